//! The pre-execution check of a trajectory (`clamp check`): before a robot runs it, is it free
//! of collisions with the scene as it really is, within the joint and velocity limits, and —
//! for a reproduced skill — close enough to what the demonstrations do to succeed?
//!
//! - [`collision`]: exact distances between the robot's collision shapes and the scene's
//!   obstacles along a dense GP interpolation, with FCL ([`fcl`], feature `gtsam`) or the Rust
//!   engine.
//! - [`self_collision`]: the robot's shapes against each other, on links that are not
//!   neighbours and pairs the robot's allowed list does not name.
//! - [`success`]: the demonstration-based success score (the paper's Section 6).
//! - [`orientation`]: the tool frame's departure from its start orientation, with a hold.
//! - Limits are checked here, on the same dense states.

pub mod collision;
#[cfg(feature = "gtsam")]
pub mod fcl;
pub mod orientation;
pub mod self_collision;
pub mod success;

use crate::gp;
use crate::robot::self_collision::SelfCollisionMode;
use crate::robot::RobotModel;
use crate::scene::scene::Scene;
use crate::skill::Skill;
use crate::trajectory::Trajectory;
use collision::{CollisionReport, DistanceEngine};
use nalgebra::DMatrix;
use success::SuccessReport;

/// Why a trajectory could not be checked (as against failing the check, which is a
/// [`CheckReport`] with [`Verdict::Fail`]).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// A [`CheckSettings`] value out of range.
    #[error("check setting {setting} = {value}: {reason}")]
    InvalidSetting {
        /// The setting, as its field is named.
        setting: &'static str,
        /// The value given.
        value: String,
        /// What the value must be.
        reason: String,
    },
    /// The robot and the scene cannot be checked against each other: a scene and robot of different
    /// dimensions, a robot shape other than a body sphere in a planar scene, an unusable mesh, or a
    /// pair of shapes the engine has no distance query for.
    #[error("collision geometry: {0}")]
    Geometry(String),
    /// The success score cannot be computed: the skill holds no demonstrations, its prior is
    /// degenerate, or the trajectory does not have the skill's support states, Δt or dimension.
    #[error("success score: {0}")]
    Skill(String),
    /// An error from FCL or the bridge: a C++ exception's message.
    #[error("FCL: {0}")]
    Cpp(String),
    /// [`Engine::Fcl`] asked of a build without the `gtsam` feature.
    #[error("the FCL engine is not available: this clamp was built without the `gtsam` feature (which brings the C++ side); use --engine rust, or rebuild with default features after scripts/install-deps.sh")]
    Unavailable,
    /// The robot's kinematics failed, or the trajectory has the wrong number of joints.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
}

/// Which engine computes the exact distances.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// FCL through the C++ bridge (needs the `gtsam` feature).
    Fcl,
    /// Analytic sphere distances and parry3d, in Rust.
    Rust,
}

impl Engine {
    /// FCL when the C++ side is built, Rust otherwise.
    pub fn default_available() -> Self {
        if cfg!(feature = "gtsam") {
            Engine::Fcl
        } else {
            Engine::Rust
        }
    }
}

/// How [`check_trajectory`] checks. `Default`: 10 interpolated states per interval, Qc = I, a
/// clearance of 0 (any contact fails), FCL where it is built, a limit tolerance of 1e-9, and
/// self-collision for robots that declare a collision model of their own.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckSettings {
    /// GP-interpolated states checked between two support states (GPMP2's `obs_check_inter`).
    pub states_per_interval: usize,
    /// The GP's Qc for the interpolation, a multiple of the identity (as both CLAMP and GPMP2
    /// use); the interpolation does not depend on its scale.
    pub qc: f64,
    /// The trajectory passes only if every robot shape stays farther than this from every
    /// obstacle, metres.
    pub min_clearance: f64,
    /// Which engine computes the exact distances.
    pub engine: Engine,
    /// Allowed excess over a joint or velocity limit (numerical slack), in the joint's units.
    pub limit_tolerance: f64,
    /// Whether the robot's shapes are checked against each other; by default for robots that
    /// declare a collision model of their own ([`crate::robot::self_collision`]).
    pub self_collision: SelfCollisionMode,
    /// The tool orientation the trajectory must keep from its first state, within its
    /// tolerance; `None`: not checked.
    pub orientation: Option<orientation::OrientationHold>,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            states_per_interval: 10,
            qc: 1.0,
            min_clearance: 0.0,
            engine: Engine::default_available(),
            limit_tolerance: 1e-9,
            self_collision: SelfCollisionMode::Auto,
            orientation: None,
        }
    }
}

