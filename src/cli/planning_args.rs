//! The planning graph's flags that `clamp plan` and `clamp replan` share: GPMP2's
//! `TrajOptimizerSetting` fields for the obstacle, limit, GP and boundary factors.

use super::args;
use super::limit_args::LimitArgs;
use super::self_collision_args::SelfCollisionArgs;
use crate::problem::planning::{self, PlanningSettings, WorkspaceGoals};
use clap::Args;

#[derive(Args, Debug)]
pub struct PlanningGraphArgs {
    /// Obstacle safety distance ε, metres (GPMP2 epsilon)
    #[arg(
        long,
        default_value_t = PlanningSettings::default().epsilon,
        value_name = "E",
        allow_negative_numbers = true
    )]
    pub epsilon: f64,
    /// σ_obs of the obstacle factors (GPMP2 cost_sigma)
    #[arg(
        long,
        default_value_t = PlanningSettings::default().cost_sigma,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub cost_sigma: f64,
    /// GP-interpolated obstacle checks per interval (GPMP2 obs_check_inter)
    #[arg(long, default_value_t = PlanningSettings::default().obs_check_inter, value_name = "K")]
    pub obs_check_inter: usize,
    #[command(flatten)]
    pub self_collision: SelfCollisionArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// GP acceleration PSD: one value for Qc = q·I, or one value per joint for a diagonal Qc
    #[arg(
        long,
        default_value = "1",
        value_name = "Q",
        allow_hyphen_values = true
    )]
    pub qc: String,
    /// σ of the configuration and velocity priors that pin the trajectory's fixed states: the
    /// start and goal (GPMP2 conf/vel_prior_model), and for replan the state it is fixed at
    #[arg(
        long,
        default_value_t = PlanningSettings::default().conf_prior_sigma,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub prior_sigma: f64,
    /// Robots on a mobile base: a base that cannot move sideways (differential drive, car-like),
    /// as GPMP2's VehicleDynamicsFactorPose2Vector with this σ on every support state (GPMP2's
    /// examples: 0.001) [default: off, the base may move in any direction]
    #[arg(long, value_name = "SIGMA", allow_negative_numbers = true)]
    pub vehicle_dynamics: Option<f64>,
}

impl PlanningGraphArgs {
    /// The planning settings of a `dof`-joint trajectory of `total_step` intervals over
    /// `total_time` seconds, with `workspace`'s tool goals.
    pub fn settings(
        &self,
        dof: usize,
        total_step: usize,
        total_time: f64,
        workspace: WorkspaceGoals,
    ) -> anyhow::Result<PlanningSettings> {
        let values = args::vector("--qc", &self.qc)?;
        let qc = planning::diagonal_qc(values.as_slice(), dof).map_err(|e| match e {
            planning::QcError::NotPositive => {
                anyhow::anyhow!("--qc: every value must be > 0, got {:?}", self.qc)
            }
            count => anyhow::anyhow!("--qc: {count}"),
        })?;
        Ok(PlanningSettings {
            total_step,
            total_time,
            qc: Some(qc),
            conf_prior_sigma: self.prior_sigma,
            vel_prior_sigma: self.prior_sigma,
            epsilon: self.epsilon,
            cost_sigma: self.cost_sigma,
            obs_check_inter: self.obs_check_inter,
            self_collision: self.self_collision.settings(),
            limits: self.limits.settings(),
            workspace,
            vehicle_dynamics: self.vehicle_dynamics,
        })
    }
}
