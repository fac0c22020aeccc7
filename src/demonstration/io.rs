//! Reading demonstrations from disk. Every error names the file and, where the format has them,
//! the line or row and the column, so a user can go straight to the bad value.
//!
//! Formats, chosen by the path:
//! - a directory: every `*.csv` inside, one demonstration each, sorted by file name;
//! - `*.json`: `{"dt"?: f, "demos": [{"t"?: [...], "pos": [[...], ...], "vel"?: [[...], ...]}]}`
//!   (`t` may be left out when `dt` is given, in the file or in [`LoadSettings::delta_t`]);
//! - `*.npy`: an M × T × D (or T × D, one demonstration) array of f64 or f32 positions, sampled every [`LoadSettings::delta_t`];
//! - anything else: one CSV file with a header row (see [`LoadSettings`] for the columns).

use super::{Demonstration, DemonstrationError};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};

/// How to read the inputs. The CLI maps `--time-column`, `--pos-columns`, `--vel-columns` and
/// `--dt` onto these fields.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadSettings {
    /// CSV column with the sample times, seconds (not needed when `delta_t` is set).
    pub time_column: String,
    /// CSV position columns by name. `None`: every column but the time and velocity columns.
    pub position_columns: Option<Vec<String>>,
    /// CSV velocity columns by name, one per position column. `None`: found by name, as the
    /// velocity of position `px` is `vx` and that of `x` is `vx`, `dx`, `x_dot` or `xdot`; with
    /// `position_columns` given and this `None`, velocities are not read.
    pub velocity_columns: Option<Vec<String>>,
    /// Sample period, seconds: sample j is at j·`delta_t`, whatever time column or `t` the input
    /// has (recorded times can be rounded: box_closing's are on a 0.08 s grid around a true
    /// 0.16 s period). Required for inputs without times (NPY, CSV without a time column, JSON
    /// without `t` or `dt`).
    pub delta_t: Option<f64>,
}

impl Default for LoadSettings {
    fn default() -> Self {
        Self {
            time_column: "t".into(),
            position_columns: None,
            velocity_columns: None,
            delta_t: None,
        }
    }
}

