//! The self-collision flags `plan`, `reproduce` and `check` share (crate::robot::self_collision).

use crate::problem::SelfCollisionSettings;
use crate::robot::self_collision::SelfCollisionMode;
use clap::{Args, ValueEnum};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ModeArg {
    /// On for robots with a collision model of their own (a URDF, a robot file's allowed list
    /// or SRDF); off for robots defined by body spheres alone (the built-in arms)
    Auto,
    On,
    Off,
}

impl From<SelfCollisionMode> for ModeArg {
    fn from(m: SelfCollisionMode) -> Self {
        match m {
            SelfCollisionMode::Auto => ModeArg::Auto,
            SelfCollisionMode::On => ModeArg::On,
            SelfCollisionMode::Off => ModeArg::Off,
        }
    }
}

impl From<ModeArg> for SelfCollisionMode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Auto => SelfCollisionMode::Auto,
            ModeArg::On => SelfCollisionMode::On,
            ModeArg::Off => SelfCollisionMode::Off,
        }
    }
}

#[derive(Args, Debug)]
pub struct SelfCollisionArgs {
    /// Self-collision factors (GPMP2's SelfCollisionArm) on the robot's body spheres, on links
    /// that are not neighbours, minus pairs the robot's allowed list names
    #[arg(long, value_enum, default_value_t = SelfCollisionSettings::default().mode.into(), value_name = "MODE")]
    self_collision: ModeArg,
    /// Self-collision safety distance ε between two body spheres, metres
    #[arg(
        long,
        default_value_t = SelfCollisionSettings::default().epsilon,
        value_name = "E",
        allow_negative_numbers = true
    )]
    self_epsilon: f64,
    /// σ of the self-collision factors
    #[arg(
        long,
        default_value_t = SelfCollisionSettings::default().cost_sigma,
        value_name = "S",
        allow_negative_numbers = true
    )]
    self_cost_sigma: f64,
}

impl SelfCollisionArgs {
    pub fn settings(&self) -> SelfCollisionSettings {
        SelfCollisionSettings {
            mode: self.self_collision.into(),
            epsilon: self.self_epsilon,
            cost_sigma: self.self_cost_sigma,
        }
    }
}

/// `check`'s one flag.
#[derive(Args, Debug)]
pub struct SelfCollisionCheckArgs {
    /// Check the robot's collision shapes against each other (links that are not neighbours,
    /// minus pairs the robot's allowed list names)
    #[arg(long, value_enum, default_value_t = crate::check::CheckSettings::default().self_collision.into(), value_name = "MODE")]
    self_collision: ModeArg,
}

impl SelfCollisionCheckArgs {
    pub fn mode(&self) -> SelfCollisionMode {
        self.self_collision.into()
    }
}
