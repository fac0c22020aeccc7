//! The crate's one error type. Each module keeps the error that names what went wrong in its own
//! terms ([`crate::scene::SceneError`], [`crate::robot::RobotError`], …); every one of them
//! converts into [`Error`], so that the pipeline functions ([`crate::reproduce`],
//! [`crate::batch`], [`crate::demo`]) and a user's `?` need one type only.
//!
//! [`Error::Context`] says what was being done when a deeper error happened ("building the field
//! of scene.json"); its `source` is the deeper error, so a caller walking
//! [`std::error::Error::source`] reads the whole story, outer to inner.

use std::path::PathBuf;

/// Anything the library can fail with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading, aligning or resampling demonstrations.
    #[error(transparent)]
    Demonstration(#[from] crate::demonstration::DemonstrationError),
    /// Learning, loading or saving a skill.
    #[error(transparent)]
    Skill(#[from] crate::skill::SkillError),
    /// A robot model: its file, its kinematics, its inverse kinematics.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    /// Obstacles: scene files, datasets, fields.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// A problem's settings or factors.
    #[error(transparent)]
    Problem(#[from] crate::problem::ProblemError),
    /// A factor that cannot be evaluated.
    #[error(transparent)]
    Factor(#[from] crate::factors::FactorError),
    /// An optimiser that could not run.
    #[error(transparent)]
    Solver(#[from] crate::solver::SolverError),
    /// A trajectory file or a trajectory that does not fit its problem.
    #[error(transparent)]
    Trajectory(#[from] crate::trajectory::TrajectoryError),
    /// Retiming or sampling a trajectory for a controller.
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// The pre-execution check.
    #[error(transparent)]
    Check(#[from] crate::check::CheckError),
    /// Leave-one-out evaluation.
    #[error(transparent)]
    Evaluation(#[from] crate::evaluation::EvaluationError),
    /// A figure.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// An animation or a viewer of a motion.
    #[error(transparent)]
    Animation(#[from] crate::animation::AnimationError),
    /// A file could not be read or written.
    #[error("{what} {}: {source}", path.display())]
    Io {
        /// What the file is ("cannot write the report to", "cannot read the scenarios file").
        what: String,
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A value a caller passed is unusable; the message names it and says what is expected.
    #[error("{0}")]
    Invalid(String),
    /// What was being done when `source` happened.
    #[error("{context}")]
    Context {
        /// What was being done, in a few words.
        context: String,
        /// What went wrong while doing it.
        #[source]
        source: Box<Error>,
    },
}

/// The library's `Result`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::Invalid`] with this message.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }

    /// An [`Error::Io`]: `what` the file was for, the file, and the I/O error.
    pub fn io(what: impl Into<String>, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            what: what.into(),
            path: path.into(),
            source,
        }
    }

    /// This error as the cause of `context`.
    pub fn context(self, context: impl Into<String>) -> Self {
        Error::Context {
            context: context.into(),
            source: Box::new(self),
        }
    }
}

/// Adds what was being done to the error of a `Result` (like `anyhow::Context`, for
/// [`Error`]).
pub trait ResultExt<T> {
    /// Wraps the error in [`Error::Context`] with the text `f` returns (called only on error).
    fn with_context<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T>;
}

impl<T, E: Into<Error>> ResultExt<T> for std::result::Result<T, E> {
    fn with_context<C: Into<String>>(self, f: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| e.into().context(f()))
    }
}

/// An error and its causes on one line, "outer: cause: root cause"; a cause whose text the
/// line already holds is not repeated.
pub fn one_line(err: &(dyn std::error::Error + 'static)) -> String {
    let mut line = err.to_string();
    let mut cause = err.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
        cause = c.source();
    }
    line
}
