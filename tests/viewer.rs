//! See the robot move (src/animation): GIFs decoded and looked at pixel by pixel, MP4 through
//! ffmpeg (or its clear error), and the HTML viewer opened in a real headless Chromium, its DOM
//! read and its screenshots decoded.
//!
//! Chromium is a test dependency: `scripts/install-deps.sh` installs it, `CLAMP_CHROMIUM=/path`
//! picks another binary. Without one the viewer test fails and says so.
//!
//! Nothing here depends on GTSAM, so it runs in the default feature set only: running it again
//! without GTSAM would only build and link one more binary and start Chromium again.
#![cfg(feature = "gtsam")]

use clamp::animation::{
    animate, write_viewer, AnimationError, AnimationSettings, Motion, LINK_COLOUR, OBSTACLE_COLOUR,
};
use clamp::robot::builtin::builtin;
use clamp::robot::RobotModel;
use clamp::scene::scene::Scene;
use nalgebra::DVector;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A directory kept under target/ so that a failure's pictures can be looked at.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("viewer")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene(name: &str) -> Scene {
    Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("data/scenes")
            .join(name),
    )
    .unwrap()
}

/// A straight line in joint space from `from` to `to` over `seconds`, sampled at 100 Hz.
fn line(from: &[f64], to: &[f64], seconds: f64) -> (Vec<f64>, Vec<DVector<f64>>) {
    let n = (seconds * 100.0).round() as usize;
    let times = (0..=n).map(|i| i as f64 / 100.0).collect();
    let q = (0..=n)
        .map(|i| {
            let s = i as f64 / n as f64;
            DVector::from_iterator(
                from.len(),
                from.iter().zip(to).map(|(a, b)| a + s * (b - a)),
            )
        })
        .collect();
    (times, q)
}

const JACO2_FROM: [f64; 6] = [0.0, 2.9, 1.3, -2.1, 1.4, 1.3];
const JACO2_TO: [f64; 6] = [-1.2, 3.6, 1.6, -2.1, 1.4, 1.3];

fn jaco2() -> RobotModel {
    builtin("jaco2").unwrap()
}

fn motion<'a>(
    robot: &'a RobotModel,
    times: &'a [f64],
    positions: &'a [DVector<f64>],
    scene: Option<&'a Scene>,
) -> Motion<'a> {
    Motion {
        robot,
        times,
        positions,
        scene,
        title: format!("{} test motion", robot.name()),
    }
}

/// A pixel in a shade of the links' orange: red over green over blue, as LINK_COLOUR is.
fn is_link(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 90 && r > g + 35 && g > b + 20 && g > r / 3
}

/// A pixel in a shade of the obstacles' blue (they are translucent: over white it is lighter).
fn is_obstacle(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    b > 90 && b > r + 40 && b > g + 25
}

#[test]
fn the_palette_colours_are_what_the_tests_look_for() {
    assert!(is_link(LINK_COLOUR) && !is_obstacle(LINK_COLOUR));
    assert!(is_obstacle(OBSTACLE_COLOUR) && !is_link(OBSTACLE_COLOUR));
}

/// The frames of a GIF as RGB, with its size and the frames' delays (1/100 s).
fn decode_gif(path: &Path) -> (u32, u32, Vec<Vec<[u8; 3]>>, Vec<u16>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (decoder.width() as u32, decoder.height() as u32);
    let (mut frames, mut delays): (Vec<Vec<[u8; 3]>>, Vec<u16>) = (Vec::new(), Vec::new());
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        // Every frame is drawn whole, so none depends on the one before.
        assert_eq!((frame.width as u32, frame.height as u32), (w, h));
        delays.push(frame.delay);
        frames.push(
            frame
                .buffer
                .chunks_exact(4)
                .map(|p| [p[0], p[1], p[2]])
                .collect(),
        );
    }
    // The first and last frames beside the GIF, to look at.
    for (k, f) in [(0, frames.first()), (frames.len() - 1, frames.last())] {
        write_png(&path.with_extension(format!("{k}.png")), w, h, f.unwrap());
    }
    (w, h, frames, delays)
}

fn write_png(path: &Path, w: u32, h: u32, pixels: &[[u8; 3]]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut encoder = png::Encoder::new(file, w, h);
    encoder.set_color(png::ColorType::Rgb);
    let mut writer = encoder.write_header().unwrap();
    writer.write_image_data(pixels.as_flattened()).unwrap();
}

fn count(pixels: &[[u8; 3]], test: fn([u8; 3]) -> bool) -> usize {
    pixels.iter().filter(|p| test(**p)).count()
}

