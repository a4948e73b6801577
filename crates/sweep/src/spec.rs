//! The sweep file: schema and validation.
//!
//! ```toml
//! title = "breakdown pressure against sigma_H"   # optional
//! base = "base.toml"         # the base case, relative to this file; or an inline [base_case]
//! design = "one-at-a-time"   # or "full-factorial", "latin-hypercube"
//! samples = 8                # latin-hypercube only: the number of cases
//! seed = 1                   # latin-hypercube only
//!
//! [set]                      # optional: fixed edits of the base case, by key path
//! "schedule[0].duration" = "4.6 s"
//!
//! [[parameter]]
//! key = "stress.sigma_H"
//! values = ["36 MPa", "44 MPa"]
//! # or range = { from = "36 MPa", to = "44 MPa", count = 3, scale = "linear" }  ("log")
//! # base = "40 MPa"          # the base value, when the base case does not give the key
//! # scale_with = ["joints.tensile_strength", { key = "schedule[0].duration", power = -1 }]
//! ```
//!
//! Values are what the case file takes: bare numbers in SI or strings with units, read by
//! `blockfrac_case::units`. `scale_with` names case keys that follow the parameter in
//! proportion: each is set to its base value times `(value / base value)^power` (power
//! 1 by default). That is how a sweep of the rock's tensile strength also moves the
//! calibrated joint strength (the tension test scales linearly with it), or how a rate
//! sweep keeps the injected volume (`schedule[0].duration` with power -1).

use std::path::{Path, PathBuf};

use blockfrac_case::units::{parse_quantity, Dimension};
use toml::{Table, Value};

use crate::error::{Problem, SweepError};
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

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// A quantity as the case file writes it: SI value and the dimension if a unit is given.
fn quantity(v: &Value) -> Result<(f64, Option<Dimension>), String> {
    match v {
        Value::Integer(i) => Ok((*i as f64, None)),
        Value::Float(f) if f.is_finite() => Ok((*f, None)),
        Value::Float(_) => Err("must be a finite number".into()),
        Value::String(s) => {
            let q = parse_quantity(s).map_err(|e| e.to_string())?;
            let unitless = s
                .trim()
                .trim_start_matches(|c: char| {
                    c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | '_' | 'e' | 'E')
                })
                .trim()
                .is_empty();
            Ok((q.value, (!unitless).then_some(q.dim)))
        }
        other => Err(format!(
            "expected a number or a string with a unit such as \"30 MPa\", found {}",
            kind(other)
        )),
    }
}

/// The keys a table may have; report the others.
fn unknown_keys(p: &mut Problems, t: &Table, at: &str, known: &[&str]) {
    for k in t.keys() {
        if !known.contains(&k.as_str()) {
            let key = if at.is_empty() {
                k.clone()
            } else {
                format!("{at}.{k}")
            };
            p.push(
                key,
                format!("unknown key (known keys: {})", known.join(", ")),
            );
        }
    }
}

/// Read and validate a sweep file (the cases are generated by [`crate::generate`]).
pub fn load(path: &Path) -> Result<Sweep, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
        path: path.display().to_string(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    parse_str(&text, &path.display().to_string(), &dir)
}

