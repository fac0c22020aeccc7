//! Dense trajectories in the files controllers and tools read (docs/trajectory-formats.md):
//!
//! - `csv`: `t, q1..qn, qd1..qdn, qdd1..qddn`, one row per sample;
//! - `json`: clamp's own, `{"format": "clamp-trajectory", "version": 1, "joint_names": [..],
//!   "times": [..], "positions": [[..]], "velocities": [[..]], "accelerations": [[..]]}`;
//! - `ros-yaml` and `ros-json`: a ROS `trajectory_msgs/JointTrajectory` message, `header`,
//!   `joint_names` and `points` with `positions`, `velocities`, `accelerations`, `effort` and
//!   `time_from_start` as ROS 2's `{sec, nanosec}` (ROS 1's `{secs, nsecs}` is read as well).
//!
//! Values are written to the last bit (shortest round-trip decimal); a `time_from_start` is
//! rounded to the nanosecond, as the message holds it. YAML numbers are written in a form YAML
//! 1.1 readers (PyYAML, which `rostopic` and `ros2 topic pub` use) also take as floats.

use super::{DenseTrajectory, TrajectoryError};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A dense trajectory file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrajectoryFormat {
    /// `t, q.., qd.., qdd..` CSV.
    Csv,
    /// clamp's JSON.
    Json,
    /// A ROS `trajectory_msgs/JointTrajectory` as YAML.
    RosYaml,
    /// A ROS `trajectory_msgs/JointTrajectory` as JSON.
    RosJson,
}

impl TrajectoryFormat {
    /// The names `--format` takes.
    pub const NAMES: &'static str = "csv, json, ros-yaml, ros-json";

    /// The format a name of [`TrajectoryFormat::NAMES`] stands for.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "csv" => TrajectoryFormat::Csv,
            "json" => TrajectoryFormat::Json,
            "ros-yaml" => TrajectoryFormat::RosYaml,
            "ros-json" => TrajectoryFormat::RosJson,
            _ => return None,
        })
    }

    /// The format a file name implies: `.csv`, `.json` (clamp's), `.yaml`/`.yml` (ROS), any
    /// case.
    pub fn of(path: &Path) -> Result<Self, TrajectoryError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(TrajectoryFormat::Csv),
            Some("json") => Ok(TrajectoryFormat::Json),
            Some("yaml" | "yml") => Ok(TrajectoryFormat::RosYaml),
            _ => Err(TrajectoryError::Read {
                path: path.display().to_string(),
                reason: "unknown trajectory format: the file name must end in .csv, .json, \
                         .yaml or .yml (or give the format: csv, json, ros-yaml, ros-json)"
                    .into(),
            }),
        }
    }
}

/// A dense trajectory as read from a file, with the joint names it carries (CSV has none).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedTrajectory {
    /// The samples.
    pub trajectory: DenseTrajectory,
    /// The file's joint names, in column order; empty for CSV.
    pub joint_names: Vec<String>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClampJson {
    format: String,
    version: u32,
    joint_names: Vec<String>,
    times: Vec<f64>,
    positions: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
    accelerations: Vec<Vec<f64>>,
}

const CLAMP_FORMAT: &str = "clamp-trajectory";

/// `trajectory_msgs/JointTrajectory`.
#[derive(Serialize, Deserialize)]
struct JointTrajectoryMsg {
    #[serde(default)]
    header: Header,
    joint_names: Vec<String>,
    points: Vec<Point>,
}

#[derive(Serialize, Deserialize, Default)]
struct Header {
    #[serde(default)]
    stamp: Duration,
    #[serde(default)]
    frame_id: String,
}

#[derive(Serialize, Deserialize)]
struct Point {
    positions: Vec<f64>,
    #[serde(default)]
    velocities: Vec<f64>,
    #[serde(default)]
    accelerations: Vec<f64>,
    #[serde(default)]
    effort: Vec<f64>,
    time_from_start: Duration,
}

/// ROS 2's `builtin_interfaces/Duration`; ROS 1's `secs`/`nsecs` are read as aliases.
#[derive(Serialize, Deserialize, Default, Clone, Copy)]
struct Duration {
    #[serde(alias = "secs")]
    sec: i64,
    #[serde(alias = "nsecs")]
    nanosec: u64,
}

