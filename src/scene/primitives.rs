//! Exact signed distances to the scene's primitive obstacles: boxes (rotatable by roll-pitch-yaw,
//! URDF order R = Rz(yaw)·Ry(pitch)·Rx(roll)), spheres and cylinders (axis along the local z) in
//! 3D; boxes (rotatable by yaw) and circles in 2D. Distances are negative inside; sizes are full
//! side lengths.

use nalgebra::{Isometry3, Rotation2, Rotation3, SMatrix, SVector, Vector2, Vector3};

/// A 3D primitive obstacle.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// A box, possibly rotated.
    Box {
        /// Its centre, metres.
        center: Vector3<f64>,
        /// Half side lengths along the box's own axes.
        half: Vector3<f64>,
        /// Its orientation: world = centre + R · local.
        rotation: Rotation3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Its centre, metres.
        center: Vector3<f64>,
        /// Its radius, metres.
        radius: f64,
    },
    /// A solid cylinder with flat ends, its axis along its local z.
    Cylinder {
        /// The centre of its axis, metres.
        center: Vector3<f64>,
        /// Its radius, metres.
        radius: f64,
        /// Half the length along the cylinder's local z axis.
        half_length: f64,
        /// Its orientation: world = centre + R · local.
        rotation: Rotation3<f64>,
    },
}

/// The rotation of URDF's `rpy`: roll about x, then pitch about y, then yaw about z (fixed axes).
pub fn rotation_from_rpy(rpy: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// Signed distance of a point in a box's own frame to the box of half extents `half`, in 2D or
/// 3D: the distance to the box outside, minus the distance to the nearest face inside.
fn box_distance<const D: usize>(q: &SVector<f64, D>, half: &SVector<f64, D>) -> f64 {
    let d = q.abs() - half;
    let outside = d.map(|v| v.max(0.0)).norm();
    // The largest component, folded in axis order as d.x.max(d.y).max(d.z) does.
    let largest = d.iter().skip(1).fold(d[0], |m, &v| m.max(v));
    outside + largest.min(0.0)
}

/// The axis-aligned bounds (min, max) of a box at `center` with half extents `half`, turned by
/// `rotation`: along each world axis it reaches the sum of its half extents' projections.
fn box_bounds<const D: usize>(
    center: &SVector<f64, D>,
    half: &SVector<f64, D>,
    rotation: &SMatrix<f64, D, D>,
) -> (SVector<f64, D>, SVector<f64, D>) {
    let e = rotation.abs() * half;
    (center - e, center + e)
}

/// The axis-aligned bounds (min, max) of a sphere or disc.
fn ball_bounds<const D: usize>(
    center: &SVector<f64, D>,
    radius: f64,
) -> (SVector<f64, D>, SVector<f64, D>) {
    let e = SVector::repeat(radius);
    (center - e, center + e)
}

impl Primitive {
    /// A box from its centre, full side lengths and roll-pitch-yaw.
    pub fn cuboid(center: Vector3<f64>, size: Vector3<f64>, rpy: [f64; 3]) -> Self {
        Primitive::Box {
            center,
            half: size / 2.0,
            rotation: rotation_from_rpy(rpy),
        }
    }

    /// A cylinder from its centre, radius, full length and roll-pitch-yaw.
    pub fn cylinder(center: Vector3<f64>, radius: f64, length: f64, rpy: [f64; 3]) -> Self {
        Primitive::Cylinder {
            center,
            radius,
            half_length: length / 2.0,
            rotation: rotation_from_rpy(rpy),
        }
    }

    /// The primitive's frame in the world: its centre and its orientation (the identity for a
    /// sphere), as the collision engines place it.
    pub fn pose(&self) -> Isometry3<f64> {
        match self {
            Primitive::Box {
                center, rotation, ..
            }
            | Primitive::Cylinder {
                center, rotation, ..
            } => Isometry3::from_parts((*center).into(), (*rotation).into()),
            Primitive::Sphere { center, .. } => {
                Isometry3::translation(center.x, center.y, center.z)
            }
        }
    }

    /// Exact signed Euclidean distance from `p` to the primitive's surface.
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        match self {
            Primitive::Box {
                center,
                half,
                rotation,
            } => box_distance(&(rotation.inverse() * (p - center)), half),
            Primitive::Sphere { center, radius } => (p - center).norm() - radius,
            Primitive::Cylinder {
                center,
                radius,
                half_length,
                rotation,
            } => {
                let q = rotation.inverse() * (p - center);
                let d0 = (q.x * q.x + q.y * q.y).sqrt() - radius;
                let d1 = q.z.abs() - half_length;
                d0.max(d1).min(0.0) + Vector2::new(d0.max(0.0), d1.max(0.0)).norm()
            }
        }
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Primitive::Box {
                center,
                half,
                rotation,
            } => box_bounds(center, half, rotation.matrix()),
            Primitive::Sphere { center, radius } => ball_bounds(center, *radius),
            Primitive::Cylinder {
                center,
                radius,
                half_length,
                rotation,
            } => {
                let axis = rotation * Vector3::z();
                let e =
                    axis.map(|a| half_length * a.abs() + radius * (1.0 - a * a).max(0.0).sqrt());
                (center - e, center + e)
            }
        }
    }
}

