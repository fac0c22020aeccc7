//! What each fuzz target does with its input: parse it as one of clamp's input formats and,
//! where it parses, use the result the way clamp would, so an inconsistency the parser let
//! through panics here rather than in a user's run. The targets in `fuzz_targets/` call these;
//! `tests/fuzz_regressions.rs` replays the saved crashing inputs through the same functions
//! (it includes this file), so both always drive the parsers alike.

use clamp::batch::parse_scenarios;
use clamp::demonstration::io::{parse_csv, parse_json, parse_npy, LoadSettings};
use clamp::robot::file::robot_from_json;
use clamp::robot::urdf::{urdf_from_str, UrdfChainOptions};
use clamp::robot::RobotModel;
use clamp::scene::io::{npy_from_bytes, parse_vol, read_binary};
use clamp::scene::mesh::{mesh_from_bytes, MeshObstacle};
use clamp::scene::{Field, Scene, SceneSettings};
use clamp::skill::file::from_json;
use clamp::trajectory::Trajectory;

use nalgebra::Vector3;
use std::path::Path;

/// A fuzz target: its name and the function that takes one input.
pub type Target = (&'static str, fn(&[u8]));

/// The targets by name, as the folders of `corpus/` and `tests/fuzz_regressions/` name them.
pub const TARGETS: &[Target] = &[
    ("demo_csv", demo_csv),
    ("demo_json", demo_json),
    ("demo_npy", demo_npy),
    ("skill_file", skill_file),
    ("robot_json", robot_json),
    ("urdf", urdf),
    ("scene_json", scene_json),
    ("field_binary", field_binary),
    ("field_npy", field_npy),
    ("field_vol", field_vol),
    ("mesh_stl", mesh_stl),
    ("mesh_obj", mesh_obj),
    ("trajectory_csv", trajectory_csv),
    ("batch_file", batch_file),
];

/// Demonstration CSV: with the file's own times, then on a fixed sample period.
pub fn demo_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let name = Path::new("fuzz.csv");
    let timed = LoadSettings::default();
    let periodic = LoadSettings {
        delta_t: Some(0.1),
        ..LoadSettings::default()
    };
    for settings in [&timed, &periodic] {
        if let Ok(demo) = parse_csv(text, name, settings) {
            let _ = demo.duration();
        }
    }
}

/// Demonstration JSON: with the file's times or `dt`, then with a sample period that overrides them.
pub fn demo_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let name = Path::new("fuzz.json");
    let timed = LoadSettings::default();
    let periodic = LoadSettings {
        delta_t: Some(0.1),
        ..LoadSettings::default()
    };
    for settings in [&timed, &periodic] {
        if let Ok(demos) = parse_json(text, name, settings) {
            for d in &demos {
                let _ = d.duration();
            }
        }
    }
}

/// Demonstration NPY (M × T × D or T × D positions).
pub fn demo_npy(data: &[u8]) {
    let settings = LoadSettings {
        delta_t: Some(0.1),
        ..LoadSettings::default()
    };
    if let Ok(demos) = parse_npy(data, Path::new("fuzz.npy"), &settings) {
        for d in &demos {
            let _ = d.duration();
        }
    }
}

/// Skill files. A skill that parses must also answer the queries planning makes of it, so that
/// a file that is valid on its face but inconsistent inside cannot panic later.
pub fn skill_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(skill) = from_json(text) else {
        return;
    };
    let mean = skill.mean();
    let _ = skill.log_likelihood(&mean);
    let _ = skill.transition_log_likelihood(&mean);
    let _ = skill.marginal_covariances();
    let _ = skill.precision();
    let mut draws = (0u32..).map(|i| f64::from(i % 7) - 3.0);
    let _ = skill.sample(&mut || draws.next().unwrap_or(0.0));
}

/// What a robot that parsed must give: its forward kinematics at q = 0 and its reach.
fn use_robot(robot: &RobotModel) {
    let q = vec![0.0; robot.dof()];
    let _ = robot.link_poses(&q);
    let _ = robot.sphere_centers(&q);
    let _ = robot.end_effector_position(&q);
    let _ = robot.reach_bound();
}

/// Robot files (JSON). A robot that parses must give its forward kinematics at q = 0.
pub fn robot_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // A referenced "urdf" resolves under a folder that does not exist, so no file is read.
    let Ok(robot) = robot_from_json(text, Path::new("/nonexistent-clamp-fuzz/robot.json")) else {
        return;
    };
    use_robot(&robot);
}

/// URDF documents. A chain that builds must give its forward kinematics at q = 0.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Mesh paths resolve under a folder that does not exist, so no file is read.
    let Ok(robot) = urdf_from_str(
        text,
        "fuzz.urdf",
        Path::new("/nonexistent-clamp-fuzz"),
        &UrdfChainOptions::default(),
    ) else {
        return;
    };
    use_robot(&robot);
}