fn io_error(path: &Path, source: std::io::Error) -> DemonstrationError {
    DemonstrationError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn format_error(path: &Path, reason: impl Into<String>) -> DemonstrationError {
    DemonstrationError::Format {
        file: path.to_path_buf(),
        reason: reason.into(),
    }
}

fn check_delta_t(delta_t: Option<f64>) -> Result<Option<f64>, DemonstrationError> {
    match delta_t {
        Some(dt) if !(dt.is_finite() && dt > 0.0) => Err(DemonstrationError::InvalidSetting {
            setting: "delta_t",
            value: dt.to_string(),
            reason: "the sample period must be finite and > 0".into(),
        }),
        other => Ok(other),
    }
}

/// Loads every path in order (files and directories may be mixed).
pub fn load_all(
    paths: &[PathBuf],
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    let mut demos = Vec::new();
    for p in paths {
        demos.extend(load(p, settings)?);
    }
    Ok(demos)
}

/// Loads the demonstrations in one file or directory.
pub fn load(
    path: &Path,
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    check_delta_t(settings.delta_t)?;
    let meta = std::fs::metadata(path).map_err(|e| io_error(path, e))?;
    if meta.is_dir() {
        return load_directory(path, settings);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("json") => load_json(path, settings),
        Some("npy") => load_npy(path, settings),
        _ => Ok(vec![load_csv(path, settings)?]),
    }
}

fn load_directory(
    dir: &Path,
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| io_error(dir, e))? {
        let entry = entry.map_err(|e| io_error(dir, e))?;
        let p = entry.path();
        let is_csv = p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        if is_csv && p.is_file() {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err(DemonstrationError::EmptyDirectory {
            path: dir.to_path_buf(),
        });
    }
    files.sort();
    files.iter().map(|f| load_csv(f, settings)).collect()
}

/// The velocity column names that pair with position column `p`.
fn velocity_names(p: &str) -> Vec<String> {
    let mut names = vec![
        format!("v{p}"),
        format!("d{p}"),
        format!("{p}_dot"),
        format!("{p}dot"),
    ];
    if let Some(rest) = p.strip_prefix('p').filter(|r| !r.is_empty()) {
        names.push(format!("v{rest}"));
    }
    names
}

/// Splits the non-time columns into positions and velocities by name (see
/// [`LoadSettings::velocity_columns`]).
fn infer_columns(
    file: &Path,
    columns: &[String],
) -> Result<(Vec<usize>, Option<Vec<usize>>), DemonstrationError> {
    let mut velocity_of: Vec<Option<usize>> = vec![None; columns.len()];
    for (pi, p) in columns.iter().enumerate() {
        let wanted = velocity_names(p);
        for (vi, v) in columns.iter().enumerate() {
            if vi != pi && wanted.iter().any(|w| w.eq_ignore_ascii_case(v)) {
                velocity_of[pi] = Some(vi);
            }
        }
    }
    let is_velocity: Vec<bool> = (0..columns.len())
        .map(|c| velocity_of.contains(&Some(c)))
        .collect();
    let positions: Vec<usize> = (0..columns.len()).filter(|&c| !is_velocity[c]).collect();
    if positions.is_empty() {
        return Err(format_error(file, "no position columns"));
    }
    let paired: Vec<Option<usize>> = positions.iter().map(|&p| velocity_of[p]).collect();
    if paired.iter().all(|v| v.is_none()) {
        return Ok((positions, None));
    }
    if paired.iter().any(|v| v.is_none())
        || is_velocity.iter().filter(|&&v| v).count() != positions.len()
    {
        let names = |idx: &[usize]| {
            idx.iter()
                .map(|&c| columns[c].as_str())
                .collect::<Vec<_>>()
                .join(",")
        };
        let vel: Vec<usize> = (0..columns.len()).filter(|&c| is_velocity[c]).collect();
        return Err(format_error(
            file,
            format!(
                "cannot pair position columns [{}] with velocity columns [{}]; name them with \
                 --pos-columns and --vel-columns",
                names(&positions),
                names(&vel)
            ),
        ));
    }
    Ok((positions, Some(paired.into_iter().flatten().collect())))
}

fn find_columns(
    file: &Path,
    header: &[String],
    wanted: &[String],
) -> Result<Vec<usize>, DemonstrationError> {
    wanted
        .iter()
        .map(|w| {
            header
                .iter()
                .position(|h| h == w)
                .ok_or_else(|| DemonstrationError::UnknownColumn {
                    file: file.to_path_buf(),
                    column: w.clone(),
                    available: header.join(","),
                })
        })
        .collect()
}

/// Loads one CSV demonstration: a header row, then one sample per line.
pub fn load_csv(path: &Path, settings: &LoadSettings) -> Result<Demonstration, DemonstrationError> {
    let file = crate::input_file::open(path).map_err(|e| io_error(path, e))?;
    read_csv(std::io::BufReader::new(file), path, settings)
}

/// Parses one CSV demonstration held in memory; `name` stands for the file in errors.
pub fn parse_csv(
    text: &str,
    name: &Path,
    settings: &LoadSettings,
) -> Result<Demonstration, DemonstrationError> {
    check_delta_t(settings.delta_t)?;
    read_csv(text.as_bytes(), name, settings)
}

fn read_csv(
    input: impl std::io::Read,
    path: &Path,
    settings: &LoadSettings,
) -> Result<Demonstration, DemonstrationError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(input);
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format_error(path, format!("cannot read the header row: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.iter().all(|h| h.is_empty()) {
        return Err(format_error(
            path,
            "empty file; expected a header row such as t,px,py,pz",
        ));
    }
    if let Some(name) = header.iter().find(|h| h.parse::<f64>().is_ok()) {
        return Err(format_error(
            path,
            format!("line 1 must be a header of column names, found the number {name}"),
        ));
    }
    let time = header.iter().position(|h| *h == settings.time_column);
    if time.is_none() && settings.delta_t.is_none() && settings.time_column != "t" {
        return Err(DemonstrationError::UnknownColumn {
            file: path.to_path_buf(),
            column: settings.time_column.clone(),
            available: header.join(","),
        });
    }
    if time.is_none() && settings.delta_t.is_none() {
        return Err(DemonstrationError::UnknownColumn {
            file: path.to_path_buf(),
            column: settings.time_column.clone(),
            available: format!("{} (give --dt for samples without times)", header.join(",")),
        });
    }
    let (positions, velocities) = match &settings.position_columns {
        Some(p) => {
            let pos = find_columns(path, &header, p)?;
            let vel = match &settings.velocity_columns {
                Some(v) => Some(find_columns(path, &header, v)?),
                None => None,
            };
            (pos, vel)
        }
        None => {
            let others: Vec<String> = header
                .iter()
                .enumerate()
                .filter(|(c, _)| Some(*c) != time)
                .map(|(_, h)| h.clone())
                .collect();
            let index_of = |names: &[usize]| -> Vec<usize> {
                names
                    .iter()
                    .filter_map(|&i| header.iter().position(|h| *h == others[i]))
                    .collect()
            };
            match &settings.velocity_columns {
                Some(v) => {
                    let vel = find_columns(path, &header, v)?;
                    let pos: Vec<usize> = (0..header.len())
                        .filter(|c| Some(*c) != time && !vel.contains(c))
                        .collect();
                    (pos, Some(vel))
                }
                None => {
                    let (p, v) = infer_columns(path, &others)?;
                    (index_of(&p), v.map(|v| index_of(&v)))
                }
            }
        }
    };
    if positions.is_empty() {
        return Err(format_error(path, "no position columns"));
    }
    if let Some(v) = &velocities {
        if v.len() != positions.len() {
            return Err(format_error(
                path,
                format!(
                    "{} velocity columns for {} position columns",
                    v.len(),
                    positions.len()
                ),
            ));
        }
    }
    let k = positions.len();
    let mut times = Vec::new();
    let mut lines: Vec<u64> = Vec::new();
    let mut pos_data: Vec<f64> = Vec::new();
    let mut vel_data: Vec<f64> = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        let more = reader.read_record(&mut record).map_err(|e| {
            let line = e.position().map(|p| p.line()).unwrap_or(0);
            format_error(path, format!("line {line}: {e}"))
        })?;
        if !more {
            break;
        }
        let line = record.position().map(|p| p.line()).unwrap_or(0);
        if record.len() != header.len() {
            return Err(DemonstrationError::RaggedRow {
                file: path.to_path_buf(),
                line,
                expected: header.len(),
                found: record.len(),
            });
        }
        let value = |c: usize| -> Result<f64, DemonstrationError> {
            let text = &record[c];
            let bad = |reason: String| DemonstrationError::Value {
                file: path.to_path_buf(),
                location: format!("line {line}, column {:?}", header[c]),
                reason,
            };
            let v: f64 = text
                .parse()
                .map_err(|_| bad(format!("{text:?} is not a number")))?;
            if !v.is_finite() {
                return Err(bad(format!("value {text} is not finite")));
            }
            Ok(v)
        };
        lines.push(line);
        times.push(match (settings.delta_t, time) {
            (Some(dt), _) => times.len() as f64 * dt,
            (None, Some(c)) => value(c)?,
            (None, None) => times.len() as f64,
        });
        for &c in &positions {
            pos_data.push(value(c)?);
        }
        if let Some(v) = &velocities {
            for &c in v {
                vel_data.push(value(c)?);
            }
        }
    }
    let t = times.len();
    let name = path.display().to_string();
    let demo = Demonstration {
        name,
        times,
        positions: DMatrix::from_vec(k, t, pos_data),
        velocities: velocities.map(|_| DMatrix::from_vec(k, t, vel_data)),
    };
    check_times(path, &demo.times, |j| format!("line {}", lines[j]))?;
    demo.validate()?;
    Ok(demo)
}