/// A 2D primitive obstacle.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive2 {
    /// A rectangle, possibly rotated.
    Box {
        /// Its centre, metres.
        center: Vector2<f64>,
        /// Half side lengths along its own axes.
        half: Vector2<f64>,
        /// Its orientation (the yaw): world = centre + R · local.
        rotation: Rotation2<f64>,
    },
    /// A disc.
    Circle {
        /// Its centre, metres.
        center: Vector2<f64>,
        /// Its radius, metres.
        radius: f64,
    },
}

impl Primitive2 {
    /// A box from its centre, full side lengths and yaw.
    pub fn rectangle(center: Vector2<f64>, size: Vector2<f64>, yaw: f64) -> Self {
        Primitive2::Box {
            center,
            half: size / 2.0,
            rotation: Rotation2::new(yaw),
        }
    }

    /// Exact signed Euclidean distance from `p` to the primitive's boundary (negative inside).
    pub fn signed_distance(&self, p: &Vector2<f64>) -> f64 {
        match self {
            Primitive2::Box {
                center,
                half,
                rotation,
            } => box_distance(&(rotation.inverse() * (p - center)), half),
            Primitive2::Circle { center, radius } => (p - center).norm() - radius,
        }
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vector2<f64>, Vector2<f64>) {
        match self {
            Primitive2::Box {
                center,
                half,
                rotation,
            } => box_bounds(center, half, rotation.matrix()),
            Primitive2::Circle { center, radius } => ball_bounds(center, *radius),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn rpy_is_urdf_order() {
        let r = rotation_from_rpy([0.3, -0.2, 0.9]);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.9)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.2)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.3);
        assert!((r.matrix() - expected.matrix()).abs().max() < 1e-15);
    }

    #[test]
    fn box_distance_is_exact_on_faces_edges_corners_and_inside() {
        let b = Primitive::cuboid(
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(2.0, 4.0, 6.0),
            [0.0; 3],
        );
        let d = |x: f64, y: f64, z: f64| b.signed_distance(&Vector3::new(x, y, z));
        assert!((d(2.5, 2.0, 3.0) - 0.5).abs() < 1e-15); // face
        assert!((d(3.0, 5.0, 3.0) - 2f64.sqrt()).abs() < 1e-15); // edge
        assert!((d(3.0, 5.0, 7.0) - 3f64.sqrt()).abs() < 1e-15); // corner
        assert!((d(1.0, 2.0, 3.0) + 1.0).abs() < 1e-15); // centre: nearest face 1 away
        assert!((d(1.2, 2.0, 5.5) + 0.5).abs() < 1e-15);
        // Rotating by 90° about z swaps the x and y extents.
        let r = Primitive::cuboid(
            Vector3::zeros(),
            Vector3::new(2.0, 4.0, 6.0),
            [0.0, 0.0, FRAC_PI_2],
        );
        assert!((r.signed_distance(&Vector3::new(3.0, 0.0, 0.0)) - 1.0).abs() < 1e-12);
        assert!((r.signed_distance(&Vector3::new(0.0, 2.0, 0.0)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cylinder_distance_is_exact_on_side_cap_and_rim() {
        let c = Primitive::cylinder(Vector3::zeros(), 1.0, 2.0, [0.0; 3]);
        let d = |x: f64, y: f64, z: f64| c.signed_distance(&Vector3::new(x, y, z));
        assert!((d(3.0, 0.0, 0.0) - 2.0).abs() < 1e-15);
        assert!((d(0.0, 0.0, 3.0) - 2.0).abs() < 1e-15);
        assert!((d(4.0, 0.0, 5.0) - 5.0).abs() < 1e-15); // rim (1, 0, 1) → (4, 0, 5): 3-4-5
        assert!((d(0.0, 0.0, 0.0) + 1.0).abs() < 1e-15);
        assert!((d(0.0, 0.0, 0.8) + 0.2).abs() < 1e-15);
        // Lying along x after pitch 90°.
        let lying = Primitive::cylinder(Vector3::zeros(), 1.0, 2.0, [0.0, FRAC_PI_2, 0.0]);
        assert!((lying.signed_distance(&Vector3::new(3.0, 0.0, 0.0)) - 2.0).abs() < 1e-12);
        let (lo, hi) = lying.bounds();
        assert!((hi - Vector3::new(1.0, 1.0, 1.0)).abs().max() < 1e-12 && lo == -hi);
    }

    #[test]
    fn planar_primitives_are_exact() {
        let b = Primitive2::rectangle(Vector2::new(0.0, 0.0), Vector2::new(2.0, 1.0), 0.0);
        assert!((b.signed_distance(&Vector2::new(2.0, 1.5)) - 2f64.sqrt()).abs() < 1e-15);
        assert!((b.signed_distance(&Vector2::new(0.0, 0.1)) + 0.4).abs() < 1e-15);
        let c = Primitive2::Circle {
            center: Vector2::new(1.0, 1.0),
            radius: 0.5,
        };
        assert!((c.signed_distance(&Vector2::new(4.0, 5.0)) - 4.5).abs() < 1e-15);
    }
}
