//! The built-in examples, usable without any file: CLAMP's box-closing skill (the six kinesthetic
//! JACO2 demonstrations of `data/box_closing/`, compiled in) with its new start and new obstacle,
//! GPMP2's WAM planning example, and synthetic 2D point-robot skills of any length. `clamp bench`
//! times them, tests and the demo reuse them, so every figure refers to one definition.
//!
//! The numbers come from `reference/gpmp2_datasets.md` (GPMP2's WAM example; CLAMP's reproduction
//! environment).

use crate::demonstration::{self, io::LoadSettings, Alignment, Demonstration, PrepareSettings};
use crate::problem::init::{self, TrackingSettings};
use crate::problem::planning::{robot_planning_problem, Boundary, PlanningSettings};
use crate::problem::reproduction::{reproduction_problem, ReproductionSettings, Scenario, Start};
use crate::problem::Problem;
use crate::robot::builtin::builtin;
use crate::scene::field::Field;
use crate::scene::scene::{Scene, SceneSettings};
use crate::skill::{self, LearnSettings, Skill};
use crate::solver::{Optimizer, SolverSettings};
use crate::trajectory::Trajectory;

use nalgebra::{DMatrix, DVector};
use std::path::Path;
use std::sync::Arc;

pub mod obstacle_weighted;

/// The recorded sample period of the box-closing demonstrations (their time column is rounded
/// to 0.08 s), as CLAMP learns them.
pub const BOX_CLOSING_DT: f64 = 0.16;
/// CLAMP's new end-effector start for the box-closing reproduction, metres.
pub const BOX_CLOSING_START: [f64; 3] = [0.2054, -0.4722, 0.2625];
/// The JACO2 configuration CLAMP initialises from, in the model's joint convention (CLAMP's
/// first joint is the negative of the model's).
pub const JACO2_SEED: [f64; 6] = [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83];
/// CLAMP's new obstacle, one of its rows [cx, cy, cz, length_x, width_y, height_z], metres, in
/// its 200³ grid at 0.01 m from (−1, −1, −1).
pub const BOX_CLOSING_OBSTACLE_SCENE: &str =
    include_str!("../data/scenes/box_closing_obstacle.json");
/// The paper's failure case: an obstacle in front of the box, where the arm must slide the lid
/// shut. The robot can avoid it but then cannot complete the skill, which `clamp check`'s
/// success score must catch.
pub const BOX_CLOSING_BLOCKED_SCENE: &str = include_str!("../data/scenes/box_closing_blocked.json");
/// σ_obs of the blocked reproduction: tighter than CLAMP's 0.05, so that the optimiser keeps
/// the arm clear of the obstacle (with 0.05 it prefers to graze it) and the failure is one of
/// the skill, not a collision.
pub const BOX_CLOSING_BLOCKED_COST_SIGMA: f64 = 0.01;
/// GPMP2's WAM example: start and goal configurations (rad), at rest.
pub const WAM_START: [f64; 7] = [-0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2];
/// The goal configuration of GPMP2's WAM example (rad), at rest.
pub const WAM_GOAL: [f64; 7] = [0.0, 0.94, 0.0, 1.6, 0.0, -0.919, 1.55];

const BOX_CLOSING_FILES: [(&str, &str); 6] = [
    (
        "demo_01.csv",
        include_str!("../data/box_closing/demo_01.csv"),
    ),
    (
        "demo_02.csv",
        include_str!("../data/box_closing/demo_02.csv"),
    ),
    (
        "demo_03.csv",
        include_str!("../data/box_closing/demo_03.csv"),
    ),
    (
        "demo_04.csv",
        include_str!("../data/box_closing/demo_04.csv"),
    ),
    (
        "demo_05.csv",
        include_str!("../data/box_closing/demo_05.csv"),
    ),
    (
        "demo_06.csv",
        include_str!("../data/box_closing/demo_06.csv"),
    ),
];

/// A problem ready to solve: what to optimise, where to start, and how.
#[derive(Clone, Debug)]
pub struct Example {
    /// A human-readable title, e.g. `reaching among boxes (jaco2-7)`, for reports and benchmarks.
    pub name: String,
    /// The factor graph to optimise.
    pub problem: Problem,
    /// The trajectory the optimiser starts from.
    pub initial: Trajectory,
    /// The solver settings to optimise it with.
    pub settings: SolverSettings,
    /// The new situation of a reproduction (`None` for planning).
    pub scenario: Option<Scenario>,
}