pub use crate::robot::limits::LimitViolation;

/// Whether a trajectory may be run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every test passed.
    Pass,
    /// At least one test failed; the report's reasons say which.
    Fail,
}

impl Verdict {
    /// "pass" or "fail", as the reports write it.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The verdict and everything it rests on.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CheckReport {
    /// Pass only if every test passed.
    pub verdict: Verdict,
    /// Why it failed; empty on a pass.
    pub reasons: Vec<String>,
    /// The robot's name.
    pub robot: String,
    /// The trajectory's support states, N + 1 (a dense trajectory's samples, see `dense`).
    pub support_states: usize,
    /// Whether the trajectory checked was a dense one ([`check_dense`]): its states are samples
    /// at a controller's rate rather than a solution's support states.
    pub dense: bool,
    /// The time of the last support state, N·Δt, seconds.
    pub duration: f64,
    /// `None` when no scene was given.
    pub collision: Option<CollisionReport>,
    /// `None` when self-collision was not checked ([`CheckSettings::self_collision`]).
    pub self_collision: Option<self_collision::SelfCollisionReport>,
    /// The clearance the check required ([`CheckSettings::min_clearance`]), metres.
    pub min_clearance: f64,
    /// Each joint's worst excess over its position limits and over its velocity limit among the
    /// checked states, where it exceeds [`CheckSettings::limit_tolerance`]; empty within limits.
    pub limit_violations: Vec<LimitViolation>,
    /// `None` when no skill was given.
    pub success: Option<SuccessReport>,
    /// The tool's departure from the orientation it starts with, on the same states; `None`
    /// when no hold was asked for ([`CheckSettings::orientation`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orientation: Option<orientation::OrientationReport>,
}

impl CheckReport {
    /// Whether the trajectory passed: no reason to fail it.
    pub fn passed(&self) -> bool {
        self.reasons.is_empty()
    }
}

fn check_settings(s: &CheckSettings) -> Result<(), CheckError> {
    let bad = |setting, value: f64, reason: &str| {
        Err(CheckError::InvalidSetting {
            setting,
            value: value.to_string(),
            reason: reason.into(),
        })
    };
    if !(s.qc.is_finite() && s.qc > 0.0) {
        return bad("qc", s.qc, "must be finite and > 0");
    }
    if !s.min_clearance.is_finite() {
        return bad("min_clearance", s.min_clearance, "must be finite");
    }
    if !(s.limit_tolerance.is_finite() && s.limit_tolerance >= 0.0) {
        return bad(
            "limit_tolerance",
            s.limit_tolerance,
            "must be finite and ≥ 0",
        );
    }
    if s.states_per_interval > 1000 {
        return bad(
            "states_per_interval",
            s.states_per_interval as f64,
            "at most 1000 (the check is exact at each checked state; 10 to 50 is dense)",
        );
    }
    Ok(())
}

/// The engine `settings` ask for, loaded with the robot's shapes and the scene's obstacles.
fn make_engine(
    engine: Engine,
    shapes: &[crate::robot::collision::CollisionShape],
    obstacles: &[collision::SceneObstacle],
    planar: bool,
) -> Result<Box<dyn DistanceEngine>, CheckError> {
    match engine {
        #[cfg(feature = "gtsam")]
        Engine::Fcl => Ok(Box::new(fcl::FclEngine::new(shapes, obstacles, planar)?)),
        #[cfg(not(feature = "gtsam"))]
        Engine::Fcl => {
            let _ = planar;
            Err(CheckError::Unavailable)
        }
        Engine::Rust => Ok(Box::new(collision::RustEngine::new(shapes, obstacles)?)),
    }
}

/// How a shape at signed distance `distance` ≤ 0 meets another, for a failure's reason: the
/// depth where the engine knows it, else that it touches (a distance of 0 may be an overlap of
/// unknown depth, see [`collision`]).
fn contact(distance: f64) -> String {
    if distance < 0.0 {
        format!("is {:.4} m inside", -distance)
    } else {
        "touches or enters".to_string()
    }
}

