//! The obstacle-weighted learning example (docs/learning.md): a 2D reach demonstrated
//! [`DEMOS`] times, each time with a disc in the way at another place along it, so each
//! demonstration detours somewhere else. The skill is learned unweighted and obstacle-weighted
//! ([`mod@crate::skill::obstacle_weights`], one scene per demonstration) and reproduced by the point
//! robot from the demonstrations' mean start (a) with no obstacle and (b) with a disc where no
//! demonstration had one ([`MOVED_DISC`]). Each reproduction is scored by how far it strays from
//! the demonstrations' unobstructed mean: at every state, the mean of the demonstrations that are
//! farther than ε from their own disc there.

use super::{synthetic_demonstration, warped_progress, Jitter};
use crate::demonstration::{self, Alignment, Demonstration, PrepareSettings, TrainingSet};
use crate::problem::init::{self, TrackingSettings};
use crate::problem::reproduction::{reproduction_problem, ReproductionSettings, Scenario, Start};
use crate::robot::builtin::builtin;
use crate::scene::field::Field;
use crate::scene::scene::{Scene, SceneSettings};
use crate::skill::{
    self, learn_obstacle_weighted, DemoScenes, LearnSettings, ObstacleWeighting, ObstacleWeights,
    RecordedScene, Skill,
};
use crate::solver::{self, Backend, SolverSettings};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How many demonstrations.
pub const DEMOS: usize = 8;
/// Samples per demonstration (the support states N + 1).
pub const STATES: usize = 61;
/// Sample period, seconds.
pub const DT: f64 = 0.05;
/// The reach: x goes from 0 to this, metres.
pub const REACH: f64 = 3.0;
/// The reach's sideways arc: y = ARC·sin(π s) at progress s.
pub const ARC: f64 = 0.2;
/// Radius of every disc, metres.
pub const DISC_RADIUS: f64 = 0.12;
/// The disc of reproduction (b), on the unobstructed path at progress 0.5, between the discs of
/// the two middle demonstrations.
pub const MOVED_DISC: [f64; 2] = [0.5 * REACH, ARC];

/// σ_obs of reproduction (b)'s obstacle factors, as [`super::BOX_CLOSING_BLOCKED_COST_SIGMA`]:
/// the obstacle-weighted skill is confident where the demonstrations agree (its covariances no
/// longer hold their detours), and with CLAMP's 0.05 its reproduction goes through the disc
/// (measured: 9 cm deep), so the obstacle factors must weigh more.
pub const MOVED_COST_SIGMA: f64 = 0.01;

/// Where the disc of demonstration m stood: on the unobstructed path, at progress 0.2 to 0.8.
pub fn disc_center(m: usize) -> [f64; 2] {
    let s = 0.2 + 0.6 * m as f64 / (DEMOS - 1) as f64;
    [REACH * s, ARC * (PI * s).sin()]
}

/// A 2D scene file with one disc of [`DISC_RADIUS`] at `center` and a grid over the reach.
pub fn disc_scene_json(center: [f64; 2]) -> String {
    format!(
        "{{\n  \"grid\": {{\"origin\": [-0.5, -0.8], \"cell_size\": 0.01, \"dims\": [401, 201]}},\n  \
         \"spheres\": [{{\"center\": [{}, {}], \"radius\": {DISC_RADIUS}}}]\n}}\n",
        center[0], center[1]
    )
}

/// The demonstrations: progress s(t) with its own timing per demonstration, x = REACH·s,
/// y = ARC·sin(π s) scaled by ±15 %, plus a sway of up to ±3 cm·sin(2π s), plus a start offset
/// that fades out, plus a bump over the demonstration's disc
/// clearing it by 5 to 10 cm, plus small deterministic jitter (velocities: the exact derivative
/// plus jitter).
pub fn demonstrations() -> crate::error::Result<Vec<Demonstration>> {
    let duration = DT * (STATES - 1) as f64;
    let mut jitter = Jitter(0x5851_f42d_4c95_7f2d);
    (0..DEMOS)
        .map(|m| {
            // Start offset, timing, arc height and a sideways sway vary independently across
            // the demonstrations (the index permutations keep them from being collinear), so
            // that the demonstrations free of their disc at a state still span its position and
            // velocity: a weighted fit rests on them alone.
            let centred = |i: usize| (i % DEMOS) as f64 / (DEMOS - 1) as f64 - 0.5;
            let (a, b, c, e) = (
                centred(3 * m),
                centred(5 * m + 2),
                centred(7 * m + 3),
                centred(3 * m + 5),
            );
            let (x0, y0, lead) = (0.04 * a, 0.04 * b, 0.1 * a);
            let (arc, sway) = (ARC * (1.0 + 0.3 * c), 0.06 * e);
            let [cx, _] = disc_center(m);
            let clearance = 0.05 + 0.05 * (b + 0.5);
            let (height, width) = (DISC_RADIUS + clearance, 0.25);
            let mut positions = DMatrix::zeros(2, STATES);
            let mut velocities = DMatrix::zeros(2, STATES);
            for j in 0..STATES {
                let (s, ds) = warped_progress(j, STATES, lead, duration);
                let x = x0 * (1.0 - s) + REACH * s;
                let dx = (REACH - x0) * ds;
                let u = (x - cx) / width;
                let bump = height * (-u * u).exp();
                let dbump = bump * (-2.0 * u / width) * dx;
                positions[(0, j)] = x + jitter.next() * 1e-3;
                positions[(1, j)] = y0 * (1.0 - s)
                    + arc * (PI * s).sin()
                    + sway * (2.0 * PI * s).sin()
                    + bump
                    + jitter.next() * 1e-3;
                velocities[(0, j)] = dx + jitter.next() * 1e-2;
                velocities[(1, j)] =
                    (-y0 + arc * PI * (PI * s).cos() + sway * 2.0 * PI * (2.0 * PI * s).cos()) * ds
                        + dbump
                        + jitter.next() * 1e-2;
            }
            synthetic_demonstration(format!("detour demo {}", m + 1), DT, positions, velocities)
        })
        .collect()
}

