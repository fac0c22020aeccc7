//! Field generation speed, measured with plain `std::time` (no timing assertions anywhere: the
//! figures go to BENCHMARKS.md, section "Fields"). Run:
//! `cargo bench --no-default-features --bench fields` (uses every core rayon finds; pin with
//! `taskset -c 0` for one core).

mod common;

use clamp::scene::edt::squared_distance_transform;
use clamp::scene::{Dataset, Scene, SceneSettings};

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

/// Median and minimum over `runs` timed calls, after one warm-up call.
fn time(runs: usize, f: impl FnMut()) -> (Duration, Duration) {
    common::time(1, runs, f)
}

fn report(name: &str, (median, min): (Duration, Duration)) {
    println!(
        "{name:<62} median {:>8.1} ms   min {:>8.1} ms",
        median.as_secs_f64() * 1e3,
        min.as_secs_f64() * 1e3
    );
}

fn main() {
    let hidden = clamp::progress::Silent;
    println!("rayon threads: {}", rayon::current_num_threads());
    let desk = Dataset::WAMDeskDataset.map();
    report(
        "WAMDeskDataset occupancy map (300^3, GPMP2 add_obstacle)",
        time(5, || {
            black_box(Dataset::WAMDeskDataset.map());
        }),
    );
    report(
        "WAMDeskDataset squared EDT to occupied cells",
        time(5, || {
            black_box(squared_distance_transform(
                desk.map.cells(),
                desk.map.dims(),
                true,
                &hidden,
            ));
        }),
    );
    report(
        "WAMDeskDataset squared EDT to free cells",
        time(5, || {
            black_box(squared_distance_transform(
                desk.map.cells(),
                desk.map.dims(),
                false,
                &hidden,
            ));
        }),
    );
    report(
        "WAMDeskDataset signed field from the map (both EDTs, combine)",
        time(5, || {
            black_box(desk.map.signed_distance(desk.cell_size, &hidden));
        }),
    );
    report(
        "WAMDeskDataset field end to end (map + field + validation)",
        time(5, || {
            black_box(Dataset::WAMDeskDataset.field(&hidden).ok());
        }),
    );
    report(
        "SmallDemo field end to end (200^3)",
        time(5, || {
            black_box(Dataset::SmallDemo.field(&hidden).ok());
        }),
    );
    report(
        "MobileMap1 field end to end (999^2)",
        time(5, || {
            black_box(Dataset::MobileMap1.field(&hidden).ok());
        }),
    );
    let scene = Scene::from_json(
        r#"{"grid": {"origin": [-1, -1, -1], "cell_size": 0.01, "dims": [200, 200, 200]},
            "boxes": [{"center": [0.3, 0.2, 0.1], "size": [0.2, 0.3, 0.1], "rpy": [0.1, 0.2, 0.3]}],
            "spheres": [{"center": [-0.3, 0, 0.3], "radius": 0.1}],
            "cylinders": [{"center": [0, -0.4, 0], "radius": 0.05, "length": 0.4}],
            "clamp_boxes": [[0.32, -0.32, 0.13, 0.09, 0.06, 0.28]]}"#,
        "bench",
        Path::new("."),
    )
    .expect("bench scene");
    report(
        "scene, 4 exact primitives on 200^3 nodes",
        time(3, || {
            black_box(scene.field(&SceneSettings::default(), &hidden).ok());
        }),
    );
}
