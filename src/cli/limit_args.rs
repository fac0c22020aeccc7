//! The joint-limit flags `plan` and `reproduce` share (crate::problem::limits).

use crate::problem::limits::LimitSettings;
use clap::{Args, ValueEnum};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

#[derive(Args, Debug)]
pub struct LimitArgs {
    /// The robot's position and velocity limits (URDF <limit>, robot file "limits") as GPMP2's
    /// JointLimitFactorVector and VelocityLimitFactorVector on every support state. Off or on,
    /// a result that leaves the limits is reported and exits with status 3
    #[arg(long, value_enum, default_value_t = if LimitSettings::default().position { OnOff::On } else { OnOff::Off }, value_name = "ON|OFF")]
    joint_limits: OnOff,
    /// How far inside each position limit the limit factor starts pushing (rad, or m)
    #[arg(
        long,
        default_value_t = LimitSettings::default().position_margin,
        value_name = "M",
        allow_negative_numbers = true
    )]
    limit_margin: f64,
    /// How far inside each velocity limit the velocity-limit factor starts pushing (rad/s, m/s)
    #[arg(
        long,
        default_value_t = LimitSettings::default().velocity_margin,
        value_name = "M",
        allow_negative_numbers = true
    )]
    velocity_limit_margin: f64,
}

impl LimitArgs {
    pub fn settings(&self) -> LimitSettings {
        LimitSettings::switched(
            self.joint_limits == OnOff::On,
            self.limit_margin,
            self.velocity_limit_margin,
        )
    }
}
