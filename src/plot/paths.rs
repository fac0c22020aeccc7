//! The path panels the prior and reproduction figures share: curves in the workspace (or the
//! phase plane) with equal axes, the obstacles as their shapes, the arm at a few instants, and
//! the start marked.

use super::canvas::{box_key, chart, err, legend, line_key, range, ranges, Axes, Chart, Curve};
use super::obstacles::{shapes, Projection, Shapes};
use super::style::{blend, ARM_GOAL, ARM_START, OBSTACLE};
use crate::robot::{JointKind, RobotError, RobotModel};
use crate::scene::field::Field;
use nalgebra::{DMatrix, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

/// The arm as a polyline at configuration `q`, world frame: the base frame's origin, every link
/// frame's origin in chain order, and the end-effector point (`dof + 2` points). On a mobile
/// base the polyline starts at the base's pose instead: the world origin and the frames the base
/// slides through are not parts of the robot (`dof` points: the base, the arm's links, the end
/// effector).
pub fn arm_points(robot: &RobotModel, q: &[f64]) -> Result<Vec<Vector3<f64>>, RobotError> {
    let poses = robot.link_poses(q)?;
    let ee = robot.end_effector();
    let mut points = Vec::with_capacity(poses.len() + 2);
    let skip = if robot.planar_base() {
        crate::robot::mobile::BASE_DOF - 1
    } else {
        points.push(robot.base().translation.vector);
        0
    };
    points.extend(poses.iter().skip(skip).map(|t| t.translation.vector));
    points.push(poses[ee.link].transform_point(&ee.point.into()).coords);
    Ok(points)
}

/// `count` support-state indices spread evenly over `n` states, the first and the last
/// included (fewer when `n < count`).
pub fn arm_instants(n: usize, count: usize) -> Vec<usize> {
    match (n, count) {
        (0, _) | (_, 0) => Vec::new(),
        (_, 1) => vec![0],
        _ => {
            let mut at: Vec<usize> = (0..count)
                .map(|j| (j * (n - 1) + (count - 1) / 2) / (count - 1))
                .collect();
            at.dedup();
            at
        }
    }
}

/// Whether drawing `robot`'s links shows anything: not for a point robot (prismatic joints
/// only, whose links are the path itself).
pub(crate) fn has_links(robot: &RobotModel) -> bool {
    robot
        .joints()
        .iter()
        .any(|j| j.kind != JointKind::Prismatic)
}

/// One panel: the plane of rows `u` (across) and `v` (up).
pub(crate) struct View {
    pub u: usize,
    pub v: usize,
    pub caption: String,
    pub u_desc: String,
    pub v_desc: String,
    /// Workspace coordinates in metres: equal axes, obstacles and the arm; otherwise (the phase
    /// plane) the ranges fit the curves.
    pub workspace: bool,
}

impl View {
    /// The views of a `k`-dimensional workspace path: a top view (x, y) and a side view
    /// (x, z) in 3D, the plane in 2D, none in 1D.
    pub fn workspace(k: usize) -> Vec<View> {
        let view = |u: usize, v: usize, caption: &str| View {
            u,
            v,
            caption: caption.to_string(),
            u_desc: format!("p_{} [m]", ["x", "y", "z"][u]),
            v_desc: format!("p_{} [m]", ["x", "y", "z"][v]),
            workspace: true,
        };
        match k {
            0 | 1 => Vec::new(),
            2 => vec![view(0, 1, "path (x, y) [m]")],
            _ => vec![
                view(0, 1, "path from above (x, y) [m]"),
                view(0, 2, "path from the side (x, z) [m], z up"),
            ],
        }
    }

    /// The phase plane of a one-dimensional skill: position against velocity.
    pub fn phase() -> View {
        View {
            u: 0,
            v: 1,
            caption: "phase (p, v)".into(),
            u_desc: "p [m]".into(),
            v_desc: "v [m/s]".into(),
            workspace: false,
        }
    }
}

/// What the path panel shows.
pub(crate) struct PathPanel<'a> {
    /// Workspace dimension k; the field is drawn when its dimension is k.
    pub dims: usize,
    pub views: Vec<View>,
    /// Drawn in order, the last on top.
    pub curves: Vec<Curve<'a>>,
    /// The curve whose first state is marked, and the marker's colour.
    pub start: (&'a DMatrix<f64>, RGBColor),
    pub field: Option<&'a Field>,
    /// Arm polylines ([`arm_points`]) from the start to the goal, world frame.
    pub arms: &'a [Vec<Vector3<f64>>],
}

/// The share of the view box added on each side of the curves, so obstacles near them show.
const MARGIN: f64 = 0.1;

fn widen(r: Range<f64>, by: f64) -> Range<f64> {
    let pad = by * (r.end - r.start);
    (r.start - pad)..(r.end + pad)
}

/// Draws the panel's views stacked on `area`.
pub(crate) fn draw_panel<DB: DrawingBackend>(
    panel: &PathPanel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    if panel.views.is_empty() {
        return Ok(());
    }
    let areas = area.split_evenly((panel.views.len(), 1));
    for (index, (view, area)) in panel.views.iter().zip(&areas).enumerate() {
        draw_view(panel, view, area, index == 0)?;
    }
    Ok(())
}

fn draw_view<DB: DrawingBackend>(
    panel: &PathPanel,
    view: &View,
    area: &DrawingArea<DB, Shift>,
    first: bool,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let arms: &[Vec<Vector3<f64>>] = if view.workspace { panel.arms } else { &[] };
    let values = |a: usize| {
        let curves = panel.curves.iter().flat_map(move |c| c.states.row(a));
        let arms = arms.iter().flatten().filter_map(move |p| p.get(a));
        curves.chain(arms).copied()
    };
    let margin = if view.workspace { MARGIN } else { 0.0 };
    let mut chart = chart(
        area,
        Axes {
            caption: view.caption.clone(),
            x: widen(range(values(view.u)), margin),
            y: widen(range(values(view.v)), margin),
            x_desc: view.u_desc.clone(),
            y_desc: view.v_desc.clone(),
            equal: view.workspace,
            grid: true,
        },
    )?;
    let (x, y) = ranges(&chart);
    let mut labelled = false;
    if let Some(field) = panel
        .field
        .filter(|f| view.workspace && f.dim() == panel.dims)
    {
        // In 3D, the obstacles within the curves' range along the axis the view looks down.
        let depth = (field.dim() == 3).then(|| {
            let w = 3 - view.u - view.v;
            (w, widen(range(values(w)), MARGIN))
        });
        let seen = Projection::of(field, [view.u, view.v], [&x, &y], depth);
        labelled |= draw_obstacles(&mut chart, shapes(&seen, &x, &y))?;
    }
    for (j, arm) in arms.iter().enumerate() {
        let t = if arms.len() > 1 {
            j as f64 / (arms.len() - 1) as f64
        } else {
            1.0
        };
        let colour = blend(ARM_START, ARM_GOAL, t);
        let points: Vec<(f64, f64)> = arm.iter().map(|p| (p[view.u], p[view.v])).collect();
        let series = chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(3)))
            .map_err(err)?;
        if j + 1 == arms.len() {
            series
                .label(format!("arm at {} instants, start to goal", arms.len()))
                .legend(line_key(colour.stroke_width(3)));
            labelled = true;
        }
        chart
            .draw_series(points.iter().map(|p| Circle::new(*p, 3, colour.filled())))
            .map_err(err)?;
    }
    for c in &panel.curves {
        let m = c.states;
        chart
            .draw_series(LineSeries::new(
                (0..m.ncols()).map(|i| (m[(view.u, i)], m[(view.v, i)])),
                c.style,
            ))
            .map_err(err)?;
    }
    let (start, colour) = panel.start;
    if start.ncols() > 0 {
        chart
            .draw_series(std::iter::once(Circle::new(
                (start[(view.u, 0)], start[(view.v, 0)]),
                6,
                colour.filled(),
            )))
            .map_err(err)?;
    }
    if first && labelled {
        legend(&mut chart)?;
    }
    Ok(())
}