/// The six box-closing demonstrations (t, p, ṗ; samples every [`BOX_CLOSING_DT`]).
pub fn box_closing_demonstrations() -> crate::error::Result<Vec<Demonstration>> {
    let load = LoadSettings {
        delta_t: Some(BOX_CLOSING_DT),
        ..LoadSettings::default()
    };
    BOX_CLOSING_FILES
        .iter()
        .map(|(name, text)| {
            let path = Path::new("data/box_closing").join(name);
            Ok(demonstration::io::parse_csv(text, &path, &load)?)
        })
        .collect()
}

/// The box-closing skill as CLAMP learns it: no time alignment (the demonstrations are equally
/// long), one support state per sample, per-axis models, λ = 1e-10.
pub fn box_closing_skill() -> crate::error::Result<Skill> {
    learn_unaligned(&box_closing_demonstrations()?, &LearnSettings::default())
}

/// Learns from demonstrations that are already aligned and equally long: one support state per
/// sample, no time warping.
pub fn learn_unaligned(
    demos: &[Demonstration],
    settings: &LearnSettings,
) -> crate::error::Result<Skill> {
    let set = demonstration::prepare(
        demos,
        &PrepareSettings {
            alignment: Alignment::None,
            ..PrepareSettings::default()
        },
    )?;
    Ok(skill::learn(&set, settings)?)
}

/// CLAMP's new obstacle as a field (200³ nodes; about a second to sample).
pub fn box_closing_obstacle_field() -> crate::error::Result<Field> {
    scene_field(&scene(
        BOX_CLOSING_OBSTACLE_SCENE,
        "box_closing_obstacle.json",
    )?)
}

/// A built-in scene (JSON text) read as if from the file `name`.
pub fn scene(json: &str, name: &str) -> crate::error::Result<Scene> {
    Ok(Scene::from_json(json, name, Path::new("."))?)
}

/// A scene's field, sampled on its grid with the default settings.
pub fn scene_field(scene: &Scene) -> crate::error::Result<Field> {
    Ok(scene.field(&SceneSettings::default(), &crate::progress::Silent)?)
}

/// CLAMP's box-closing reproduction on the JACO2 from its new start, with CLAMP's settings and
/// the prior-tracking initialisation seeded at [`JACO2_SEED`]; with `obstacle`, its new obstacle.
pub fn box_closing_reproduction(
    skill: &Skill,
    obstacle: Option<Arc<Field>>,
) -> crate::error::Result<Example> {
    box_closing_reproduction_with(skill, obstacle, &ReproductionSettings::default())
}

/// CLAMP's new situation for the box-closing skill: its new start position, no goal.
pub fn box_closing_scenario() -> Scenario {
    from_start(Start::Position(DVector::from_row_slice(&BOX_CLOSING_START)))
}

/// A new situation that sets only the start: the skill decides where the reproduction ends.
fn from_start(start: Start) -> Scenario {
    Scenario {
        start,
        goal: None,
        via: Vec::new(),
    }
}

/// The reproduction of `skill` by the built-in robot `robot` in `scenario` (with `obstacle`,
/// among its obstacles), with CLAMP's solver settings and the prior-tracking initialisation,
/// its IK seeded at `seed` (else at the robot's own start).
fn reproduction_example(
    name: String,
    skill: &Skill,
    robot: &str,
    obstacle: Option<Arc<Field>>,
    scenario: Scenario,
    seed: Option<&[f64]>,
    settings: &ReproductionSettings,
) -> crate::error::Result<Example> {
    let robot = Arc::new(builtin(robot)?);
    let problem = reproduction_problem(skill, robot.clone(), obstacle, &scenario, settings)?;
    let seed = seed.map(DVector::from_row_slice);
    let initial = init::track_skill(
        skill,
        &robot,
        &scenario,
        seed.as_ref(),
        &TrackingSettings::default(),
    )?;
    Ok(Example {
        name,
        problem,
        initial,
        settings: SolverSettings::clamp(),
        scenario: Some(scenario),
    })
}

/// [`box_closing_reproduction`] with other reproduction settings.
pub fn box_closing_reproduction_with(
    skill: &Skill,
    obstacle: Option<Arc<Field>>,
    settings: &ReproductionSettings,
) -> crate::error::Result<Example> {
    let name = if obstacle.is_some() {
        "box closing (jaco2, obstacle)"
    } else {
        "box closing (jaco2)"
    };
    reproduction_example(
        name.into(),
        skill,
        "jaco2",
        obstacle,
        box_closing_scenario(),
        Some(&JACO2_SEED),
        settings,
    )
}

