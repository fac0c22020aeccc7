//! ROS description packages as published: `package://` lookups (explicit mapping, then
//! ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and the URDF's parent folders), STL/OBJ/COLLADA meshes, and
//! the sphere cover of meshes, on the Franka Panda and UR5 of example-robot-data
//! (tests/fixtures/robots/example-robot-data, in that package's own layout).

use clamp::robot::collision::Geometry;
use clamp::robot::file::load_robot_file;
use clamp::robot::package::{resolve_package_file, PackageEnv, PackageSearch};
use clamp::robot::spheres::{cover_mesh_local, mesh_cover_excess, MESH_COVER_EXCESS};
use clamp::robot::urdf::{load_urdf, urdf_from_str, UrdfChainOptions};
use clamp::scene::mesh::{load_mesh_file, TriangleSoup};
use nalgebra::{Point3, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const PACKAGE: &str = "example-robot-data";

fn package_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/robots/example-robot-data")
}

fn panda_urdf() -> PathBuf {
    package_root().join("robots/panda_description/urdf/panda.urdf")
}

fn panda_collision_meshes() -> Vec<(String, PathBuf)> {
    let dir = package_root().join("robots/panda_description/meshes/collision");
    let mut out: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "stl"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), p))
        .collect();
    out.sort();
    out
}

/// A fresh, empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clamp-packages-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Options that see no environment at all.
fn no_env() -> UrdfChainOptions {
    UrdfChainOptions {
        package_env: Some(PackageEnv::default()),
        ..Default::default()
    }
}

/// Copies the Panda's collision meshes into `dir` in the package's layout (no package.xml).
fn copy_panda_meshes(dir: &Path) {
    let to = dir.join("robots/panda_description/meshes/collision");
    std::fs::create_dir_all(&to).unwrap();
    for (_, mesh) in panda_collision_meshes() {
        std::fs::copy(&mesh, to.join(mesh.file_name().unwrap())).unwrap();
    }
}

/// The Panda URDF alone in a folder of its own, far from its meshes.
fn lone_panda_urdf(dir: &Path) -> PathBuf {
    let urdf = dir.join("urdf/panda.urdf");
    std::fs::create_dir_all(urdf.parent().unwrap()).unwrap();
    std::fs::copy(panda_urdf(), &urdf).unwrap();
    urdf
}

fn mesh_shapes(robot: &clamp::robot::RobotModel) -> usize {
    robot
        .collision_shapes()
        .iter()
        .filter(|s| matches!(s.geometry, Geometry::Mesh(_)))
        .count()
}

#[test]
fn panda_loads_in_its_package_layout_with_no_flags_and_no_environment() {
    for options in [no_env(), UrdfChainOptions::default()] {
        let robot = load_urdf(&panda_urdf(), &options).unwrap();
        assert_eq!(robot.dof(), 7);
        // link1..link7 and the hand move with the chain (link0 is fixed to the base).
        assert_eq!(mesh_shapes(&robot), 8, "{:?}", robot.warnings());
    }
    // The UR5 in the same package too.
    let ur5 = package_root().join("robots/ur_description/urdf/ur5_robot.urdf");
    let options = UrdfChainOptions {
        tip_link: Some("tool0".into()),
        ..no_env()
    };
    let robot = load_urdf(&ur5, &options).unwrap();
    assert_eq!(robot.dof(), 6);
    assert!(mesh_shapes(&robot) >= 6);
}

