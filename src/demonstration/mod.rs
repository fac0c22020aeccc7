//! Demonstrations: loading them (CSV, a directory of CSV, JSON, NPY), aligning them in time by
//! dynamic time warping, resampling them onto N + 1 support states and estimating velocities as a
//! cubic spline's derivative. The result, a [`TrainingSet`], is what [`crate::skill`] learns from.
//!
//! Positions are k-dimensional (k = 2 or 3 for a workspace point, any k ≥ 1 is accepted); a
//! state is x = [p; ṗ] (docs/math.md §1). Samples are stored as the columns of k × T matrices so
//! that one sample is contiguous.

pub mod align;
pub mod io;
pub mod spline;

pub use align::{prepare, Alignment, PrepareSettings};
pub use io::{load, load_all, LoadSettings};

use nalgebra::{DMatrix, DVectorView};
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum DemonstrationError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A value that cannot be used, located as precisely as the format allows (line and column
    /// for CSV, demonstration, row and column for JSON and NPY).
    #[error("{}: {location}: {reason}", file.display())]
    Value {
        file: PathBuf,
        location: String,
        reason: String,
    },
    #[error("{}: line {line}: {found} fields, but the header has {expected}", file.display())]
    RaggedRow {
        file: PathBuf,
        line: u64,
        expected: usize,
        found: usize,
    },
    #[error("{}: no column {column:?} (the header has {available})", file.display())]
    UnknownColumn {
        file: PathBuf,
        column: String,
        available: String,
    },
    #[error("{}: {reason}", file.display())]
    Format { file: PathBuf, reason: String },
    #[error("{}: directory holds no .csv files", path.display())]
    EmptyDirectory { path: PathBuf },
    #[error("{name}: {found} sample(s); a demonstration needs at least 2")]
    TooFewSamples { name: String, found: usize },
    #[error("{count} demonstration(s) given; learning needs at least 2 (3 or more for a non-degenerate covariance)")]
    TooFewDemos { count: usize },
    #[error("the {count} demonstrations ({names}) are identical: copies of one recording count as one, and learning needs at least 2 different ones")]
    IdenticalDemos { count: usize, names: String },
    #[error("{name} has {found} position dimension(s), but {first} has {expected}")]
    DimensionMismatch {
        name: String,
        found: usize,
        first: String,
        expected: usize,
    },
    #[error("{setting} = {value}: {reason}")]
    InvalidSetting {
        setting: &'static str,
        value: String,
        reason: String,
    },
}

/// One demonstration as recorded: sample times (strictly increasing), positions and, when the
/// input has them, velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct Demonstration {
    /// Where it came from, for messages: a file name, or "file.json demo 3".
    pub name: String,
    pub times: Vec<f64>,
    /// k × T, column j = p(t_j).
    pub positions: DMatrix<f64>,
    /// k × T, column j = ṗ(t_j); `None` when the input has no velocities.
    pub velocities: Option<DMatrix<f64>>,
}

impl Demonstration {
    /// Checks the invariants the loaders establish, for demonstrations built in code: at least 2
    /// samples, finite strictly increasing times, finite values, consistent shapes.
    pub fn new(
        name: impl Into<String>,
        times: Vec<f64>,
        positions: DMatrix<f64>,
        velocities: Option<DMatrix<f64>>,
    ) -> Result<Self, DemonstrationError> {
        let demo = Self {
            name: name.into(),
            times,
            positions,
            velocities,
        };
        demo.validate()?;
        Ok(demo)
    }

    pub fn dims(&self) -> usize {
        self.positions.nrows()
    }

