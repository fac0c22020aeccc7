//! The checks the factors' validations share; each gives the reason a factor does not fit,
//! which [`crate::problem::Problem::add`] reports with the factor's index and kind.

use super::Context;
use nalgebra::{DMatrix, DVector};

impl Context<'_> {
    /// A support state of the problem.
    pub(super) fn check_state(&self, state: usize) -> Result<(), String> {
        if state >= self.num_states() {
            return Err(format!(
                "state {state} out of range 0..={}",
                self.num_intervals
            ));
        }
        Ok(())
    }

    /// The first state of an interval of the problem.
    pub(super) fn check_interval(&self, from_state: usize) -> Result<(), String> {
        if from_state >= self.num_intervals {
            return Err(format!(
                "interval {from_state} out of range 0..{}",
                self.num_intervals
            ));
        }
        Ok(())
    }

    /// 2k for the problem's robot; an error when the problem has none.
    pub(super) fn workspace_state_dim(&self) -> Result<usize, String> {
        match self.robot {
            Some(robot) => Ok(2 * robot.workspace_dim()),
            None => Err("a workspace factor needs a problem made with Problem::for_robot".into()),
        }
    }
}

pub(super) fn check_vector(name: &str, v: &DVector<f64>, len: usize) -> Result<(), String> {
    if v.len() != len {
        return Err(format!("{name} has {} values, expected {len}", v.len()));
    }
    if v.iter().any(|x| x.is_nan()) {
        return Err(format!("{name} has a NaN"));
    }
    Ok(())
}

pub(super) fn check_square(name: &str, m: &DMatrix<f64>, d: usize) -> Result<(), String> {
    if m.nrows() != d || m.ncols() != d {
        return Err(format!(
            "{name} is {}x{}, expected {d}x{d}",
            m.nrows(),
            m.ncols()
        ));
    }
    if m.iter().any(|x| !x.is_finite()) {
        return Err(format!("{name} has a non-finite entry"));
    }
    Ok(())
}

pub(super) fn check_covariance(name: &str, m: &DMatrix<f64>, d: usize) -> Result<(), String> {
    check_square(name, m, d)?;
    if !crate::gp::is_symmetric_positive_definite(m) {
        return Err(format!("{name} must be symmetric positive definite"));
    }
    Ok(())
}

pub(super) fn check_sigma(sigma: f64) -> Result<(), String> {
    if !(sigma > 0.0 && sigma.is_finite()) {
        return Err(format!("sigma must be finite and > 0, got {sigma}"));
    }
    Ok(())
}