/// Strictly increasing times; `location(j)` names sample j.
fn check_times(
    path: &Path,
    times: &[f64],
    location: impl Fn(usize) -> String,
) -> Result<(), DemonstrationError> {
    for j in 1..times.len() {
        if times[j] <= times[j - 1] {
            return Err(DemonstrationError::Value {
                file: path.to_path_buf(),
                location: location(j),
                reason: format!(
                    "time {} does not increase (previous {}); times must be strictly increasing",
                    times[j],
                    times[j - 1]
                ),
            });
        }
    }
    Ok(())
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonFile {
    dt: Option<f64>,
    demos: Vec<JsonDemo>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonDemo {
    t: Option<Vec<f64>>,
    pos: Vec<Vec<f64>>,
    vel: Option<Vec<Vec<f64>>>,
}

fn load_json(
    path: &Path,
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    let text = crate::input_file::read_to_string(path).map_err(|e| io_error(path, e))?;
    parse_json(&text, path, settings)
}

/// Parses demonstrations in the JSON format held in memory; `path` stands for the file in errors.
pub fn parse_json(
    text: &str,
    path: &Path,
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    check_delta_t(settings.delta_t)?;
    let file: JsonFile = serde_json::from_str(text).map_err(|e| {
        format_error(
            path,
            format!("line {}, column {}: {e}", e.line(), e.column()),
        )
    })?;
    let dt = settings.delta_t.or(check_delta_t(file.dt)?);
    let mut demos = Vec::with_capacity(file.demos.len());
    for (m, d) in file.demos.into_iter().enumerate() {
        let bad = |location: String, reason: String| DemonstrationError::Value {
            file: path.to_path_buf(),
            location,
            reason,
        };
        let rows = d.pos.len();
        let k = d.pos.first().map_or(0, Vec::len);
        if k == 0 {
            return Err(bad(format!("demos[{m}].pos"), "no positions".into()));
        }
        let matrix =
            |field: &str, rows_data: &[Vec<f64>]| -> Result<DMatrix<f64>, DemonstrationError> {
                if rows_data.len() != rows {
                    return Err(bad(
                        format!("demos[{m}].{field}"),
                        format!("{} rows, but pos has {rows}", rows_data.len()),
                    ));
                }
                let mut out = DMatrix::zeros(k, rows);
                for (j, r) in rows_data.iter().enumerate() {
                    if r.len() != k {
                        return Err(bad(
                            format!("demos[{m}].{field} row {j}"),
                            format!("{} values, but row 0 of pos has {k}", r.len()),
                        ));
                    }
                    out.set_column(j, &nalgebra::DVector::from_column_slice(r));
                }
                Ok(out)
            };
        let positions = matrix("pos", &d.pos)?;
        let velocities = d.vel.as_ref().map(|v| matrix("vel", v)).transpose()?;
        let times = match (d.t, dt) {
            (_, Some(dt)) if settings.delta_t.is_some() => {
                (0..rows).map(|j| j as f64 * dt).collect()
            }
            (Some(t), _) => {
                if t.len() != rows {
                    return Err(bad(
                        format!("demos[{m}].t"),
                        format!("{} times for {rows} rows of pos", t.len()),
                    ));
                }
                t
            }
            (None, Some(dt)) => (0..rows).map(|j| j as f64 * dt).collect(),
            (None, None) => {
                return Err(bad(
                    format!("demos[{m}]"),
                    "no \"t\"; give \"dt\" in the file or --dt".into(),
                ))
            }
        };
        check_times(path, &times, |j| format!("demos[{m}].t row {j}"))?;
        let demo = Demonstration {
            name: format!("{} demo {m}", path.display()),
            times,
            positions,
            velocities,
        };
        demo.validate()?;
        demos.push(demo);
    }
    Ok(demos)
}

fn load_npy(
    path: &Path,
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    let bytes = crate::input_file::read(path).map_err(|e| io_error(path, e))?;
    parse_npy(&bytes, path, settings)
}

/// Parses an NPY array of demonstrations held in memory; `path` stands for the file in errors.
pub fn parse_npy(
    bytes: &[u8],
    path: &Path,
    settings: &LoadSettings,
) -> Result<Vec<Demonstration>, DemonstrationError> {
    check_delta_t(settings.delta_t)?;
    let array = crate::npy::parse(bytes).map_err(|reason| format_error(path, reason))?;
    let shape = array.shape.clone();
    let (m, t, d) = match shape[..] {
        [m, t, d] => (m, t, d),
        [t, d] => (1, t, d),
        _ => {
            return Err(format_error(
                path,
                format!("shape {shape:?}; expected M × T × D (demonstrations × samples × dimensions) or T × D"),
            ))
        }
    };
    // Before anything is sized by the shape: a count of zero on one axis would let the others
    // claim any size without a byte of data behind them.
    let empty = if m == 0 {
        Some("the array holds no demonstrations".to_string())
    } else if t < 2 {
        Some(format!(
            "{t} sample(s) per demonstration; a demonstration needs at least 2"
        ))
    } else if d == 0 {
        Some("no position dimensions".to_string())
    } else {
        None
    };
    if let Some(reason) = empty {
        return Err(format_error(path, format!("shape {shape:?}: {reason}")));
    }
    let dt = settings.delta_t.ok_or_else(|| {
        format_error(
            path,
            "an NPY array has no times: give the sample period with --dt",
        )
    })?;
    let fortran = array.fortran_order;
    let dims = if shape.len() == 3 {
        vec![m, t, d]
    } else {
        vec![t, d]
    };
    let flat_index = |idx: &[usize]| -> usize {
        // C order: last index fastest; Fortran order: first index fastest.
        let mut flat = 0;
        if fortran {
            for a in (0..idx.len()).rev() {
                flat = flat * dims[a] + idx[a];
            }
        } else {
            for a in 0..idx.len() {
                flat = flat * dims[a] + idx[a];
            }
        }
        flat
    };
    let mut demos = Vec::with_capacity(m);
    for demo in 0..m {
        let mut positions = DMatrix::zeros(d, t);
        for j in 0..t {
            for c in 0..d {
                let idx = if shape.len() == 3 {
                    vec![demo, j, c]
                } else {
                    vec![j, c]
                };
                let v = array.value(flat_index(&idx));
                if !v.is_finite() {
                    return Err(DemonstrationError::Value {
                        file: path.to_path_buf(),
                        location: format!("demo {demo}, row {j}, column {c}"),
                        reason: format!("value {v} is not finite"),
                    });
                }
                positions[(c, j)] = v;
            }
        }
        let demo = Demonstration {
            name: format!("{} demo {demo}", path.display()),
            times: (0..t).map(|j| j as f64 * dt).collect(),
            positions,
            velocities: None,
        };
        demo.validate()?;
        demos.push(demo);
    }
    if demos.is_empty() {
        return Err(format_error(path, "the array holds no demonstrations"));
    }
    Ok(demos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_columns_pair_with_positions_by_name() {
        let cols: Vec<String> = ["px", "py", "vx", "vy"].map(String::from).to_vec();
        let (p, v) = infer_columns(Path::new("f"), &cols).unwrap();
        assert_eq!(p, vec![0, 1]);
        assert_eq!(v, Some(vec![2, 3]));
        let cols: Vec<String> = ["x", "y", "x_dot", "y_dot"].map(String::from).to_vec();
        assert_eq!(
            infer_columns(Path::new("f"), &cols).unwrap().1,
            Some(vec![2, 3])
        );
        let cols: Vec<String> = ["x", "y"].map(String::from).to_vec();
        assert_eq!(
            infer_columns(Path::new("f"), &cols).unwrap(),
            (vec![0, 1], None)
        );
        let cols: Vec<String> = ["px", "py", "vx"].map(String::from).to_vec();
        let err = infer_columns(Path::new("f"), &cols)
            .unwrap_err()
            .to_string();
        assert!(err.contains("--pos-columns"), "{err}");
    }
}
