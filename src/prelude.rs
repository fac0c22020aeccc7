//! The names most programs need, in one `use clamp::prelude::*;`: learning, robots, obstacles,
//! scenarios, reproduction and planning, the check, dense output and retiming for a controller,
//! and the crate's error.

pub use crate::check::{check_dense, check_trajectory, CheckReport, CheckSettings, Verdict};
pub use crate::demonstration::{
    Alignment, Demonstration, LoadSettings, PrepareSettings, TrainingSet,
};
pub use crate::environment::{Environment, GridSettings, ObstacleSource};
pub use crate::error::{Error, Result};
pub use crate::export::{prepare as prepare_export, Export, ExportSettings};
pub use crate::plan::{Plan, Planner};
pub use crate::problem::planning::{Boundary, PlanningSettings};
pub use crate::problem::reproduction::{Goal, ReproductionSettings, Scenario, Start, ViaPoint};
pub use crate::progress::{Progress, Silent};
pub use crate::report::{Failure, Report};
pub use crate::reproduce::{Initialization, Reproducer, Reproduction, RunOptions};
pub use crate::robot::file::load_robot;
pub use crate::robot::RobotModel;
pub use crate::skill::{Coupling, LearnSettings, Skill};
pub use crate::solver::{Backend, SolverSettings};
pub use crate::trajectory::{
    retime, DenseTrajectory, RetimeSettings, Trajectory, TrajectoryFormat,
};