/// Parse and validate a sweep from its text; `dir` is the folder relative paths start
/// from.
pub fn parse_str(text: &str, origin: &str, dir: &Path) -> Result<Sweep, SweepError> {
    let invalid = |problems: Vec<Problem>| SweepError::Invalid {
        origin: origin.to_string(),
        problems,
    };
    let top: Table = text.parse().map_err(|e: toml::de::Error| {
        invalid(vec![Problem {
            key: "syntax".into(),
            reason: e.message().trim().replace('\n', " "),
        }])
    })?;
    let mut p = Problems(Vec::new());
    unknown_keys(
        &mut p,
        &top,
        "",
        &[
            "title",
            "base",
            "base_case",
            "design",
            "samples",
            "seed",
            "set",
            "parameter",
        ],
    );
    let title = match top.get("title") {
        None => Path::new(origin)
            .file_stem()
            .map_or(origin.to_string(), |s| s.to_string_lossy().into_owned()),
        Some(Value::String(s)) => s.clone(),
        Some(v) => {
            p.push("title", format!("expected a string, found {}", kind(v)));
            String::new()
        }
    };
    let base = base_case(&mut p, &top, origin, dir)?;
    let design = design(&mut p, &top);
    let set = set_edits(&mut p, &top);
    let mut parameters = Vec::new();
    match top.get("parameter") {
        None => p.push(
            "parameter",
            "missing: a sweep needs at least one [[parameter]] (key and values or range)",
        ),
        Some(Value::Array(a)) if a.is_empty() => p.push(
            "parameter",
            "empty: a sweep needs at least one [[parameter]]",
        ),
        Some(Value::Array(a)) => {
            for (i, v) in a.iter().enumerate() {
                match v {
                    Value::Table(t) => {
                        if let Some(par) = parameter(&mut p, i, t) {
                            parameters.push(par);
                        }
                    }
                    other => p.push(
                        format!("parameter[{i}]"),
                        format!("expected a table, found {}", kind(other)),
                    ),
                }
            }
        }
        Some(v) => p.push(
            "parameter",
            format!(
                "expected an array of tables [[parameter]], found {}",
                kind(v)
            ),
        ),
    }
    for (i, a) in parameters.iter().enumerate() {
        if parameters[..i].iter().any(|b| b.key == a.key) {
            p.push(
                format!("{}.key", a.sweep_key()),
                format!("'{}' is swept twice", a.key),
            );
        }
    }
    let mut sweep = Sweep {
        origin: origin.to_string(),
        title,
        base: BaseCase {
            table: base.0,
            dir: base.1,
            origin: base.2,
        },
        design: design.unwrap_or(Design::OneAtATime),
        base_file: match top.get("base") {
            Some(Value::String(f)) => Some(f.clone()),
            _ => None,
        },
        set,
        parameters,
    };
    if p.0.is_empty() {
        crate::generate::prepare(&mut sweep, &mut p);
    }
    // A Latin hypercube samples a range without a count continuously.
    if !matches!(sweep.design, Design::LatinHypercube { .. }) {
        for par in &sweep.parameters {
            if let Values::Range { count: None, .. } = par.values {
                p.push(
                    format!("{}.range.count", par.sweep_key()),
                    format!(
                        "missing: a {} design needs the number of values of a range (count, at least 2)",
                        sweep.design.name()
                    ),
                );
            }
        }
    }
    // (Only once everything else is right: a base value is looked up in a valid base.)
    if sweep.design == Design::OneAtATime && p.0.is_empty() {
        for par in &sweep.parameters {
            if par.base.is_none() {
                p.push(
                    format!("{}.base", par.sweep_key()),
                    format!(
                        "the base case does not give '{}': a one-at-a-time design needs its base value (give base = ...)",
                        par.key
                    ),
                );
            }
        }
    }
    if p.0.is_empty() {
        Ok(sweep)
    } else {
        Err(invalid(p.0))
    }
}

/// The base case's tree, folder and name.
fn base_case(
    p: &mut Problems,
    top: &Table,
    origin: &str,
    dir: &Path,
) -> Result<(Table, PathBuf, String), SweepError> {
    match (top.get("base"), top.get("base_case")) {
        (Some(_), Some(_)) => {
            p.push(
                "base",
                "give either base (a case file) or [base_case] (inline), not both",
            );
            Ok((Table::new(), dir.to_path_buf(), origin.to_string()))
        }
        (Some(Value::String(file)), None) => {
            let path = dir.join(file);
            let text = std::fs::read_to_string(&path).map_err(|source| SweepError::Read {
                path: path.display().to_string(),
                source,
            })?;
            let table: Table = text
                .parse()
                .map_err(|e: toml::de::Error| SweepError::Base {
                    origin: origin.to_string(),
                    message: format!(
                        "{}: {}",
                        path.display(),
                        e.message().trim().replace('\n', " ")
                    ),
                })?;
            let case_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
            Ok((table, case_dir, path.display().to_string()))
        }
        (Some(v), None) => {
            p.push(
                "base",
                format!("expected the case file's path, found {}", kind(v)),
            );
            Ok((Table::new(), dir.to_path_buf(), origin.to_string()))
        }
        (None, Some(Value::Table(t))) => Ok((
            t.clone(),
            dir.to_path_buf(),
            format!("{origin} [base_case]"),
        )),
        (None, Some(v)) => {
            p.push(
                "base_case",
                format!("expected a table (the inline case), found {}", kind(v)),
            );
            Ok((Table::new(), dir.to_path_buf(), origin.to_string()))
        }
        (None, None) => {
            p.push(
                "base",
                "missing: the base case, as base = \"case.toml\" or an inline [base_case]",
            );
            Ok((Table::new(), dir.to_path_buf(), origin.to_string()))
        }
    }
}

