//! The cxx bridge of the factor graph and GTSAM's optimisers: the Rust half of `cpp/bridge/graph.cc` and `cpp/bridge/graph.h`, used by
//! `crate::solver::gtsam`.

#[cxx::bridge(namespace = "clamp::bridge")]
pub mod bridge {
    enum Optimizer {
        LevenbergMarquardt,
        GaussNewton,
        Dogleg,
    }

    struct SolveSettings {
        optimizer: Optimizer,
        lambda_initial: f64,
        lambda_factor: f64,
        lambda_upper_bound: f64,
        lambda_lower_bound: f64,
        max_iterations: u32,
        relative_error_tol: f64,
        absolute_error_tol: f64,
        /// LM: λ·clamp(diag H, damping_min, damping_max) instead of λ·I.
        diagonal_damping: bool,
        damping_min: f64,
        damping_max: f64,
        /// LM: Nielsen's λ rule instead of GTSAM's fixed factor.
        nielsen: bool,
        corrections: u32,
        correct_below_fidelity: f64,
        restore_position_priors: bool,
        /// Dogleg: the initial trust region (DoglegParams::deltaInitial).
        delta_initial: f64,
        /// GPMP2's final_iter_no_increase: keep the values before a last iteration that raised
        /// the error.
        revert_increase: bool,
    }

    struct SolveOutput {
        /// q of every state, state after state.
        positions: Vec<f64>,
        /// q̇ of every state, state after state.
        velocities: Vec<f64>,
        iterations: usize,
        initial_error: f64,
        final_error: f64,
        /// ½‖whitened error‖² of every factor at the solution, in the order they were added.
        factor_errors: Vec<f64>,
    }

    struct FactorEvaluation {
        error: Vec<f64>,
        whitened_error: Vec<f64>,
        /// The Jacobian blocks, one per key in the factor's key order, each column-major.
        jacobians: Vec<f64>,
        cost: f64,
    }

    extern "Rust" {
        /// Where the C++ optimiser reports after every iteration.
        type ProgressSink<'a>;
        /// `control` 0: λ (`value`), 1: trust region, 2: nothing.
        fn report(self: &mut ProgressSink, iteration: usize, error: f64, control: u8, value: f64);
    }

    unsafe extern "C++" {
        include!("clamp/cpp/bridge/graph.h");

        type GraphBuilder;
        type RobotHandle = crate::ffi::kinematics::RobotHandle;
        type Sdf3 = crate::ffi::field::Sdf3;
        type Sdf2 = crate::ffi::field::Sdf2;

        fn new_graph_builder(dof: usize, num_states: usize) -> Result<UniquePtr<GraphBuilder>>;
        /// Makes the graph a mobile robot's: its positions become `Pose2Vector`s, passed and
        /// returned as (x, y, θ, arm…), its velocities the base's body twist then the arm's
        /// rates. Call before any factor or initial value; needs dof ≥ 3, and the robot must
        /// have the planar base (x, y prismatic, z revolute) as its first three joints.
        fn set_mobile_base(self: Pin<&mut GraphBuilder>) -> Result<()>;
        fn add_joint_prior(
            self: Pin<&mut GraphBuilder>,
            velocity: bool,
            state: usize,
            mean: &[f64],
            sigma: f64,
        ) -> Result<()>;
        fn add_gp_prior_linear(
            self: Pin<&mut GraphBuilder>,
            from_state: usize,
            delta_t: f64,
            qc: &[f64],
        ) -> Result<()>;
        fn set_robot(self: Pin<&mut GraphBuilder>, robot: &RobotHandle) -> Result<()>;
        fn add_learned_workspace_prior(
            self: Pin<&mut GraphBuilder>,
            from_state: usize,
            phi: &[f64],
            u: &[f64],
            q: &[f64],
        ) -> Result<()>;
        fn add_workspace_state_prior(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            mean: &[f64],
            covariance: &[f64],
        ) -> Result<()>;
        fn add_workspace_position_prior(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            target: &[f64],
            sigma: f64,
        ) -> Result<()>;
        fn add_workspace_orientation_prior(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            target_wxyz: &[f64],
            sigma: f64,
        ) -> Result<()>;
        fn add_workspace_pose_prior(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            rotation_wxyz: &[f64],
            translation: &[f64],
            sigmas: &[f64],
        ) -> Result<()>;
        fn add_workspace_axis_prior(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            tool_axis: &[f64],
            world_axis: &[f64],
            sigma: f64,
        ) -> Result<()>;
        fn add_joint_limit(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            lower: &[f64],
            upper: &[f64],
            threshold: &[f64],
            sigma: f64,
        ) -> Result<()>;
        fn add_velocity_limit(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            limit: &[f64],
            threshold: &[f64],
            sigma: f64,
        ) -> Result<()>;
        fn set_field3(self: Pin<&mut GraphBuilder>, field: &Sdf3);
        fn set_field2(self: Pin<&mut GraphBuilder>, field: &Sdf2);
        fn add_obstacle(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            epsilon: f64,
            cost_sigma: f64,
        ) -> Result<()>;
        fn add_self_collision(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            sphere_a: &[usize],
            sphere_b: &[usize],
            epsilon: f64,
            cost_sigma: f64,
        ) -> Result<()>;
        fn add_obstacle_gp(
            self: Pin<&mut GraphBuilder>,
            from_state: usize,
            delta_t: f64,
            tau: f64,
            epsilon: f64,
            cost_sigma: f64,
            qc: &[f64],
        ) -> Result<()>;
        /// GPMP2's `VehicleDynamicsFactorPose2Vector` on state `state` of a mobile graph: the
        /// base's sideways body velocity, whitened by `cost_sigma`.
        fn add_vehicle_dynamics(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            cost_sigma: f64,
        ) -> Result<()>;
        fn set_initial(
            self: Pin<&mut GraphBuilder>,
            state: usize,
            q: &[f64],
            qd: &[f64],
        ) -> Result<()>;
        fn optimize<'a>(
            self: &GraphBuilder,
            settings: &SolveSettings,
            progress: &mut ProgressSink<'a>,
        ) -> Result<SolveOutput>;