/// The workspace states [p; ṗ] of `robot`'s end effector along `traj`, 2k × (N + 1).
pub fn workspace_states(robot: &RobotModel, traj: &Trajectory) -> Result<DMatrix<f64>, CheckError> {
    let k = robot.workspace_dim();
    let mut states = DMatrix::zeros(2 * k, traj.num_states());
    for i in 0..traj.num_states() {
        let w =
            robot.workspace_state(traj.positions[i].as_slice(), traj.velocities[i].as_slice())?;
        states.column_mut(i).copy_from(&w.state);
    }
    Ok(states)
}

/// Checks `traj` of `robot` against `scene` (collisions), the robot's limits, and `skill` (the
/// success score). The trajectory must have one value per joint; with a skill, the skill's
/// number of support states and Δt. Accelerations are checked exactly on the continuous GP mean
/// ([`crate::trajectory::peak_rates`]).
pub fn check_trajectory(
    robot: &RobotModel,
    traj: &Trajectory,
    scene: Option<&Scene>,
    skill: Option<&Skill>,
    settings: &CheckSettings,
) -> Result<CheckReport, CheckError> {
    check_settings(settings)?;
    robot.check_dof("trajectory", traj.positions[0].as_slice())?;
    let n = robot.dof();
    let qc = DMatrix::identity(n, n) * settings.qc;
    let states = gp::interpolate_dense(traj, &qc, settings.states_per_interval)
        .expect("a positive multiple of the identity is a valid Qc");
    let peaks = crate::trajectory::peak_rates(traj);
    let mut motion = check_motion(robot, &states, &peaks, scene, settings)?;
    let success = match skill {
        None => None,
        Some(skill) => {
            if traj.num_states() != skill.num_states()
                || (traj.delta_t - skill.delta_t()).abs() > 1e-6 * skill.delta_t()
            {
                return Err(CheckError::Skill(format!(
                    "the trajectory has {} states {} s apart; the skill has {} states {} s \
                     apart (check the trajectory that `clamp reproduce` made with this skill)",
                    traj.num_states(),
                    traj.delta_t,
                    skill.num_states(),
                    skill.delta_t()
                )));
            }
            if robot.workspace_dim() != skill.dims() {
                return Err(CheckError::Skill(format!(
                    "robot {} works in {}-D, the skill in {}-D",
                    robot.name(),
                    robot.workspace_dim(),
                    skill.dims()
                )));
            }
            let report = success::success(skill, &workspace_states(robot, traj)?)?;
            let reasons = &mut motion.reasons;
            if !report.pass {
                let t = &report.trajectory;
                reasons.push(format!(
                    "success: the end effector's path scores {:.2} per state against the skill, \
                     below every demonstration (the worst scores {:.2}); it strays {:.1} standard \
                     deviations from what the demonstrations do at t = {:.2} s, so the skill is \
                     unlikely to succeed",
                    t.score, report.threshold, t.worst_mahalanobis, report.worst_time
                ));
            }
            Some(report)
        }
    };

    Ok(motion.report(
        robot,
        traj.num_states(),
        false,
        traj.duration(),
        success,
        settings,
    ))
}

/// Checks a dense trajectory (a controller's samples, e.g. from `clamp export`) as
/// [`check_trajectory`] does, with `settings.states_per_interval` states interpolated between
/// samples by the same GP mean. Accelerations are the samples' own. The success score needs
/// the support states of a reproduction and is not computed here.
pub fn check_dense(
    robot: &RobotModel,
    traj: &crate::trajectory::DenseTrajectory,
    scene: Option<&Scene>,
    settings: &CheckSettings,
) -> Result<CheckReport, CheckError> {
    check_settings(settings)?;
    robot.check_dof("trajectory", traj.positions[0].as_slice())?;
    let states = gp::interpolate_samples(traj, settings.states_per_interval);
    let motion = check_motion(robot, &states, &traj.peaks(), scene, settings)?;
    Ok(motion.report(robot, traj.len(), true, traj.duration(), None, settings))
}

/// What the checks that need no skill found.
struct MotionChecks {
    reasons: Vec<String>,
    collision: Option<CollisionReport>,
    self_collision: Option<self_collision::SelfCollisionReport>,
    limit_violations: Vec<LimitViolation>,
    orientation: Option<orientation::OrientationReport>,
}