/// GPMP2's WAM example (`BatchTrajOptimize3DArm` with its settings: 10 intervals over 2 s,
/// obs_check_inter 9, cost_sigma 0.02, ε 0.2) in `field` — the WAMDeskDataset for the published
/// numbers — with LM and the rest of GPMP2's optimiser settings ([`SolverSettings::gpmp2_planning`]:
/// λ₀ = 100, at most 50 iterations, relative threshold 1e-2).
pub fn wam_planning(field: Option<Arc<Field>>) -> crate::error::Result<Example> {
    let robot = Arc::new(builtin("wam")?);
    let start = Boundary::at_rest(DVector::from_row_slice(&WAM_START));
    let goal = Boundary::at_rest(DVector::from_row_slice(&WAM_GOAL));
    let settings = PlanningSettings {
        total_step: 10,
        total_time: 2.0,
        epsilon: 0.2,
        cost_sigma: 0.02,
        obs_check_inter: 9,
        ..PlanningSettings::default()
    };
    let name = if field.is_some() {
        "GPMP2 WAM example"
    } else {
        "GPMP2 WAM example (free space)"
    };
    let problem = robot_planning_problem(robot, field, &start, &goal, &settings)?;
    let initial = init::straight_line(&start.conf, &goal.conf, 10, problem.delta_t())?;
    Ok(Example {
        name: name.into(),
        problem,
        initial,
        settings: SolverSettings {
            optimizer: Optimizer::LevenbergMarquardt,
            ..SolverSettings::gpmp2_planning()
        },
        scenario: None,
    })
}

/// Seven synthetic 2D demonstrations of `num_states` samples, Δt = 0.05 s: a reach along x with
/// a sideways arc, each with its own start offset, arc height and timing, plus small
/// deterministic jitter so that no covariance is degenerate (velocities: the exact derivative
/// plus jitter).
pub fn point2d_demonstrations(num_states: usize) -> crate::error::Result<Vec<Demonstration>> {
    if num_states < 2 {
        return Err(crate::error::Error::invalid(
            "a demonstration needs at least 2 samples",
        ));
    }
    let dt = 0.05;
    let duration = dt * (num_states - 1) as f64;
    let mut jitter = Jitter(0x2545_f491_4f6c_dd1d);
    (0..7)
        .map(|m| {
            // Start offset, arc height and timing vary independently across the demonstrations
            // (the index permutations keep them from being collinear, which would make the start
            // covariance singular).
            let (a, b, c) = (
                m as f64 - 3.0,
                ((3 * m) % 7) as f64 - 3.0,
                ((2 * m + 1) % 7) as f64 - 3.0,
            );
            let (x0, y0) = (0.02 * a, 0.015 * b);
            let (height, lead) = (0.3 + 0.02 * c, 0.04 * b);
            let mut positions = DMatrix::zeros(2, num_states);
            let mut velocities = DMatrix::zeros(2, num_states);
            for j in 0..num_states {
                let (sigma, dsigma) = warped_progress(j, num_states, lead, duration);
                let phase = std::f64::consts::PI * sigma;
                let noise = (jitter.next() * 1e-4, jitter.next() * 1e-4);
                positions[(0, j)] = x0 + sigma + noise.0;
                positions[(1, j)] = y0 * (1.0 - sigma) + height * phase.sin() + noise.1;
                velocities[(0, j)] = dsigma + jitter.next() * 1e-3;
                velocities[(1, j)] = (-y0 + height * std::f64::consts::PI * phase.cos()) * dsigma
                    + jitter.next() * 1e-3;
            }
            synthetic_demonstration(
                format!("synthetic 2D demo {}", m + 1),
                dt,
                positions,
                velocities,
            )
        })
        .collect()
}

/// The skill of [`point2d_demonstrations`] (no alignment; per-axis; CLAMP's λ).
pub fn point2d_skill(num_states: usize) -> crate::error::Result<Skill> {
    learn_unaligned(
        &point2d_demonstrations(num_states)?,
        &LearnSettings {
            leave_one_out: false,
            ..LearnSettings::default()
        },
    )
}