impl Duration {
    fn from_seconds(t: f64) -> Self {
        let total = (t * 1e9).round() as i64;
        Duration {
            sec: total.div_euclid(1_000_000_000),
            nanosec: total.rem_euclid(1_000_000_000) as u64,
        }
    }

    fn seconds(self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

fn rows(values: &[DVector<f64>]) -> Vec<Vec<f64>> {
    values.iter().map(|v| v.as_slice().to_vec()).collect()
}

/// Writes `traj` to `path` in `format`; `joint_names` (one per joint) go into the JSON and ROS
/// forms.
pub fn save(
    traj: &DenseTrajectory,
    joint_names: &[String],
    format: TrajectoryFormat,
    path: &Path,
) -> Result<(), TrajectoryError> {
    let text = to_string(traj, joint_names, format)?;
    std::fs::write(path, text).map_err(|source| TrajectoryError::Write {
        path: path.display().to_string(),
        source,
    })
}

/// The text [`save`] writes.
pub fn to_string(
    traj: &DenseTrajectory,
    joint_names: &[String],
    format: TrajectoryFormat,
) -> Result<String, TrajectoryError> {
    if joint_names.len() != traj.dof() {
        return Err(TrajectoryError::Shape(format!(
            "{} joint names for {} joints",
            joint_names.len(),
            traj.dof()
        )));
    }
    Ok(match format {
        TrajectoryFormat::Csv => csv_text(traj),
        TrajectoryFormat::Json => pretty_json(&ClampJson {
            format: CLAMP_FORMAT.into(),
            version: 1,
            joint_names: joint_names.to_vec(),
            times: traj.times.clone(),
            positions: rows(&traj.positions),
            velocities: rows(&traj.velocities),
            accelerations: rows(&traj.accelerations),
        }),
        TrajectoryFormat::RosJson => pretty_json(&message(traj, joint_names)),
        TrajectoryFormat::RosYaml => ros_yaml(&message(traj, joint_names)),
    })
}

/// The two JSON forms: pretty, newline-terminated.
fn pretty_json<T: Serialize>(value: &T) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("plain data serialises");
    s.push('\n');
    s
}

fn message(traj: &DenseTrajectory, joint_names: &[String]) -> JointTrajectoryMsg {
    JointTrajectoryMsg {
        header: Header::default(),
        joint_names: joint_names.to_vec(),
        points: (0..traj.len())
            .map(|k| Point {
                positions: traj.positions[k].as_slice().to_vec(),
                velocities: traj.velocities[k].as_slice().to_vec(),
                accelerations: traj.accelerations[k].as_slice().to_vec(),
                effort: Vec::new(),
                time_from_start: Duration::from_seconds(traj.times[k]),
            })
            .collect(),
    }
}

fn csv_text(traj: &DenseTrajectory) -> String {
    let n = traj.dof();
    let mut header = vec!["t".to_string()];
    for prefix in ["q", "qd", "qdd"] {
        header.extend((1..=n).map(|j| format!("{prefix}{j}")));
    }
    let mut s = header.join(",");
    s.push('\n');
    for k in 0..traj.len() {
        let mut row = vec![format!("{:?}", traj.times[k])];
        for part in [
            &traj.positions[k],
            &traj.velocities[k],
            &traj.accelerations[k],
        ] {
            row.extend(part.iter().map(|v| format!("{v:?}")));
        }
        s += &row.join(",");
        s.push('\n');
    }
    s
}

/// A float as YAML 1.1 and 1.2 readers both take it: the shortest round-trip digits, with a
/// decimal point and a signed exponent (`1e-5` is a string to PyYAML, `1.0e-05` a float).
fn yaml_float(v: f64) -> String {
    let s = format!("{v:?}");
    match s.split_once('e') {
        None => s,
        Some((mantissa, exponent)) => {
            let mantissa = if mantissa.contains('.') {
                mantissa.to_string()
            } else {
                format!("{mantissa}.0")
            };
            let exponent = if exponent.starts_with('-') {
                exponent.to_string()
            } else {
                format!("+{exponent}")
            };
            format!("{mantissa}e{exponent}")
        }
    }
}

/// The message as block YAML with flow sequences, one point per block, written by hand so that
/// every number has the YAML 1.1 float form (serializers write `1e-5`).
fn ros_yaml(m: &JointTrajectoryMsg) -> String {
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| yaml_float(*x)).collect();
        format!("[{}]", items.join(", "))
    };
    let quoted = |s: &str| serde_json::to_string(s).expect("a string serialises");
    let mut s = String::from("header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: \"\"\n");
    let names: Vec<String> = m.joint_names.iter().map(|n| quoted(n)).collect();
    s += &format!("joint_names: [{}]\npoints:\n", names.join(", "));
    for p in &m.points {
        s += &format!("  - positions: {}\n", list(&p.positions));
        s += &format!("    velocities: {}\n", list(&p.velocities));
        s += &format!("    accelerations: {}\n", list(&p.accelerations));
        s += "    effort: []\n";
        s += &format!(
            "    time_from_start:\n      sec: {}\n      nanosec: {}\n",
            p.time_from_start.sec, p.time_from_start.nanosec
        );
    }
    s
}