fn differing(a: &[[u8; 3]], b: &[[u8; 3]]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

#[test]
fn a_jaco2_gif_has_a_frame_per_period_the_arm_moving_and_the_box() {
    let robot = jaco2();
    let boxes = scene("box_closing_obstacle.json");
    let (times, q) = line(&JACO2_FROM, &JACO2_TO, 2.0);
    let out = scratch("jaco2").join("box.gif");
    let settings = AnimationSettings {
        fps: 10.0,
        width: 320,
        height: 240,
        max_frames: 400,
    };
    let summary = animate(&motion(&robot, &times, &q, Some(&boxes)), &settings, &out).unwrap();
    assert_eq!(summary.frames, 21, "2 s at 10 fps, both ends: {summary:?}");
    assert_eq!(summary.format, "gif");
    assert_eq!(summary.fps_lowered_from, None);
    assert_eq!(summary.duration, 2.0);
    assert_eq!(summary.robot_geometry, "body spheres");

    let (w, h, frames, delays) = decode_gif(&out);
    assert_eq!((w, h), (320, 240));
    assert_eq!(frames.len(), 21);
    assert!(delays.iter().all(|&d| d == 10), "{delays:?}");
    let area = (w * h) as usize;
    for (k, f) in frames.iter().enumerate() {
        let arm = count(f, is_link);
        assert!(arm > area / 100, "frame {k}: {arm} arm pixels");
        let obstacle = count(f, is_obstacle);
        assert!(
            obstacle > area / 400,
            "frame {k}: {obstacle} obstacle pixels"
        );
    }
    let moved = differing(&frames[0], &frames[20]);
    assert!(
        moved > area / 50,
        "first and last frame differ in {moved} pixels"
    );
    // Frame to frame the picture changes (the arm, the path, the caption).
    assert!(frames.windows(2).all(|w| differing(&w[0], &w[1]) > 0));
}

#[test]
fn gifs_are_deterministic() {
    let robot = builtin("wam").unwrap();
    let (times, q) = line(&[0.0; 7], &[1.0, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0], 1.0);
    let settings = AnimationSettings {
        fps: 5.0,
        width: 160,
        height: 120,
        max_frames: 400,
    };
    let dir = scratch("deterministic");
    let m = motion(&robot, &times, &q, None);
    animate(&m, &settings, &dir.join("a.gif")).unwrap();
    animate(&m, &settings, &dir.join("b.gif")).unwrap();
    assert_eq!(
        std::fs::read(dir.join("a.gif")).unwrap(),
        std::fs::read(dir.join("b.gif")).unwrap()
    );
}

#[test]
fn a_planar_arm_is_drawn_in_the_plane_with_its_circle_obstacle() {
    let robot = builtin("planar-2link").unwrap();
    let circle = scene("planar_arm_obstacle.json");
    let (times, q) = line(&[0.0, 0.0], &[1.5, 0.5], 1.0);
    let out = scratch("planar").join("arm.gif");
    let settings = AnimationSettings {
        fps: 4.0,
        width: 200,
        height: 200,
        max_frames: 400,
    };
    let summary = animate(&motion(&robot, &times, &q, Some(&circle)), &settings, &out).unwrap();
    assert_eq!(summary.frames, 5);
    let (_, _, frames, _) = decode_gif(&out);
    assert_eq!(frames.len(), 5);
    for f in &frames {
        assert!(count(f, is_link) > 200);
        assert!(count(f, is_obstacle) > 20);
    }
    assert!(differing(&frames[0], &frames[4]) > 200);
}

#[test]
fn max_frames_lowers_the_frame_rate_and_says_so() {
    let robot = builtin("planar-2link").unwrap();
    let (times, q) = line(&[0.0, 0.0], &[1.0, 1.0], 3.0);
    let settings = AnimationSettings {
        fps: 20.0,
        width: 100,
        height: 100,
        max_frames: 7,
    };
    let out = scratch("capped").join("arm.gif");
    let summary = animate(&motion(&robot, &times, &q, None), &settings, &out).unwrap();
    assert_eq!(summary.frames, 7);
    assert_eq!(summary.fps_lowered_from, Some(20.0));
    assert!((summary.fps - 2.0).abs() < 1e-12, "{}", summary.fps);
    assert_eq!(decode_gif(&out).2.len(), 7);
}

#[test]
fn bad_requests_are_errors_naming_the_file() {
    let robot = jaco2();
    let (times, q) = line(&JACO2_FROM, &JACO2_TO, 0.1);
    let settings = AnimationSettings::default();
    let dir = scratch("errors");
    let m = motion(&robot, &times, &q, None);
    let e = animate(&m, &settings, &dir.join("a.webm")).unwrap_err();
    assert!(matches!(e, AnimationError::UnknownExtension { .. }));
    assert!(e.to_string().contains("a.webm") && e.to_string().contains(".gif or .mp4"));
    let empty = motion(&robot, &[], &[], None);
    let e = animate(&empty, &settings, &dir.join("a.gif")).unwrap_err();
    assert!(e.to_string().contains("no states"), "{e}");
    let wrong = [DVector::zeros(7)];
    let e = write_viewer(&motion(&robot, &[0.0], &wrong, None), &dir.join("a.html")).unwrap_err();
    assert!(e.to_string().contains("7 joint values"), "{e}");
    let e = animate(&m, &settings, &dir.join("missing-dir/a.gif")).unwrap_err();
    assert!(matches!(e, AnimationError::Write { .. }), "{e}");
}

#[test]
fn mp4_goes_through_ffmpeg_or_says_it_is_missing() {
    let robot = builtin("planar-2link").unwrap();
    let (times, q) = line(&[0.0, 0.0], &[1.0, 1.0], 1.0);
    let settings = AnimationSettings {
        fps: 10.0,
        width: 161, // odd: ffmpeg pads it for yuv420p
        height: 120,
        max_frames: 400,
    };
    let out = scratch("mp4").join("arm.mp4");
    let _ = std::fs::remove_file(&out);
    let result = animate(&motion(&robot, &times, &q, None), &settings, &out);
    let has_ffmpeg = Command::new("ffmpeg").arg("-version").output().is_ok();
    if has_ffmpeg {
        let summary = result.unwrap();
        assert_eq!(summary.frames, 11);
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.len() > 1000 && &bytes[4..8] == b"ftyp", "not an MP4");
    } else {
        let e = result.unwrap_err();
        assert!(matches!(e, AnimationError::FfmpegMissing { .. }), "{e}");
        let text = e.to_string();
        assert!(
            text.contains("ffmpeg") && text.contains(".gif") && text.contains("arm.mp4"),
            "{text}"
        );
        assert!(!out.exists());
    }
}

