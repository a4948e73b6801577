//! Reading and validating a case file: a walk over the spanned TOML tree that collects
//! every problem it can, each with its key path and position.

use std::io::{BufRead, BufReader, Read};
use std::ops::Range;
use std::path::Path;

use toml::de::{DeArray, DeTable, DeValue};
use toml::Spanned;

use crate::error::{CaseError, Problem};
use crate::schema::*;
use crate::units::{parse_as, Dimension, UnitError};

type Val<'i> = Spanned<DeValue<'i>>;

/// Nesting deeper than this is refused before parsing (guards the recursive parser).
const MAX_NESTING: usize = 64;

/// The collector of problems.
struct Cx<'t> {
    text: &'t str,
    problems: Vec<(Option<usize>, Problem)>,
}

impl<'t> Cx<'t> {
    fn push(
        &mut self,
        span: Option<Range<usize>>,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) {
        let (line, column) = match &span {
            Some(s) => {
                let (l, c) = line_col(self.text, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        self.problems.push((
            span.map(|s| s.start),
            Problem {
                line,
                column,
                key: key.into(),
                reason: reason.into(),
            },
        ));
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut off = offset.min(text.len());
    while off > 0 && !text.is_char_boundary(off) {
        off -= 1;
    }
    let before = &text[..off];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let col = before[line_start..].chars().count() + 1;
    (line, col)
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A table being read: remembers which keys were asked for, to report the others.
struct Tbl<'a, 'i> {
    path: String,
    map: &'a DeTable<'i>,
    span: Option<Range<usize>>,
    asked: Vec<&'static str>,
}

impl<'a, 'i> Tbl<'a, 'i> {
    fn new(path: String, map: &'a DeTable<'i>, span: Option<Range<usize>>) -> Self {
        Tbl {
            path,
            map,
            span,
            asked: Vec::new(),
        }
    }

    fn key(&self, k: &str) -> String {
        join(&self.path, k)
    }

    fn get(&mut self, k: &'static str) -> Option<&'a Val<'i>> {
        if !self.asked.contains(&k) {
            self.asked.push(k);
        }
        self.map.get(k)
    }

    fn has(&mut self, k: &'static str) -> bool {
        self.get(k).is_some()
    }

    fn span_of(&self, k: &str) -> Option<Range<usize>> {
        self.map.get(k).map(|v| v.span())
    }

    fn missing(&self, cx: &mut Cx, k: &str, what: &str) {
        cx.push(
            self.span.clone(),
            self.key(k),
            format!("missing required key ({what})"),
        );
    }

    /// A required quantity.
    fn q(&mut self, cx: &mut Cx, k: &'static str, dim: Dimension) -> Option<f64> {
        match self.get(k) {
            Some(v) => quantity(cx, &self.key(k), v, dim),
            None => {
                self.missing(cx, k, &what(dim));
                None
            }
        }
    }

    /// An optional quantity (no error when absent).
    fn oq(&mut self, cx: &mut Cx, k: &'static str, dim: Dimension) -> Option<f64> {
        let v = self.get(k)?;
        quantity(cx, &self.key(k), v, dim)
    }

    fn obool(&mut self, cx: &mut Cx, k: &'static str) -> Option<bool> {
        let v = self.get(k)?;
        match v.get_ref() {
            DeValue::Boolean(b) => Some(*b),
            other => {
                cx.push(
                    Some(v.span()),
                    self.key(k),
                    format!("expected true or false, found {}", kind(other)),
                );
                None
            }
        }
    }

    fn ostr(&mut self, cx: &mut Cx, k: &'static str) -> Option<&'a str> {
        let v = self.get(k)?;
        match v.get_ref() {
            DeValue::String(s) => Some(s.as_ref()),
            other => {
                cx.push(
                    Some(v.span()),
                    self.key(k),
                    format!("expected a string, found {}", kind(other)),
                );
                None
            }
        }
    }

    fn oint(&mut self, cx: &mut Cx, k: &'static str, min: i64) -> Option<i64> {
        let v = self.get(k)?;
        let key = self.key(k);
        let n = integer(cx, &key, v)?;
        if n < min {
            cx.push(
                Some(v.span()),
                key,
                format!("must be at least {min}, found {n}"),
            );
            return None;
        }
        Some(n)
    }

    /// One of a set of words.
    fn oword<T: Copy>(&mut self, cx: &mut Cx, k: &'static str, words: &[(&str, T)]) -> Option<T> {
        let s = self.ostr(cx, k)?;
        match words.iter().find(|(w, _)| *w == s) {
            Some((_, t)) => Some(*t),
            None => {
                let list: Vec<String> = words.iter().map(|(w, _)| format!("\"{w}\"")).collect();
                cx.push(
                    self.span_of(k),
                    self.key(k),
                    format!("unknown value \"{s}\", expected {}", list.join(" or ")),
                );
                None
            }
        }
    }

    /// A sub-table; reports a missing required one.
    fn sub(&mut self, cx: &mut Cx, k: &'static str, required: bool) -> Option<Tbl<'a, 'i>> {
        let key = self.key(k);
        match self.get(k) {
            None => {
                if required {
                    cx.push(
                        self.span.clone(),
                        key.clone(),
                        format!("missing required table [{key}]"),
                    );
                }
                None
            }
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => Some(Tbl::new(key, t, Some(v.span()))),
                other => {
                    cx.push(
                        Some(v.span()),
                        key.clone(),
                        format!("expected a table [{key}], found {}", kind(other)),
                    );
                    None
                }
            },
        }
    }

    /// Report every key that was not asked for.
    fn finish(self, cx: &mut Cx) {
        for (k, _) in self.map.iter() {
            let name: &str = k.get_ref();
            if !self.asked.contains(&name) {
                let where_ = if self.path.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in [{}]", self.path)
                };
                let mut reason = format!("unknown key '{name}' {where_}");
                if let Some(s) = closest(name, &self.asked) {
                    reason.push_str(&format!("; did you mean '{s}'?"));
                }
                reason.push_str(&format!(" (known keys: {})", self.asked.join(", ")));
                cx.push(Some(k.span()), self.key(name), reason);
            }
        }
    }
}

/// The asked key nearest to `name` by edit distance, if near enough.
fn closest<'k>(name: &str, keys: &[&'k str]) -> Option<&'k str> {
    let lower = name.to_lowercase();
    keys.iter()
        .map(|k| (edit_distance(&lower, &k.to_lowercase()), *k))
        .filter(|(d, k)| *d <= 2.max(k.len() / 4))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

fn kind(v: &DeValue) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// What a key of this dimension expects, for messages.
fn what(dim: Dimension) -> String {
    if dim == Dimension::DIMENSIONLESS {
        "a number".to_string()
    } else {
        format!("{}, e.g. \"1 {}\"", dim.describe(), dim.example_unit())
    }
}

fn integer(cx: &mut Cx, key: &str, v: &Val) -> Option<i64> {
    match v.get_ref() {
        DeValue::Integer(i) => {
            let digits: String = i.as_str().chars().filter(|c| *c != '_').collect();
            match i64::from_str_radix(&digits, i.radix()) {
                Ok(n) => Some(n),
                Err(_) => {
                    cx.push(Some(v.span()), key, "integer out of range");
                    None
                }
            }
        }
        other => {
            cx.push(
                Some(v.span()),
                key,
                format!("expected an integer, found {}", kind(other)),
            );
            None
        }
    }
}

fn number(cx: &mut Cx, key: &str, v: &Val) -> Option<f64> {
    let f = match v.get_ref() {
        DeValue::Integer(_) => integer(cx, key, v)? as f64,
        DeValue::Float(f) => {
            let digits: String = f.as_str().chars().filter(|c| *c != '_').collect();
            match digits.parse::<f64>() {
                Ok(x) => x,
                Err(_) => {
                    cx.push(
                        Some(v.span()),
                        key,
                        format!("cannot read the number '{}'", f.as_str()),
                    );
                    return None;
                }
            }
        }
        _ => return None,
    };
    if !f.is_finite() {
        cx.push(Some(v.span()), key, "must be a finite number");
        return None;
    }
    Some(f)
}

/// A quantity: a bare number (SI) or a string "<number> <unit>" of dimension `dim`.
fn quantity(cx: &mut Cx, key: &str, v: &Val, dim: Dimension) -> Option<f64> {
    match v.get_ref() {
        DeValue::Integer(_) | DeValue::Float(_) => number(cx, key, v),
        DeValue::String(s) => match parse_as(s, dim) {
            Ok(x) => Some(x),
            Err(e) => {
                let reason = match &e {
                    UnitError::NoNumber(_) if dim != Dimension::DIMENSIONLESS => {
                        format!("{e}; expected {}", what(dim))
                    }
                    _ => e.to_string(),
                };
                cx.push(Some(v.span()), key, reason);
                None
            }
        },
        other => {
            let expect = if dim == Dimension::DIMENSIONLESS {
                "a number".to_string()
            } else {
                format!(
                    "{} (a number in SI units or a string such as \"1 {}\")",
                    dim.describe(),
                    dim.example_unit()
                )
            };
            cx.push(
                Some(v.span()),
                key,
                format!("expected {expect}, found {}", kind(other)),
            );
            None
        }
    }
}

fn array<'a, 'i>(
    cx: &mut Cx,
    key: &str,
    v: &'a Val<'i>,
    len: Option<usize>,
) -> Option<&'a DeArray<'i>> {
    match v.get_ref() {
        DeValue::Array(a) => {
            if let Some(n) = len {
                if a.len() != n {
                    cx.push(
                        Some(v.span()),
                        key,
                        format!("expected an array of {n} values, found {}", a.len()),
                    );
                    return None;
                }
            }
            Some(a)
        }
        other => {
            let n = len.map(|n| format!("of {n} values ")).unwrap_or_default();
            cx.push(
                Some(v.span()),
                key,
                format!("expected an array {n}found {}", kind(other)),
            );
            None
        }
    }
}

fn vec3(cx: &mut Cx, key: &str, v: &Val, dim: Dimension) -> Option<[f64; 3]> {
    let a = array(cx, key, v, Some(3))?;
    let xs: Vec<Option<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, x)| quantity(cx, &format!("{key}[{i}]"), x, dim))
        .collect();
    Some([xs[0]?, xs[1]?, xs[2]?])
}