/// Reads a dense trajectory: the format from the file name (`.csv`, `.yaml`/`.yml`; another
/// name is read as CSV if its header has `qdd1`), and for `.json` from the content (a ROS message has `points`, clamp's has `"format":
/// "clamp-trajectory"`).
pub fn load(path: &Path) -> Result<LoadedTrajectory, TrajectoryError> {
    let text = crate::input_file::read_to_string(path).map_err(|e| TrajectoryError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    // Another extension is read as CSV when its header is a dense trajectory's.
    let format = match TrajectoryFormat::of(path) {
        Ok(format) => format,
        Err(_) if csv_is_dense(&text) => TrajectoryFormat::Csv,
        Err(e) => return Err(e),
    };
    parse(&text, format).map_err(|reason| TrajectoryError::Read {
        path: path.display().to_string(),
        reason,
    })
}

/// [`load`] on text in memory; `Json` also accepts a ROS message in JSON.
pub fn parse(text: &str, format: TrajectoryFormat) -> Result<LoadedTrajectory, String> {
    match format {
        TrajectoryFormat::Csv => parse_csv(text),
        TrajectoryFormat::Json | TrajectoryFormat::RosJson => {
            let value: serde_json::Value =
                serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
            if value.get("points").is_some() {
                let m: JointTrajectoryMsg = serde_json::from_value(value)
                    .map_err(|e| format!("not a ROS JointTrajectory: {e}"))?;
                from_message(m)
            } else {
                let f: ClampJson = serde_json::from_value(value).map_err(|e| {
                    format!(
                        "neither a ROS JointTrajectory (no \"points\") nor a clamp trajectory: {e}"
                    )
                })?;
                if f.format != CLAMP_FORMAT || f.version != 1 {
                    return Err(format!(
                        "\"format\" {:?} version {}; expected {CLAMP_FORMAT:?} version 1",
                        f.format, f.version
                    ));
                }
                let vectors = |name: &str, rows: Vec<Vec<f64>>| -> Result<_, String> {
                    if rows.len() != f.times.len() {
                        return Err(format!("{} {name} for {} times", rows.len(), f.times.len()));
                    }
                    Ok(rows.into_iter().map(DVector::from_vec).collect())
                };
                let traj = DenseTrajectory::new(
                    f.times.clone(),
                    vectors("positions", f.positions)?,
                    vectors("velocities", f.velocities)?,
                    vectors("accelerations", f.accelerations)?,
                )
                .map_err(reason)?;
                named(traj, f.joint_names)
            }
        }
        TrajectoryFormat::RosYaml => {
            let m: JointTrajectoryMsg = serde_yaml_ng::from_str(text)
                .map_err(|e| format!("not a ROS JointTrajectory in YAML: {e}"))?;
            from_message(m)
        }
    }
}

fn named(
    trajectory: DenseTrajectory,
    joint_names: Vec<String>,
) -> Result<LoadedTrajectory, String> {
    if joint_names.len() != trajectory.dof() {
        return Err(format!(
            "{} joint names for {} joints",
            joint_names.len(),
            trajectory.dof()
        ));
    }
    Ok(LoadedTrajectory {
        trajectory,
        joint_names,
    })
}

fn from_message(m: JointTrajectoryMsg) -> Result<LoadedTrajectory, String> {
    let n = m.joint_names.len();
    let (mut times, mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, p) in m.points.into_iter().enumerate() {
        // A point may leave velocities or accelerations empty (the message allows it); a
        // controller then interpolates positions alone. clamp needs them: zero would be a lie.
        for (name, v) in [
            ("positions", &p.positions),
            ("velocities", &p.velocities),
            ("accelerations", &p.accelerations),
        ] {
            if v.len() != n {
                return Err(format!(
                    "points[{k}].{name} has {} values for {n} joint names",
                    v.len()
                ));
            }
        }
        if p.time_from_start.nanosec >= 1_000_000_000 {
            return Err(format!(
                "points[{k}].time_from_start.nanosec is {}; it must be below 1e9",
                p.time_from_start.nanosec
            ));
        }
        times.push(p.time_from_start.seconds());
        q.push(DVector::from_vec(p.positions));
        qd.push(DVector::from_vec(p.velocities));
        qdd.push(DVector::from_vec(p.accelerations));
    }
    let traj = DenseTrajectory::new(times, q, qd, qdd).map_err(reason)?;
    named(traj, m.joint_names)
}

fn parse_csv(text: &str) -> Result<LoadedTrajectory, String> {
    let (times, [q, qd, qdd]) = super::csv_columns(text, ["q", "qd", "qdd"])?;
    let traj = DenseTrajectory::new(times, q, qd, qdd).map_err(reason)?;
    Ok(LoadedTrajectory {
        trajectory: traj,
        joint_names: Vec::new(),
    })
}

/// What is wrong with a file's samples, without the "trajectory: " that a shape error's
/// message starts with (the file error names the file already).
fn reason(e: TrajectoryError) -> String {
    match e {
        TrajectoryError::Shape(message) => message,
        other => other.to_string(),
    }
}

/// Whether `path` names a dense trajectory (an exported file) rather than a solution's
/// support-state CSV: .json, .yaml and .yml always, another file when its CSV header has
/// acceleration columns (whatever its extension, as a solution's CSV may have any name). A file
/// that cannot be read is not dense: its loader then says why it cannot be read.
pub fn is_dense_file(path: &Path) -> bool {
    use std::io::BufRead;
    match TrajectoryFormat::of(path) {
        Ok(TrajectoryFormat::Json | TrajectoryFormat::RosYaml | TrajectoryFormat::RosJson) => true,
        // The header is enough: the loader reads the file.
        _ => crate::input_file::open(path).is_ok_and(|file| {
            std::io::BufReader::new(file)
                .lines()
                .map_while(Result::ok)
                .find(|l| !l.trim().is_empty())
                .is_some_and(|header| csv_is_dense(&header))
        }),
    }
}

/// Whether a CSV header (its first non-empty line) has acceleration columns, i.e. is a dense
/// trajectory rather than support states.
pub fn csv_is_dense(text: &str) -> bool {
    text.lines()
        .find(|l| !l.trim().is_empty())
        .is_some_and(|h| h.split(',').any(|c| c.trim() == "qdd1"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_floats_have_a_point_and_a_signed_exponent() {
        assert_eq!(yaml_float(1e-5), "1.0e-5");
        assert_eq!(yaml_float(1.5e20), "1.5e+20");
        assert_eq!(yaml_float(-2.0), "-2.0");
        assert_eq!(yaml_float(0.1), "0.1");
        for v in [1e-5, 1.5e20, -2.0, 0.1, 1.0 / 3.0, -7.25e-300] {
            assert_eq!(yaml_float(v).parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn durations_round_to_the_nanosecond() {
        let d = Duration::from_seconds(1.2345678904);
        assert_eq!((d.sec, d.nanosec), (1, 234_567_890));
        assert!((Duration::from_seconds(0.01).seconds() - 0.01).abs() < 1e-15);
    }
}