/// Fills the obstacles' inside and outlines their surface ([`shapes`]). Returns whether a legend
/// entry was added.
pub(crate) fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    shapes: Shapes,
) -> Result<bool, String>
where
    DB::ErrorType: 'static,
{
    if shapes.fills.is_empty() {
        return Ok(false);
    }
    // Opaque, so that the pieces do not darken where they meet.
    let fill = blend(WHITE, OBSTACLE, 0.45).filled();
    chart
        .draw_series(shapes.fills.into_iter().map(|p| Polygon::new(p, fill)))
        .map_err(err)?
        .label("obstacles")
        .legend(box_key(fill));
    let edge = OBSTACLE.stroke_width(2);
    chart
        .draw_series(
            shapes
                .edges
                .into_iter()
                .map(|[a, b]| PathElement::new(vec![a, b], edge)),
        )
        .map_err(err)?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin::{builtin, point_robot};

    #[test]
    fn the_arm_polyline_runs_from_the_base_through_every_link_to_the_end_effector() {
        for (name, dof) in [("jaco2", 6), ("wam", 7)] {
            let robot = builtin(name).unwrap();
            assert_eq!(robot.dof(), dof);
            let q = vec![0.3; dof];
            let points = arm_points(&robot, &q).unwrap();
            assert_eq!(points.len(), dof + 2, "{name}");
            assert_eq!(points[0], robot.base().translation.vector);
            let (ee, _) = robot.end_effector_position(&q).unwrap();
            let last = points[dof + 1];
            assert!(
                (last - Vector3::new(ee[0], ee[1], ee[2])).norm() < 1e-12,
                "{name}"
            );
            assert!(has_links(&robot));
        }
        assert!(!has_links(&point_robot(3)));
        // A mobile arm's polyline starts at its base's pose, not at the world origin.
        let mobile = builtin("mobile-2link").unwrap();
        let points = arm_points(&mobile, &[1.0, 2.0, 0.0, 0.0, 0.0]).unwrap();
        assert_eq!(points.len(), 4);
        assert_eq!(points[0], Vector3::new(1.0, 2.0, 0.0));
        assert!((points[3] - Vector3::new(1.6, 2.0, 0.0)).norm() < 1e-12);
        assert!(arm_points(&builtin("wam").unwrap(), &[0.0; 3]).is_err());
    }

    #[test]
    fn arm_instants_spread_from_start_to_goal() {
        assert_eq!(arm_instants(101, 5), vec![0, 25, 50, 75, 100]);
        assert_eq!(arm_instants(11, 5), vec![0, 3, 5, 8, 10]);
        assert_eq!(arm_instants(3, 5), vec![0, 1, 2]);
        assert_eq!(arm_instants(1, 5), vec![0]);
        assert!(arm_instants(0, 5).is_empty());
    }
}