/// Scene files (JSON). A scene that parses must give its bounds, its grid, distances at its
/// obstacles' centres and, when its grid is small, its field.
pub fn scene_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Mesh paths resolve under a folder that does not exist, so no file is read.
    let Ok(scene) = Scene::from_json(text, "fuzz.json", Path::new("/nonexistent-clamp-fuzz"))
    else {
        return;
    };
    let _ = scene.bounds();
    let _ = scene.grid(&SceneSettings::default());
    for o in &scene.obstacles {
        let (lo, hi) = o.bounds();
        let _ = o.signed_distance(&((lo + hi) / 2.0));
    }
    for o in &scene.obstacles_2d {
        let (lo, hi) = o.bounds();
        let _ = o.signed_distance(&((lo + hi) / 2.0));
    }
    let small = SceneSettings {
        cell_size: 0.25,
        max_nodes: 4096,
        ..SceneSettings::default()
    };
    let _ = scene.field(&small, &clamp::progress::Silent);
}

/// clamp's binary field format. A field that loads must answer a query at its centre and far
/// outside.
pub fn field_binary(data: &[u8]) {
    let Ok(field) = read_binary(data, Path::new("fuzz.sdf")) else {
        return;
    };
    let c = field.cell_size();
    let centre: Vec<f64> = field
        .origin()
        .iter()
        .zip(field.dims())
        .map(|(o, n)| o + c * (n - 1) as f64 / 2.0)
        .collect();
    let _ = field.probe(&centre);
    let far: Vec<f64> = centre.iter().map(|x| x + 1e6).collect();
    let _ = field.probe(&far);
}

/// NPY fields (2 or 3 axes, either order, f64 or f32), placed at a fixed origin. A field that
/// loads must answer a query at its centre.
pub fn field_npy(data: &[u8]) {
    for origin in [&[0.0, 0.0][..], &[0.0, 0.0, 0.0][..]] {
        let Ok(field) = npy_from_bytes(data, Path::new("fuzz.npy"), origin, 0.1) else {
            continue;
        };
        let centre: Vec<f64> = field
            .dims()
            .iter()
            .map(|&n| 0.05 * (n - 1) as f64)
            .collect();
        let _ = field.probe(&centre);
    }
}

/// GPMP2's `.vol` pair: the input is the head text, a NUL byte, then the data text. A field that
/// loads must answer a query at its centre.
pub fn field_vol(data: &[u8]) {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let (head, rest) = data.split_at(split);
    let (Ok(head), Ok(values)) = (
        std::str::from_utf8(head),
        std::str::from_utf8(rest.get(1..).unwrap_or(&[])),
    ) else {
        return;
    };
    let Ok(sdf) = parse_vol(
        head,
        Path::new("fuzz.vol.head"),
        values,
        Path::new("fuzz.vol.data"),
    ) else {
        return;
    };
    let field = Field::Spatial(sdf);
    let c = field.cell_size();
    let centre: Vec<f64> = field
        .origin()
        .iter()
        .zip(field.dims())
        .map(|(o, n)| o + c * (n - 1) as f64 / 2.0)
        .collect();
    let _ = field.probe(&centre);
}

/// Mesh files (stl).
pub fn mesh_stl(data: &[u8]) {
    mesh(data, "fuzz.stl");
}

/// Mesh files (obj).
pub fn mesh_obj(data: &[u8]) {
    mesh(data, "fuzz.obj");
}

/// A mesh file (its format by the extension of `name`): one that loads is placed as an obstacle
/// and asked for the distance at its centre and far outside.
fn mesh(data: &[u8], name: &str) {
    let Ok(soup) = mesh_from_bytes(data, Path::new(name)) else {
        return;
    };
    let Ok(mesh) = MeshObstacle::new(&soup, Vector3::zeros(), [0.0; 3], Vector3::repeat(1.0))
    else {
        return;
    };
    let (lo, hi) = mesh.bounds();
    let _ = mesh.signed_distance(&((lo + hi) / 2.0));
    let _ = mesh.signed_distance(&(hi + Vector3::repeat(1.0)));
    let _ = mesh.signed_distance_below(&(hi + Vector3::repeat(1.0)), 0.5);
}

/// Trajectory CSV (what `clamp reproduce` writes and `clamp check` reads).
pub fn trajectory_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(traj) = Trajectory::parse_csv(text) {
        let _ = traj.time(traj.num_states() - 1);
        let mut out = Vec::new();
        let _ = traj.write_csv(&mut out);
    }
}

/// Batch scenario files (`clamp reproduce --batch`), for a 6-joint arm in 3D and a 2-joint arm
/// in the plane.
pub fn batch_file(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz/batch.json");
    let _ = parse_scenarios(text, file, 6, 3, "jaco");
    let _ = parse_scenarios(text, file, 2, 2, "planar");
}
