//! blockfrac sensitivity studies: the sweep file, its designs, the generated cases and
//! the aggregation of their results.
//!
//! A sweep is a base case plus parameters named by their key path in the case file
//! (`stress.sigma_H`, `schedule.rate`, `fluid.viscosity`), each a list of values or a
//! range ([`spec`]). A design (one-at-a-time around the base, full factorial, Latin
//! hypercube with a seed) picks the cases; [`generate`](mod@generate) writes each as a case file by
//! editing the base case's TOML tree and validates every one with `blockfrac_case`
//! before anything runs. Running the cases is the command line's job (`blockfrac
//! sweep`); [`results`] reads each run folder back into a row of `results.csv`, and
//! [`report`] writes `report.md` and the plots.
//!
//! Units: values are what the case file takes (bare SI numbers or strings with units,
//! read by `blockfrac_case::units`); everything inside is SI.
#![warn(missing_docs)]

mod definition;
mod error;
pub mod generate;
pub mod keypath;
mod prepare;
pub mod report;
pub mod results;
pub mod spec;

pub use error::{Problem, SweepError};
pub use generate::{generate, same_case, GeneratedCase};
pub use results::{results_csv, timing_csv, CaseResult, OUTPUTS};
pub use spec::{load, parse_str, Design, Parameter, Sweep, Values};
