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

pub use align::{prepare, prepare_onto, prepare_with_clock, Alignment, Clock, PrepareSettings};
pub use io::{load, load_all, LoadSettings};

use nalgebra::{DMatrix, DVectorView};
use std::path::PathBuf;

/// Why demonstrations could not be loaded, checked or prepared; every variant names the file,
/// demonstration or setting at fault (docs/errors.md lists the messages).
#[derive(Debug, thiserror::Error)]
pub enum DemonstrationError {
    /// A file or directory could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory being read.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A value that cannot be used, located as precisely as the format allows (line and column
    /// for CSV, demonstration, row and column for JSON and NPY).
    #[error("{}: {location}: {reason}", file.display())]
    Value {
        /// The file (for a demonstration built in code, its name).
        file: PathBuf,
        /// Where in the file, e.g. `line 3, column "x"`.
        location: String,
        /// What is wrong with the value, e.g. `value NaN is not finite`.
        reason: String,
    },
    /// A CSV row with more or fewer fields than the header.
    #[error("{}: line {line}: {found} fields, but the header has {expected}", file.display())]
    RaggedRow {
        /// The CSV file.
        file: PathBuf,
        /// 1-based line number of the row.
        line: u64,
        /// Number of fields in the header.
        expected: usize,
        /// Number of fields in the row.
        found: usize,
    },
    /// A CSV column asked for (a time, position or velocity column) that the header lacks.
    #[error("{}: no column {column:?} (the header has {available})", file.display())]
    UnknownColumn {
        /// The CSV file.
        file: PathBuf,
        /// The column name asked for.
        column: String,
        /// The header's column names, comma-separated (followed by a hint where one helps).
        available: String,
    },
    /// A file whose structure is wrong for its format (no header row, malformed JSON or NPY,
    /// unpairable columns, ...).
    #[error("{}: {reason}", file.display())]
    Format {
        /// The file.
        file: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A directory given as input that holds no `.csv` file.
    #[error("{}: directory holds no .csv files", path.display())]
    EmptyDirectory {
        /// The directory.
        path: PathBuf,
    },
    /// A demonstration with fewer than 2 samples.
    #[error("{name}: {found} sample(s); a demonstration needs at least 2")]
    TooFewSamples {
        /// The demonstration's [`Demonstration::name`].
        name: String,
        /// Its number of samples.
        found: usize,
    },
    /// Fewer than 2 demonstrations to learn from.
    #[error("{count} demonstration(s) given; learning needs at least 2, and the data determine the skill's covariances only from 5 per axis (Q_i) and 2k + 1 (Q₀) on (`clamp learn --help`)")]
    TooFewDemos {
        /// The number given.
        count: usize,
    },
    /// All demonstrations are identical, so there is no variation to learn.
    #[error("the {count} demonstrations ({names}) are identical: copies of one recording count as one, and learning needs at least 2 different ones")]
    IdenticalDemos {
        /// The number of demonstrations.
        count: usize,
        /// Their names, comma-separated.
        names: String,
    },
    /// Demonstrations with different position dimensions k.
    #[error("{name} has {found} position dimension(s), but {first} has {expected}")]
    DimensionMismatch {
        /// The demonstration that differs.
        name: String,
        /// Its position dimension.
        found: usize,
        /// The first demonstration, whose dimension the others must have.
        first: String,
        /// The first demonstration's position dimension.
        expected: usize,
    },
    /// A preparation or loading setting out of range, or inconsistent with the data.
    #[error("{setting} = {value}: {reason}")]
    InvalidSetting {
        /// The setting's name, e.g. `"delta_t"`, `"states"`, `"reference"`, `"subset"`.
        setting: &'static str,
        /// The value given, formatted.
        value: String,
        /// Why it cannot be used.
        reason: String,
    },
}

/// One demonstration as recorded: sample times (strictly increasing), positions and, when the
/// input has them, velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct Demonstration {
    /// Where it came from, for messages: a file name, or "file.json demo 3".
    pub name: String,
    /// Sample times t_j (s), T of them, strictly increasing; they need not start at 0.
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

    /// k, the position dimension.
    pub fn dims(&self) -> usize {
        self.positions.nrows()
    }

    /// T, the number of samples.
    pub fn num_samples(&self) -> usize {
        self.times.len()
    }

    /// t_{T−1} − t_0 (s).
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
        Self::validated(delta_t, names, states, 2)
    }

    /// Like [`TrainingSet::new`] but accepting a single demonstration: demonstrations to add to a
    /// learned skill ([`crate::skill::update()`]), which cannot be learned from on their own.
    pub fn additions(
        delta_t: f64,
        names: Vec<String>,
        states: Vec<DMatrix<f64>>,
    ) -> Result<Self, DemonstrationError> {
        Self::validated(delta_t, names, states, 1)
    }

    fn validated(
        delta_t: f64,
        names: Vec<String>,
        states: Vec<DMatrix<f64>>,
        min_demos: usize,
    ) -> Result<Self, DemonstrationError> {
        if !(delta_t.is_finite() && delta_t > 0.0) {
            return Err(DemonstrationError::InvalidSetting {
                setting: "delta_t",
                value: delta_t.to_string(),
                reason: "must be finite and > 0".into(),
            });
        }
        if states.len() < min_demos.max(1) {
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
    /// The number of demonstrations.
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
    /// Δt (s), the time between consecutive support states.
    pub fn delta_t(&self) -> f64 {
        self.delta_t
    }
    /// The demonstrations' names, in the order of [`TrainingSet::demos`].
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Demonstration m, 2k × (N + 1).
    pub fn demo(&self, m: usize) -> &DMatrix<f64> {
        &self.states[m]
    }
    /// All demonstrations, each 2k × (N + 1).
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

    /// These demonstrations followed by `other`'s, on the same support states (Δt equal to a
    /// relative 1e-9, same k and N).
    pub fn concat(&self, other: &TrainingSet) -> Result<Self, DemonstrationError> {
        if (self.delta_t - other.delta_t).abs() > 1e-9 * self.delta_t {
            return Err(DemonstrationError::InvalidSetting {
                setting: "delta_t",
                value: other.delta_t.to_string(),
                reason: format!("the demonstrations to join have Δt = {}", self.delta_t),
            });
        }
        if other.num_states() != self.num_states() {
            return Err(DemonstrationError::InvalidSetting {
                setting: "states",
                value: other.num_states().to_string(),
                reason: format!(
                    "the demonstrations to join have {} support states",
                    self.num_states()
                ),
            });
        }
        let mut names = self.names.clone();
        names.extend(other.names.iter().cloned());
        let mut states = self.states.clone();
        states.extend(other.states.iter().cloned());
        Self::validated(self.delta_t, names, states, 1)
    }

    /// All demonstrations but `m` (leave-one-out).
    pub fn without(&self, m: usize) -> Result<Self, DemonstrationError> {
        let keep: Vec<usize> = (0..self.num_demos()).filter(|&j| j != m).collect();
        self.subset(&keep)
    }
}