#[test]
fn an_explicit_mapping_finds_a_package_nothing_else_would() {
    let dir = scratch("mapping");
    let urdf = lone_panda_urdf(&dir);
    let err = load_urdf(&urdf, &no_env()).unwrap_err().to_string();
    assert!(err.contains("not found"), "{err}");
    // The mapping, as --package gives it.
    let mut options = no_env();
    options
        .packages
        .insert(PACKAGE.into(), package_root().to_path_buf());
    let robot = load_urdf(&urdf, &options).unwrap();
    assert_eq!(mesh_shapes(&robot), 8);
    // A robot file's "packages", relative to the robot file, in a folder that is neither named
    // after the package nor has its package.xml.
    copy_panda_meshes(&dir.join("vendor/erd"));
    let file = dir.join("panda.json");
    std::fs::write(
        &file,
        r#"{"urdf": "urdf/panda.urdf", "packages": {"example-robot-data": "vendor/erd"}}"#,
    )
    .unwrap();
    let robot = load_robot_file(&file).unwrap();
    assert_eq!(mesh_shapes(&robot), 8);
    // "packages" means nothing without a URDF.
    std::fs::write(
        &file,
        r#"{"dh": {"a": [1], "alpha": [0], "d": [0]}, "packages": {"x": "y"}}"#,
    )
    .unwrap();
    let err = load_robot_file(&file).unwrap_err().to_string();
    assert!(
        err.contains("\"packages\" only apply with \"urdf\""),
        "{err}"
    );
}

#[test]
fn ros_package_path_finds_a_package_by_folder_name_or_by_its_package_xml() {
    let dir = scratch("ros");
    let urdf = lone_panda_urdf(&dir.join("elsewhere"));
    // A folder somewhere below a root whose package.xml names the package.
    let root = dir.join("ws");
    let pkg = root.join("src/vendor/erd_checkout");
    copy_panda_meshes(&pkg);
    std::fs::write(
        pkg.join("package.xml"),
        "<?xml version=\"1.0\"?>\n<package format=\"3\">\n  <name>example-robot-data</name>\n</package>\n",
    )
    .unwrap();
    let env = |paths: String| UrdfChainOptions {
        package_env: Some(PackageEnv {
            ros_package_path: Some(paths),
            ament_prefix_path: None,
        }),
        ..Default::default()
    };
    let options = env(format!(
        "{}:{}",
        dir.join("nothing-here").display(),
        root.display()
    ));
    assert_eq!(mesh_shapes(&load_urdf(&urdf, &options).unwrap()), 8);
    // A folder named after the package, directly under a root, needs no package.xml.
    let root2 = dir.join("ws2");
    copy_panda_meshes(&root2.join(PACKAGE));
    let options = env(root2.display().to_string());
    assert_eq!(mesh_shapes(&load_urdf(&urdf, &options).unwrap()), 8);
    // Without the environment the same URDF finds nothing.
    assert!(load_urdf(&urdf, &no_env()).is_err());
}

#[test]
fn ament_prefix_path_finds_share_name() {
    let dir = scratch("ament");
    let urdf = lone_panda_urdf(&dir.join("elsewhere"));
    let prefix = dir.join("install");
    copy_panda_meshes(&prefix.join("share").join(PACKAGE));
    let options = UrdfChainOptions {
        package_env: Some(PackageEnv {
            ros_package_path: None,
            ament_prefix_path: Some(format!("/nonexistent-clamp-prefix:{}", prefix.display())),
        }),
        ..Default::default()
    };
    assert_eq!(mesh_shapes(&load_urdf(&urdf, &options).unwrap()), 8);
}

#[test]
fn the_lookup_order_is_mapping_ros_ament_then_parent_folders() {
    let dir = scratch("order");
    let rest = "meshes/part.stl";
    let make = |at: &Path| {
        std::fs::create_dir_all(at.join("meshes")).unwrap();
        std::fs::write(at.join(rest), b"solid x\nendsolid x\n").unwrap();
    };
    let mapped = dir.join("mapped");
    let ros_root = dir.join("ros");
    let prefix = dir.join("prefix");
    let local = dir.join("pkg"); // the URDF lives in pkg/urdf: its parent is named "pkg"
    for d in [
        &mapped,
        &ros_root.join("pkg"),
        &prefix.join("share/pkg"),
        &local,
    ] {
        make(d);
    }
    let urdf_dir = local.join("urdf");
    std::fs::create_dir_all(&urdf_dir).unwrap();
    let mapping: BTreeMap<String, PathBuf> = [("pkg".to_string(), mapped.clone())].into();
    let empty = BTreeMap::new();
    let env = PackageEnv {
        ros_package_path: Some(ros_root.display().to_string()),
        ament_prefix_path: Some(prefix.display().to_string()),
    };
    let ament_only = PackageEnv {
        ros_package_path: None,
        ..env.clone()
    };
    let none = PackageEnv::default();
    let find = |mapping, env| {
        resolve_package_file("pkg", rest, &urdf_dir, PackageSearch { mapping, env }).unwrap()
    };
    assert_eq!(find(&mapping, &env), mapped.join(rest));
    assert_eq!(find(&empty, &env), ros_root.join("pkg").join(rest));
    assert_eq!(
        find(&empty, &ament_only),
        prefix.join("share/pkg").join(rest)
    );
    assert_eq!(find(&empty, &none), local.join(rest));
}

