//! The plan figure (`clamp plan --plot`): the motion seen from above (x, y) with equal axes, the
//! obstacles as their shapes, the end effector's path, and the robot at every support state
//! from the start (light) to the goal (dark). A robot on a mobile base is drawn, at up to twelve
//! states, as its footprint
//! (the circles of the base's body spheres) with an arrow along its heading, its arm as a
//! polyline, and its base's path; a fixed arm as its polyline at a few instants.

use super::canvas::{chart, err, legend, line_key, range, ranges, render, Axes, Draw};
use super::obstacles::{shapes, Projection};
use super::paths::{arm_instants, arm_points, draw_obstacles, has_links};
use super::style::{blend, ARM_GOAL, ARM_START, MEAN, REPRODUCTION};
use super::PlotError;
use crate::robot::mobile::BASE_DOF;
use crate::robot::RobotModel;
use crate::scene::field::Field;
use crate::trajectory::Trajectory;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

/// What a plan figure shows.
pub struct PlanFigure<'a> {
    /// The robot that moves.
    pub robot: &'a RobotModel,
    /// Its planned trajectory.
    pub trajectory: &'a Trajectory,
    /// The obstacles, if any.
    pub field: Option<&'a Field>,
    /// The figure's title.
    pub title: String,
}

/// How many instants of a fixed arm the figure draws.
const ARM_INSTANTS: usize = 6;

/// How many instants of a mobile robot the figure draws at most: every support state of a
/// short plan, fewer of a long one, so that the footprints do not cover each other.
const BASE_INSTANTS: usize = 12;

/// Sides of the polygon a footprint circle is drawn as.
const CIRCLE_SIDES: usize = 32;

/// Draws the plan figure into `path`, `.png` or `.svg`, 900 × 800 pixels.
pub fn plot_plan(figure: &PlanFigure, path: &Path) -> Result<(), PlotError> {
    let (robot, t) = (figure.robot, figure.trajectory);
    let states: Vec<usize> = if robot.planar_base() {
        arm_instants(t.num_states(), BASE_INSTANTS)
    } else if has_links(robot) {
        arm_instants(t.num_states(), ARM_INSTANTS)
    } else {
        Vec::new()
    };
    let mut poses = Vec::with_capacity(states.len());
    for &i in &states {
        let q = t.positions[i].as_slice();
        poses.push(Pose {
            arm: arm_points(robot, q)?,
            footprint: footprint(robot, q)?,
        });
    }
    let ee = t
        .positions
        .iter()
        .map(|q| robot.end_effector_position(q.as_slice()).map(|(p, _)| p))
        .collect::<Result<Vec<_>, _>>()?;
    let base = robot.planar_base().then(|| {
        t.positions
            .iter()
            .map(|q| Vector3::new(q[0], q[1], 0.0))
            .collect()
    });
    let drawing = Drawing {
        figure,
        poses,
        end_effector: ee
            .iter()
            .map(|p| Vector3::new(p[0], p[1], p.get(2).copied().unwrap_or(0.0)))
            .collect(),
        base,
    };
    render(&drawing, path, (900, 800))
}

/// A mobile base at one state: its body spheres (world centre, radius) and its pose (x, y, θ).
type Footprint = (Vec<(Vector3<f64>, f64)>, [f64; 3]);

/// The robot at one state.
struct Pose {
    arm: Vec<Vector3<f64>>,
    footprint: Option<Footprint>,
}

/// A mobile base's footprint at `q`: its base link's spheres and its pose.
fn footprint(robot: &RobotModel, q: &[f64]) -> Result<Option<Footprint>, PlotError> {
    if !robot.planar_base() {
        return Ok(None);
    }
    let centers = robot.sphere_centers(q)?;
    let base_link = BASE_DOF - 1;
    let spheres = robot
        .spheres()
        .iter()
        .zip(centers)
        .filter(|(s, _)| s.link == base_link)
        .map(|(s, c)| (c, s.radius))
        .collect();
    Ok(Some((spheres, [q[0], q[1], q[2]])))
}

struct Drawing<'a> {
    figure: &'a PlanFigure<'a>,
    poses: Vec<Pose>,
    end_effector: Vec<Vector3<f64>>,
    base: Option<Vec<Vector3<f64>>>,
}

fn widen(r: Range<f64>, by: f64) -> Range<f64> {
    let pad = by * (r.end - r.start).max(0.2);
    (r.start - pad)..(r.end + pad)
}

