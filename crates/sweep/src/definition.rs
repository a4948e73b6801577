//! A sweep as data: its base case, design and parameters, and the values a parameter
//! takes. The sweep file is read into these by [`crate::spec`]; the cases are made from
//! them by [`crate::generate()`].

use std::path::PathBuf;

use blockfrac_case::units::Dimension;
use toml::{Table, Value};

use crate::error::Problem;
use crate::keypath::KeyPath;

/// How the cases are chosen from the parameters' values.
#[derive(Clone, Debug, PartialEq)]
pub enum Design {
    /// The base case, then each parameter alone at each of its values other than the
    /// base value, the others at the base (a tornado chart shows the swings).
    OneAtATime,
    /// Every combination of the parameters' values (the last parameter varies fastest).
    FullFactorial,
    /// `samples` cases, each parameter's range cut into `samples` equal strata, one
    /// sample in each, the strata paired at random (seeded: the same seed gives the same
    /// cases).
    LatinHypercube {
        /// Number of cases.
        samples: usize,
        /// Seed of the pseudo-random pairing and positions.
        seed: u64,
    },
}

impl Design {
    /// The name used in the sweep file.
    pub fn name(&self) -> &'static str {
        match self {
            Design::OneAtATime => "one-at-a-time",
            Design::FullFactorial => "full-factorial",
            Design::LatinHypercube { .. } => "latin-hypercube",
        }
    }
}

/// A value of a case key: what is written into the case, and its SI value.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseValue {
    /// The TOML value written into the generated case.
    pub toml: Value,
    /// The value in SI units.
    pub si: f64,
    /// Computed (a range, a follower) rather than written in the sweep file.
    pub computed: bool,
}

/// How a value is written when it is computed (a range, a followed key): in SI with the
/// dimension's base units, so that the case parser checks the dimension (a bare number
/// would pass as SI for any key).
pub fn write_si(si: f64, dim: Option<Dimension>) -> Value {
    match dim {
        Some(d) if d != Dimension::DIMENSIONLESS => Value::String(format!("{si:?} {d}")),
        _ => Value::Float(si),
    }
}

/// A parameter's values.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// The values as listed.
    List(Vec<CaseValue>),
    /// A range from `from` to `to` (SI), in `count` values (required by the designs but
    /// the Latin hypercube, which samples it continuously), evenly spaced (`log`: in
    /// the logarithm).
    Range {
        /// First end, SI.
        from: f64,
        /// Second end, SI.
        to: f64,
        /// Number of values, at least 2 (ends included).
        count: Option<usize>,
        /// Evenly spaced in the logarithm (both ends positive).
        log: bool,
    },
}

/// A key that follows a parameter in proportion.
#[derive(Clone, Debug, PartialEq)]
pub struct Follower {
    /// The case key.
    pub key: KeyPath,
    /// The exponent of the parameter's ratio to its base value.
    pub power: f64,
}

/// One swept parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Index in the sweep file (`parameter[i]`).
    pub index: usize,
    /// The case key.
    pub key: KeyPath,
    /// Its values.
    pub values: Values,
    /// The base value, SI (from `base` or the base case), if known.
    pub base: Option<f64>,
    /// The dimension of the values, when a unit gives it.
    pub dim: Option<Dimension>,
    /// Keys that follow it.
    pub followers: Vec<Follower>,
}

impl Parameter {
    /// The key of this parameter in the sweep file, for messages (`parameter[2]`).
    pub fn sweep_key(&self) -> String {
        format!("parameter[{}]", self.index)
    }

    /// The listed (or ranged, with a count) values, SI, with what is written for each.
    pub fn levels(&self) -> Vec<CaseValue> {
        match &self.values {
            Values::List(v) => v.clone(),
            Values::Range {
                from,
                to,
                count,
                log,
            } => {
                let n = count.unwrap_or(2);
                (0..n)
                    .map(|i| {
                        let t = i as f64 / (n - 1) as f64;
                        let si = interpolate(*from, *to, t, *log);
                        CaseValue {
                            toml: write_si(si, self.dim),
                            si,
                            computed: true,
                        }
                    })
                    .collect()
            }
        }
    }

    /// The value at fraction `t` in [0, 1] of a range (ends exact).
    pub fn at(&self, t: f64) -> Option<CaseValue> {
        match &self.values {
            Values::Range { from, to, log, .. } => {
                let si = interpolate(*from, *to, t, *log);
                Some(CaseValue {
                    toml: write_si(si, self.dim),
                    si,
                    computed: true,
                })
            }
            Values::List(_) => None,
        }
    }
}

/// `from + t (to - from)`, or its logarithmic form; the ends exactly.
fn interpolate(from: f64, to: f64, t: f64, log: bool) -> f64 {
    if t <= 0.0 {
        from
    } else if t >= 1.0 {
        to
    } else if log {
        (from.ln() + t * (to.ln() - from.ln())).exp()
    } else {
        from + t * (to - from)
    }
}

/// The base case: its TOML tree (after `[set]`) and where relative paths start.
#[derive(Clone, Debug)]
pub struct BaseCase {
    /// The tree, `[set]` applied, `mesh.file` made absolute.
    pub table: Table,
    /// Folder its relative paths start from.
    pub dir: PathBuf,
    /// Its name in messages.
    pub origin: String,
}

/// A sweep: the base case, the design and the parameters.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file's name, for messages.
    pub origin: String,
    /// Title (default: the file name).
    pub title: String,
    /// The base case.
    pub base: BaseCase,
    /// The base case's file as the sweep file names it (`None`: inline).
    pub base_file: Option<String>,
    /// The design.
    pub design: Design,
    /// Fixed edits of the base case (`[set]`), as key path and value.
    pub set: Vec<(KeyPath, Value)>,
    /// The swept parameters, in the order of the file.
    pub parameters: Vec<Parameter>,
}

/// Collects problems with their sweep-file keys.
pub(crate) struct Problems(pub Vec<Problem>);

impl Problems {
    pub(crate) fn push(&mut self, key: impl Into<String>, reason: impl Into<String>) {
        self.0.push(Problem {
            key: key.into(),
            reason: reason.into(),
        });
    }
}