fn design(p: &mut Problems, top: &Table) -> Option<Design> {
    let name = match top.get("design") {
        None => "one-at-a-time",
        Some(Value::String(s)) => s.as_str(),
        Some(v) => {
            p.push("design", format!("expected a string, found {}", kind(v)));
            return None;
        }
    };
    let int = |p: &mut Problems, key: &str, min: i64| -> Option<i64> {
        match top.get(key) {
            Some(Value::Integer(n)) if *n >= min => Some(*n),
            Some(Value::Integer(n)) => {
                p.push(key, format!("must be at least {min}, found {n}"));
                None
            }
            Some(v) => {
                p.push(key, format!("expected an integer, found {}", kind(v)));
                None
            }
            None => None,
        }
    };
    match name {
        "one-at-a-time" | "full-factorial" => {
            for k in ["samples", "seed"] {
                if top.contains_key(k) {
                    p.push(k, format!("only a latin-hypercube design takes {k}"));
                }
            }
            Some(if name == "one-at-a-time" {
                Design::OneAtATime
            } else {
                Design::FullFactorial
            })
        }
        "latin-hypercube" => {
            let samples = int(p, "samples", 1);
            if !top.contains_key("samples") {
                p.push(
                    "samples",
                    "missing: a latin-hypercube design needs the number of cases",
                );
            }
            let seed = if top.contains_key("seed") {
                int(p, "seed", 0)
            } else {
                Some(1)
            };
            Some(Design::LatinHypercube {
                samples: usize::try_from(samples?).ok()?,
                seed: u64::try_from(seed?).ok()?,
            })
        }
        other => {
            p.push(
                "design",
                format!(
                    "unknown design \"{other}\", expected \"one-at-a-time\", \"full-factorial\" or \"latin-hypercube\""
                ),
            );
            None
        }
    }
}

/// `[set]`: nested tables are flattened into dotted key paths.
fn set_edits(p: &mut Problems, top: &Table) -> Vec<(KeyPath, Value)> {
    let mut out = Vec::new();
    match top.get("set") {
        None => {}
        Some(Value::Table(t)) => flatten(p, t, "", &mut out),
        Some(v) => p.push("set", format!("expected a table, found {}", kind(v))),
    }
    out
}

fn flatten(p: &mut Problems, t: &Table, prefix: &str, out: &mut Vec<(KeyPath, Value)>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(sub) => flatten(p, sub, &path, out),
            _ => match KeyPath::parse(&path) {
                Ok(kp) => out.push((kp, v.clone())),
                Err(e) => p.push(format!("set.{path}"), e),
            },
        }
    }
}

fn parameter(p: &mut Problems, i: usize, t: &Table) -> Option<Parameter> {
    let at = format!("parameter[{i}]");
    unknown_keys(p, t, &at, &["key", "values", "range", "base", "scale_with"]);
    let key = match t.get("key") {
        Some(Value::String(s)) => match KeyPath::parse(s) {
            Ok(k) => Some(k),
            Err(e) => {
                p.push(format!("{at}.key"), e);
                None
            }
        },
        Some(v) => {
            p.push(
                format!("{at}.key"),
                format!(
                    "expected a key path such as \"stress.sigma_H\", found {}",
                    kind(v)
                ),
            );
            None
        }
        None => {
            p.push(
                format!("{at}.key"),
                "missing: the case key to sweep, e.g. \"stress.sigma_H\"",
            );
            None
        }
    };
    let mut dims: Vec<(String, Dimension)> = Vec::new();
    let values = match (t.get("values"), t.get("range")) {
        (Some(_), Some(_)) => {
            p.push(&at, "give either values or range, not both");
            None
        }
        (None, None) => {
            p.push(
                format!("{at}.values"),
                "missing: a list of values, or a range = { from, to, count }",
            );
            None
        }
        (Some(Value::Array(a)), None) if a.is_empty() => {
            p.push(
                format!("{at}.values"),
                "empty list: a parameter needs at least one value",
            );
            None
        }
        (Some(Value::Array(a)), None) => {
            let mut list = Vec::new();
            for (j, v) in a.iter().enumerate() {
                match quantity(v) {
                    Ok((si, dim)) => {
                        if let Some(d) = dim {
                            dims.push((format!("{at}.values[{j}]"), d));
                        }
                        list.push(CaseValue {
                            toml: v.clone(),
                            si,
                            computed: false,
                        });
                    }
                    Err(e) => p.push(format!("{at}.values[{j}]"), e),
                }
            }
            for (j, v) in list.iter().enumerate() {
                if list[..j].iter().any(|w| w.si == v.si) {
                    p.push(
                        format!("{at}.values[{j}]"),
                        "repeats an earlier value".to_string(),
                    );
                }
            }
            (list.len() == a.len()).then_some(Values::List(list))
        }
        (Some(v), None) => {
            p.push(
                format!("{at}.values"),
                format!("expected an array of values, found {}", kind(v)),
            );
            None
        }
        (None, Some(Value::Table(r))) => range(p, &at, r, &mut dims),
        (None, Some(v)) => {
            p.push(
                format!("{at}.range"),
                format!(
                    "expected a table such as {{ from = \"30 MPa\", to = \"40 MPa\", count = 3 }}, found {}",
                    kind(v)
                ),
            );
            None
        }
    };
    let base = match t.get("base") {
        None => None,
        Some(v) => match quantity(v) {
            Ok((si, dim)) => {
                if let Some(d) = dim {
                    dims.push((format!("{at}.base"), d));
                }
                Some(si)
            }
            Err(e) => {
                p.push(format!("{at}.base"), e);
                None
            }
        },
    };
    let dim = dims.first().map(|(_, d)| *d);
    if let Some(d) = dim {
        for (k, other) in &dims[1..] {
            if *other != d {
                p.push(
                    k.clone(),
                    format!(
                        "wrong unit: {} where the other values are {}",
                        other.describe(),
                        d.describe()
                    ),
                );
            }
        }
    }
    let followers = followers(p, &at, t.get("scale_with"));
    Some(Parameter {
        index: i,
        key: key?,
        values: values?,
        base,
        dim,
        followers,
    })
}

