//! A joint-space trajectory on the support states: (q_i, q̇_i) at t_i = i·Δt, and its CSV form;
//! the same trajectory at a controller's rate ([`dense`]), retimed within joint limits
//! ([`mod@retime`]), and in the files controllers read ([`mod@format`]). [`crate::export`] puts
//! these together for a robot.

pub mod dense;
pub mod format;
pub mod retime;

pub use dense::{peak_rates, DenseTrajectory, PeakRates, MAX_DENSE_SAMPLES};
pub use format::{LoadedTrajectory, TrajectoryFormat};
pub use retime::{retime, LimitKind, RetimeError, RetimeSettings, Retiming};

use nalgebra::DVector;
use std::io::Write;
use std::path::Path;

/// The most support states a problem (and so a skill) may have. GPMP2's problems have tens,
/// CLAMP's hundreds; a million states of a 7-dof arm would take gigabytes, and a typo such as
/// `--steps 1000000000` must be an error, not an attempt to allocate terabytes.
pub const MAX_SUPPORT_STATES: usize = 100_000;

/// Why a trajectory could not be built, read or written.
#[derive(Debug, thiserror::Error)]
pub enum TrajectoryError {
    /// Parts that do not make a trajectory (a Δt that is not finite and > 0, unequal or empty
    /// state lists, states of different dimensions, non-finite values); the message says which.
    #[error("trajectory: {0}")]
    Shape(String),
    /// A trajectory CSV that could not be read or parsed.
    #[error("trajectory file {path}: {reason}")]
    Read {
        /// The CSV file.
        path: String,
        /// Why it could not be read, or where and why it does not parse.
        reason: String,
    },
    /// A trajectory CSV that could not be written.
    #[error("cannot write trajectory to {path}: {source}")]
    Write {
        /// The CSV file.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

/// Joint positions and velocities on N + 1 support states at t_i = i·Δt (rad and rad/s for
/// revolute joints, m and m/s for prismatic ones); every state has the robot's n joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Time between consecutive support states, seconds.
    pub delta_t: f64,
    /// q_i for i = 0..=N.
    pub positions: Vec<DVector<f64>>,
    /// q̇_i for i = 0..=N.
    pub velocities: Vec<DVector<f64>>,
}

impl Trajectory {
    /// A trajectory from its parts; every state must have the same dimension and finite values.
    pub fn new(
        delta_t: f64,
        positions: Vec<DVector<f64>>,
        velocities: Vec<DVector<f64>>,
    ) -> Result<Self, TrajectoryError> {
        if !(delta_t > 0.0 && delta_t.is_finite()) {
            return Err(TrajectoryError::Shape(format!(
                "delta_t must be finite and > 0, got {delta_t}"
            )));
        }
        if positions.is_empty() || positions.len() != velocities.len() {
            return Err(TrajectoryError::Shape(format!(
                "{} positions and {} velocities; need the same non-zero number",
                positions.len(),
                velocities.len()
            )));
        }
        let dof = positions[0].len();
        for (i, (q, qd)) in positions.iter().zip(&velocities).enumerate() {
            if q.len() != dof || qd.len() != dof {
                return Err(TrajectoryError::Shape(format!(
                    "state {i} has {} positions and {} velocities, expected {dof} of each",
                    q.len(),
                    qd.len()
                )));
            }
            if q.iter().chain(qd.iter()).any(|v| !v.is_finite()) {
                return Err(TrajectoryError::Shape(format!(
                    "state {i} has a non-finite value"
                )));
            }
        }
        Ok(Self {
            delta_t,
            positions,
            velocities,
        })
    }

    /// n, the number of joints (0 for no states, which [`Trajectory::new`] does not build).
    pub fn dof(&self) -> usize {
        self.positions.first().map_or(0, |q| q.len())
    }

    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.positions.len()
    }

    /// t_i = i·Δt (s) of support state `state`.
    pub fn time(&self, state: usize) -> f64 {
        state as f64 * self.delta_t
    }

    /// Writes `t, q1..qn, qd1..qdn`, one row per support state, full precision.
    pub fn write_csv<W: Write>(&self, out: W) -> std::io::Result<()> {
        self.write_csv_with(out, &[], &[])
    }

    /// The same with extra columns after the joint values (`extra[i]` is row i's values), e.g.
    /// the end-effector position.
    pub fn write_csv_with<W: Write>(
        &self,
        mut out: W,
        names: &[String],
        extra: &[Vec<f64>],
    ) -> std::io::Result<()> {
        let n = self.dof();
        let mut header = vec!["t".to_string()];
        header.extend((1..=n).map(|j| format!("q{j}")));
        header.extend((1..=n).map(|j| format!("qd{j}")));
        header.extend(names.iter().cloned());
        writeln!(out, "{}", header.join(","))?;
        for i in 0..self.num_states() {
            let mut row = vec![format!("{:?}", self.time(i))];
            row.extend(self.positions[i].iter().map(|v| format!("{v:?}")));
            row.extend(self.velocities[i].iter().map(|v| format!("{v:?}")));
            if let Some(values) = extra.get(i) {
                row.extend(values.iter().map(|v| format!("{v:?}")));
            }
            writeln!(out, "{}", row.join(","))?;
        }
        Ok(())
    }

    /// [`Trajectory::write_csv`] into a file.
    pub fn save_csv(&self, path: &Path) -> Result<(), TrajectoryError> {
        self.save_csv_with(path, &[], &[])
    }