/// Normalise a direction; reports a zero vector.
fn unit_vector(
    cx: &mut Cx,
    key: &str,
    span: Option<Range<usize>>,
    v: [f64; 3],
) -> Option<[f64; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(n.is_finite() && n > 1e-12) {
        cx.push(span, key, "a direction cannot be the zero vector");
        return None;
    }
    Some(v.map(|x| x / n))
}

/// Number of wall segments the generator places around a hole of circumference `c` for
/// a wall edge `w`: `ceil(c / w)` (with a relative tolerance of 1e-9 against round-off).
pub(crate) fn wall_segments(c: f64, w: f64) -> u64 {
    let n = (c / w * (1.0 - 1e-9)).ceil();
    if n.is_finite() && n >= 0.0 {
        n.min(u64::MAX as f64) as u64
    } else {
        u64::MAX
    }
}

/// Report when `ok` is false.
fn ensure(cx: &mut Cx, ok: bool, t: &Tbl, k: &str, reason: impl Into<String>) {
    if !ok {
        cx.push(t.span_of(k), t.key(k), reason);
    }
}

fn positive(cx: &mut Cx, t: &Tbl, k: &str, v: Option<f64>, unit: &str) {
    if let Some(x) = v {
        ensure(
            cx,
            x > 0.0,
            t,
            k,
            format!("must be positive, found {}", show(x, unit)),
        );
    }
}

fn non_negative(cx: &mut Cx, t: &Tbl, k: &str, v: Option<f64>, unit: &str) {
    if let Some(x) = v {
        ensure(
            cx,
            x >= 0.0,
            t,
            k,
            format!("must not be negative, found {}", show(x, unit)),
        );
    }
}

/// A value in a display unit: `show(30e6, "MPa")` is "30 MPa".
fn show(si: f64, unit: &str) -> String {
    let f = match unit {
        "MPa" => 1e6,
        "GPa" => 1e9,
        "GPa/m" => 1e9,
        "um" => 1e-6,
        "deg" => std::f64::consts::PI / 180.0,
        "L/s" => 1e-3,
        "cP" => 1e-3,
        _ => 1.0,
    };
    let v = si / f;
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if unit.is_empty() {
        s.to_string()
    } else {
        format!("{s} {unit}")
    }
}

fn angle_0_90(cx: &mut Cx, t: &Tbl, k: &str, v: Option<f64>) {
    if let Some(x) = v {
        let deg = x.to_degrees();
        if !(0.0..90.0).contains(&deg) {
            let hint = if t
                .map
                .get(k)
                .is_some_and(|v| matches!(v.get_ref(), DeValue::Integer(_) | DeValue::Float(_)))
            {
                format!(
                    " (a bare number is in radians: write e.g. \"{} deg\")",
                    show(x, "")
                )
            } else {
                String::new()
            };
            cx.push(
                t.span_of(k),
                t.key(k),
                format!("must be in [0, 90) deg, found {}{hint}", show(x, "deg")),
            );
        }
    }
}