/// The 2D skill reproduced by the point robot from a start 5 cm off the demonstrations' mean
/// start, no obstacle: a linear-Gaussian problem.
pub fn point2d_reproduction(skill: &Skill) -> crate::error::Result<Example> {
    let start = skill.initial_mean().rows(0, 2) + DVector::from_row_slice(&[0.03, -0.04]);
    reproduction_example(
        format!("2D point skill, N = {}", skill.num_intervals()),
        skill,
        "point2d",
        None,
        from_start(Start::Configuration(start)),
        None,
        &ReproductionSettings::default(),
    )
}

/// The three boxes of the 7-DOF reaching skill: a tall box between the reach's start and goal,
/// one beside the goal and one beside the start, on a 1 cm grid covering the arm's workspace.
pub const REACHING_BOXES_SCENE: &str = include_str!("../data/scenes/reaching_boxes.json");
/// Sample period of the reaching demonstrations.
pub const REACHING_DT: f64 = 0.02;
/// Where the demonstrations of the reaching skill start on average, metres.
pub const REACHING_START: [f64; 3] = [0.45, -0.35, 0.25];
/// Where the demonstrations of the reaching skill end on average, metres.
pub const REACHING_GOAL: [f64; 3] = [0.40, 0.35, 0.20];
/// The reproduction's new start: 7 cm off the demonstrations' mean start in x and y and 3 cm
/// higher, outside their ±3 cm spread.
pub const REACHING_NEW_START: [f64; 3] = [0.38, -0.42, 0.28];
/// A JACO2 (7 dof) configuration from which IK reaches the new start with the hand above the
/// boxes and the elbow out to the side.
pub const JACO2_7_SEED: [f64; 7] = [-0.9, 4.0, 0.0, 2.0, 0.0, 4.0, 0.0];

/// Nine synthetic demonstrations of a reach among [`REACHING_BOXES_SCENE`]'s boxes, 250 samples
/// [`REACHING_DT`] apart: from around [`REACHING_START`] to around [`REACHING_GOAL`] along a
/// minimum-jerk profile, arcing over the tall box, each with its own start and goal offsets (up
/// to 3 cm), arc height and timing, plus small deterministic jitter; velocities are the exact
/// derivative plus jitter.
pub fn reaching_demonstrations() -> crate::error::Result<Vec<Demonstration>> {
    let samples = 250;
    let duration = REACHING_DT * (samples - 1) as f64;
    let mut jitter = Jitter(0x9e37_79b9_7f4a_7c15);
    (0..9)
        .map(|m| {
            // Offsets and shape vary independently across the demonstrations (the index
            // permutations keep them from being collinear).
            let centred = |k: usize| (k % 9) as f64 / 4.0 - 1.0; // in [−1, 1]
            let start = [
                REACHING_START[0] + 0.03 * centred(m),
                REACHING_START[1] + 0.03 * centred(4 * m + 1),
                REACHING_START[2] + 0.03 * centred(2 * m + 3),
            ];
            let goal = [
                REACHING_GOAL[0] + 0.02 * centred(5 * m + 2),
                REACHING_GOAL[1] + 0.02 * centred(7 * m + 4),
                REACHING_GOAL[2] + 0.02 * centred(8 * m + 6),
            ];
            let height = 0.25 + 0.03 * centred(3 * m + 5);
            let lead = 0.15 * centred(6 * m + 7);
            let mut positions = DMatrix::zeros(3, samples);
            let mut velocities = DMatrix::zeros(3, samples);
            for j in 0..samples {
                let (sigma, dsigma) = warped_progress(j, samples, lead, duration);
                // Minimum-jerk progress h(σ) and its derivative.
                let h = sigma.powi(3) * (10.0 - 15.0 * sigma + 6.0 * sigma * sigma);
                let dh = 30.0 * sigma * sigma * (1.0 - sigma).powi(2) * dsigma;
                let arc = std::f64::consts::PI * h;
                for a in 0..3 {
                    let (mut p, mut v) = (
                        start[a] + (goal[a] - start[a]) * h,
                        (goal[a] - start[a]) * dh,
                    );
                    if a == 2 {
                        p += height * arc.sin();
                        v += height * std::f64::consts::PI * arc.cos() * dh;
                    }
                    positions[(a, j)] = p + jitter.next() * 1e-4;
                    velocities[(a, j)] = v + jitter.next() * 1e-3;
                }
            }
            synthetic_demonstration(
                format!("synthetic reaching demo {}", m + 1),
                REACHING_DT,
                positions,
                velocities,
            )
        })
        .collect()
}