    pub fn num_samples(&self) -> usize {
        self.times.len()
    }

    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1] - self.times[0]
    }

    pub(crate) fn validate(&self) -> Result<(), DemonstrationError> {
        let invalid = |location: String, reason: String| DemonstrationError::Value {
            file: PathBuf::from(&self.name),
            location,
            reason,
        };
        let t = self.times.len();
        if t < 2 {
            return Err(DemonstrationError::TooFewSamples {
                name: self.name.clone(),
                found: t,
            });
        }
        if self.positions.ncols() != t || self.positions.nrows() == 0 {
            return Err(invalid(
                "positions".into(),
                format!(
                    "{} × {} matrix for {t} times",
                    self.positions.nrows(),
                    self.positions.ncols()
                ),
            ));
        }
        for (j, w) in self.times.windows(2).enumerate() {
            if !w[0].is_finite() || !w[1].is_finite() {
                return Err(invalid(
                    format!("row {}", j + 1),
                    "time is not finite".into(),
                ));
            }
            if w[1] <= w[0] {
                return Err(invalid(
                    format!("row {}", j + 2),
                    format!(
                        "time {} does not increase (previous {}); times must be strictly increasing",
                        w[1], w[0]
                    ),
                ));
            }
        }
        for (what, m) in [
            ("position", Some(&self.positions)),
            ("velocity", self.velocities.as_ref()),
        ] {
            let Some(m) = m else { continue };
            if m.shape() != self.positions.shape() {
                return Err(invalid(
                    "velocities".into(),
                    format!(
                        "{} × {}, positions are {} × {}",
                        m.nrows(),
                        m.ncols(),
                        self.positions.nrows(),
                        t
                    ),
                ));
            }
            for j in 0..t {
                for c in 0..m.nrows() {
                    if !m[(c, j)].is_finite() {
                        return Err(invalid(
                            format!("row {}, {what} column {}", j + 1, c + 1),
                            format!("value {} is not finite", m[(c, j)]),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Demonstrations aligned in time and resampled onto the same N + 1 support states, each with
/// velocities: what learning consumes. Demonstration m is a 2k × (N + 1) matrix whose column i is
/// the state x_i = [p_i; ṗ_i] at t_i = i·Δt.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingSet {
    delta_t: f64,
    names: Vec<String>,
    states: Vec<DMatrix<f64>>,
}

impl TrainingSet {
    /// Validates: at least 2 demonstrations, equal shapes 2k × (N + 1) with N ≥ 1, finite values,
    /// Δt finite and > 0.
    pub fn new(
        delta_t: f64,
        names: Vec<String>,
        states: Vec<DMatrix<f64>>,
    ) -> Result<Self, DemonstrationError> {
        if !(delta_t.is_finite() && delta_t > 0.0) {
            return Err(DemonstrationError::InvalidSetting {
                setting: "delta_t",
                value: delta_t.to_string(),
                reason: "must be finite and > 0".into(),
            });
        }
        if states.len() < 2 {
            return Err(DemonstrationError::TooFewDemos {
                count: states.len(),
            });
        }
        if names.len() != states.len() {
            return Err(DemonstrationError::InvalidSetting {
                setting: "names",
                value: names.len().to_string(),
                reason: format!("{} demonstrations need as many names", states.len()),
            });
        }
        let (rows, cols) = states[0].shape();
        if rows == 0 || rows % 2 != 0 || cols < 2 {
            return Err(DemonstrationError::Value {
                file: PathBuf::from(&names[0]),
                location: "states".into(),
                reason: format!("{rows} × {cols}; expected 2k × (N + 1) with k ≥ 1, N ≥ 1"),
            });
        }
        for (m, s) in states.iter().enumerate() {
            if s.shape() != (rows, cols) {
                return Err(DemonstrationError::DimensionMismatch {
                    name: names[m].clone(),
                    found: s.nrows() / 2,
                    first: names[0].clone(),
                    expected: rows / 2,
                });
            }
            if let Some(pos) = s.iter().position(|v| !v.is_finite()) {
                return Err(DemonstrationError::Value {
                    file: PathBuf::from(&names[m]),
                    location: format!("state {}, coordinate {}", pos / rows, pos % rows + 1),
                    reason: "value is not finite".into(),
                });
            }
        }
        Ok(Self {
            delta_t,
            names,
            states,
        })
    }

    /// k, the position dimension.
    pub fn dims(&self) -> usize {
        self.states[0].nrows() / 2
    }
    pub fn num_demos(&self) -> usize {
        self.states.len()
    }
    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.states[0].ncols()
    }
    /// N.
    pub fn num_intervals(&self) -> usize {
        self.num_states() - 1
    }
    pub fn delta_t(&self) -> f64 {
        self.delta_t
    }
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Demonstration m, 2k × (N + 1).
    pub fn demo(&self, m: usize) -> &DMatrix<f64> {
        &self.states[m]
    }
    pub fn demos(&self) -> &[DMatrix<f64>] {
        &self.states
    }
    /// State i of demonstration m, [p_i; ṗ_i].
    pub fn state(&self, m: usize, i: usize) -> DVectorView<'_, f64> {
        self.states[m].column(i)
    }

    /// The demonstrations `indices` (in that order), e.g. to learn from a subset.
    pub fn subset(&self, indices: &[usize]) -> Result<Self, DemonstrationError> {
        if let Some(&bad) = indices.iter().find(|&&m| m >= self.num_demos()) {
            return Err(DemonstrationError::InvalidSetting {
                setting: "subset",
                value: bad.to_string(),
                reason: format!("there are {} demonstrations", self.num_demos()),
            });
        }
        Self::new(
            self.delta_t,
            indices.iter().map(|&m| self.names[m].clone()).collect(),
            indices.iter().map(|&m| self.states[m].clone()).collect(),
        )
    }

    /// All demonstrations but `m` (leave-one-out).
    pub fn without(&self, m: usize) -> Result<Self, DemonstrationError> {
        let keep: Vec<usize> = (0..self.num_demos()).filter(|&j| j != m).collect();
        self.subset(&keep)
    }
}
