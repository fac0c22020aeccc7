//! The Rust solver allocates its buffers once per solve: more iterations must not mean more
//! allocations. A counting global allocator sees every allocation of this test binary, which
//! therefore holds this one test only, and counts per thread: the test harness's main thread
//! allocates now and then while the test runs, which made a global count flaky.

mod common;

use clamp::problem::init;
use clamp::problem::planning::{robot_planning_problem, Boundary, PlanningSettings};
use clamp::robot::builtin::builtin;
use clamp::solver::{rust, Optimizer, SolverSettings};
use nalgebra::{DVector, Vector2};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;

struct Counting;

thread_local! {
    /// Allocations made by this thread (const-initialised: touching it never allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: the slot is gone while a thread is being torn down.
    let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn iterations_allocate_nothing() {
    // A planar arm among discs: every factor family of a planning problem, obstacles included.
    let robot = Arc::new(builtin("planar-2link").unwrap());
    let field = common::discs_field(
        &[
            (Vector2::new(0.4, 0.4), 0.2),
            (Vector2::new(-0.3, 0.6), 0.15),
        ],
        Vector2::new(-1.2, -1.2),
        0.02,
        [121, 121],
    );
    let start = Boundary::at_rest(DVector::from_vec(vec![0.0, 0.3]));
    let goal = Boundary::at_rest(DVector::from_vec(vec![1.8, -0.4]));
    let settings = PlanningSettings {
        total_step: 12,
        epsilon: 0.1,
        cost_sigma: 0.05,
        obs_check_inter: 2,
        ..PlanningSettings::default()
    };
    let problem =
        robot_planning_problem(robot, Some(Arc::new(field)), &start, &goal, &settings).unwrap();
    let initial = init::straight_line(&start.conf, &goal.conf, 12, problem.delta_t()).unwrap();
    for optimizer in [
        Optimizer::LevenbergMarquardt,
        Optimizer::GaussNewton,
        Optimizer::Dogleg,
    ] {
        let count = |max_iterations| {
            let s = SolverSettings {
                optimizer,
                max_iterations,
                relative_error_tol: 0.0,
                absolute_error_tol: 0.0,
                ..SolverSettings::default()
            };
            let before = allocations();
            let solution = rust::solve(&problem, &initial, &s).unwrap();
            (allocations() - before, solution.iterations)
        };
        let (one, one_iterations) = count(1);
        let (more, more_iterations) = count(6);
        assert!(
            more_iterations > one_iterations,
            "{optimizer:?}: {one_iterations} and {more_iterations} iterations"
        );
        assert_eq!(
            one, more,
            "{optimizer:?}: {one} allocations in {one_iterations} iterations, {more} in \
             {more_iterations}"
        );
    }
}