/// Guard against pathological nesting before the recursive TOML parser sees it.
fn nesting_too_deep(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_str: Option<char> = None;
    let mut escaped = false;
    let mut comment = false;
    for (i, c) in text.char_indices() {
        if comment {
            comment = c != '\n';
            continue;
        }
        if let Some(q) = in_str {
            if escaped {
                escaped = false;
            } else if c == '\\' && q == '"' {
                escaped = true;
            } else if c == q || c == '\n' {
                in_str = None;
            }
            continue;
        }
        match c {
            '#' => comment = true,
            '"' | '\'' => in_str = Some(c),
            '[' | '{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(i);
                }
            }
            ']' | '}' => depth = depth.saturating_sub(1),
            '\n' => {}
            _ => {}
        }
    }
    None
}

/// Parse and validate a case from its text.
///
/// `origin` names the text in messages (usually the file name); `base_dir` is the folder
/// relative paths (the mesh file) are resolved against.
pub fn parse_str(text: &str, origin: &str, base_dir: &Path) -> Result<Case, CaseError> {
    let mut cx = Cx {
        text,
        problems: Vec::new(),
    };
    let case = if let Some(at) = nesting_too_deep(text) {
        cx.push(
            Some(at..at),
            "syntax",
            format!("arrays or tables nested deeper than {MAX_NESTING} levels"),
        );
        None
    } else {
        let (root, errors) = DeTable::parse_recoverable(text);
        if errors.is_empty() {
            let span = root.span();
            let top = Tbl::new(String::new(), root.get_ref(), None);
            let _ = span;
            build(&mut cx, top, base_dir)
        } else {
            for e in errors {
                let reason = e.message().trim().replace('\n', " ");
                cx.push(e.span(), "syntax", reason);
            }
            None
        }
    };
    if cx.problems.is_empty() {
        if let Some(c) = case {
            return Ok(c);
        }
        // Defensive: a missing value must have been reported.
        cx.push(
            None,
            "case",
            "could not be read (internal: no problem recorded)",
        );
    }
    let mut problems = cx.problems;
    // By position in the text; problems without position last, in discovery order.
    problems.sort_by_key(|(off, _)| off.unwrap_or(usize::MAX));
    Err(CaseError::Invalid {
        origin: origin.to_string(),
        problems: problems.into_iter().map(|(_, p)| p).collect(),
    })
}

/// Read, parse and validate a case file; the mesh file is resolved against its folder.
pub fn load(path: &Path) -> Result<Case, CaseError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CaseError::Read {
        origin: origin.clone(),
        source,
    })?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let off = e.utf8_error().valid_up_to();
            let valid = String::from_utf8_lossy(&e.as_bytes()[..off]).into_owned();
            let (line, column) = line_col(&valid, off);
            return Err(CaseError::Invalid {
                origin,
                problems: vec![Problem {
                    line: Some(line),
                    column: Some(column),
                    key: "syntax".into(),
                    reason: "the file is not valid UTF-8 text".into(),
                }],
            });
        }
    };
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    parse_str(&text, &origin, base)
}

fn build(cx: &mut Cx, mut top: Tbl, base_dir: &Path) -> Option<Case> {
    let title = top.ostr(cx, "title").unwrap_or_default().to_string();
    let geometry = top.sub(cx, "geometry", true).and_then(|mut t| {
        let g = geometry(cx, &mut t);
        t.finish(cx);
        g
    });
    let mesh = top.sub(cx, "mesh", true).and_then(|mut t| {
        let m = mesh(cx, &mut t, base_dir, geometry.as_ref());
        t.finish(cx);
        m
    });
    let rock = top.sub(cx, "rock", true).and_then(|mut t| {
        let r = rock(cx, &mut t);
        t.finish(cx);
        r
    });
    let blocks = match top.sub(cx, "blocks", false) {
        Some(mut t) => {
            let b = blocks(cx, &mut t);
            t.finish(cx);
            b.map(Some)
        }
        None => Some(None),
    };
    let joints = top.sub(cx, "joints", true).and_then(|mut t| {
        let j = joints(cx, &mut t, rock.as_ref());
        t.finish(cx);
        j
    });
    let stress = top.sub(cx, "stress", true).and_then(|mut t| {
        let s = stress(cx, &mut t);
        t.finish(cx);
        s
    });
    let fluid = top.sub(cx, "fluid", true).and_then(|mut t| {
        let f = fluid(cx, &mut t);
        t.finish(cx);
        f
    });
    let wellbore = top.sub(cx, "wellbore", true).and_then(|mut t| {
        let w = wellbore(cx, &mut t, stress.as_ref());
        t.finish(cx);
        w
    });
    let schedule = schedule(cx, &mut top);
    let boundary = match top.sub(cx, "boundary", false) {
        Some(mut t) => {
            let b = boundary(cx, &mut t);
            t.finish(cx);
            b
        }
        None => Some(Boundary::default()),
    };
    let solver = match top.sub(cx, "solver", false) {
        Some(mut t) => {
            let s = solver(cx, &mut t);
            t.finish(cx);
            s
        }
        None => Some(Solver::default()),
    };
    let total = schedule
        .as_ref()
        .map(|s| s.iter().map(|st| st.duration).sum::<f64>());
    let output = match top.sub(cx, "output", false) {
        Some(mut t) => {
            let o = output(cx, &mut t, total);
            t.finish(cx);
            o
        }
        None => Some(Output::default()),
    };
    top.finish(cx);
    Some(Case {
        title,
        geometry: geometry?,
        mesh: mesh?,
        rock: rock?,
        blocks: blocks?,
        joints: joints?,
        stress: stress?,
        fluid: fluid?,
        wellbore: wellbore?,
        schedule: schedule?,
        boundary: boundary?,
        solver: solver?,
        output: output?,
    })
}

