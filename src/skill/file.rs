//! The skill file: JSON with a format name and version, matrices as arrays of rows. Loading
//! validates everything [`Skill::from_parts`] checks (shapes, finiteness, positive definite
//! covariances) and says which field is wrong.
//!
//! ```json
//! {"format": "clamp-skill", "version": 1, "dims": 3, "delta_t": 0.16, "num_intervals": 249,
//!  "lambda": 1e-10, "coupling": "per-axis", "num_demos": 6, "state": "[p; pdot]",
//!  "initial_mean": [...], "initial_covariance": [[...], ...],
//!  "intervals": [{"phi": [[...]], "u": [...], "q": [[...]]}, ...],
//!  "demo_scores": [{"name": "demo_01.csv", "log_likelihood": 1234.5, "leave_one_out": 1200.1}],
//!  "demonstrations": [{"name": "demo_01.csv", "states": [[p; pdot at t_0], ...]}],
//!  "warnings": []}
//! ```

use super::{Coupling, DemoScore, Interval, Skill, SkillError, SkillParts};
use crate::demonstration::TrainingSet;
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// The value of a skill file's `"format"` field.
pub const FORMAT: &str = "clamp-skill";
/// The skill file version this clamp writes and reads (its `"version"` field).
pub const VERSION: u32 = 1;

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
    if value.get("version").and_then(|v| v.as_u64()) != Some(u64::from(VERSION)) {
        return Err(invalid(
            "version",
            format!(
                "{}; this clamp reads skill files of version {VERSION}",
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
    Skill::from_parts(SkillParts {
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