impl MotionChecks {
    /// The report of these checks and the success score, if any, on `count` states or samples
    /// over `duration` seconds.
    fn report(
        self,
        robot: &RobotModel,
        count: usize,
        dense: bool,
        duration: f64,
        success: Option<SuccessReport>,
        settings: &CheckSettings,
    ) -> CheckReport {
        CheckReport {
            verdict: if self.reasons.is_empty() {
                Verdict::Pass
            } else {
                Verdict::Fail
            },
            reasons: self.reasons,
            robot: robot.name().to_string(),
            support_states: count,
            dense,
            duration,
            collision: self.collision,
            self_collision: self.self_collision,
            min_clearance: settings.min_clearance,
            limit_violations: self.limit_violations,
            success,
            orientation: self.orientation,
        }
    }
}

/// Collisions, self-collisions, limits and orientation on `states`, with `peaks` the exact
/// acceleration peaks.
fn check_motion(
    robot: &RobotModel,
    states: &[gp::DenseState],
    peaks: &crate::trajectory::PeakRates,
    scene: Option<&Scene>,
    settings: &CheckSettings,
) -> Result<MotionChecks, CheckError> {
    let mut reasons = Vec::new();
    // The engine loaded for the scene has the robot's shapes, so the self-collision sweep reuses it.
    let mut loaded: Option<Box<dyn DistanceEngine>> = None;

    let collision = match scene {
        None => None,
        Some(scene) => {
            if (scene.dim == 2) != (robot.workspace_dim() == 2) {
                return Err(CheckError::Geometry(format!(
                    "the scene is {}-D but robot {} works in {}-D",
                    scene.dim,
                    robot.name(),
                    robot.workspace_dim()
                )));
            }
            let shapes = robot.collision_shapes();
            let obstacles = collision::scene_obstacles(scene);
            let engine = make_engine(settings.engine, &shapes, &obstacles, scene.dim == 2)?;
            let report = collision::sweep(robot, &shapes, &obstacles, states, engine.as_ref())?;
            if let Some(c) = &report.closest {
                if c.distance <= 0.0 {
                    reasons.push(format!(
                        "collision: {} of link {} {} {} at t = {:.3} s ({} of {} checked states \
                         collide)",
                        c.robot_shape,
                        c.link,
                        contact(c.distance),
                        c.obstacle,
                        c.time,
                        report.colliding_states,
                        report.checked_states
                    ));
                } else if c.distance <= settings.min_clearance {
                    reasons.push(format!(
                        "clearance: {} of link {} comes within {:.4} m of {} at t = {:.3} s, \
                         less than the required {} m",
                        c.robot_shape,
                        c.link,
                        c.distance,
                        c.obstacle,
                        c.time,
                        settings.min_clearance
                    ));
                }
            }
            loaded = Some(engine);
            Some(report)
        }
    };

    let self_collision = if settings.self_collision.enabled_for(robot) {
        let shapes = robot.collision_shapes();
        let engine = match loaded {
            Some(engine) => engine,
            None => make_engine(settings.engine, &shapes, &[], robot.workspace_dim() == 2)?,
        };
        let report = self_collision::sweep_self(robot, &shapes, states, engine.as_ref())?;
        if let Some(c) = report.closest.as_ref().filter(|c| c.distance <= 0.0) {
            let depth = contact(c.distance);
            let at = if c.fraction == 0.0 {
                format!("support state {}", c.state)
            } else {
                format!("between support states {} and {}", c.state, c.state + 1)
            };
            reasons.push(format!(
                "self-collision: {} ({at}; {} of {} checked states collide)",
                c.describe(&depth),
                report.colliding_states,
                report.checked_states
            ));
        }
        Some(report)
    } else {
        None
    };

    let mut limit_violations =
        crate::robot::limits::violations(robot, states, settings.limit_tolerance);
    limit_violations.extend(crate::robot::limits::acceleration_violations(
        robot,
        peaks,
        settings.limit_tolerance,
    ));
    limit_violations.sort_by_key(|v| v.joint);
    for v in &limit_violations {
        reasons.push(v.to_string());
    }

    let orientation = match &settings.orientation {
        None => None,
        Some(hold) => {
            let report = orientation::OrientationReport::new(robot, hold, states)?;
            reasons.extend(report.reason());
            Some(report)
        }
    };

    Ok(MotionChecks {
        reasons,
        collision,
        self_collision,
        limit_violations,
        orientation,
    })
}