fn geometry(cx: &mut Cx, t: &mut Tbl) -> Option<Geometry> {
    let size = match t.get("size") {
        Some(v) => {
            let key = t.key("size");
            let s = vec3(cx, &key, v, Dimension::LENGTH);
            if let Some(s) = s {
                for (i, x) in s.iter().enumerate() {
                    if *x <= 0.0 {
                        let item = array(cx, &key, v, Some(3)).map(|a| a[i].span());
                        cx.push(
                            item,
                            format!("{key}[{i}]"),
                            format!("box edges must be positive, found {}", show(*x, "m")),
                        );
                    }
                }
            }
            s.filter(|s| s.iter().all(|x| *x > 0.0))
        }
        None => {
            t.missing(
                cx,
                "size",
                "three lengths [Lx, Ly, Lz], e.g. [\"5 m\", \"5 m\", \"3 m\"]",
            );
            None
        }
    };
    let d = t.q(cx, "borehole_diameter", Dimension::LENGTH);
    positive(cx, t, "borehole_diameter", d, "m");
    let d = d.filter(|d| *d > 0.0);
    if let (Some(d), Some(s)) = (d, size) {
        ensure(
            cx,
            d < s[0].min(s[1]),
            t,
            "borehole_diameter",
            format!(
                "the borehole ({}) does not fit in the box ({} x {} across the well)",
                show(d, "m"),
                show(s[0], "m"),
                show(s[1], "m")
            ),
        );
    }
    let axis = match t.get("axis") {
        Some(v) => {
            let key = t.key("axis");
            vec3(cx, &key, v, Dimension::DIMENSIONLESS)
                .and_then(|a| unit_vector(cx, &key, Some(v.span()), a))
        }
        None => Some([0.0, 0.0, 1.0]),
    };
    let open_hole = match t.get("open_hole") {
        Some(v) => {
            let key = t.key("open_hole");
            let a = array(cx, &key, v, Some(2));
            let vals = a.map(|a| {
                [
                    quantity(cx, &format!("{key}[0]"), &a[0], Dimension::LENGTH),
                    quantity(cx, &format!("{key}[1]"), &a[1], Dimension::LENGTH),
                ]
            });
            match vals {
                Some([Some(s0), Some(s1)]) => {
                    let mut ok = true;
                    if s0 >= s1 {
                        cx.push(
                            Some(v.span()),
                            key.clone(),
                            format!(
                                "the interval must run upward, s0 < s1; found [{}, {}]",
                                show(s0, "m"),
                                show(s1, "m")
                            ),
                        );
                        ok = false;
                    }
                    if let Some(s) = size {
                        if s0 < 0.0 || s1 > s[2] {
                            cx.push(
                                Some(v.span()),
                                key.clone(),
                                format!(
                                    "the interval [{}, {}] lies outside the model, whose axial extent is [0, {}]",
                                    show(s0, "m"),
                                    show(s1, "m"),
                                    show(s[2], "m")
                                ),
                            );
                            ok = false;
                        }
                    }
                    ok.then_some([s0, s1])
                }
                _ => None,
            }
        }
        None => {
            t.missing(
                cx,
                "open_hole",
                "the pressurised interval [s0, s1] along the well, e.g. [\"1 m\", \"2 m\"]",
            );
            None
        }
    };
    Some(Geometry {
        size: size?,
        borehole_diameter: d?,
        axis: axis?,
        open_hole: open_hole?,
    })
}

const GENERATOR_KEYS: [&str; 5] = [
    "far_edge",
    "wall_edge",
    "grading_distance",
    "seed",
    "plane_normal",
];

fn mesh(
    cx: &mut Cx,
    t: &mut Tbl,
    base_dir: &Path,
    geometry: Option<&Geometry>,
) -> Option<MeshSpec> {
    if let Some(file) = t.ostr(cx, "file") {
        let given: Vec<&str> = GENERATOR_KEYS.into_iter().filter(|k| t.has(k)).collect();
        if let Some(first) = given.first() {
            cx.push(
                t.span_of(first),
                t.key(first),
                format!(
                    "the generator's keys ({}) are not allowed together with mesh.file: give either a Gmsh file or the generator's keys",
                    given.join(", ")
                ),
            );
        }
        let path = base_dir.join(file);
        let fspan = t.span_of("file");
        let fkey = t.key("file");
        match std::fs::File::open(&path) {
            Err(e) => {
                cx.push(
                    fspan,
                    fkey,
                    format!("cannot open the mesh file {}: {e}", path.display()),
                );
                None
            }
            Ok(f) => {
                let mut first = String::new();
                let read = BufReader::new(f.take(256)).read_line(&mut first);
                match read {
                    Ok(_) if first.trim_end().starts_with("$MeshFormat") => {
                        Some(MeshSpec::Gmsh(path))
                    }
                    Ok(_) => {
                        cx.push(
                            fspan,
                            fkey,
                            format!(
                                "{} is not a Gmsh MSH file (its first line is not $MeshFormat)",
                                path.display()
                            ),
                        );
                        None
                    }
                    Err(e) => {
                        cx.push(
                            fspan,
                            fkey,
                            format!("cannot read the mesh file {}: {e}", path.display()),
                        );
                        None
                    }
                }
            }
        }
    } else {
        if t.has("file") {
            // Wrong type: already reported by ostr. Mark the generator keys as known.
            for k in GENERATOR_KEYS {
                t.has(k);
            }
            return None;
        }
        let far = t.q(cx, "far_edge", Dimension::LENGTH);
        let wall = t.q(cx, "wall_edge", Dimension::LENGTH);
        let grading = t.oq(cx, "grading_distance", Dimension::LENGTH).or(Some(
            blockfrac_mesh::generate::BoreholeBox::paper().grading_distance,
        ));
        positive(cx, t, "far_edge", far, "m");
        positive(cx, t, "wall_edge", wall, "m");
        non_negative(cx, t, "grading_distance", grading, "m");
        let far = far.filter(|x| *x > 0.0);
        let wall = wall.filter(|x| *x > 0.0);
        if let (Some(f), Some(w)) = (far, wall) {
            ensure(
                cx,
                w <= f,
                t,
                "wall_edge",
                format!(
                    "must not exceed far_edge ({} > {})",
                    show(w, "m"),
                    show(f, "m")
                ),
            );
        }
        if let (Some(w), Some(g)) = (wall, geometry) {
            let c = std::f64::consts::PI * g.borehole_diameter;
            let segments = wall_segments(c, w);
            ensure(
                cx,
                segments >= 32,
                t,
                "wall_edge",
                format!(
                    "too coarse for the borehole: ceil(pi d / wall_edge) = {segments} segments around the hole, at least 32 are needed (wall_edge <= {})",
                    show(c / 32.0, "m")
                ),
            );
        }
        let seed = if t.has("seed") {
            t.oint(cx, "seed", 0).map(|s| s as u64)
        } else {
            Some(1)
        };
        let plane_normal = match t.get("plane_normal") {
            None => Some(None),
            Some(v) => {
                let key = t.key("plane_normal");
                let n = vec3(cx, &key, v, Dimension::DIMENSIONLESS)
                    .and_then(|a| unit_vector(cx, &key, Some(v.span()), a));
                match n {
                    Some(n) if n[2].abs() > 1e-6 => {
                        cx.push(Some(v.span()), key, "the embedded plane passes through the well axis, so its normal (well frame) must be perpendicular to it: its z component must be 0");
                        None
                    }
                    Some(n) => Some(Some(n)),
                    None => None,
                }
            }
        };
        Some(MeshSpec::Builtin {
            far_edge: far?,
            wall_edge: wall?,
            grading_distance: grading.filter(|g| *g >= 0.0)?,
            seed: seed?,
            plane_normal: plane_normal?,
        })
    }
}

/// `youngs_modulus` (a positive pressure) and `poisson_ratio` (0 < nu < 0.5), each
/// reported if wrong; `[rock]` and `[blocks]` share them.
fn elastic_pair(cx: &mut Cx, t: &mut Tbl) -> (Option<f64>, Option<f64>) {
    let e = t.q(cx, "youngs_modulus", Dimension::PRESSURE);
    positive(cx, t, "youngs_modulus", e, "GPa");
    let nu = t.q(cx, "poisson_ratio", Dimension::DIMENSIONLESS);
    if let Some(nu) = nu {
        ensure(
            cx,
            nu > 0.0 && nu < 0.5,
            t,
            "poisson_ratio",
            format!("must satisfy 0 < nu < 0.5, found {}", show(nu, "")),
        );
    }
    (e, nu)
}