/// The reaching skill (no alignment, per-axis, CLAMP's λ).
pub fn reaching_skill() -> crate::error::Result<Skill> {
    learn_unaligned(&reaching_demonstrations()?, &LearnSettings::default())
}

/// The reaching skill reproduced by the 7-dof JACO2 from [`REACHING_NEW_START`] among the three
/// boxes (`field`, from [`REACHING_BOXES_SCENE`]), with CLAMP's settings and the prior-tracking
/// initialisation seeded at [`JACO2_7_SEED`].
pub fn reaching_reproduction(skill: &Skill, field: Arc<Field>) -> crate::error::Result<Example> {
    reproduction_example(
        "reaching among boxes (jaco2-7)".into(),
        skill,
        "jaco2-7",
        Some(field),
        from_start(Start::Position(DVector::from_row_slice(
            &REACHING_NEW_START,
        ))),
        Some(&JACO2_7_SEED),
        &ReproductionSettings::default(),
    )
}

/// A circle on the 2D skill's path ([`point2d_demonstrations`] peak near x = 0.5).
pub const POINT2D_OBSTACLE_SCENE: &str = include_str!("../data/scenes/point2d_obstacle.json");
/// A circle on the path of the planar 3-link arm's 2D skill (shifted by [`PLANAR_ARM_OFFSET`]),
/// near its peak.
pub const PLANAR_ARM_OBSTACLE_SCENE: &str = include_str!("../data/scenes/planar_arm_obstacle.json");
/// Where the planar arm's 2D skill is demonstrated: [`point2d_demonstrations`] moved by this.
pub const PLANAR_ARM_OFFSET: [f64; 2] = [0.2, 0.6];
/// A planar 3-link configuration (elbow up) from which IK reaches the shifted skill's start.
pub const PLANAR_ARM_SEED: [f64; 3] = [0.3, 1.6, -0.6];

/// The 2D skill reproduced by the point robot from [`point2d_reproduction`]'s start around the
/// circle of [`POINT2D_OBSTACLE_SCENE`].
pub fn point2d_obstacle_reproduction(
    skill: &Skill,
    field: Arc<Field>,
) -> crate::error::Result<Example> {
    let mut example = point2d_reproduction(skill)?;
    let scenario = example.scenario.clone().expect("a reproduction");
    let robot = Arc::new(builtin("point2d")?);
    example.problem = reproduction_problem(
        skill,
        robot,
        Some(field),
        &scenario,
        &ReproductionSettings::default(),
    )?;
    example.name = format!(
        "2D point skill around a circle, N = {}",
        skill.num_intervals()
    );
    Ok(example)
}

/// [`point2d_demonstrations`] moved by [`PLANAR_ARM_OFFSET`], learned as [`point2d_skill`].
pub fn planar_arm_skill(num_states: usize) -> crate::error::Result<Skill> {
    let offset = DVector::from_row_slice(&PLANAR_ARM_OFFSET);
    let demos = point2d_demonstrations(num_states)?
        .into_iter()
        .map(|mut d| {
            for mut column in d.positions.column_iter_mut() {
                column += &offset;
            }
            Ok(Demonstration::new(
                d.name,
                d.times,
                d.positions,
                d.velocities,
            )?)
        })
        .collect::<crate::error::Result<Vec<_>>>()?;
    learn_unaligned(
        &demos,
        &LearnSettings {
            leave_one_out: false,
            ..LearnSettings::default()
        },
    )
}

/// The planar 3-link arm (one redundant joint) reproducing [`planar_arm_skill`] from a start 5 cm
/// off the demonstrations' mean start, around the circle of [`PLANAR_ARM_OBSTACLE_SCENE`].
pub fn planar_arm_reproduction(skill: &Skill, field: Arc<Field>) -> crate::error::Result<Example> {
    let start = skill.initial_mean().rows(0, 2) + DVector::from_row_slice(&[0.03, -0.04]);
    reproduction_example(
        format!(
            "2D skill on a planar 3-link arm around a circle, N = {}",
            skill.num_intervals()
        ),
        skill,
        "planar-3link",
        Some(field),
        from_start(Start::Position(start)),
        Some(&PLANAR_ARM_SEED),
        &ReproductionSettings::default(),
    )
}

