//! The self-collision part of the check: the robot's collision shapes against each other at every
//! checked state, on the pairs [`crate::robot::self_collision`] describes (bodies on chain links
//! that are not neighbours, not named by the allowed list, apart in the reference
//! configuration). A robot without exact shapes is its body spheres, so its pairs are the
//! self-collision factor's. Distances follow [`super::collision`]'s sign convention; two shapes
//! touching (distance ≤ 0) fail the check.

use super::collision::DistanceEngine;
use super::CheckError;
use crate::gp::DenseState;
use crate::robot::collision::{CollisionShape, Geometry};
use crate::robot::RobotModel;
use nalgebra::{Isometry3, Point3, Vector3};

/// The closest approach of two of the robot's own shapes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SelfClosest {
    /// Signed distance, metres.
    pub distance: f64,
    /// When, seconds from the trajectory's start.
    pub time: f64,
    /// The support state at or before it.
    pub state: usize,
    /// Where in the interval after `state`: 0 at the support state, in (0, 1) between.
    pub fraction: f64,
    /// One shape ("link panda_hand, collision 0", "sphere 12").
    pub shape_a: String,
    /// The body (link) `shape_a` belongs to.
    pub link_a: String,
    /// The other shape.
    pub shape_b: String,
    /// The body (link) `shape_b` belongs to.
    pub link_b: String,
}

impl SelfClosest {
    /// "A of link X {contact} B of link Y at t = … s", the pair in a message; `contact` says
    /// how they meet ("touches", "is 0.0100 m inside").
    pub fn describe(&self, contact: &str) -> String {
        format!(
            "{} of link {} {contact} {} of link {} at t = {:.3} s",
            self.shape_a, self.link_a, self.shape_b, self.link_b, self.time
        )
    }
}

/// What the self-collision sweep found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SelfCollisionReport {
    /// "fcl" or "rust".
    pub engine: String,
    /// Shape pairs checked.
    pub pairs: usize,
    /// Candidate pairs left out because they already touch in the reference configuration.
    pub touching_at_reference: usize,
    /// States checked: the support states and the GP-interpolated ones between them.
    pub checked_states: usize,
    /// `None` when no pair is checked.
    pub closest: Option<SelfClosest>,
    /// Checked states in which some pair touches (distance ≤ 0).
    pub colliding_states: usize,
    /// The first such state's time, seconds (`None` when no state collides).
    pub first_collision_time: Option<f64>,
}

/// A sphere in the shape's frame containing the whole shape.
fn bounding_sphere(shape: &CollisionShape) -> (Vector3<f64>, f64) {
    match &shape.geometry {
        Geometry::Sphere { radius } => (Vector3::zeros(), *radius),
        Geometry::Box { size } => (Vector3::zeros(), Vector3::from(*size).norm() / 2.0),
        Geometry::Cylinder { radius, length } => (Vector3::zeros(), radius.hypot(length / 2.0)),
        Geometry::Capsule { radius, length } => (Vector3::zeros(), radius + length / 2.0),
        Geometry::Mesh(soup) => {
            let (lo, hi) = soup.vertices.iter().fold(
                (
                    Vector3::repeat(f64::INFINITY),
                    Vector3::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), v| (lo.inf(v), hi.sup(v)),
            );
            let center = (lo + hi) / 2.0;
            let radius = soup
                .vertices
                .iter()
                .map(|v| (v - center).norm())
                .fold(0.0, f64::max);
            (center, radius)
        }
    }
}

/// What the sweep needs of the robot's shapes: the pairs to check and the poses at a state.
struct Shapes<'a> {
    robot: &'a RobotModel,
    shapes: &'a [CollisionShape],
    bounds: Vec<(Vector3<f64>, f64)>,
    planar: bool,
}

impl Shapes<'_> {
    /// World poses of every shape at `q`; a planar robot's in the plane z = 0.
    fn poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, CheckError> {
        let links = self.robot.link_poses(q)?;
        Ok(self
            .shapes
            .iter()
            .map(|s| {
                let mut pose = links[s.link] * s.pose;
                if self.planar {
                    pose.translation.vector.z = 0.0;
                }
                pose
            })
            .collect())
    }

    /// A lower bound of the distance between shapes a and b at `poses`, from their bounding
    /// spheres.
    fn lower_bound(&self, poses: &[Isometry3<f64>], a: usize, b: usize) -> f64 {
        let (ca, ra) = &self.bounds[a];
        let (cb, rb) = &self.bounds[b];
        let (pa, pb) = (poses[a] * Point3::from(*ca), poses[b] * Point3::from(*cb));
        (pa - pb).norm() - ra - rb
    }
}

/// Sweeps `states` of `robot` for self-collisions among all its exact collision shapes with the
/// Rust engine: what `plan` and `reproduce` test their results and pinned configurations with.
pub fn sweep_self_exact(
    robot: &RobotModel,
    states: &[DenseState],
) -> Result<SelfCollisionReport, CheckError> {
    let shapes = robot.collision_shapes();
    let engine = super::collision::RustEngine::new(&shapes, &[])?;
    sweep_self(robot, &shapes, states, &engine)
}

/// Sweeps `states` of `robot` for self-collisions among `shapes` (the robot's
/// [`RobotModel::collision_shapes`]) with `engine`.
pub fn sweep_self(
    robot: &RobotModel,
    shapes: &[CollisionShape],
    states: &[DenseState],
    engine: &dyn DistanceEngine,
) -> Result<SelfCollisionReport, CheckError> {
    let set = Shapes {
        robot,
        shapes,
        bounds: shapes.iter().map(bounding_sphere).collect(),
        planar: robot.workspace_dim() == 2,
    };
    let links: Vec<usize> = shapes.iter().map(|s| s.link).collect();
    let candidates = robot.candidate_pairs(&links, |k| robot.shape_body(k));
    let reference = set.poses(&robot.reference_configuration())?;
    let mut pairs = Vec::with_capacity(candidates.len());
    for (a, b) in candidates.iter().copied() {
        let apart = set.lower_bound(&reference, a, b) > 0.0
            || engine.self_distance(a, &reference[a], b, &reference[b])? > 0.0;
        if apart {
            pairs.push((a, b));
        }
    }
    let mut report = SelfCollisionReport {
        engine: engine.name().into(),
        pairs: pairs.len(),
        touching_at_reference: candidates.len() - pairs.len(),
        checked_states: states.len(),
        closest: None,
        colliding_states: 0,
        first_collision_time: None,
    };
    for s in states {
        let poses = set.poses(s.position.as_slice())?;
        let mut colliding = false;
        for &(a, b) in &pairs {
            // Shapes whose bounding spheres are apart and farther than the closest pair so far
            // can neither touch nor be the closest: skip the exact query.
            let bound = set.lower_bound(&poses, a, b);
            if bound > 0.0 && report.closest.as_ref().is_some_and(|c| bound >= c.distance) {
                continue;
            }
            let d = engine.self_distance(a, &poses[a], b, &poses[b])?;
            colliding |= d <= 0.0;
            if report.closest.as_ref().is_none_or(|c| d < c.distance) {
                report.closest = Some(SelfClosest {
                    distance: d,
                    time: s.time,
                    state: s.interval,
                    fraction: s.fraction,
                    shape_a: shapes[a].label.clone(),
                    link_a: robot.shape_body(a).to_string(),
                    shape_b: shapes[b].label.clone(),
                    link_b: robot.shape_body(b).to_string(),
                });
            }
        }
        if colliding {
            report.colliding_states += 1;
            report.first_collision_time.get_or_insert(s.time);
        }
    }
    Ok(report)
}
