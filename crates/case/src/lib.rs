//! The blockfrac case file: schema, units, validation with clear errors.
//!
//! A case file is TOML. Physical values are bare numbers (SI) or strings with units
//! (`"30 MPa"`, `"0.5 L/s"`, `"10 um"`, see [`units`]), converted to SI once, here.
//! [`load`] / [`parse_str`] read and validate a case, collecting every problem they can
//! find; [`CaseError`] prints one line per problem as
//! `<origin>:<line>:<col>: <key.path>: <reason>`.
//!
//! Signs: in the case file and in [`Case`], in-situ stresses, strengths and pressures are
//! positive compressive magnitudes; [`Case::stress_tensor`] gives the code convention
//! (tension-positive). See [`schema`] for frames.
#![warn(missing_docs)]

mod error;
mod parse;
pub mod schema;
pub mod units;

pub use error::{CaseError, Problem};
pub use parse::{load, parse_str};
pub use schema::*;

/// Every key a case file accepts, as a dotted path, in the order of the case-file
/// reference: `title`, then each table's keys as `table.key` (`geometry.size`,
/// `solver.tolerance`), the keys of a `[[schedule]]` stage as `schedule.key`
/// (`schedule.rate`) and those of a nested table as `a.b.key` (`boundary.zmin.flow`).
/// Tables themselves are not listed, only their keys.
///
/// These are the lists the parser accepts keys from (any other key is refused as
/// unknown), so the two cannot drift apart. Keys that are refused with a reason (such as
/// a removed one) are not listed.
pub fn schema_keys() -> Vec<&'static str> {
    parse::keys::dotted_paths()
        .iter()
        .map(String::as_str)
        .collect()
}

/// The reference case (DESIGN section 5: the paper's XLOT model), as shipped in
/// `examples/paper_xlot.toml`.
pub const REFERENCE_CASE_TOML: &str = include_str!("../../../examples/paper_xlot.toml");

/// The reference case, parsed. Its mesh is the built-in generator, so no file is read.
pub fn reference() -> Case {
    match parse_str(
        REFERENCE_CASE_TOML,
        "examples/paper_xlot.toml",
        std::path::Path::new("."),
    ) {
        Ok(c) => c,
        // The embedded text is fixed at compile time and checked by a unit test.
        Err(e) => panic!("the embedded reference case is invalid:\n{e}"),
    }
}

#[cfg(test)]
mod tests;
