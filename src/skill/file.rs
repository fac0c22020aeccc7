//! The skill file: JSON with a format name and version, matrices as arrays of rows. Loading
//! validates everything [`Skill::from_parts`] checks (shapes, finiteness, positive definite
//! covariances) and says which field is wrong.
//!
//! ```json
//! {"format": "clamp-skill", "version": 2, "dims": 3, "delta_t": 0.16, "num_intervals": 249,
//!  "lambda": 1e-10, "coupling": "per-axis", "num_demos": 6, "state": "[p; pdot]",
//!  "initial_mean": [...], "initial_covariance": [[...], ...],
//!  "intervals": [{"phi": [[...]], "u": [...], "q": [[...]]}, ...],
//!  "demo_scores": [{"name": "demo_01.csv", "log_likelihood": 1234.5, "leave_one_out": 1200.1}],
//!  "demonstrations": [{"name": "demo_01.csv", "states": [[p; pdot at t_0], ...]}],
//!  "warnings": [],
//!  "learning": {"jitter": 1e-12, "variance_floor": 1e-6, "weights": [[...]]?,
//!               "alignment": {"method": "none", "num_states": 250,
//!                             "reference": {"name": "demo_03.csv", "times": [...], "positions": [[...]]}}?,
//!               "initial": {"count": 6, "mean": [...], "scatter": [[...]]},
//!               "coordinates": {"count": 1500, "mean": [...], "scatter": [[...]]},
//!               "intervals": [[{"weight": 6.0, "weight_squared": 6.0, "positive": 6,
//!                               "x_mean": [...], "y_mean": [...], "root": [[...]]}, ...], ...]}}
//! ```
//!
//! `"learning"` (version 2) holds what adding demonstrations needs (see
//! [`super::update::LearningRecord`]); version-1 files have none.