    /// [`Trajectory::write_csv_with`] into a file.
    pub fn save_csv_with(
        &self,
        path: &Path,
        names: &[String],
        extra: &[Vec<f64>],
    ) -> Result<(), TrajectoryError> {
        let wrap = |source| TrajectoryError::Write {
            path: path.display().to_string(),
            source,
        };
        let file = std::fs::File::create(path).map_err(wrap)?;
        let mut out = std::io::BufWriter::new(file);
        self.write_csv_with(&mut out, names, extra).map_err(wrap)?;
        out.flush().map_err(wrap)
    }
}

impl Trajectory {
    /// Reads the CSV that `save_csv` writes: a header `t,q1..qn,qd1..qdn` (further columns, such
    /// as the end-effector position, are ignored) and one row per support state, equally spaced
    /// in time.
    pub fn load_csv(path: &Path) -> Result<Self, TrajectoryError> {
        let text = crate::input_file::read_to_string(path).map_err(|e| TrajectoryError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::parse_csv(&text).map_err(|reason| TrajectoryError::Read {
            path: path.display().to_string(),
            reason,
        })
    }

    /// [`Trajectory::load_csv`] on text held in memory.
    pub fn parse_csv(text: &str) -> Result<Self, String> {
        let (times, [positions, velocities]) = csv_columns(text, ["q", "qd"])?;
        if times.len() < 2 {
            return Err(format!(
                "{} state(s); a trajectory needs at least 2",
                times.len()
            ));
        }
        let delta_t = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
        for (i, w) in times.windows(2).enumerate() {
            let step = w[1] - w[0];
            if !(step > 0.0) || (step - delta_t).abs() > 1e-6 * delta_t.max(1e-9) + 1e-9 {
                return Err(format!(
                    "times must be equally spaced and increasing: t[{}] − t[{i}] = {step}, the \
                     mean step is {delta_t}",
                    i + 1
                ));
            }
        }
        Trajectory::new(delta_t, positions, velocities).map_err(|e| e.to_string())
    }
}

/// One quantity of every row of a trajectory CSV (positions, say), one vector per row.
pub(crate) type Columns = Vec<DVector<f64>>;

/// The rows of a trajectory CSV: its `t` column, and for each of `prefixes` (`q`, `qd`, `qdd`)
/// the columns `<prefix>1..<prefix>n` as one vector per row. Other columns are ignored; every
/// value must be a finite number. Errors name the line and the column.
pub(crate) fn csv_columns<const K: usize>(
    text: &str,
    prefixes: [&str; K],
) -> Result<(Vec<f64>, [Columns; K]), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or("the file is empty")?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let t_col = column("t").ok_or("the header has no column `t`")?;
    let mut cols: [Vec<usize>; K] = std::array::from_fn(|_| Vec::new());
    for j in 1.. {
        let found: Vec<Option<usize>> = prefixes
            .iter()
            .map(|p| column(&format!("{p}{j}")))
            .collect();
        if found.iter().all(Option::is_none) {
            break;
        }
        if found.iter().any(Option::is_none) {
            let wanted: Vec<String> = prefixes.iter().map(|p| format!("{p}{j}")).collect();
            return Err(match wanted.as_slice() {
                [a, b] => format!("the header has only one of {a} and {b}"),
                _ => format!("the header needs {} together", wanted.join(", ")),
            });
        }
        for (c, f) in cols.iter_mut().zip(found) {
            c.push(f.expect("all found"));
        }
    }
    if cols[0].is_empty() {
        let first: Vec<String> = prefixes.iter().map(|p| format!("{p}1..")).collect();
        return Err(format!(
            "the header has no joint columns {}",
            first.join(", ")
        ));
    }
    let mut times = Vec::new();
    let mut parts: [Columns; K] = std::array::from_fn(|_| Vec::new());
    for (line_no, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(format!(
                "line {}: {} values, the header has {}",
                line_no + 1,
                fields.len(),
                names.len()
            ));
        }
        let value = |c: usize| -> Result<f64, String> {
            let v: f64 = fields[c].parse().map_err(|_| {
                format!(
                    "line {}, column {}: {:?} is not a number",
                    line_no + 1,
                    names[c],
                    fields[c]
                )
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!(
                    "line {}, column {}: {v} is not finite",
                    line_no + 1,
                    names[c]
                ))
            }
        };
        times.push(value(t_col)?);
        for (part, c) in parts.iter_mut().zip(&cols) {
            let row: Result<Vec<f64>, String> = c.iter().map(|&c| value(c)).collect();
            part.push(DVector::from_vec(row?));
        }
    }
    Ok((times, parts))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_a_header_and_one_row_per_state() {
        let traj = Trajectory::new(
            0.5,
            vec![
                DVector::from_vec(vec![0.0, 1.0]),
                DVector::from_vec(vec![0.5, 1.25]),
            ],
            vec![
                DVector::from_vec(vec![1.0, 0.5]),
                DVector::from_vec(vec![1.0, 0.5]),
            ],
        )
        .unwrap();
        let mut buf = Vec::new();
        traj.write_csv(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert_eq!(
            text,
            "t,q1,q2,qd1,qd2\n0.0,0.0,1.0,1.0,0.5\n0.5,0.5,1.25,1.0,0.5\n"
        );
    }

    #[test]
    fn ragged_or_non_finite_states_are_rejected() {
        let one = DVector::from_vec(vec![0.0]);
        let two = DVector::from_vec(vec![0.0, 0.0]);
        assert!(
            Trajectory::new(0.1, vec![one.clone(), two.clone()], vec![one.clone(), two]).is_err()
        );
        let nan = DVector::from_vec(vec![f64::NAN]);
        let err = Trajectory::new(0.1, vec![nan], vec![one.clone()]).unwrap_err();
        assert!(
            err.to_string().contains("state 0 has a non-finite value"),
            "{err}"
        );
        assert!(Trajectory::new(0.0, vec![one.clone()], vec![one]).is_err());
    }
}