        fn evaluate_gp_prior_linear(
            delta_t: f64,
            qc: &[f64],
            x1: &[f64],
            v1: &[f64],
            x2: &[f64],
            v2: &[f64],
        ) -> Result<FactorEvaluation>;
        /// One `GaussianProcessPriorPose2Vector` evaluated at (x1, v1, x2, v2), positions as
        /// (x, y, θ, arm…) and velocities as body twist then arm rates: raw and whitened error,
        /// its four Jacobians (in `Pose2Vector`'s tangent spaces, column-major, concatenated) and
        /// GTSAM's cost.
        fn evaluate_gp_prior_pose2_vector(
            delta_t: f64,
            qc: &[f64],
            x1: &[f64],
            v1: &[f64],
            x2: &[f64],
            v2: &[f64],
        ) -> Result<FactorEvaluation>;
        fn evaluate_factor(self: &GraphBuilder, index: usize) -> Result<FactorEvaluation>;
    }
}

pub use bridge::*;

/// A GTSAM factor graph being built (`cpp/bridge/graph.cc`'s `GraphBuilder`), as a factor's
/// [`crate::factors::FactorSpec::add_to_graph`] adds its C++ twin to it.
pub struct Graph<'a>(std::pin::Pin<&'a mut bridge::GraphBuilder>);

impl<'a> Graph<'a> {
    /// The graph `builder` is building.
    pub(crate) fn new(builder: std::pin::Pin<&'a mut bridge::GraphBuilder>) -> Self {
        Graph(builder)
    }

    /// The bridge's builder, whose `add_*` functions insert the C++ factors.
    pub(crate) fn builder(&mut self) -> std::pin::Pin<&mut bridge::GraphBuilder> {
        self.0.as_mut()
    }
}

/// The Rust end of the C++ optimiser's iteration hook: `report(iteration, error, control,
/// value)` after every iteration, `control` 0 for LM's λ, 1 for dogleg's trust region, else none.
pub struct ProgressSink<'a> {
    report: &'a mut dyn FnMut(usize, f64, u8, f64),
}

impl<'a> ProgressSink<'a> {
    /// A sink that calls `report`.
    pub fn new(report: &'a mut dyn FnMut(usize, f64, u8, f64)) -> Self {
        Self { report }
    }

    fn report(&mut self, iteration: usize, error: f64, control: u8, value: f64) {
        // A panic must not unwind into C++ (it would abort): a failing display is dropped.
        let report = &mut *self.report;
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            report(iteration, error, control, value)
        }));
    }
}
