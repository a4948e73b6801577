//! Errors of reading a case file: every problem found, each naming its key.

use std::fmt;

/// One problem in a case file: where, which key, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// 1-based line of the offending text, if known.
    pub line: Option<usize>,
    /// 1-based column (in characters) of the offending text, if known.
    pub column: Option<usize>,
    /// The key path, e.g. `schedule[2].duration` or `rock.poisson_ratio` (array indices
    /// count from 0); `syntax` for a TOML syntax error.
    pub key: String,
    /// What is wrong, in words, with what is expected.
    pub reason: String,
}

impl Problem {
    /// Format as `<origin>:<line>:<col>: <key>: <reason>` (the position left out when
    /// unknown).
    pub fn display_with<'a>(&'a self, origin: &'a str) -> impl fmt::Display + 'a {
        struct D<'a>(&'a Problem, &'a str);
        impl fmt::Display for D<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let p = self.0;
                write!(f, "{}:", self.1)?;
                if let Some(l) = p.line {
                    write!(f, "{l}:")?;
                    if let Some(c) = p.column {
                        write!(f, "{c}:")?;
                    }
                }
                write!(f, " {}: {}", p.key, p.reason)
            }
        }
        D(self, origin)
    }
}

/// Why a case could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The case file could not be read at all.
    #[error("{origin}: cannot read the case file: {source}")]
    Read {
        /// The file name as given.
        origin: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The case file was read but has problems: one line per problem, in the form
    /// `<origin>:<line>:<col>: <key.path>: <reason>`.
    #[error("{}", render(origin, problems))]
    Invalid {
        /// The file name (or other origin) the text came from.
        origin: String,
        /// Every problem found, in the order of the text (at least one).
        problems: Vec<Problem>,
    },
}

impl CaseError {
    /// The problems found (empty for a read error).
    pub fn problems(&self) -> &[Problem] {
        match self {
            CaseError::Read { .. } => &[],
            CaseError::Invalid { problems, .. } => problems,
        }
    }
}

fn render(origin: &str, problems: &[Problem]) -> String {
    let lines: Vec<String> = problems
        .iter()
        .map(|p| p.display_with(origin).to_string())
        .collect();
    lines.join("\n")
}