#[test]
fn a_missing_package_lists_every_place_tried_once_and_names_the_link() {
    let dir = scratch("missing");
    let ros_root = dir.join("ros");
    std::fs::create_dir_all(ros_root.join("no_such_pkg")).unwrap(); // the package, without the file
    let prefix = dir.join("prefix");
    std::fs::create_dir_all(&prefix).unwrap();
    let urdf_dir = dir.join("robot/urdf");
    std::fs::create_dir_all(&urdf_dir).unwrap();
    let text = r#"<robot name="m"><link name="a"/><link name="arm"><collision>
        <geometry><mesh filename="package://no_such_pkg/meshes/x.stl"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#;
    let mut options = UrdfChainOptions {
        package_env: Some(PackageEnv {
            ros_package_path: Some(format!("{}:{}", ros_root.display(), ros_root.display())),
            ament_prefix_path: Some(prefix.display().to_string()),
        }),
        ..Default::default()
    };
    options
        .packages
        .insert("other_pkg".into(), dir.join("other"));
    let err = urdf_from_str(text, "m.urdf", &urdf_dir, &options)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with(
            "m.urdf: link \"arm\": mesh \"package://no_such_pkg/meshes/x.stl\" not found"
        ),
        "{err}"
    );
    let places = [
        "no --package or robot-file \"packages\" mapping for \"no_such_pkg\"".to_string(),
        format!(
            "{} (ROS_PACKAGE_PATH)",
            ros_root.join("no_such_pkg/meshes/x.stl").display()
        ),
        format!(
            "{} (AMENT_PREFIX_PATH)",
            prefix.join("share/no_such_pkg/meshes/x.stl").display()
        ),
        format!(
            "no parent folder of {} is named \"no_such_pkg\" or has a package.xml naming it",
            urdf_dir.display()
        ),
        format!(
            "{} (beside the URDF)",
            urdf_dir.join("../no_such_pkg/meshes/x.stl").display()
        ),
        format!(
            "{} (beside the URDF)",
            urdf_dir.join("no_such_pkg/meshes/x.stl").display()
        ),
        format!(
            "{} (beside the URDF)",
            urdf_dir.join("meshes/x.stl").display()
        ),
    ];
    let mut at = 0;
    for place in &places {
        // Each place once (the root given twice is looked at once), in the order tried.
        assert_eq!(err.matches(place.as_str()).count(), 1, "{place} in {err}");
        let found = err.find(place.as_str()).unwrap();
        assert!(found >= at, "{place} out of order in {err}");
        at = found;
    }
    assert_eq!(err.matches("ROS_PACKAGE_PATH").count(), 1, "{err}");
}

/// Bounds of a soup's vertices.
fn bounds(soup: &TriangleSoup) -> (Vector3<f64>, Vector3<f64>) {
    soup.vertices.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), v| (lo.inf(v), hi.sup(v)),
    )
}

