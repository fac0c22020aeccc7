//! The stage painted frame by frame: a fixed orthographic camera fitted to the stage's bounds,
//! the solids sorted far to near and filled (painter's algorithm), balls as shaded discs, faces
//! shaded by their angle to a light, then the end effector's path, the base and the captions on
//! top. Obstacles of 3D stages are translucent, so that the robot shows through them. Frames go
//! to an animated GIF (the `gif` crate; one palette, of the colours most used in a sample of the
//! frames, so the same motion gives the same bytes) or, as raw RGB, to `ffmpeg`.

use super::stage::{Role, Solid, Stage};
use super::{AnimationError, AnimationSettings};
use nalgebra::Vector3;
use plotters::prelude::*;
use std::collections::HashMap;
use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};

/// The robot's links (orange; drawn in shades of it).
pub const LINK_COLOUR: [u8; 3] = [232, 119, 34];
/// The obstacles (blue; drawn in shades of it).
pub const OBSTACLE_COLOUR: [u8; 3] = [60, 110, 200];
/// The end effector's path travelled so far, and the end effector (green).
pub const PATH_COLOUR: [u8; 3] = [20, 150, 70];
/// The path still to come (light grey).
pub const PATH_AHEAD_COLOUR: [u8; 3] = [185, 185, 185];
/// The base marker (near black).
pub const BASE_COLOUR: [u8; 3] = [30, 30, 30];
/// The background (white).
pub const BACKGROUND_COLOUR: [u8; 3] = [255, 255, 255];
const TEXT_COLOUR: [u8; 3] = [40, 40, 40];

/// Shades of a solid's colour, darkest first.
const LEVELS: usize = 8;
/// Camera: azimuth and elevation of the eye (degrees), as the HTML viewer starts.
pub(crate) const AZIMUTH: f64 = -60.0;
pub(crate) const ELEVATION: f64 = 25.0;
/// Pixels kept for the title above and the caption below the picture.
const TOP: f64 = 30.0;
const BOTTOM: f64 = 28.0;

/// `colour` at shade `level` (0 ..= LEVELS − 1): from half its brightness to all of it.
pub(crate) fn shade(colour: [u8; 3], level: usize) -> [u8; 3] {
    let f = 0.5 + 0.5 * level.min(LEVELS - 1) as f64 / (LEVELS - 1) as f64;
    colour.map(|c| (c as f64 * f).round() as u8)
}

/// `colour` lightened towards white, for the highlight on balls.
fn highlight(colour: [u8; 3]) -> [u8; 3] {
    colour.map(|c| (c as f64 + 0.45 * (255.0 - c as f64)).round() as u8)
}