fn rock(cx: &mut Cx, t: &mut Tbl) -> Option<Rock> {
    let (e, nu) = elastic_pair(cx, t);
    let rho = t.q(cx, "density", Dimension::DENSITY);
    positive(cx, t, "density", rho, "kg/m3");
    let ts = t.q(cx, "tensile_strength", Dimension::PRESSURE);
    non_negative(cx, t, "tensile_strength", ts, "MPa");
    let c = t.q(cx, "cohesion", Dimension::PRESSURE);
    non_negative(cx, t, "cohesion", c, "MPa");
    let phi = t.q(cx, "friction_angle", Dimension::ANGLE);
    angle_0_90(cx, t, "friction_angle", phi);
    Some(Rock {
        youngs_modulus: e.filter(|x| *x > 0.0)?,
        poisson_ratio: nu.filter(|x| *x > 0.0 && *x < 0.5)?,
        density: rho.filter(|x| *x > 0.0)?,
        tensile_strength: ts.filter(|x| *x >= 0.0)?,
        cohesion: c.filter(|x| *x >= 0.0)?,
        friction_angle: phi.filter(|x| (0.0..90.0).contains(&x.to_degrees()))?,
    })
}

/// The joint stiffness: the absolute pair (Pa/m) or the ratio pair (of `(K + 4G/3) / h`),
/// not both; required unless `calibrate` (which takes the ratio form only). `None` is an
/// error (reported); `Some(None)` means not given.
fn joint_stiffness(
    cx: &mut Cx,
    t: &mut Tbl,
    calibrate: Option<bool>,
) -> Option<Option<JointStiffnessSpec>> {
    const ABS: [&str; 2] = ["normal_stiffness", "shear_stiffness"];
    const RATIO: [&str; 2] = ["normal_stiffness_ratio", "shear_stiffness_ratio"];
    let abs = ABS.map(|k| (t.has(k), t.oq(cx, k, Dimension::STIFFNESS)));
    let ratio = RATIO.map(|k| (t.has(k), t.oq(cx, k, Dimension::DIMENSIONLESS)));
    for (k, (_, v)) in ABS.iter().zip(abs) {
        positive(cx, t, k, v, "GPa/m");
    }
    for (k, (_, v)) in RATIO.iter().zip(ratio) {
        positive(cx, t, k, v, "");
    }
    let any_abs = abs.iter().any(|x| x.0);
    let any_ratio = ratio.iter().any(|x| x.0);
    if any_abs && any_ratio {
        let k = ABS[if abs[0].0 { 0 } else { 1 }];
        cx.push(
            t.span_of(k),
            t.key(k),
            "give the stiffness either in Pa/m (normal_stiffness, shear_stiffness) or as \
             ratios (normal_stiffness_ratio, shear_stiffness_ratio), not both",
        );
        return None;
    }
    if calibrate == Some(true) && any_abs {
        let k = ABS[if abs[0].0 { 0 } else { 1 }];
        cx.push(
            t.span_of(k),
            t.key(k),
            "with calibrate = true the stiffness is given as ratios \
             (normal_stiffness_ratio, shear_stiffness_ratio; default 10, 3DEC's rule), \
             because the calibrated assembly must not depend on the block size",
        );
        return None;
    }
    let pair = |names: [&str; 2], v: [(bool, Option<f64>); 2], example: &str, cx: &mut Cx| {
        if v[0].0 != v[1].0 {
            let k = names[if v[0].0 { 1 } else { 0 }];
            t.missing(
                cx,
                k,
                &format!(
                    "{} is given, so is this ({example})",
                    names[if v[0].0 { 0 } else { 1 }]
                ),
            );
            return None;
        }
        Some([v[0].1.filter(|x| *x > 0.0)?, v[1].1.filter(|x| *x > 0.0)?])
    };
    if any_abs {
        let [normal, shear] = pair(ABS, abs, "\"4000 GPa/m\"", cx)?;
        return Some(Some(JointStiffnessSpec::Absolute { normal, shear }));
    }
    if any_ratio {
        let [normal, shear] = pair(RATIO, ratio, "10", cx)?;
        return Some(Some(JointStiffnessSpec::Ratio { normal, shear }));
    }
    if calibrate == Some(false) {
        t.missing(
            cx,
            "normal_stiffness",
            "a stiffness per unit area, e.g. \"10000 GPa/m\", or normal_stiffness_ratio; \
             or set calibrate = true",
        );
        return None;
    }
    Some(None)
}

/// `[blocks]`: the blocks' own elastic properties.
fn blocks(cx: &mut Cx, t: &mut Tbl) -> Option<Blocks> {
    let (e, nu) = elastic_pair(cx, t);
    Some(Blocks {
        youngs_modulus: e.filter(|x| *x > 0.0)?,
        poisson_ratio: nu.filter(|x| *x > 0.0 && *x < 0.5)?,
    })
}

