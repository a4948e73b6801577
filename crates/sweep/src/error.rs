//! Errors of reading a sweep file and generating its cases: each names the key.

use std::fmt;

/// One problem in a sweep file, or in a case it generates: which key, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// The key path in the sweep file (`parameter[1].range.count`, `design`), or in the
    /// case for a problem a generated case has (`stress.sigma_H`).
    pub key: String,
    /// What is wrong, with what is expected.
    pub reason: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.key, self.reason)
    }
}

/// Why a sweep could not be set up. Every variant is bad input (exit code 2) except
/// [`SweepError::Io`] on an output file.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The sweep file has problems: one line per problem, `<origin>: <key>: <reason>`.
    #[error("{}", render(origin, problems))]
    Invalid {
        /// The sweep file's name.
        origin: String,
        /// Every problem found (at least one).
        problems: Vec<Problem>,
    },
    /// The base case itself is not a valid case (the case parser's message).
    #[error("the base case of {origin} is not valid:\n{message}")]
    Base {
        /// The sweep file's name.
        origin: String,
        /// The case parser's message, one line per problem.
        message: String,
    },
    /// A generated case is not valid for a reason that is not one parameter's value
    /// (e.g. two values that contradict each other): the case parser's message.
    #[error("{origin}: {case} ({assignment}) is not a valid case:\n{message}")]
    Case {
        /// The sweep file's name.
        origin: String,
        /// The case's name, `case-007`.
        case: String,
        /// The parameter values of the case, `stress.sigma_H = 35 MPa, ...`.
        assignment: String,
        /// The case parser's message.
        message: String,
    },
    /// An output file could not be written (exit code 1).
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

impl SweepError {
    /// The problems of an invalid sweep file (empty for the other variants).
    pub fn problems(&self) -> &[Problem] {
        match self {
            SweepError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }

    /// Whether the error is bad input (exit code 2) rather than a failure to write.
    pub fn is_input(&self) -> bool {
        !matches!(self, SweepError::Io { .. })
    }
}

fn render(origin: &str, problems: &[Problem]) -> String {
    let lines: Vec<String> = problems.iter().map(|p| format!("{origin}: {p}")).collect();
    lines.join("\n")
}