/// How far a reproduction strays from the demonstrations' unobstructed mean.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Deviation {
    /// The mean distance, metres, over the states scored.
    pub mean: f64,
    /// The largest distance, metres, over the states scored.
    pub max: f64,
    /// How many states were scored.
    pub states: usize,
}

/// One skill's results.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The skill.
    pub skill: Skill,
    /// Reproduction (a), no obstacle: positions, 2 × (N + 1).
    pub free_path: DMatrix<f64>,
    /// Reproduction (b), around [`MOVED_DISC`]: positions, 2 × (N + 1).
    pub moved_path: DMatrix<f64>,
    /// (a) against the unobstructed mean, every state.
    pub free: Deviation,
    /// (b) against the unobstructed mean, over the states farther than [`DISC_RADIUS`] + ε from
    /// the moved disc.
    pub moved: Deviation,
    /// (b)'s least signed distance to the moved disc, metres.
    pub moved_clearance: f64,
    /// The skill's prior mean against the unobstructed mean, every state.
    pub prior_mean: Deviation,
}

/// The whole study.
#[derive(Clone, Debug)]
pub struct Study {
    /// The demonstrations as recorded.
    pub demonstrations: Vec<Demonstration>,
    /// Each demonstration's scene file (JSON), in order.
    pub scene_files: Vec<String>,
    /// The moved disc's scene file (JSON).
    pub moved_scene_file: String,
    /// The moved disc's field, for reproduction (b) and the figure.
    pub moved_field: Arc<Field>,
    /// The demonstrations aligned (none needed: same duration) and resampled.
    pub set: TrainingSet,
    /// The weights of the obstacle-weighted fit.
    pub weights: ObstacleWeights,
    /// The demonstrations' unobstructed mean, 2 × (N + 1).
    pub unobstructed_mean: DMatrix<f64>,
    /// Learned without weights.
    pub unweighted: Outcome,
    /// Learned obstacle-weighted (CLAMP's ε and σ).
    pub weighted: Outcome,
}

impl Study {
    /// Writes the inputs as `clamp learn` reads them into `dir`: `demo_<m>.csv` (t, x, y, vx,
    /// vy) and `scene_<m>.json` for m = 1..=[`DEMOS`], and `moved_disc.json`. Returns the
    /// demonstration and scene paths, in order.
    pub fn write_inputs(&self, dir: &Path) -> std::io::Result<(Vec<PathBuf>, Vec<PathBuf>)> {
        use std::fmt::Write as _;
        let (mut demos, mut scenes) = (Vec::new(), Vec::new());
        for (m, demo) in self.demonstrations.iter().enumerate() {
            let mut csv = String::from("t,x,y,vx,vy\n");
            let p = &demo.positions;
            if let Some(v) = &demo.velocities {
                for (j, t) in demo.times.iter().enumerate() {
                    // Rust prints the shortest text that reads back to the same number.
                    let _ = writeln!(
                        csv,
                        "{t},{},{},{},{}",
                        p[(0, j)],
                        p[(1, j)],
                        v[(0, j)],
                        v[(1, j)]
                    );
                }
            }
            let demo_file = dir.join(format!("demo_{}.csv", m + 1));
            std::fs::write(&demo_file, csv)?;
            let scene_file = dir.join(format!("scene_{}.json", m + 1));
            std::fs::write(&scene_file, &self.scene_files[m])?;
            demos.push(demo_file);
            scenes.push(scene_file);
        }
        std::fs::write(dir.join("moved_disc.json"), &self.moved_scene_file)?;
        Ok((demos, scenes))
    }
}