fn joints(cx: &mut Cx, t: &mut Tbl, rock: Option<&Rock>) -> Option<Joints> {
    let calibrate = if t.has("calibrate") {
        t.obool(cx, "calibrate")
    } else {
        Some(false)
    };
    let stiffness = joint_stiffness(cx, t, calibrate);
    let ts = t
        .oq(cx, "tensile_strength", Dimension::PRESSURE)
        .or(rock.map(|r| r.tensile_strength));
    non_negative(cx, t, "tensile_strength", ts, "MPa");
    let c = t
        .oq(cx, "cohesion", Dimension::PRESSURE)
        .or(rock.map(|r| r.cohesion));
    non_negative(cx, t, "cohesion", c, "MPa");
    let phi = t
        .oq(cx, "friction_angle", Dimension::ANGLE)
        .or(rock.map(|r| r.friction_angle));
    angle_0_90(cx, t, "friction_angle", phi);
    let rts = t
        .oq(cx, "residual_tensile_strength", Dimension::PRESSURE)
        .or(Some(0.0));
    non_negative(cx, t, "residual_tensile_strength", rts, "MPa");
    if let (Some(r), Some(p)) = (rts, ts) {
        ensure(
            cx,
            r <= p,
            t,
            "residual_tensile_strength",
            format!(
                "must not exceed the tensile strength ({} > {})",
                show(r, "MPa"),
                show(p, "MPa")
            ),
        );
    }
    let rc = t
        .oq(cx, "residual_cohesion", Dimension::PRESSURE)
        .or(Some(0.0));
    non_negative(cx, t, "residual_cohesion", rc, "MPa");
    if let (Some(r), Some(p)) = (rc, c) {
        ensure(
            cx,
            r <= p,
            t,
            "residual_cohesion",
            format!(
                "must not exceed the cohesion ({} > {})",
                show(r, "MPa"),
                show(p, "MPa")
            ),
        );
    }
    let rphi = t
        .oq(cx, "residual_friction_angle", Dimension::ANGLE)
        .or(phi);
    angle_0_90(cx, t, "residual_friction_angle", rphi);
    let dil = t.oq(cx, "dilation_angle", Dimension::ANGLE).or(Some(0.0));
    angle_0_90(cx, t, "dilation_angle", dil);
    if let (Some(d), Some(r)) = (dil, rphi) {
        ensure(
            cx,
            d <= r,
            t,
            "dilation_angle",
            format!(
                "must not exceed the residual friction angle ({} > {}): slip would then create energy",
                show(d, "deg"),
                show(r, "deg")
            ),
        );
    }
    let gf = t.oq(cx, "fracture_energy", Dimension::ENERGY_PER_AREA);
    positive(cx, t, "fracture_energy", gf, "J/m2");
    let a0 = t.q(cx, "aperture_zero_stress", Dimension::LENGTH);
    let ares = t.q(cx, "aperture_residual", Dimension::LENGTH);
    let amax = t.q(cx, "aperture_max", Dimension::LENGTH);
    positive(cx, t, "aperture_zero_stress", a0, "um");
    positive(cx, t, "aperture_residual", ares, "um");
    positive(cx, t, "aperture_max", amax, "um");
    let mut apertures_ok = true;
    if let (Some(r), Some(z)) = (ares, a0) {
        if r > z {
            apertures_ok = false;
            cx.push(t.span_of("aperture_residual"), t.key("aperture_residual"), format!("a_res <= a0 <= a_max is required, but aperture_residual ({}) > aperture_zero_stress ({})", show(r, "um"), show(z, "um")));
        }
    }
    if let (Some(z), Some(m)) = (a0, amax) {
        if z > m {
            apertures_ok = false;
            cx.push(t.span_of("aperture_zero_stress"), t.key("aperture_zero_stress"), format!("a_res <= a0 <= a_max is required, but aperture_zero_stress ({}) > aperture_max ({})", show(z, "um"), show(m, "um")));
        }
    }
    let crack_flow = if t.has("crack_flow") {
        t.obool(cx, "crack_flow")
    } else {
        Some(true)
    };
    let pos = |x: Option<f64>| x.filter(|v| *v > 0.0);
    let nonneg = |x: Option<f64>| x.filter(|v| *v >= 0.0);
    let ang = |x: Option<f64>| x.filter(|v| (0.0..90.0).contains(&v.to_degrees()));
    let calibrate = calibrate?;
    // A given optional value must be valid; an absent one is None.
    let given = |t: &mut Tbl, k: &'static str, v: Option<f64>| -> Option<Option<f64>> {
        if t.has(k) {
            pos(v).map(Some)
        } else {
            Some(None)
        }
    };
    let gf = given(t, "fracture_energy", gf)?;
    let stiffness = stiffness?;
    if !apertures_ok {
        return None;
    }
    Some(Joints {
        stiffness,
        calibrate,
        tensile_strength: nonneg(ts)?,
        cohesion: nonneg(c)?,
        friction_angle: ang(phi)?,
        residual_tensile_strength: nonneg(rts).filter(|r| ts.is_none_or(|p| *r <= p))?,
        residual_cohesion: nonneg(rc).filter(|r| c.is_none_or(|p| *r <= p))?,
        residual_friction_angle: ang(rphi)?,
        dilation_angle: ang(dil)?,
        fracture_energy: gf,
        aperture_zero_stress: pos(a0)?,
        aperture_residual: pos(ares)?,
        aperture_max: pos(amax)?,
        crack_flow: crack_flow?,
    })
}

const FORM_A: [&str; 4] = ["sigma_v", "sigma_H", "sigma_h", "azimuth"];
const FORM_B: [&str; 2] = ["principal", "rotation"];

fn stress(cx: &mut Cx, t: &mut Tbl) -> Option<Stress> {
    let a = FORM_A.iter().fold(false, |acc, k| t.has(k) | acc);
    let b = FORM_B.iter().fold(false, |acc, k| t.has(k) | acc);
    let p0 = t.q(cx, "pore_pressure", Dimension::PRESSURE);
    non_negative(cx, t, "pore_pressure", p0, "MPa");
    let field = match (a, b) {
        (true, true) => {
            let k = FORM_B
                .iter()
                .find(|k| t.map.contains_key(**k))
                .copied()
                .unwrap_or("principal");
            cx.push(t.span_of(k), t.key(k), "give the stress in one form only: either sigma_v, sigma_H, sigma_h (and azimuth), or principal and rotation");
            None
        }
        (false, false) => {
            cx.push(t.span.clone(), t.path.clone(), "missing the in-situ stress: give sigma_v, sigma_H, sigma_h (and azimuth), or principal and rotation");
            None
        }
        (true, false) => {
            let sv = t.q(cx, "sigma_v", Dimension::PRESSURE);
            let sh_max = t.q(cx, "sigma_H", Dimension::PRESSURE);
            let sh_min = t.q(cx, "sigma_h", Dimension::PRESSURE);
            let az = t.oq(cx, "azimuth", Dimension::ANGLE).or(Some(0.0));
            for (k, v) in [("sigma_v", sv), ("sigma_H", sh_max), ("sigma_h", sh_min)] {
                compressive(cx, t, k, v);
            }
            match (sh_max, sh_min) {
                (Some(big), Some(small)) if big < small => {
                    cx.push(t.span_of("sigma_H"), t.key("sigma_H"), format!("sigma_H is the largest horizontal stress, but sigma_H ({}) < sigma_h ({}); swap them and turn the azimuth by 90 deg", show(big, "MPa"), show(small, "MPa")));
                    None
                }
                (Some(big), Some(small))
                    if big >= 0.0 && small >= 0.0 && sv.is_some_and(|v| v >= 0.0) =>
                {
                    Some(StressField::Andersonian {
                        sigma_v: sv?,
                        sigma_h_max: big,
                        sigma_h_min: small,
                        azimuth: az?,
                    })
                }
                _ => None,
            }
        }
        (false, true) => {
            let values = match t.get("principal") {
                Some(v) => {
                    let key = t.key("principal");
                    let vals = vec3(cx, &key, v, Dimension::PRESSURE);
                    if let Some(s) = vals {
                        if s.iter().any(|x| *x < 0.0) {
                            cx.push(Some(v.span()), key, "in-situ stresses are positive compressive magnitudes; tension is not supported");
                        }
                    }
                    vals.filter(|s| s.iter().all(|x| *x >= 0.0))
                }
                None => {
                    t.missing(cx, "principal", "three pressures [s1, s2, s3]");
                    None
                }
            };
            let rotation = match t.get("rotation") {
                Some(v) => rotation(cx, &t.key("rotation"), v),
                None => {
                    t.missing(
                        cx,
                        "rotation",
                        "a 3x3 array whose rows are the unit directions of the principal stresses",
                    );
                    None
                }
            };
            Some(StressField::Principal {
                values: values?,
                directions: rotation?,
            })
        }
    };
    let stress = Stress {
        field: field?,
        pore_pressure: p0.filter(|p| *p >= 0.0)?,
    };
    let least = stress.least_principal();
    if stress.pore_pressure >= least {
        cx.push(
            t.span_of("pore_pressure"),
            t.key("pore_pressure"),
            format!("the pore pressure ({}) must be below the least principal stress ({}), or the rock is in effective tension", show(stress.pore_pressure, "MPa"), show(least, "MPa")),
        );
        return None;
    }
    Some(stress)
}