/// The headless browser: CLAMP_CHROMIUM, else /usr/bin/chromium, else `chromium` on PATH.
fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("CLAMP_CHROMIUM") {
        return PathBuf::from(p);
    }
    for candidate in ["/usr/bin/chromium", "chromium", "chromium-browser"] {
        if Command::new(candidate).arg("--version").output().is_ok() {
            return PathBuf::from(candidate);
        }
    }
    panic!(
        "the viewer test needs Chromium: run scripts/install-deps.sh (it installs the `chromium` \
         package), or set CLAMP_CHROMIUM=/path/to/chromium"
    );
}

/// Runs headless Chromium on `url` with `mode` (`--dump-dom` or `--screenshot=…`), with a
/// profile of its own; its stdout.
fn run_chromium(browser: &Path, profile: &Path, url: &str, mode: &str) -> String {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
            "--window-size=800,600",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(mode)
        .arg(url)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", browser.display()));
    assert!(
        out.status.success(),
        "{} {mode} {url}: {}\n{}",
        browser.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(info.bit_depth == png::BitDepth::Eight && channels >= 3);
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, pixels)
}

/// The value of `attribute="…"` in the dumped DOM.
fn attribute<'a>(dom: &'a str, attribute: &str) -> Option<&'a str> {
    let start = dom.find(&format!("{attribute}=\""))? + attribute.len() + 2;
    Some(&dom[start..start + dom[start..].find('"')?])
}

