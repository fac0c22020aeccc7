//! The cxx bridge of the robot model and its kinematics: the Rust half of `cpp/bridge/kinematics.cc` and `cpp/bridge/kinematics.h`, used by
//! `crate::robot::cpp`.

#[cxx::bridge(namespace = "clamp::bridge")]
pub mod bridge {
    struct JointData {
        prismatic: bool,
        /// 4 × 4 homogeneous transform, column-major.
        origin: [f64; 16],
        axis: [f64; 3],
        offset: f64,
        post: [f64; 16],
    }

    struct SphereData {
        link: usize,
        center: [f64; 3],
        radius: f64,
    }

    struct RobotData {
        base: [f64; 16],
        joints: Vec<JointData>,
        spheres: Vec<SphereData>,
        ee_link: usize,
        ee_point: [f64; 3],
        /// The tool frame's orientation in link frame ee_link, [w, x, y, z].
        ee_orientation: [f64; 4],
        workspace_dim: usize,
    }

    struct KinematicsOutput {
        values: Vec<f64>,
        jacobian_q: Vec<f64>,
        jacobian_qd: Vec<f64>,
    }

    unsafe extern "C++" {
        include!("clamp/cpp/bridge/kinematics.h");

        type RobotHandle;

        fn new_robot(data: &RobotData) -> Result<UniquePtr<RobotHandle>>;
        fn link_poses(robot: &RobotHandle, q: &[f64]) -> Result<Vec<f64>>;
        fn sphere_centers(robot: &RobotHandle, q: &[f64]) -> Result<KinematicsOutput>;
        fn end_effector_position(robot: &RobotHandle, q: &[f64]) -> Result<KinematicsOutput>;
        fn workspace_state(robot: &RobotHandle, q: &[f64], qd: &[f64]) -> Result<KinematicsOutput>;
        fn tool_pose(robot: &RobotHandle, q: &[f64]) -> Result<KinematicsOutput>;
    }
}

pub use bridge::*;