fn compressive(cx: &mut Cx, t: &Tbl, k: &str, v: Option<f64>) {
    if let Some(x) = v {
        ensure(cx, x >= 0.0, t, k, format!("in-situ stresses are positive compressive magnitudes; found {} (tension is not supported)", show(x, "MPa")));
    }
}

fn rotation(cx: &mut Cx, key: &str, v: &Val) -> Option<[[f64; 3]; 3]> {
    let rows = array(cx, key, v, Some(3))?;
    let mut r = [[0.0; 3]; 3];
    let mut ok = true;
    for (i, row) in rows.iter().enumerate() {
        match vec3(cx, &format!("{key}[{i}]"), row, Dimension::DIMENSIONLESS) {
            Some(x) => r[i] = x,
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for i in 0..3 {
        let n = dot(r[i], r[i]).sqrt();
        if (n - 1.0).abs() > 1e-6 {
            cx.push(Some(rows[i].span()), format!("{key}[{i}]"), format!("rows must be unit vectors (orthonormal rotation), but row {i} has length {n:.9}"));
            ok = false;
        }
    }
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let d = dot(r[i], r[j]);
        if d.abs() > 1e-6 {
            cx.push(Some(v.span()), key, format!("rows must be orthogonal (orthonormal rotation), but rows {i} and {j} have dot product {d:.3e}"));
            ok = false;
        }
    }
    if ok {
        let c = [
            r[1][1] * r[2][2] - r[1][2] * r[2][1],
            r[1][2] * r[2][0] - r[1][0] * r[2][2],
            r[1][0] * r[2][1] - r[1][1] * r[2][0],
        ];
        let det = dot(r[0], c);
        if (det - 1.0).abs() > 1e-6 {
            cx.push(Some(v.span()), key, format!("must be a proper rotation with determinant +1, found {det:.6} (reverse one row)"));
            ok = false;
        }
    }
    ok.then_some(r)
}

fn fluid(cx: &mut Cx, t: &mut Tbl) -> Option<Fluid> {
    let mu = t.q(cx, "viscosity", Dimension::VISCOSITY);
    positive(cx, t, "viscosity", mu, "cP");
    let kf = t.q(cx, "bulk_modulus", Dimension::PRESSURE);
    positive(cx, t, "bulk_modulus", kf, "GPa");
    let rho = t.oq(cx, "density", Dimension::DENSITY).or(Some(1000.0));
    positive(cx, t, "density", rho, "kg/m3");
    let pos = |x: Option<f64>| x.filter(|v| *v > 0.0);
    Some(Fluid {
        viscosity: pos(mu)?,
        bulk_modulus: pos(kf)?,
        density: pos(rho)?,
    })
}

fn wellbore(cx: &mut Cx, t: &mut Tbl, stress: Option<&Stress>) -> Option<Wellbore> {
    let v = t.q(cx, "system_volume", Dimension::VOLUME);
    positive(cx, t, "system_volume", v, "m3");
    let p = match t.oq(cx, "initial_pressure", Dimension::PRESSURE) {
        Some(p) => Some(p),
        None if t.has("initial_pressure") => None,
        None => stress.map(|s| s.pore_pressure),
    };
    non_negative(cx, t, "initial_pressure", p, "MPa");
    Some(Wellbore {
        system_volume: v.filter(|x| *x > 0.0)?,
        initial_pressure: p.filter(|x| *x >= 0.0)?,
    })
}

fn schedule(cx: &mut Cx, top: &mut Tbl) -> Option<Vec<Stage>> {
    let Some(v) = top.get("schedule") else {
        cx.push(None, "schedule", "missing the injection schedule: add at least one [[schedule]] stage with a duration and a rate or a pressure");
        return None;
    };
    let a = array(cx, "schedule", v, None)?;
    if a.is_empty() {
        cx.push(
            Some(v.span()),
            "schedule",
            "the schedule is empty: add at least one [[schedule]] stage",
        );
        return None;
    }
    let mut stages = Vec::new();
    let mut ok = true;
    for (i, item) in a.iter().enumerate() {
        let path = format!("schedule[{i}]");
        let DeValue::Table(map) = item.get_ref() else {
            cx.push(
                Some(item.span()),
                path,
                format!("expected a stage table, found {}", kind(item.get_ref())),
            );
            ok = false;
            continue;
        };
        let mut t = Tbl::new(path.clone(), map, Some(item.span()));
        let stage = stage(cx, &mut t);
        t.finish(cx);
        match stage {
            Some(s) => stages.push(s),
            None => ok = false,
        }
    }
    ok.then_some(stages)
}

fn stage(cx: &mut Cx, t: &mut Tbl) -> Option<Stage> {
    let name_given = t.has("name");
    let name = t.ostr(cx, "name").map(str::to_string);
    let d = t.q(cx, "duration", Dimension::TIME);
    positive(cx, t, "duration", d, "s");
    let has_rate = t.has("rate");
    let has_p = t.has("pressure");
    let control = match (has_rate, has_p) {
        (true, true) => {
            cx.push(
                t.span_of("pressure"),
                t.key("pressure"),
                "a stage prescribes either a rate or a pressure, not both",
            );
            None
        }
        (false, false) => {
            cx.push(t.span.clone(), t.key("rate"), "missing: a stage needs a rate (e.g. \"0.5 L/s\", 0 for shut-in) or a pressure (e.g. \"30 MPa\")");
            None
        }
        (true, false) => t
            .oq(cx, "rate", Dimension::VOLUME_RATE)
            .map(StageControl::Rate),
        (false, true) => {
            let p = t.oq(cx, "pressure", Dimension::PRESSURE);
            non_negative(cx, t, "pressure", p, "MPa");
            p.filter(|p| *p >= 0.0).map(StageControl::Pressure)
        }
    };
    if name_given && name.is_none() {
        return None;
    }
    Some(Stage {
        name,
        duration: d.filter(|d| *d > 0.0)?,
        control: control?,
    })
}

const MECH: [(&str, MechanicalBc); 2] = [
    ("stress", MechanicalBc::Stress),
    ("roller", MechanicalBc::Roller),
];
const FLOW: [(&str, FlowBc); 2] = [("drained", FlowBc::Drained), ("no_flow", FlowBc::NoFlow)];

fn boundary(cx: &mut Cx, t: &mut Tbl) -> Option<Boundary> {
    let mut ok = true;
    let default = FaceBc {
        mechanical: if t.has("mechanical") {
            t.oword(cx, "mechanical", &MECH).unwrap_or_else(|| {
                ok = false;
                MechanicalBc::Stress
            })
        } else {
            MechanicalBc::Stress
        },
        flow: if t.has("flow") {
            t.oword(cx, "flow", &FLOW).unwrap_or_else(|| {
                ok = false;
                FlowBc::Drained
            })
        } else {
            FlowBc::Drained
        },
    };
    let mut face = |cx: &mut Cx, t: &mut Tbl, k: &'static str| -> FaceBc {
        match t.sub(cx, k, false) {
            None => {
                if t.has(k) {
                    ok = false;
                }
                default
            }
            Some(mut f) => {
                let mut bc = default;
                if f.has("mechanical") {
                    match f.oword(cx, "mechanical", &MECH) {
                        Some(m) => bc.mechanical = m,
                        None => ok = false,
                    }
                }
                if f.has("flow") {
                    match f.oword(cx, "flow", &FLOW) {
                        Some(m) => bc.flow = m,
                        None => ok = false,
                    }
                }
                f.finish(cx);
                bc
            }
        }
    };
    let b = Boundary {
        xmin: face(cx, t, "xmin"),
        xmax: face(cx, t, "xmax"),
        ymin: face(cx, t, "ymin"),
        ymax: face(cx, t, "ymax"),
        zmin: face(cx, t, "zmin"),
        zmax: face(cx, t, "zmax"),
    };
    ok.then_some(b)
}