#[test]
fn the_html_viewer_draws_the_arm_and_the_box_in_a_headless_browser() {
    let browser = chromium();
    let robot = jaco2();
    let boxes = scene("box_closing_obstacle.json");
    let (times, q) = line(&JACO2_FROM, &JACO2_TO, 2.0);
    let dir = scratch("html");
    let page = dir.join("viewer.html");
    let summary = write_viewer(&motion(&robot, &times, &q, Some(&boxes)), &page).unwrap();
    assert_eq!(summary.frames, 201);
    let html = std::fs::read_to_string(&page).unwrap();
    for external in ["<script src", "http://", "https://", "<link "] {
        assert!(!html.contains(external), "the page refers to {external}");
    }
    let last = summary.frames - 1;
    let url = |k: usize| format!("file://{}#frame={k}", page.display());

    // The DOM and the two screenshots, each in its own browser, at once.
    let jobs: Vec<(String, String)> = vec![
        (url(7), "--dump-dom".into()),
        (
            url(0),
            format!("--screenshot={}", dir.join("first.png").display()),
        ),
        (
            url(last),
            format!("--screenshot={}", dir.join("last.png").display()),
        ),
    ];
    let outputs: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = jobs
            .iter()
            .enumerate()
            .map(|(i, (url, mode))| {
                let profile = dir.join(format!("profile-{i}"));
                let _ = std::fs::remove_dir_all(&profile);
                let browser = &browser;
                s.spawn(move || run_chromium(browser, &profile, url, mode))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for i in 0..jobs.len() {
        let _ = std::fs::remove_dir_all(dir.join(format!("profile-{i}")));
    }
    let dom = &outputs[0];
    assert_eq!(attribute(dom, "data-frames"), Some("201"), "{dom:.2000}");
    assert_eq!(attribute(dom, "data-frame"), Some("7"));
    assert_eq!(attribute(dom, "data-status"), Some("ready"));
    assert!(dom.contains("frame 8 / 201"), "the readout shows frame 8");

    let (w, h, first) = decode_png(&dir.join("first.png"));
    let (_, _, final_) = decode_png(&dir.join("last.png"));
    assert_eq!((w, h), (800, 600));
    let area = (w * h) as usize;
    for (name, shot) in [("first", &first), ("last", &final_)] {
        let arm = count(shot, is_link);
        assert!(
            arm > area / 200 && arm < area / 3,
            "{name} frame: {arm} arm pixels of {area}"
        );
        let obstacle = count(shot, is_obstacle);
        assert!(
            obstacle > area / 1000,
            "{name} frame: {obstacle} box pixels"
        );
    }
    let moved = differing(&first, &final_);
    assert!(
        moved > area / 100,
        "first and last screenshots differ in {moved} pixels"
    );
}

#[test]
fn a_250_state_jaco2_motion_animates_at_the_default_rate() {
    let robot = jaco2();
    let boxes = scene("box_closing_obstacle.json");
    let (times, q) = line(&JACO2_FROM, &JACO2_TO, 2.49);
    assert_eq!(times.len(), 250);
    let out = scratch("timing").join("jaco2.gif");
    // Speed is measured in BENCHMARKS.md, not asserted here.
    let summary = animate(
        &motion(&robot, &times, &q, Some(&boxes)),
        &AnimationSettings::default(),
        &out,
    )
    .unwrap();
    assert_eq!(summary.frames, 51);
    assert_eq!((summary.width, summary.height), (640, 480));
    assert!(std::fs::metadata(&out).unwrap().len() > 10_000);
}

#[test]
fn a_urdf_robot_is_drawn_as_its_collision_meshes() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/robots/example-robot-data/robots/panda_description/urdf/panda.urdf");
    let robot = clamp::robot::urdf::load_urdf(&urdf, &Default::default()).unwrap();
    assert!(robot.has_exact_collision_shapes());
    let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut to = ready;
    to[0] = 1.0;
    to[3] = -1.6;
    let (times, q) = line(&ready, &to, 1.0);
    let slab = scene("reaching_boxes.json");
    let dir = scratch("panda");
    let settings = AnimationSettings {
        fps: 4.0,
        width: 320,
        height: 240,
        max_frames: 400,
    };
    let m = motion(&robot, &times, &q, Some(&slab));
    let summary = animate(&m, &settings, &dir.join("panda.gif")).unwrap();
    assert_eq!(summary.robot_geometry, "exact shapes");
    let (w, h, frames, _) = decode_gif(&dir.join("panda.gif"));
    let area = (w * h) as usize;
    assert!(count(&frames[0], is_link) > area / 100);
    assert!(differing(&frames[0], &frames[4]) > area / 100);
    let viewer = write_viewer(&m, &dir.join("panda.html")).unwrap();
    assert_eq!(viewer.frames, 101);
    assert_eq!(viewer.robot_geometry, "exact shapes");
}

#[test]
fn a_gpmp2_dataset_is_drawn_as_its_boxes() {
    let desk = clamp::scene::datasets::Dataset::from_name("WAMDeskDataset")
        .unwrap()
        .map()
        .scene();
    let robot = builtin("wam").unwrap();
    let (times, q) = line(
        &[-0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2],
        &[-0.0, 0.94, 0.0, 1.6, 0.0, -0.919, 1.55],
        1.0,
    );
    let out = scratch("dataset").join("desk.gif");
    let settings = AnimationSettings {
        fps: 2.0,
        width: 480,
        height: 360,
        max_frames: 400,
    };
    let summary = animate(&motion(&robot, &times, &q, Some(&desk)), &settings, &out).unwrap();
    assert_eq!(summary.frames, 3);
    let (w, h, frames, _) = decode_gif(&out);
    let area = (w * h) as usize;
    for f in &frames {
        let desk = count(f, is_obstacle);
        assert!(desk > area / 20, "the desk: {desk} pixels");
        // The arm is small beside the desk and partly behind it (seen through it, bluish).
        let arm = count(f, is_link);
        assert!(arm > area / 1000, "the arm: {arm} pixels");
    }
}