use super::update::{Moments, RegressionStatistics};
use super::{Coupling, DemoScore, Interval, LearningRecord, Skill, SkillError, SkillParts};
use crate::demonstration::{Alignment, Clock, Demonstration, TrainingSet};
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// The value of a skill file's `"format"` field.
pub const FORMAT: &str = "clamp-skill";
/// The skill file version this clamp writes (its `"version"` field). Version 2 added
/// `"learning"`, what adding demonstrations needs; version 1 files are still read (and cannot be
/// updated).
pub const VERSION: u32 = 2;

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileInterval {
    phi: Vec<Vec<f64>>,
    u: Vec<f64>,
    q: Vec<Vec<f64>>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDemo {
    name: String,
    /// One row per support state: [p; ṗ].
    states: Vec<Vec<f64>>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SkillFile {
    format: String,
    version: u32,
    dims: usize,
    delta_t: f64,
    num_intervals: usize,
    lambda: f64,
    coupling: Coupling,
    num_demos: usize,
    /// Documents the ordering of a state vector; always "[p; pdot]".
    state: String,
    initial_mean: Vec<f64>,
    initial_covariance: Vec<Vec<f64>>,
    intervals: Vec<FileInterval>,
    demo_scores: Vec<DemoScore>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    demonstrations: Option<Vec<FileDemo>>,
    #[serde(default)]
    warnings: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    learning: Option<FileLearning>,
}

/// [`LearningRecord`] in the file.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileLearning {
    jitter: f64,
    variance_floor: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    weights: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    alignment: Option<FileClock>,
    initial: FileMoments,
    coordinates: FileMoments,
    intervals: Vec<Vec<FileBlock>>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileClock {
    /// "dtw" or "none".
    method: String,
    num_states: usize,
    reference: FileRecording,
}

/// A demonstration as recorded (positions only: what alignment onto it reads).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRecording {
    name: String,
    times: Vec<f64>,
    /// One row per sample.
    positions: Vec<Vec<f64>>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMoments {
    count: usize,
    mean: Vec<f64>,
    scatter: Vec<Vec<f64>>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBlock {
    weight: f64,
    weight_squared: f64,
    positive: usize,
    x_mean: Vec<f64>,
    y_mean: Vec<f64>,
    /// R, upper triangular, RᵀR = the joint scatter of [x; y] about the means.
    root: Vec<Vec<f64>>,
}

fn learning_to_file(r: &LearningRecord) -> FileLearning {
    let moments = |m: &Moments| FileMoments {
        count: m.count,
        mean: m.mean.iter().copied().collect(),
        scatter: rows(&m.scatter),
    };
    FileLearning {
        jitter: r.jitter,
        variance_floor: r.variance_floor,
        weights: r.weights.as_ref().map(rows),
        alignment: r.clock.as_ref().map(|c| FileClock {
            method: c.alignment.name().into(),
            num_states: c.num_states,
            reference: FileRecording {
                name: c.reference.name.clone(),
                times: c.reference.times.clone(),
                positions: rows(&c.reference.positions.transpose()),
            },
        }),
        initial: moments(&r.initial),
        coordinates: moments(&r.coordinates),
        intervals: r
            .intervals
            .iter()
            .map(|iv| {
                iv.iter()
                    .map(|b| FileBlock {
                        weight: b.weight,
                        weight_squared: b.weight_squared,
                        positive: b.positive,
                        x_mean: b.x_mean.iter().copied().collect(),
                        y_mean: b.y_mean.iter().copied().collect(),
                        root: rows(&b.root),
                    })
                    .collect()
            })
            .collect(),
    }
}

/// A `rows` × `cols` matrix from the file, `field` naming it in errors.
fn sized(
    m: &[Vec<f64>],
    rows: usize,
    cols: usize,
    field: &str,
) -> Result<DMatrix<f64>, SkillError> {
    if m.len() != rows {
        return Err(invalid(
            field,
            format!("has {} rows, expected {rows}", m.len()),
        ));
    }
    matrix(m, cols, field)
}

fn sized_vector(v: &[f64], len: usize, field: &str) -> Result<DVector<f64>, SkillError> {
    if v.len() != len {
        return Err(invalid(
            field,
            format!("has {} entries, expected {len}", v.len()),
        ));
    }
    Ok(DVector::from_column_slice(v))
}

/// The record from the file; shapes against the skill's are checked here, the rest by
/// [`Skill::from_parts`].
fn learning_from_file(
    f: &FileLearning,
    dims: usize,
    coupling: Coupling,
) -> Result<LearningRecord, SkillError> {
    let n = 2 * dims;
    let moments = |m: &FileMoments, field: &str| -> Result<Moments, SkillError> {
        Ok(Moments {
            count: m.count,
            mean: sized_vector(&m.mean, n, &format!("learning.{field}.mean"))?,
            scatter: sized(&m.scatter, n, n, &format!("learning.{field}.scatter"))?,
        })
    };
    let clock = match &f.alignment {
        None => None,
        Some(c) => {
            let alignment = match c.method.as_str() {
                "dtw" => Alignment::Dtw,
                "none" => Alignment::None,
                other => {
                    return Err(invalid(
                        "learning.alignment.method",
                        format!("is {other:?}; expected \"dtw\" or \"none\""),
                    ))
                }
            };
            let field = "learning.alignment.reference";
            let positions = sized(
                &c.reference.positions,
                c.reference.times.len(),
                dims,
                &format!("{field}.positions"),
            )?
            .transpose();
            let reference = Demonstration::new(
                c.reference.name.clone(),
                c.reference.times.clone(),
                positions,
                None,
            )
            .map_err(|e| invalid(field, e.to_string()))?;
            if c.num_states < 2 {
                return Err(invalid(
                    "learning.alignment.num_states",
                    format!("is {}; expected at least 2", c.num_states),
                ));
            }
            Some(Clock {
                alignment,
                num_states: c.num_states,
                reference,
            })
        }
    };
    let d = match coupling {
        Coupling::PerAxis => 2,
        Coupling::Full => n,
    };
    let mut intervals = Vec::with_capacity(f.intervals.len());
    for (i, iv) in f.intervals.iter().enumerate() {
        let mut blocks = Vec::with_capacity(iv.len());
        for (b, s) in iv.iter().enumerate() {
            let field = |name: &str| format!("learning.intervals[{i}][{b}].{name}");
            blocks.push(RegressionStatistics {
                weight: s.weight,
                weight_squared: s.weight_squared,
                positive: s.positive,
                x_mean: sized_vector(&s.x_mean, d, &field("x_mean"))?,
                y_mean: sized_vector(&s.y_mean, d, &field("y_mean"))?,
                root: sized(&s.root, 2 * d, 2 * d, &field("root"))?,
            });
        }
        intervals.push(blocks);
    }
    let weights = match &f.weights {
        None => None,
        Some(w) => {
            let cols = w.first().map_or(0, |r| r.len());
            Some(matrix(w, cols, "learning.weights")?)
        }
    };
    Ok(LearningRecord {
        jitter: f.jitter,
        variance_floor: f.variance_floor,
        weights,
        clock,
        initial: moments(&f.initial, "initial")?,
        coordinates: moments(&f.coordinates, "coordinates")?,
        intervals,
    })
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SkillError {
    SkillError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

fn matrix(rows_data: &[Vec<f64>], cols: usize, field: &str) -> Result<DMatrix<f64>, SkillError> {
    for (r, row) in rows_data.iter().enumerate() {
        if row.len() != cols {
            return Err(invalid(
                format!("{field}[{r}]"),
                format!("has {} entries, expected {cols}", row.len()),
            ));
        }
    }
    Ok(DMatrix::from_fn(rows_data.len(), cols, |r, c| {
        rows_data[r][c]
    }))
}

/// The skill as JSON text.
pub fn to_json(skill: &Skill) -> Result<String, SkillError> {
    let p = skill.parts();
    let file = SkillFile {
        format: FORMAT.into(),
        version: VERSION,
        dims: p.dims,
        delta_t: p.delta_t,
        num_intervals: p.intervals.len(),
        lambda: p.lambda,
        coupling: p.coupling,
        num_demos: p.num_demos,
        state: "[p; pdot]".into(),
        initial_mean: p.initial_mean.iter().copied().collect(),
        initial_covariance: rows(&p.initial_covariance),
        intervals: p
            .intervals
            .iter()
            .map(|iv| FileInterval {
                phi: rows(&iv.transition),
                u: iv.bias.iter().copied().collect(),
                q: rows(&iv.noise),
            })
            .collect(),
        demo_scores: p.demo_scores.clone(),
        demonstrations: p.demonstrations.as_ref().map(|set| {
            set.demos()
                .iter()
                .zip(set.names())
                .map(|(d, name)| FileDemo {
                    name: name.clone(),
                    states: rows(&d.transpose()),
                })
                .collect()
        }),
        warnings: p.warnings.clone(),
        learning: p.record.as_ref().map(learning_to_file),
    };
    serde_json::to_string_pretty(&file).map_err(|e| invalid("(skill)", e.to_string()))
}

/// Parses and validates skill-file text.
pub fn from_json(text: &str) -> Result<Skill, SkillError> {
    // Check the format and version before the schema, so an old or foreign file says so.
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        invalid(
            "(file)",
            format!("not JSON: line {}, column {}: {e}", e.line(), e.column()),
        )
    })?;
    // What a field holds, for messages: its JSON text, or "missing".
    let shown = |key: &str| {
        value
            .get(key)
            .map_or("missing".to_string(), |v| format!("is {v}"))
    };
    if value.get("format").and_then(|v| v.as_str()) != Some(FORMAT) {
        return Err(invalid(
            "format",
            format!(
                "{}; a skill file has \"format\": \"{FORMAT}\"",
                shown("format")
            ),
        ));
    }
    if !value
        .get("version")
        .and_then(|v| v.as_u64())
        .is_some_and(|v| (1..=u64::from(VERSION)).contains(&v))
    {
        return Err(invalid(
            "version",
            format!(
                "{}; this clamp reads skill files of versions 1 to {VERSION}",
                shown("version")
            ),
        ));
    }
    let f: SkillFile =
        serde_json::from_value(value).map_err(|e| invalid("(schema)", e.to_string()))?;
    if f.dims == 0 || f.dims > 1000 {
        return Err(invalid(
            "dims",
            format!("is {}; expected 1 to 1000", f.dims),
        ));
    }
    if !(f.delta_t.is_finite() && f.delta_t > 0.0) {
        return Err(invalid(
            "delta_t",
            format!(
                "is {}; the support-state period must be finite and > 0",
                f.delta_t
            ),
        ));
    }
    let n = 2 * f.dims;
    if f.intervals.len() != f.num_intervals {
        return Err(invalid(
            "intervals",
            format!(
                "{} entries, but num_intervals is {}",
                f.intervals.len(),
                f.num_intervals
            ),
        ));
    }
    let vector = |v: &[f64], field: &str| -> Result<DVector<f64>, SkillError> {
        if v.len() != n {
            return Err(invalid(
                field,
                format!("has {} entries, expected 2k = {n}", v.len()),
            ));
        }
        Ok(DVector::from_column_slice(v))
    };
    let square = |m: &[Vec<f64>], field: &str| -> Result<DMatrix<f64>, SkillError> {
        if m.len() != n {
            return Err(invalid(
                field,
                format!("has {} rows, expected 2k = {n}", m.len()),
            ));
        }
        matrix(m, n, field)
    };
    let mut intervals = Vec::with_capacity(f.intervals.len());
    for (i, iv) in f.intervals.iter().enumerate() {
        intervals.push(Interval {
            transition: square(&iv.phi, &format!("intervals[{i}].phi"))?,
            bias: vector(&iv.u, &format!("intervals[{i}].u"))?,
            noise: square(&iv.q, &format!("intervals[{i}].q"))?,
        });
    }
    if f.demo_scores.len() != f.num_demos && !f.demo_scores.is_empty() {
        return Err(invalid(
            "demo_scores",
            format!(
                "{} entries for num_demos = {}",
                f.demo_scores.len(),
                f.num_demos
            ),
        ));
    }
    let demonstrations = match &f.demonstrations {
        None => None,
        Some(demos) => {
            let mut names = Vec::new();
            let mut states = Vec::new();
            for (m, d) in demos.iter().enumerate() {
                let field = format!("demonstrations[{m}].states");
                if d.states.len() != f.num_intervals + 1 {
                    return Err(invalid(
                        field,
                        format!(
                            "{} rows, expected N + 1 = {}",
                            d.states.len(),
                            f.num_intervals + 1
                        ),
                    ));
                }
                names.push(d.name.clone());
                states.push(matrix(&d.states, n, &field)?.transpose());
            }
            Some(
                TrainingSet::new(f.delta_t, names, states)
                    .map_err(|e| invalid("demonstrations", e.to_string()))?,
            )
        }
    };
    let record = match &f.learning {
        Some(l) if f.version >= 2 => Some(learning_from_file(l, f.dims, f.coupling)?),
        Some(_) => {
            return Err(invalid(
                "learning",
                "appears in a version-1 skill file; it was added in version 2",
            ))
        }
        None => None,
    };
    Skill::from_parts(SkillParts {
        record,
        dims: f.dims,
        delta_t: f.delta_t,
        lambda: f.lambda,
        coupling: f.coupling,
        num_demos: f.num_demos,
        initial_mean: vector(&f.initial_mean, "initial_mean")?,
        initial_covariance: square(&f.initial_covariance, "initial_covariance")?,
        intervals,
        demo_scores: f.demo_scores,
        demonstrations,
        warnings: f.warnings,
    })
}

/// Writes the skill file.
pub fn save(skill: &Skill, path: &Path) -> Result<(), SkillError> {
    let text = to_json(skill)?;
    std::fs::write(path, format!("{text}\n")).map_err(|source| SkillError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads and validates a skill file; errors name the file and the field.
pub fn load(path: &Path) -> Result<Skill, SkillError> {
    let text = crate::input_file::read_to_string(path).map_err(|source| SkillError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    from_json(&text).map_err(|e| SkillError::InFile {
        path: path.to_path_buf(),
        source: Box::new(e),
    })
}

impl Skill {
    /// Reads a skill file ([`load`]).
    pub fn load(path: &Path) -> Result<Skill, SkillError> {
        load(path)
    }
    /// Writes a skill file ([`save`]).
    pub fn save(&self, path: &Path) -> Result<(), SkillError> {
        save(self, path)
    }
}
