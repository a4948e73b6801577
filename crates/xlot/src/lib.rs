//! Interpretation of the pressure record of an (extended) leak-off test, XLOT: the leak-off
//! point (LOP), formation breakdown pressure (FBP), fracture propagation pressure (FPP),
//! instantaneous shut-in pressure (ISIP), fracture closure pressure (FCP) by the
//! square-root-of-time and the G-function methods, and the reopening pressure (Pr) of the
//! cycle after breakdown, with the stress estimates that follow from them (DESIGN section 3).
//!
//! This crate depends on nothing of blockfrac's solver, so that it interprets a simulated
//! record and a measured field record in the same way: [`read_csv`] reads a CSV of time,
//! pressure and rate in the units of the file, [`interpret`] returns the [`Picks`].
//!
//! # Units and signs
//! SI throughout: time in s, pressure in Pa, rate in m3/s. **Pressures are absolute and
//! compression-positive** (a positive number is a compressive magnitude, as a gauge reads
//! it); stresses estimated from them are compression-positive magnitudes too. Rates are
//! positive for injection into the well.
//!
//! # Confidence
//! Every [`Pick`] carries a [`Confidence`], `clear` or `weak`, and a `reason` in words with
//! the numbers measured. A pick at a departure from a fitted line (LOP, Pr, both closures)
//! is `clear` when at least [`CLEAR_SAMPLES`] (20) samples after it lie beyond
//! [`CLEAR_SIGMA`] (6) noise standard deviations from the line, the noise being the
//! residual standard deviation of the line's fit (floored at `min_tolerance` of the range
//! searched); `weak` when the departure is detected but smaller or shorter. A peak (per
//! cycle, FBP) is graded the same way by the fall of the pressure after it; an ISIP is
//! `weak` when its extrapolation overshoots the pressure at shut-in by more than
//! `noise_factor` sigma (the pick is then capped) or its window is short; an FPP is `weak`
//! when its window still drifts by more than `noise_factor` sigma. A closure the decline
//! does not reach before its shut-in or the record ends is [`Closure::NotReached`]: no
//! pressure, the lowest pressure of that shut-in as an upper bound, confidence
//! `not reached` ([`confidence`] has the rule in full).
//!
//! # Oddities
//! [`Picks::oddities`] reports, rather than hides, what the picks do not expect
//! ([`OddityKind`]): a cycle's peak after its shut-in (the pressure still rising with the
//! pump stopped), a pressure that rises during a shut-in by more than the noise, a record
//! without any shut-in, and a time step longer than [`GAP_FACTOR`] (10) times the median.
//! Time that does not increase strictly is an error naming the sample
//! ([`XlotError::TimeNotIncreasing`]).
//!
//! # Plots
//! [`CycleSummary::diagnostics`] holds, per shut-in, the data of the square-root-of-time and
//! G-function plots with the fitted lines and departure points of the closure picks
//! ([`diagnostics`]); it is not written to JSON.
//!
//! # Errors
//! Every fallible function returns [`XlotError`], which names the file, line or sample and
//! the column at fault. A record that lacks a feature (no second cycle, no shut-in) is not
//! an error: the pick is `None`; a closure not reached within its shut-in is a bound.
#![warn(missing_docs)]

pub mod confidence;
mod csv_io;
mod cycles;
pub mod diagnostics;
mod fit;
pub mod gfunction;
mod interpret;
pub mod oddities;
mod record;
pub mod units;

pub use confidence::{Confidence, CLEAR_SAMPLES, CLEAR_SIGMA};
pub use csv_io::{parse_csv, parse_csv_with_units, read_csv, read_csv_with_units, CsvUnits};
pub use cycles::{detect_cycles, Cycle};
pub use diagnostics::{FittedLine, GFunctionPlot, GPoint, ShutInDiagnostics, SqrtTimePlot};
pub use gfunction::{g_function, GBound};
pub use interpret::{
    interpret, Closure, ClosureBound, CycleSummary, Estimate, Options, Pick, Picks,
};
pub use oddities::{Oddity, OddityKind, GAP_FACTOR};
pub use record::{Record, MIN_SAMPLES};

use std::fmt;
use std::path::PathBuf;

/// Where in the input a fault is: a sample of a [`Record`] (0-based index) or a line of a
/// CSV file (1-based, the header is line 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// Index of a sample in the record's vectors, 0-based.
    Sample(usize),
    /// Line of the CSV text, 1-based (the header is line 1).
    Line(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Sample(i) => write!(f, "sample {i}"),
            Location::Line(l) => write!(f, "line {l}"),
        }
    }
}

/// Which column a fault is in: a vector of a [`Record`], or a column of a CSV file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Column {
    /// The `time`, `pressure` or `rate` vector of a [`Record`].
    Record(&'static str),
    /// A column of a CSV file.
    Csv {
        /// Position in the header, 1-based.
        position: usize,
        /// The header cell as written (trimmed), e.g. `pressure [psi]`.
        header: String,
    },
}

