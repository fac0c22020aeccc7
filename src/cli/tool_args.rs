//! The tool-frame options `clamp plan`, `clamp reproduce` and `clamp check` share: an orientation
//! held from the start (--keep-orientation, --orientation-tolerance) and, for plan, a goal pose
//! (--goal-pose; plan's --goal-pos is its own flag).

use super::args;
use crate::problem::orientation::{
    KeepOrientation, OrientationHold, ToolGoal, DEFAULT_ORIENTATION_TOLERANCE_DEG,
};
use clap::Args;

/// --keep-orientation and --orientation-tolerance.
#[derive(Args, Debug, Clone)]
pub struct OrientationArgs {
    /// Keep the tool frame's orientation of the start along the whole trajectory: x, y or z
    /// holds the world direction of that axis of the tool frame (rotation about it stays free:
    /// z keeps a gripper pointing as it starts, a glass upright), all holds the whole
    /// orientation. Plan and reproduce add a prior on every state; check fails a trajectory
    /// that departs from it by more than --orientation-tolerance
    #[arg(long, value_name = "AXIS", value_parser = parse_keep)]
    pub keep_orientation: Option<KeepOrientation>,
    /// The largest departure --keep-orientation allows, degrees, in (0, 180); plan and
    /// reproduce set the prior's σ to a tenth of it
    #[arg(
        long,
        default_value_t = DEFAULT_ORIENTATION_TOLERANCE_DEG,
        value_name = "DEG",
        allow_negative_numbers = true
    )]
    pub orientation_tolerance: f64,
}

fn parse_keep(text: &str) -> Result<KeepOrientation, String> {
    text.parse()
}

impl OrientationArgs {
    /// The hold asked for, with its tolerance checked.
    pub fn hold(&self) -> anyhow::Result<Option<OrientationHold>> {
        let t = self.orientation_tolerance;
        if !(t > 0.0 && t < 180.0) {
            anyhow::bail!("--orientation-tolerance must be in (0, 180) degrees, got {t}");
        }
        Ok(self.keep_orientation.map(|keep| OrientationHold {
            keep,
            tolerance_deg: t,
        }))
    }
}

/// A --goal-pose value: x,y,z,roll,pitch,yaw (m, rad).
pub fn goal_pose(text: &str) -> anyhow::Result<ToolGoal> {
    let values = args::vector("--goal-pose", text)?;
    ToolGoal::pose_from_xyz_rpy(values.as_slice()).map_err(|e| anyhow::anyhow!("--goal-pose: {e}"))
}