fn solver(cx: &mut Cx, t: &mut Tbl) -> Option<Solver> {
    let d = Solver::default();
    let mut ok = true;
    let mechanics = if t.has("mechanics") {
        t.oword(
            cx,
            "mechanics",
            &[
                ("implicit", Mechanics::Implicit),
                ("explicit", Mechanics::Explicit),
            ],
        )
    } else {
        Some(d.mechanics)
    };
    let tol = if t.has("tolerance") {
        t.oq(cx, "tolerance", Dimension::DIMENSIONLESS)
    } else {
        Some(d.tolerance)
    };
    if let Some(x) = tol {
        ensure(
            cx,
            x > 0.0 && x < 1.0,
            t,
            "tolerance",
            format!("must lie in (0, 1), found {x:e}"),
        );
    }
    let max_iterations = if t.has("max_iterations") {
        match t.oint(cx, "max_iterations", 1) {
            Some(n) => Some(n as u64),
            None => {
                ok = false;
                None
            }
        }
    } else {
        None
    };
    let threads = if t.has("threads") {
        match t.oint(cx, "threads", 1) {
            Some(n) => usize::try_from(n).ok(),
            None => {
                ok = false;
                None
            }
        }
    } else {
        None
    };
    let pressure_step = if t.has("pressure_step") {
        t.oq(cx, "pressure_step", Dimension::PRESSURE)
    } else {
        Some(d.pressure_step)
    };
    positive(cx, t, "pressure_step", pressure_step, "MPa");
    let coulomb_slip = if t.has("coulomb_slip") {
        t.obool(cx, "coulomb_slip")
    } else {
        Some(d.coulomb_slip)
    };
    if !ok {
        return None;
    }
    Some(Solver {
        mechanics: mechanics?,
        tolerance: tol.filter(|x| *x > 0.0 && *x < 1.0)?,
        max_iterations,
        threads,
        pressure_step: pressure_step.filter(|x| *x > 0.0)?,
        coulomb_slip: coulomb_slip?,
    })
}

fn output(cx: &mut Cx, t: &mut Tbl, total: Option<f64>) -> Option<Output> {
    let mut ok = true;
    let mut times = Vec::new();
    if let Some(v) = t.get("vtu_times") {
        let key = t.key("vtu_times");
        match array(cx, &key, v, None) {
            Some(a) => {
                for (i, x) in a.iter().enumerate() {
                    let k = format!("{key}[{i}]");
                    match quantity(cx, &k, x, Dimension::TIME) {
                        Some(s) if s < 0.0 => {
                            cx.push(Some(x.span()), k, format!("times count from the start of the schedule and cannot be negative, found {s} s"));
                            ok = false;
                        }
                        Some(s) if total.is_some_and(|tt| s > tt * (1.0 + 1e-12)) => {
                            cx.push(
                                Some(x.span()),
                                k,
                                format!(
                                    "{s} s is after the end of the schedule ({} s)",
                                    total.unwrap_or(0.0)
                                ),
                            );
                            ok = false;
                        }
                        Some(s) => times.push(s),
                        None => ok = false,
                    }
                }
            }
            None => ok = false,
        }
    }
    times.sort_by(|a, b| a.total_cmp(b));
    let interval = t.oq(cx, "vtu_interval", Dimension::TIME);
    if t.has("vtu_interval") {
        positive(cx, t, "vtu_interval", interval, "s");
        ok &= interval.is_some_and(|x| x > 0.0);
        if t.has("vtu_times") {
            cx.push(
                t.span_of("vtu_interval"),
                t.key("vtu_interval"),
                "give either vtu_times or vtu_interval, not both",
            );
            ok = false;
        }
    }
    let ts = t.oq(cx, "timeseries_interval", Dimension::TIME);
    if t.has("timeseries_interval") {
        positive(cx, t, "timeseries_interval", ts, "s");
        ok &= ts.is_some_and(|x| x > 0.0);
    }
    ok.then_some(Output {
        vtu_times: times,
        vtu_interval: interval,
        timeseries_interval: ts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        let t = "ab\nµc d\n";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 3), (2, 1));
        assert_eq!(line_col(t, 6), (2, 3)); // 'µ' is two bytes
        assert_eq!(line_col(t, 1000), (3, 1));
        assert_eq!(line_col(t, 4), (2, 1)); // inside 'µ': clamps back
    }

    #[test]
    fn edit_distance_and_suggestion() {
        assert_eq!(edit_distance("sigma_hh", "sigma_h"), 1);
        assert_eq!(
            closest("poison_ratio", &["poisson_ratio", "density"]),
            Some("poisson_ratio")
        );
        assert_eq!(closest("zzz", &["poisson_ratio"]), None);
    }

    #[test]
    fn nesting_guard() {
        let deep = format!("a = {}{}", "[".repeat(100), "]".repeat(100));
        assert!(nesting_too_deep(&deep).is_some());
        assert!(nesting_too_deep("a = \"[[[[[[[[[\" # [[[[[[[").is_none());
    }
}