fn range(
    p: &mut Problems,
    at: &str,
    r: &Table,
    dims: &mut Vec<(String, Dimension)>,
) -> Option<Values> {
    let at = format!("{at}.range");
    unknown_keys(p, r, &at, &["from", "to", "count", "scale"]);
    let mut end = |k: &str| -> Option<f64> {
        match r.get(k) {
            None => {
                p.push(format!("{at}.{k}"), "missing: a range has from and to");
                None
            }
            Some(v) => match quantity(v) {
                Ok((si, dim)) => {
                    if let Some(d) = dim {
                        dims.push((format!("{at}.{k}"), d));
                    }
                    Some(si)
                }
                Err(e) => {
                    p.push(format!("{at}.{k}"), e);
                    None
                }
            },
        }
    };
    let from = end("from");
    let to = end("to");
    let count = match r.get("count") {
        None => None,
        Some(Value::Integer(n)) if *n >= 2 => usize::try_from(*n).ok(),
        Some(Value::Integer(n)) => {
            p.push(
                format!("{at}.count"),
                format!("empty range: count must be at least 2 (the two ends), found {n}"),
            );
            return None;
        }
        Some(v) => {
            p.push(
                format!("{at}.count"),
                format!("expected an integer, found {}", kind(v)),
            );
            return None;
        }
    };
    let log = match r.get("scale") {
        None => false,
        Some(Value::String(s)) if s == "linear" => false,
        Some(Value::String(s)) if s == "log" => true,
        Some(v) => {
            p.push(
                format!("{at}.scale"),
                format!("expected \"linear\" or \"log\", found {v}"),
            );
            return None;
        }
    };
    let (from, to) = (from?, to?);
    if from == to {
        p.push(
            format!("{at}.to"),
            format!("empty range: from and to are equal ({from:?} in SI)"),
        );
        return None;
    }
    if log && (from <= 0.0 || to <= 0.0) {
        p.push(
            format!("{at}.scale"),
            "a log range needs both ends positive",
        );
        return None;
    }
    Some(Values::Range {
        from,
        to,
        count,
        log,
    })
}

fn followers(p: &mut Problems, at: &str, v: Option<&Value>) -> Vec<Follower> {
    let Some(v) = v else {
        return Vec::new();
    };
    let Value::Array(items) = v else {
        p.push(
            format!("{at}.scale_with"),
            format!("expected an array of key paths, found {}", kind(v)),
        );
        return Vec::new();
    };
    let mut out = Vec::new();
    for (j, item) in items.iter().enumerate() {
        let k = format!("{at}.scale_with[{j}]");
        let (key, power) = match item {
            Value::String(s) => (s.as_str(), 1.0),
            Value::Table(t) => {
                unknown_keys(p, t, &k, &["key", "power"]);
                let power = match t.get("power") {
                    None => 1.0,
                    Some(Value::Integer(n)) => *n as f64,
                    Some(Value::Float(f)) if f.is_finite() => *f,
                    Some(v) => {
                        p.push(
                            format!("{k}.power"),
                            format!("expected a number, found {}", kind(v)),
                        );
                        continue;
                    }
                };
                match t.get("key") {
                    Some(Value::String(s)) => (s.as_str(), power),
                    _ => {
                        p.push(format!("{k}.key"), "missing: the case key that follows");
                        continue;
                    }
                }
            }
            other => {
                p.push(
                    k,
                    format!(
                        "expected a key path or {{ key, power }}, found {}",
                        kind(other)
                    ),
                );
                continue;
            }
        };
        match KeyPath::parse(key) {
            Ok(kp) => out.push(Follower { key: kp, power }),
            Err(e) => p.push(k, e),
        }
    }
    out
}