impl fmt::Display for Column {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Column::Record(name) => write!(f, "column `{name}`"),
            Column::Csv { position, header } => write!(f, "column {position} ({header})"),
        }
    }
}

/// Why a record could not be read or interpreted.
#[derive(Debug, thiserror::Error)]
pub enum XlotError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The CSV text is malformed (a row with the wrong number of fields, bad UTF-8...).
    #[error("{at}: {message}")]
    Csv {
        /// Where.
        at: Location,
        /// What the CSV reader said.
        message: String,
    },
    /// A needed column is absent from the header.
    #[error("no `{column}` column in the header (found: {found}); expected columns time, pressure and rate (or injectionRate), in any order")]
    MissingColumn {
        /// The column looked for.
        column: &'static str,
        /// The header's column names, comma-separated.
        found: String,
    },
    /// Two header columns map to the same quantity.
    #[error("two `{column}` columns in the header: `{first}` and `{second}`")]
    DuplicateColumn {
        /// The quantity.
        column: &'static str,
        /// The first header name.
        first: String,
        /// The second header name.
        second: String,
    },
    /// A column has no unit in the header and none was given.
    #[error("column `{column}` needs a unit: write it in the header as `{column} [{example}]` or `{column} ({example})`, or pass it (--{column}-unit {example})")]
    MissingUnit {
        /// The column.
        column: &'static str,
        /// An example unit for the message.
        example: &'static str,
    },
    /// A unit string is not in the crate's table.
    #[error("column `{column}`: unknown unit `{unit}` (known: {known})")]
    UnknownUnit {
        /// The column.
        column: &'static str,
        /// The unit given.
        unit: String,
        /// The units known for that column.
        known: String,
    },
    /// The header and the caller give different units for a column.
    #[error("column `{column}`: the header says `{header}` but `{given}` was given")]
    UnitConflict {
        /// The column.
        column: &'static str,
        /// The unit in the header.
        header: String,
        /// The unit given by the caller.
        given: String,
    },
    /// A field is not a number.
    #[error("{at}, {column}: `{text}` is not a number")]
    BadNumber {
        /// Where.
        at: Location,
        /// The column.
        column: Column,
        /// The text of the field.
        text: String,
    },
    /// A time field is neither a number nor an ISO 8601 timestamp.
    #[error("{at}, {column}: `{text}` is neither a number nor an ISO 8601 timestamp")]
    BadTime {
        /// Where.
        at: Location,
        /// The column.
        column: Column,
        /// The text of the field.
        text: String,
    },
    /// The time column mixes numbers and ISO 8601 timestamps.
    #[error("{at}, {column}: `{text}` is {kind}, but the first sample's time (line {first_line}) is {first}; the time column must be all numbers or all ISO 8601 timestamps")]
    MixedTime {
        /// Where.
        at: Location,
        /// The column.
        column: Column,
        /// The text of the field.
        text: String,
        /// What the field is: `a number` or `an ISO 8601 timestamp`.
        kind: &'static str,
        /// What the first sample's time is, the other of the two.
        first: &'static str,
        /// The line of the first sample, 1-based.
        first_line: u64,
    },
    /// A value is NaN or infinite.
    #[error("{at}, {column}: value {value} is not finite")]
    NotFinite {
        /// Where.
        at: Location,
        /// The column.
        column: Column,
        /// The value.
        value: f64,
    },
    /// Time does not increase strictly from one sample to the next.
    #[error("{at}, {column}: non-monotonic time, {time} s is not after the previous sample's {previous} s (time must increase strictly)")]
    TimeNotIncreasing {
        /// Where.
        at: Location,
        /// The column.
        column: Column,
        /// The time of this sample, s.
        time: f64,
        /// The time of the previous sample, s.
        previous: f64,
    },
    /// The time, pressure and rate vectors differ in length.
    #[error(
        "the record's vectors differ in length: time {time}, pressure {pressure}, rate {rate}"
    )]
    LengthMismatch {
        /// Length of `time`.
        time: usize,
        /// Length of `pressure`.
        pressure: usize,
        /// Length of `rate`.
        rate: usize,
    },
    /// Too few samples to interpret.
    #[error("the record has {n} samples; at least {min} are needed")]
    TooFewSamples {
        /// Number of samples.
        n: usize,
        /// Minimum.
        min: usize,
    },
    /// The rate never exceeds the injection threshold: no cycle to interpret.
    #[error("no injection cycle: the rate is never above {threshold} m3/s (the rate column is zero or negative throughout?)")]
    NoInjection {
        /// The threshold, m3/s.
        threshold: f64,
    },
    /// An option is out of its domain.
    #[error("invalid option `{name}` = {value}: {reason}")]
    InvalidOption {
        /// The option's field name in [`Options`].
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        reason: &'static str,
    },
}