/// Runs the study: learning, four point-robot reproductions with the Rust solver, the scores.
pub fn run() -> crate::error::Result<Study> {
    let demonstrations = demonstrations()?;
    let set = demonstration::prepare(
        &demonstrations,
        &PrepareSettings {
            alignment: Alignment::None,
            ..PrepareSettings::default()
        },
    )?;
    let scene_files: Vec<String> = (0..DEMOS)
        .map(|m| disc_scene_json(disc_center(m)))
        .collect();
    let scenes = scene_files
        .iter()
        .enumerate()
        .map(|(m, json)| {
            let name = format!("scene_{}.json", m + 1);
            Ok(RecordedScene::from_scene(
                name.clone(),
                Scene::from_json(json, &name, Path::new("."))?,
            ))
        })
        .collect::<crate::error::Result<Vec<_>>>()?;
    let settings = LearnSettings::default();
    let weighting = ObstacleWeighting::default();
    let unweighted = skill::learn(&set, &settings)?;
    let (weighted, weights) =
        learn_obstacle_weighted(&set, &settings, DemoScenes::PerDemo(&scenes), &weighting)?;
    let unobstructed_mean = unobstructed_mean(&set, &weights);

    let moved_scene_file = disc_scene_json(MOVED_DISC);
    let moved_scene = Scene::from_json(&moved_scene_file, "moved_disc.json", Path::new("."))?;
    let moved_field =
        Arc::new(moved_scene.field(&SceneSettings::default(), &crate::progress::Silent)?);
    let near_moved = |p: DVectorView| {
        ((p[0] - MOVED_DISC[0]).powi(2) + (p[1] - MOVED_DISC[1]).powi(2)).sqrt()
            < DISC_RADIUS + weighting.epsilon
    };
    let scored: Vec<usize> = (0..set.num_states())
        .filter(|&i| !near_moved(unobstructed_mean.column(i)))
        .collect();
    let all: Vec<usize> = (0..set.num_states()).collect();
    let outcome = |skill: Skill| -> crate::error::Result<Outcome> {
        let start = unobstructed_mean.column(0).into_owned();
        let free_path = reproduce(&skill, &start, None, MOVED_COST_SIGMA)?;
        let moved_path = reproduce(&skill, &start, Some(moved_field.clone()), MOVED_COST_SIGMA)?;
        let moved_clearance = (0..moved_path.ncols())
            .map(|i| {
                moved_scene
                    .signed_distance(moved_path.column(i).as_slice())
                    .unwrap_or(f64::INFINITY)
            })
            .fold(f64::INFINITY, f64::min);
        let mean = skill.mean().rows(0, 2).into_owned();
        Ok(Outcome {
            prior_mean: deviation(&mean, &unobstructed_mean, &all),
            free: deviation(&free_path, &unobstructed_mean, &all),
            moved: deviation(&moved_path, &unobstructed_mean, &scored),
            skill,
            free_path,
            moved_path,
            moved_clearance,
        })
    };
    Ok(Study {
        unweighted: outcome(unweighted)?,
        weighted: outcome(weighted)?,
        demonstrations,
        scene_files,
        moved_scene_file,
        moved_field,
        set,
        weights,
        unobstructed_mean,
    })
}

type DVectorView<'a> = nalgebra::DVectorView<'a, f64>;

/// At every state, the mean position of the demonstrations farther than ε from their own disc
/// there (of all of them where none is).
fn unobstructed_mean(set: &TrainingSet, weights: &ObstacleWeights) -> DMatrix<f64> {
    let k = set.dims();
    DMatrix::from_fn(k, set.num_states(), |a, i| {
        let free: Vec<usize> = (0..set.num_demos())
            .filter(|&m| weights.distances[(m, i)] >= weights.settings.epsilon)
            .collect();
        let used: Vec<usize> = if free.is_empty() {
            (0..set.num_demos()).collect()
        } else {
            free
        };
        used.iter().map(|&m| set.demo(m)[(a, i)]).sum::<f64>() / used.len() as f64
    })
}

fn deviation(path: &DMatrix<f64>, reference: &DMatrix<f64>, states: &[usize]) -> Deviation {
    let d: Vec<f64> = states
        .iter()
        .map(|&i| (path.column(i) - reference.column(i)).norm())
        .collect();
    Deviation {
        mean: d.iter().sum::<f64>() / d.len().max(1) as f64,
        max: d.iter().copied().fold(0.0, f64::max),
        states: d.len(),
    }
}

/// The point robot's reproduction of `skill` from `start` (no goal), among `obstacle` with
/// obstacle factors of σ_obs `cost_sigma`, with CLAMP's other settings and the Rust solver:
/// positions, 2 × (N + 1).
fn reproduce(
    skill: &Skill,
    start: &DVector<f64>,
    obstacle: Option<Arc<Field>>,
    cost_sigma: f64,
) -> crate::error::Result<DMatrix<f64>> {
    let robot = Arc::new(builtin("point2d")?);
    let scenario = Scenario {
        start: Start::Configuration(start.clone()),
        goal: None,
        via: Vec::new(),
    };
    let problem = reproduction_problem(
        skill,
        robot.clone(),
        obstacle,
        &scenario,
        &ReproductionSettings {
            cost_sigma,
            ..ReproductionSettings::default()
        },
    )?;
    let initial = init::track_skill(skill, &robot, &scenario, None, &TrackingSettings::default())?;
    let solution = solver::solve(Backend::Rust, &problem, &initial, &SolverSettings::clamp())?;
    let q = &solution.trajectory.positions;
    Ok(DMatrix::from_fn(2, q.len(), |a, i| q[i][a]))
}