fn role_colour(role: Role) -> [u8; 3] {
    match role {
        Role::Link => LINK_COLOUR,
        Role::Obstacle => OBSTACLE_COLOUR,
    }
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// An orthographic camera: world point p ↦ pixel (cx + s·(p·right − r₀), cy − s·(p·up − u₀)),
/// depth p·eye (larger is nearer).
#[derive(Clone, Debug)]
pub(crate) struct Camera {
    right: Vector3<f64>,
    up: Vector3<f64>,
    eye: Vector3<f64>,
    light: Vector3<f64>,
    scale: f64,
    r0: f64,
    u0: f64,
    cx: f64,
    cy: f64,
}

impl Camera {
    /// Looking at the stage's bounds from (azimuth, elevation) degrees, or from above when the
    /// stage is planar, scaled to fill `width` × `height` less the caption bands.
    pub fn fit(stage: &Stage, width: u32, height: u32) -> Camera {
        let (right, up, eye) = if stage.planar {
            (Vector3::x(), Vector3::y(), Vector3::z())
        } else {
            let (az, el) = (AZIMUTH.to_radians(), ELEVATION.to_radians());
            let eye = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            let right = Vector3::new(-az.sin(), az.cos(), 0.0);
            (right, eye.cross(&right), eye)
        };
        let (lo, hi) = stage.bounds;
        let (mut rmin, mut rmax, mut umin, mut umax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..8 {
            let p = Vector3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let (r, u) = (p.dot(&right), p.dot(&up));
            (rmin, rmax, umin, umax) = (rmin.min(r), rmax.max(r), umin.min(u), umax.max(u));
        }
        let (w, h) = (width as f64, height as f64 - TOP - BOTTOM);
        let span_r = (rmax - rmin).max(1e-3);
        let span_u = (umax - umin).max(1e-3);
        let scale = (0.92 * w / span_r).min(0.92 * h / span_u);
        Camera {
            right,
            up,
            eye,
            light: (eye * 0.8 + up * 0.5 - right * 0.3).normalize(),
            scale,
            r0: 0.5 * (rmin + rmax),
            u0: 0.5 * (umin + umax),
            cx: 0.5 * w,
            cy: TOP + 0.5 * h,
        }
    }

    fn project(&self, p: &Vector3<f64>) -> (f64, f64, f64) {
        (
            self.cx + self.scale * (p.dot(&self.right) - self.r0),
            self.cy - self.scale * (p.dot(&self.up) - self.u0),
            p.dot(&self.eye),
        )
    }

    fn pixel(&self, p: &Vector3<f64>) -> (i32, i32) {
        let (x, y, _) = self.project(p);
        (x.round() as i32, y.round() as i32)
    }
}

/// One filled thing to paint, with its depth.
enum Item {
    /// Corners (pixels), colour, opacity.
    Polygon(Vec<(i32, i32)>, [u8; 3], f64),
    /// Centre (pixels), radius (pixels), base colour, opacity.
    Ball((f64, f64), f64, [u8; 3], f64),
    /// A line segment of the skeleton: its ends (pixels).
    Segment((i32, i32), (i32, i32)),
}

/// Width of the skeleton's lines, pixels.
const SKELETON_WIDTH: u32 = 3;

/// Opacity of the obstacles in 3D, so that the robot shows through them.
pub const OBSTACLE_OPACITY: f64 = 0.6;

/// How opaque `role`'s solids are: obstacles of a 3D stage are translucent (in a planar stage
/// they lie under the robot anyway).
fn opacity(stage: &Stage, role: Role) -> f64 {
    if role == Role::Obstacle && !stage.planar {
        OBSTACLE_OPACITY
    } else {
        1.0
    }
}

/// The solids of `frame`, sorted far to near (in a planar stage, obstacles under the links).
fn items(stage: &Stage, camera: &Camera, frame: usize) -> Vec<Item> {
    let mut keyed: Vec<(f64, u8, Item)> = Vec::new();
    for (role, solid) in stage.posed(frame) {
        let colour = role_colour(role);
        let layer = u8::from(stage.planar && role == Role::Link);
        match solid {
            Solid::Sphere { center, radius } => {
                let (x, y, d) = camera.project(&center);
                let alpha = opacity(stage, role);
                keyed.push((
                    d,
                    layer,
                    Item::Ball((x, y), radius * camera.scale, colour, alpha),
                ));
            }
            Solid::Faces {
                vertices,
                faces,
                closed,
            } => {
                for f in &faces {
                    if f.len() < 3 {
                        continue;
                    }
                    let v = |i: usize| vertices[f[i] as usize];
                    let n = (v(1) - v(0)).cross(&(v(2) - v(0)));
                    let norm = n.norm();
                    if norm == 0.0 {
                        continue;
                    }
                    let n = n / norm;
                    let facing = n.dot(&camera.eye);
                    if closed && facing < 0.0 {
                        continue;
                    }
                    let lit = n.dot(&camera.light);
                    let lit = if closed { lit.max(0.0) } else { lit.abs() };
                    let level = (((0.3 + 0.7 * lit) * (LEVELS - 1) as f64).round()) as usize;
                    let depth = f
                        .iter()
                        .map(|&i| camera.project(&vertices[i as usize]).2)
                        .sum::<f64>()
                        / f.len() as f64;
                    let points = f
                        .iter()
                        .map(|&i| camera.pixel(&vertices[i as usize]))
                        .collect();
                    keyed.push((
                        depth,
                        layer,
                        Item::Polygon(points, shade(colour, level), opacity(stage, role)),
                    ));
                }
            }
        }
    }
    if stage.skeleton {
        let layer = u8::from(stage.planar);
        let points = stage.skeleton_at(frame);
        // Under every solid: it shows thin links and hides in thick ones.
        for w in points.windows(2) {
            keyed.push((
                f64::NEG_INFINITY,
                layer,
                Item::Segment(camera.pixel(&w[0]), camera.pixel(&w[1])),
            ));
        }
    }
    keyed.sort_by(|a, b| a.1.cmp(&b.1).then(a.0.total_cmp(&b.0)));
    keyed.into_iter().map(|(_, _, item)| item).collect()
}

/// Paints frame `frame` into `buffer` (RGB, `width` × `height`).
fn paint(
    stage: &Stage,
    camera: &Camera,
    frame: usize,
    size: (u32, u32),
    buffer: &mut [u8],
) -> Result<(), String> {
    let root = BitMapBackend::with_buffer(buffer, size).into_drawing_area();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&rgb(BACKGROUND_COLOUR)).map_err(e)?;
    for item in items(stage, camera, frame) {
        match item {
            Item::Polygon(points, colour, alpha) => {
                root.draw(&Polygon::new(points, rgb(colour).mix(alpha).filled()))
                    .map_err(e)?;
            }
            Item::Segment(a, b) => {
                root.draw(&PathElement::new(
                    vec![a, b],
                    rgb(shade(LINK_COLOUR, 1)).stroke_width(SKELETON_WIDTH),
                ))
                .map_err(e)?;
            }
            Item::Ball((x, y), r, colour, alpha) => {
                // A rim, a lit body and a highlight towards the light (up and to the left).
                let r = r.max(1.0);
                if alpha < 1.0 {
                    // A translucent ball: one disc and its highlight, so that overlapping
                    // discs do not darken it.
                    let centre = (x.round() as i32, y.round() as i32);
                    root.draw(&Circle::new(
                        centre,
                        r.round().max(1.0) as i32,
                        rgb(shade(colour, 5)).mix(alpha).filled(),
                    ))
                    .map_err(e)?;
                    continue;
                }
                let discs = [
                    (0.0, 1.0, shade(colour, 2)),
                    (0.1, 0.8, shade(colour, 5)),
                    (0.22, 0.48, shade(colour, 7)),
                    (0.3, 0.2, highlight(colour)),
                ];
                for (offset, radius, c) in discs {
                    let rr = (r * radius).round() as i32;
                    if rr < 1 && radius < 1.0 {
                        continue;
                    }
                    let centre = (
                        (x - offset * r).round() as i32,
                        (y - offset * r).round() as i32,
                    );
                    root.draw(&Circle::new(centre, rr.max(1), rgb(c).filled()))
                        .map_err(e)?;
                }
            }
        }
    }
    // The path: travelled (thick, green) up to this frame, the rest thin and grey.
    let path: Vec<(i32, i32)> = stage.path.iter().map(|p| camera.pixel(p)).collect();
    if path.len() > 1 {
        root.draw(&PathElement::new(
            path[frame..].to_vec(),
            rgb(PATH_AHEAD_COLOUR).stroke_width(1),
        ))
        .map_err(e)?;
        root.draw(&PathElement::new(
            path[..=frame].to_vec(),
            rgb(PATH_COLOUR).stroke_width(3),
        ))
        .map_err(e)?;
    }
    let (ex, ey) = path[frame];
    root.draw(&Circle::new((ex, ey), 5, rgb(BASE_COLOUR).filled()))
        .map_err(e)?;
    root.draw(&Circle::new((ex, ey), 3, rgb(PATH_COLOUR).filled()))
        .map_err(e)?;
    // The base: a dark square.
    let (bx, by) = camera.pixel(&stage.base);
    root.draw(&Rectangle::new(
        [(bx - 6, by - 6), (bx + 6, by + 6)],
        rgb(BASE_COLOUR).filled(),
    ))
    .map_err(e)?;
    let font = |size: u32| {
        (crate::plot::style::FAMILY, size)
            .into_font()
            .color(&rgb(TEXT_COLOUR))
    };
    root.draw(&Text::new(stage.title.clone(), (10, 6), font(18)))
        .map_err(e)?;
    let caption = format!(
        "t = {:.2} s    frame {} / {}",
        stage.times[frame],
        frame + 1,
        stage.times.len()
    );
    root.draw(&Text::new(
        caption,
        (10, size.1 as i32 - BOTTOM as i32 + 4),
        font(16),
    ))
    .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Every frame as RGB, handed to `sink` in order.
fn frames(
    stage: &Stage,
    settings: &AnimationSettings,
    path: &Path,
    sink: impl FnMut(&[u8]) -> Result<(), AnimationError>,
) -> Result<usize, AnimationError> {
    frames_every(stage, settings, path, 1, sink)
}

/// Every `step`-th frame (and the last) as RGB, handed to `sink` in order; how many.
fn frames_every(
    stage: &Stage,
    settings: &AnimationSettings,
    path: &Path,
    step: usize,
    mut sink: impl FnMut(&[u8]) -> Result<(), AnimationError>,
) -> Result<usize, AnimationError> {
    crate::plot::register_font().map_err(|e| AnimationError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let size = (settings.width, settings.height);
    let camera = Camera::fit(stage, size.0, size.1);
    let mut buffer = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let n = stage.times.len();
    let mut count = 0;
    for frame in (0..n).filter(|k| k % step == 0 || k + 1 == n) {
        count += 1;
        paint(stage, &camera, frame, size, &mut buffer).map_err(|message| {
            AnimationError::Draw {
                path: path.to_path_buf(),
                message,
            }
        })?;
        sink(&buffer)?;
    }
    Ok(count)
}

/// Frames sampled to choose the GIF palette from, at most.
const PALETTE_FRAMES: usize = 12;

/// The GIF palette: the 256 colours most used in a sample of the frames (ties broken by the
/// colour, so the palette is deterministic), which holds every shade of a solid and most blends
/// of the translucent obstacles exactly; any other colour (edges of text and lines) maps to its
/// nearest palette entry.
struct Palette {
    rgb: Vec<u8>,
    exact: HashMap<[u8; 3], u8>,
}

impl Palette {
    fn from_counts(counts: &HashMap<[u8; 3], u64>) -> Palette {
        let mut colours: Vec<([u8; 3], u64)> = counts.iter().map(|(c, n)| (*c, *n)).collect();
        colours.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        colours.truncate(256);
        if colours.is_empty() {
            colours.push((BACKGROUND_COLOUR, 1));
        }
        let mut exact = HashMap::new();
        let mut rgb = Vec::new();
        for (c, _) in colours {
            exact.insert(c, (rgb.len() / 3) as u8);
            rgb.extend_from_slice(&c);
        }
        Palette { rgb, exact }
    }

    fn nearest(&self, c: [u8; 3]) -> u8 {
        let d = |p: &[u8]| -> i32 { (0..3).map(|i| (p[i] as i32 - c[i] as i32).pow(2)).sum() };
        let mut best = (i32::MAX, 0u8);
        for (i, p) in self.rgb.chunks_exact(3).enumerate() {
            let e = d(p);
            if e < best.0 {
                best = (e, i as u8);
            }
        }
        best.1
    }

    fn indices(&mut self, buffer: &[u8], out: &mut Vec<u8>) {
        out.clear();
        let mut last: Option<([u8; 3], u8)> = None;
        for p in buffer.chunks_exact(3) {
            let c = [p[0], p[1], p[2]];
            let index = match last {
                Some((l, i)) if l == c => i,
                _ => {
                    let i = match self.exact.get(&c) {
                        Some(&i) => i,
                        None => {
                            // Remembered: the next pixel of this colour is a lookup.
                            let i = self.nearest(c);
                            self.exact.insert(c, i);
                            i
                        }
                    };
                    last = Some((c, i));
                    i
                }
            };
            out.push(index);
        }
    }
}

/// Writes the frames as an animated GIF looping forever, `fps` frames per second (GIF delays
/// are whole hundredths of a second).
pub(crate) fn write_gif(
    stage: &Stage,
    settings: &AnimationSettings,
    fps: f64,
    path: &Path,
) -> Result<usize, AnimationError> {
    let write_err = |source: std::io::Error| AnimationError::Write {
        path: path.to_path_buf(),
        source,
    };
    let gif_err = |e: gif::EncodingError| match e {
        gif::EncodingError::Io(source) => write_err(source),
        other => AnimationError::Draw {
            path: path.to_path_buf(),
            message: other.to_string(),
        },
    };
    let mut counts: HashMap<[u8; 3], u64> = HashMap::new();
    let step = stage.times.len().div_ceil(PALETTE_FRAMES).max(1);
    frames_every(stage, settings, path, step, |rgb| {
        for p in rgb.chunks_exact(3) {
            *counts.entry([p[0], p[1], p[2]]).or_default() += 1;
        }
        Ok(())
    })?;
    let mut palette = Palette::from_counts(&counts);
    let file = std::fs::File::create(path).map_err(write_err)?;
    let (w, h) = (settings.width as u16, settings.height as u16);
    let mut encoder =
        gif::Encoder::new(std::io::BufWriter::new(file), w, h, &palette.rgb).map_err(gif_err)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
    let delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
    let mut indices = Vec::with_capacity(w as usize * h as usize);
    let n = frames(stage, settings, path, |rgb| {
        palette.indices(rgb, &mut indices);
        let frame = gif::Frame {
            width: w,
            height: h,
            delay,
            buffer: std::borrow::Cow::Borrowed(&indices),
            ..gif::Frame::default()
        };
        encoder.write_frame(&frame).map_err(gif_err)
    })?;
    let mut out = encoder.into_inner().map_err(write_err)?;
    out.flush().map_err(write_err)?;
    Ok(n)
}

/// Pipes the frames as raw RGB into `ffmpeg`, which writes an MP4 (H.264 where ffmpeg has it)
/// with a frame rate of `fps`.
pub(crate) fn write_mp4(
    stage: &Stage,
    settings: &AnimationSettings,
    fps: f64,
    path: &Path,
) -> Result<usize, AnimationError> {
    pipe_frames("ffmpeg".as_ref(), stage, settings, fps, path)
}

/// [`write_mp4`] with `program` as ffmpeg (the tests hand it stand-ins).
fn pipe_frames(
    program: &std::ffi::OsStr,
    stage: &Stage,
    settings: &AnimationSettings,
    fps: f64,
    path: &Path,
) -> Result<usize, AnimationError> {
    let spawned = Command::new(program)
        .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
        .args(["-f", "rawvideo", "-pixel_format", "rgb24"])
        .arg("-video_size")
        .arg(format!("{}x{}", settings.width, settings.height))
        .arg("-framerate")
        .arg(format!("{fps}"))
        .args(["-i", "-"])
        // yuv420p (what players expect) needs even sides.
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
        ])
        .args(["-movflags", "+faststart"])
        .arg(path)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match spawned {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(AnimationError::FfmpegMissing {
                path: path.to_path_buf(),
            })
        }
        Err(e) => {
            return Err(AnimationError::Ffmpeg {
                path: path.to_path_buf(),
                message: format!("could not start it: {e}"),
            })
        }
    };
    // ffmpeg's messages, read on a thread so that a full stderr pipe cannot stall it.
    let mut stderr = child.stderr.take().expect("stderr is piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let mut stdin = child.stdin.take().expect("stdin is piped");
    let written = frames(stage, settings, path, |rgb| {
        // A broken pipe means ffmpeg stopped; its status and message say why, below.
        let _ = stdin.write_all(rgb);
        Ok(())
    });
    drop(stdin);
    let status = child.wait().map_err(|e| AnimationError::Ffmpeg {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let messages = reader.join().unwrap_or_default();
    let n = written?;
    if !status.success() {
        let tail: Vec<&str> = messages.lines().rev().take(3).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(AnimationError::Ffmpeg {
            path: path.to_path_buf(),
            message: format!("{status}: {}", tail.join(" / ")),
        });
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::animation::Motion;
    use nalgebra::DVector;

    fn stage() -> Stage {
        let robot = crate::robot::builtin::builtin("planar-2link").unwrap();
        let times = [0.0, 1.0];
        let q = [DVector::zeros(2), DVector::from_vec(vec![1.0, 1.0])];
        let motion = Motion {
            robot: &robot,
            times: &times,
            positions: &q,
            scene: None,
            title: "pipe".into(),
        };
        Stage::build(&motion, &[0.0, 0.5, 1.0], Path::new("x.mp4")).unwrap()
    }

    fn script(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
        use std::os::unix::fs::PermissionsExt;
        let path = dir.join(name);
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
        path
    }

    #[test]
    fn frames_are_piped_whole_and_a_failing_ffmpeg_is_reported() {
        let dir = std::env::temp_dir().join(format!("clamp-animation-pipe-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let settings = AnimationSettings {
            fps: 2.0,
            width: 80,
            height: 64,
            max_frames: 10,
        };
        // A stand-in that stores its input in the last argument, the output file.
        let cat = script(
            &dir,
            "cat-ffmpeg",
            r#"for a; do out="$a"; done; cat > "$out""#,
        );
        let out = dir.join("raw.mp4");
        let n = pipe_frames(cat.as_os_str(), &stage(), &settings, 2.0, &out).unwrap();
        assert_eq!(n, 3);
        assert_eq!(std::fs::metadata(&out).unwrap().len(), 3 * 80 * 64 * 3);
        let fail = script(&dir, "bad-ffmpeg", "echo 'Unknown encoder' >&2; exit 1");
        let e = pipe_frames(fail.as_os_str(), &stage(), &settings, 2.0, &out)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("ffmpeg failed") && e.contains("Unknown encoder"),
            "{e}"
        );
        assert!(e.contains("a .gif needs no ffmpeg"), "{e}");
        let none = dir.join("no-such-ffmpeg");
        let e = pipe_frames(none.as_os_str(), &stage(), &settings, 2.0, &out).unwrap_err();
        assert!(matches!(e, AnimationError::FfmpegMissing { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_palette_is_the_most_used_colours_and_maps_the_rest_to_the_nearest() {
        let mut counts = HashMap::new();
        counts.insert(BACKGROUND_COLOUR, 1000);
        counts.insert(LINK_COLOUR, 10);
        for i in 0..300u32 {
            counts.insert([(i % 256) as u8, 7, (i / 256) as u8], 1);
        }
        let mut p = Palette::from_counts(&counts);
        assert_eq!(p.rgb.len(), 3 * 256);
        assert_eq!(&p.rgb[0..3], &BACKGROUND_COLOUR);
        assert_eq!(&p.rgb[3..6], &LINK_COLOUR);
        let mut out = Vec::new();
        p.indices(
            &[255, 255, 255, 232, 119, 34, 250, 250, 250, 230, 120, 30],
            &mut out,
        );
        assert_eq!(out, vec![0, 1, 0, 1]);
    }
}