#[test]
fn collada_meshes_load_at_the_size_of_their_stl_counterparts() {
    let robots = package_root().join("robots");
    for (dae, stl, triangles) in [
        (
            "panda_description/meshes/visual/finger.dae",
            "panda_description/meshes/collision/finger.stl",
            600,
        ),
        (
            "panda_description/meshes/visual/hand.dae",
            "panda_description/meshes/collision/hand.stl",
            7000,
        ),
        (
            "ur_description/meshes/ur5/visual/wrist3.dae",
            "ur_description/meshes/ur5/collision/wrist3.stl",
            1600,
        ),
    ] {
        let visual = load_mesh_file(&robots.join(dae)).unwrap();
        let collision = load_mesh_file(&robots.join(stl)).unwrap();
        assert!(
            visual.triangles.len() >= triangles,
            "{dae}: {} triangles",
            visual.triangles.len()
        );
        let (vl, vh) = bounds(&visual);
        let (cl, ch) = bounds(&collision);
        // Same frame and units: the boxes agree to a millimetre.
        assert!(
            (vl - cl).amax() < 1e-3 && (vh - ch).amax() < 1e-3,
            "{dae}: {vl:?}..{vh:?} vs {cl:?}..{ch:?}"
        );
    }
    // The Panda finger as Franka publishes it: 21 mm wide, 54 mm long (metres, not mm).
    let finger =
        load_mesh_file(&robots.join("panda_description/meshes/visual/finger.dae")).unwrap();
    let (lo, hi) = bounds(&finger);
    let size = hi - lo;
    assert!(
        (size.x - 0.021).abs() < 1e-3 && (size.z - 0.054).abs() < 1e-3,
        "{size:?}"
    );
}

#[test]
fn a_urdf_may_use_collada_collision_meshes() {
    // The Panda with its visual COLLADA meshes as collision geometry where the fixtures have them.
    let dir = scratch("collada");
    let text = std::fs::read_to_string(panda_urdf())
        .unwrap()
        .replace("collision/hand.stl", "visual/hand.dae");
    let urdf = dir.join("panda.urdf");
    std::fs::write(&urdf, text).unwrap();
    let mut options = no_env();
    options.packages.insert(PACKAGE.into(), package_root());
    let robot = load_urdf(&urdf, &options).unwrap();
    let hand = robot
        .collision_shapes()
        .into_iter()
        .find(|s| s.label.contains("panda_hand"))
        .unwrap();
    let Geometry::Mesh(soup) = &hand.geometry else {
        panic!("{:?}", hand.geometry.kind());
    };
    assert!(soup.triangles.len() > 7000);
}

#[test]
fn an_unknown_mesh_format_names_the_link_and_the_format() {
    let dir = scratch("format");
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(
        dir.join("meshes/part.ply"),
        b"ply\nformat ascii 1.0\nend_header\n",
    )
    .unwrap();
    let text = r#"<robot name="m"><link name="a"/><link name="forearm"><collision>
        <geometry><mesh filename="meshes/part.ply"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="forearm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#;
    let err = urdf_from_str(text, "m.urdf", &dir, &no_env())
        .unwrap_err()
        .to_string();
    let path = dir.join("meshes/part.ply").display().to_string();
    assert_eq!(
        err,
        format!(
            "m.urdf: link \"forearm\": {path}: mesh format \".ply\" is not supported; clamp \
             reads STL (.stl), Wavefront OBJ (.obj) and COLLADA (.dae)"
        )
    );
    assert!(!err.contains('\n'));
    // A broken STL: the mesh's path once, and the link.
    std::fs::write(dir.join("meshes/part.stl"), b"not an stl at all").unwrap();
    let err = urdf_from_str(&text.replace(".ply", ".stl"), "m.urdf", &dir, &no_env())
        .unwrap_err()
        .to_string();
    assert!(err.contains("link \"forearm\""), "{err}");
    assert_eq!(err.matches("part.stl").count(), 1, "{err}");
}

