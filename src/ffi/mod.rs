//! The cxx bridges to the C++ side (feature `gtsam`), file for file the Rust halves of
//! `cpp/bridge/`: [`collision`] (FCL's distances, `collision.cc`), [`field`] (the signed distance
//! fields, `field.cc`), [`graph`] (the GTSAM factor graph and optimisers, `graph.cc`),
//! [`kinematics`] (the robot model, `kinematics.cc`) and [`replan`] (ISAM2's incremental
//! updates, `replan.cc`). They declare the types and functions that cross the boundary and
//! nothing else; the safe Rust wrappers live beside the concepts they serve (`solver::gtsam`,
//! `scene::cpp`, `robot::cpp`, `check::fcl`, `replan`). Every bridged C++ function
//! catches its exceptions, so an error comes back as a `Result`, never an abort.

pub mod collision;
pub mod field;
pub mod graph;
pub mod kinematics;
pub mod replan;
