//! The library's errors as Python exceptions. The exception classes are defined in Python
//! (`clamp/errors.py`), where they can have two bases (`InvalidInputError` is also a
//! `ValueError`); this file picks the class by the kind of error and keeps the library's message,
//! with its causes, as the exception's text.

use clamp::Error;
use pyo3::prelude::*;

/// The `clamp.errors` class for a library error: the innermost error's kind decides, so that an
/// error wrapped in context ("building the field of scene.json: ...") keeps its class.
fn class_name(err: &Error) -> &'static str {
    match err {
        Error::Context { source, .. } => class_name(source),
        Error::Demonstration(_) => "DemonstrationError",
        Error::Skill(_) => "SkillError",
        Error::Robot(_) => "RobotError",
        Error::Scene(_) => "SceneError",
        Error::Problem(_) | Error::Factor(_) => "ProblemError",
        Error::Solver(_) => "SolverError",
        Error::Trajectory(_) | Error::Export(_) => "TrajectoryError",
        Error::Check(_) => "CheckError",
        Error::Evaluation(_) => "EvaluationError",
        Error::Plot(_) | Error::Animation(_) => "PlotError",
        Error::Io { .. } => "FileError",
        Error::Invalid(_) => "InvalidInputError",
        _ => "ClampError",
    }
}

/// Raises `class` of `clamp.errors` with `message`; a `RuntimeError` if the package's Python
/// half cannot be imported (the native module imported on its own).
fn raise(class: &str, message: String) -> PyErr {
    Python::attach(|py| {
        match py
            .import("clamp.errors")
            .and_then(|module| module.getattr(class))
        {
            Ok(class) => PyErr::from_type(class.cast_into().expect("an exception class"), message),
            Err(_) => pyo3::exceptions::PyRuntimeError::new_err(message),
        }
    })
}

/// A library error as the matching exception, its message the whole chain on one line.
pub fn to_py(err: impl Into<Error>) -> PyErr {
    let err = err.into();
    raise(class_name(&err), clamp::error::one_line(&err))
}

/// An argument the binding itself refuses (a wrong shape, an unknown name): `InvalidInputError`,
/// which is also a `ValueError`.
pub fn invalid(message: impl Into<String>) -> PyErr {
    raise("InvalidInputError", message.into())
}

/// `Result::map_err(to_py)` in one word.
pub trait OrRaise<T> {
    /// The error, if any, as the matching Python exception.
    fn or_raise(self) -> PyResult<T>;
}

impl<T, E: Into<Error>> OrRaise<T> for Result<T, E> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