#[test]
fn every_panda_collision_mesh_is_covered_within_two_centimetres() {
    let mut report = Vec::new();
    for (name, path) in panda_collision_meshes() {
        let soup = load_mesh_file(&path).unwrap();
        let cover = cover_mesh_local(&soup, MESH_COVER_EXCESS);
        for v in &soup.vertices {
            assert!(
                cover.iter().any(|s| (s.center - v).norm() <= s.radius),
                "{name}: vertex {v:?} outside every sphere"
            );
        }
        // Points inside the triangles too (centroids and edge midpoints).
        for t in &soup.triangles {
            let [a, b, c] = t.map(|i| soup.vertices[i as usize]);
            for p in [
                (a + b + c) / 3.0,
                (a + b) / 2.0,
                (b + c) / 2.0,
                (a + c) / 2.0,
            ] {
                assert!(
                    cover.iter().any(|s| (s.center - p).norm() <= s.radius),
                    "{name}: surface point {p:?} outside every sphere"
                );
            }
        }
        let excess = mesh_cover_excess(&cover, &soup);
        report.push(format!(
            "{name}: {} spheres, worst excess {:.1} mm",
            cover.len(),
            excess * 1e3
        ));
        assert!(excess <= 0.02, "{name}: worst excess {excess} m");
        assert!(cover.len() <= 40, "{name}: {} spheres", cover.len());
    }
    println!("{}", report.join("\n"));
}

#[test]
fn the_panda_model_spheres_cover_its_meshes_in_every_pose_they_ride_on() {
    let robot = load_urdf(&panda_urdf(), &no_env()).unwrap();
    for q in [vec![0.0; 7], vec![0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.7]] {
        let poses = robot.link_poses(&q).unwrap();
        let centers = robot.sphere_centers(&q).unwrap();
        for shape in robot.collision_shapes() {
            let Geometry::Mesh(soup) = &shape.geometry else {
                continue;
            };
            let to_world = poses[shape.link] * shape.pose;
            for v in &soup.vertices {
                let p = (to_world * Point3::from(*v)).coords;
                let inside = robot
                    .spheres()
                    .iter()
                    .zip(&centers)
                    .any(|(s, c)| s.link == shape.link && (c - p).norm() <= s.radius + 1e-9);
                assert!(
                    inside,
                    "{}: vertex {p:?} outside the link's spheres",
                    shape.label
                );
            }
        }
    }
}

#[test]
fn the_cli_takes_package_flags_and_reads_the_environment() {
    let dir = scratch("cli");
    let urdf = lone_panda_urdf(&dir);
    let prefix = dir.join("install");
    copy_panda_meshes(&prefix.join("share").join(PACKAGE));
    let run = |args: &[String], env: &[(&str, PathBuf)]| {
        let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_clamp"));
        command
            .args(["fk", "--robot"])
            .arg(&urdf)
            .args(["--conf", "0,0,0,-1.5,0,1.5,0.7"])
            .args(args)
            .env_remove("ROS_PACKAGE_PATH")
            .env_remove("AMENT_PREFIX_PATH");
        for (name, value) in env {
            command.env(name, value);
        }
        let out = command.output().unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (ok, stderr) = run(&[], &[]);
    assert!(!ok);
    assert!(
        stderr.contains("not found") && stderr.contains("ROS_PACKAGE_PATH is not set"),
        "{stderr}"
    );
    let flag = format!("{PACKAGE}={}", package_root().display());
    let (ok, stderr) = run(&["--package".into(), flag], &[]);
    assert!(ok, "{stderr}");
    let (ok, stderr) = run(&[], &[("ROS_PACKAGE_PATH", package_root().join(".."))]);
    assert!(ok, "{stderr}");
    let (ok, stderr) = run(&[], &[("AMENT_PREFIX_PATH", prefix)]);
    assert!(ok, "{stderr}");
    let (ok, stderr) = run(&["--package".into(), "no-equals-sign".into()], &[]);
    assert!(!ok && stderr.contains("is not NAME=DIR"), "{stderr}");
    let help = std::process::Command::new(env!("CARGO_BIN_EXE_clamp"))
        .args(["fk", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("--package <NAME=DIR>"), "{help}");
}
