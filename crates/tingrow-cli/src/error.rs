//! The CLI's error: a one-line message for people and the exit code. Library errors get the
//! file they are about added here; nothing below this module prints.

use std::fmt;
use std::path::Path;

/// Exit code of a failed run (bad input, unwritable output).
pub const EXIT_ERROR: u8 = 1;
/// Exit code of `check` when the mesh is not a Delaunay triangulation.
pub const EXIT_NOT_DELAUNAY: u8 = 3;
/// Exit code of an internal error (a bug in tingrow: a caught panic, or the core's
/// `internal` and `triangle-limit` errors, broken invariants that no input causes).
pub const EXIT_INTERNAL: u8 = 70;

/// A failure of a command.
#[derive(Debug)]
pub struct CliError {
    /// One line.
    pub message: String,
    /// Process exit code.
    pub code: u8,
}

impl CliError {
    /// An error with exit code 1.
    pub fn new(message: impl Into<String>) -> CliError {
        CliError {
            message: message.into(),
            code: EXIT_ERROR,
        }
    }

    /// A triangulation error about the points of `path` (exit code 70 for the core's broken
    /// invariants, 1 for everything else).
    pub fn core(path: &Path, err: tingrow::Error) -> CliError {
        CliError::core_at(path.display(), err)
    }

    /// A triangulation error about `what` (a file, or "paper-a on 5000 points").
    pub fn core_at(what: impl fmt::Display, err: tingrow::Error) -> CliError {
        let code = match err {
            tingrow::Error::Internal { .. } | tingrow::Error::TriangleLimit { .. } => EXIT_INTERNAL,
            _ => EXIT_ERROR,
        };
        CliError {
            message: format!("{what}: {err}"),
            code,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<tingrow_io::IoError> for CliError {
    fn from(e: tingrow_io::IoError) -> CliError {
        CliError::new(e.to_string())
    }
}

/// Result of a command: the exit code on success.
pub type CliResult = Result<u8, CliError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bugs_exit_70_and_other_core_errors_exit_1() {
        let code = |e| CliError::core_at("x", e).code;
        assert_eq!(
            code(tingrow::Error::TriangleLimit { limit: 1 }),
            EXIT_INTERNAL
        );
        assert_eq!(code(tingrow::Error::Cancelled), EXIT_ERROR);
        assert_eq!(code(tingrow::Error::ThreadPool { threads: 2 }), EXIT_ERROR);
    }
}