impl Draw for Drawing<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(err)?;
        let root = root
            .titled(
                &self.figure.title,
                (super::style::FAMILY, super::style::TITLE_SIZE),
            )
            .map_err(err)?;
        // Everything drawn must fit: the paths, the arm and the footprints' circles.
        let points = || {
            let arms = self.poses.iter().flat_map(|p| p.arm.iter().copied());
            let feet = self.poses.iter().flat_map(|p| {
                p.footprint.iter().flat_map(|(spheres, _)| {
                    spheres.iter().flat_map(|(c, r)| {
                        [c + Vector3::new(*r, *r, 0.0), c - Vector3::new(*r, *r, 0.0)]
                    })
                })
            });
            self.end_effector
                .iter()
                .copied()
                .chain(arms)
                .chain(feet)
                .collect::<Vec<_>>()
        };
        let all = points();
        let mut chart = chart(
            &root,
            Axes {
                caption: "the plan from above (x, y) [m]".into(),
                x: widen(range(all.iter().map(|p| p.x)), 0.1),
                y: widen(range(all.iter().map(|p| p.y)), 0.1),
                x_desc: "x [m]".into(),
                y_desc: "y [m]".into(),
                equal: true,
                grid: true,
            },
        )?;
        let (x, y) = ranges(&chart);
        if let Some(field) = self.figure.field {
            let depth = (field.dim() == 3).then(|| (2, widen(range(all.iter().map(|p| p.z)), 0.1)));
            let seen = Projection::of(field, [0, 1], [&x, &y], depth);
            draw_obstacles(&mut chart, shapes(&seen, &x, &y))?;
        }
        let count = self.poses.len();
        for (j, pose) in self.poses.iter().enumerate() {
            let t = if count > 1 {
                j as f64 / (count - 1) as f64
            } else {
                1.0
            };
            let colour = blend(ARM_START, ARM_GOAL, t);
            let last = j + 1 == count;
            if let Some((spheres, [px, py, theta])) = &pose.footprint {
                for (c, r) in spheres {
                    let ring: Vec<(f64, f64)> = (0..=CIRCLE_SIDES)
                        .map(|k| {
                            let a = k as f64 / CIRCLE_SIDES as f64 * std::f64::consts::TAU;
                            (c.x + r * a.cos(), c.y + r * a.sin())
                        })
                        .collect();
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            ring,
                            colour.stroke_width(2),
                        )))
                        .map_err(err)?;
                }
                // The heading: an arrow from the base's centre as long as its footprint.
                let reach = spheres
                    .iter()
                    .map(|(c, r)| (c.x - px).hypot(c.y - py) + r)
                    .fold(0.05, f64::max);
                let (s, c) = theta.sin_cos();
                let tip = (px + reach * c, py + reach * s);
                let head = 0.3 * reach;
                let barb = |side: f64| {
                    let a = theta + std::f64::consts::PI - side * 0.45;
                    (tip.0 + head * a.cos(), tip.1 + head * a.sin())
                };
                let arrow = vec![(*px, *py), tip, barb(1.0), tip, barb(-1.0)];
                let series = chart
                    .draw_series(std::iter::once(PathElement::new(
                        arrow,
                        colour.stroke_width(2),
                    )))
                    .map_err(err)?;
                if last {
                    series
                        .label("base: footprint and heading, start to goal")
                        .legend(line_key(colour.stroke_width(2)));
                }
            }
            let arm: Vec<(f64, f64)> = pose.arm.iter().map(|p| (p.x, p.y)).collect();
            if arm.len() > 1 && (pose.footprint.is_none() || arm.len() > 2) {
                let series = chart
                    .draw_series(LineSeries::new(arm.clone(), colour.stroke_width(3)))
                    .map_err(err)?;
                if last {
                    series
                        .label("arm, start to goal")
                        .legend(line_key(colour.stroke_width(3)));
                }
            }
        }
        if let Some(base) = &self.base {
            chart
                .draw_series(LineSeries::new(
                    base.iter().map(|p| (p.x, p.y)),
                    MEAN.stroke_width(2),
                ))
                .map_err(err)?
                .label("base path")
                .legend(line_key(MEAN.stroke_width(2)));
        }
        // A bare base's end effector is its centre: the base path is all there is.
        if self.figure.robot.dof() > BASE_DOF || self.base.is_none() {
            chart
                .draw_series(LineSeries::new(
                    self.end_effector.iter().map(|p| (p.x, p.y)),
                    REPRODUCTION.stroke_width(3),
                ))
                .map_err(err)?
                .label("end-effector path")
                .legend(line_key(REPRODUCTION.stroke_width(3)));
        }
        if let Some(start) = self.end_effector.first() {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (start.x, start.y),
                    6,
                    REPRODUCTION.filled(),
                )))
                .map_err(err)?;
        }
        legend(&mut chart)
    }
}
