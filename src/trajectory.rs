//! A joint-space trajectory on the support states: (q_i, q̇_i) at t_i = i·Δt, and its CSV form.

use nalgebra::DVector;
use std::io::Write;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum TrajectoryError {
    #[error("trajectory: {0}")]
    Shape(String),
    #[error("cannot write trajectory to {path}: {source}")]
    Write {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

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

    pub fn dof(&self) -> usize {
        self.positions.first().map_or(0, |q| q.len())
    }

    /// N + 1.
    pub fn num_states(&self) -> usize {
        self.positions.len()
    }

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