/// The replanning example's scene before the obstacle moves: a ball behind the planar 2-link
/// arm, far from its path.
pub const REPLAN_SCENE: &str = include_str!("../data/scenes/replan_planar_arm.json");
/// The same ball moved into the arm's path: the tip of the original plan passes through it at
/// t ≈ 1.1 s.
pub const REPLAN_MOVED_SCENE: &str = include_str!("../data/scenes/replan_planar_arm_moved.json");
/// The planar 2-link arm's start configuration in the replanning example, rad, at rest.
pub const REPLAN_START: [f64; 2] = [-0.2, 0.9];
/// Its goal configuration, rad, at rest.
pub const REPLAN_GOAL: [f64; 2] = [1.6, 0.3];
/// When the obstacle is seen to have moved, seconds after the start (the arm is then between
/// support states 5 and 6).
pub const REPLAN_AT: f64 = 0.55;

/// An obstacle moves into the path mid-motion: the planar 2-link arm from [`REPLAN_START`] to
/// [`REPLAN_GOAL`] (20 intervals over 2 s, σ_obs = 0.05, GPMP2's other settings), planned among
/// [`REPLAN_SCENE`] and replanned at [`REPLAN_AT`] among [`REPLAN_MOVED_SCENE`].
#[derive(Clone, Debug)]
pub struct ReplanningExample {
    /// The arm.
    pub robot: Arc<crate::robot::RobotModel>,
    /// The obstacles it was planned among.
    pub before: crate::environment::Environment,
    /// The obstacles after the ball moved.
    pub moved: crate::environment::Environment,
    /// Start and goal, at rest.
    pub start: Boundary,
    /// The goal.
    pub goal: Boundary,
    /// GPMP2's planning settings for it.
    pub settings: PlanningSettings,
    /// GPMP2's optimiser settings (dogleg, 50 iterations, relative threshold 10⁻²).
    pub solver: SolverSettings,
    /// When to replan, seconds.
    pub at: f64,
}

/// The [`ReplanningExample`].
pub fn replanning_example() -> crate::error::Result<ReplanningExample> {
    let environment = |json, name| -> crate::error::Result<crate::environment::Environment> {
        let scene = scene(json, name)?;
        Ok(crate::environment::Environment {
            field: Arc::new(scene_field(&scene)?),
            scene: Some(scene),
        })
    };
    Ok(ReplanningExample {
        robot: Arc::new(builtin("planar-2link")?),
        before: environment(REPLAN_SCENE, "replan_planar_arm.json")?,
        moved: environment(REPLAN_MOVED_SCENE, "replan_planar_arm_moved.json")?,
        start: Boundary::at_rest(DVector::from_row_slice(&REPLAN_START)),
        goal: Boundary::at_rest(DVector::from_row_slice(&REPLAN_GOAL)),
        settings: PlanningSettings {
            total_step: 20,
            total_time: 2.0,
            // Firmer than GPMP2's default 0.1, which lets the replanned arm pass the ball
            // within millimetres.
            cost_sigma: 0.05,
            ..PlanningSettings::default()
        },
        solver: SolverSettings::gpmp2_planning(),
        at: REPLAN_AT,
    })
}

/// The progress σ of sample `j` of `samples` (s = j / (samples − 1)) along a synthetic
/// demonstration whose time runs slightly early or late, σ(s) = s + lead·s(1 − s), and its rate
/// dσ/dt over `duration` seconds.
fn warped_progress(j: usize, samples: usize, lead: f64, duration: f64) -> (f64, f64) {
    let s = j as f64 / (samples - 1) as f64;
    let sigma = s + lead * s * (1.0 - s);
    let dsigma = (1.0 + lead * (1.0 - 2.0 * s)) / duration;
    (sigma, dsigma)
}

/// A synthetic demonstration sampled every `dt` seconds from time 0.
fn synthetic_demonstration(
    name: String,
    dt: f64,
    positions: DMatrix<f64>,
    velocities: DMatrix<f64>,
) -> crate::error::Result<Demonstration> {
    let times = (0..positions.ncols()).map(|j| j as f64 * dt).collect();
    Ok(Demonstration::new(
        name,
        times,
        positions,
        Some(velocities),
    )?)
}

/// A small xorshift generator in [−1, 1), so the synthetic data are the same everywhere.
struct Jitter(u64);

impl Jitter {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}
