//! Reading one table of a case file: typed keys with units and ranges, every problem
//! reported under its dotted key path, and every key the table does not accept reported
//! at the end ([`TableReader::reject_unknown_keys`]).

use std::ops::Range;

use toml::de::{DeTable, DeValue};

use super::keys::TableKeys;
use super::problems::Problems;
use super::values::{self, format_in, join_key, kind_of, SpannedValue};
use crate::units::Dimension;

/// A table being read: its path, its keys as written, and the keys it accepts.
pub(super) struct TableReader<'a, 'i> {
    /// Dotted path of the table, e.g. `boundary.zmin` or `schedule[2]`; empty at the top.
    pub(super) path: String,
    /// The table as written.
    pub(super) map: &'a DeTable<'i>,
    /// The span of the table's value, if it has one (not the top level).
    pub(super) span: Option<Range<usize>>,
    /// What the table accepts.
    spec: &'static TableKeys,
    /// The keys read so far (to check that every accepted key present is read).
    asked: Vec<&'static str>,
}

impl<'a, 'i> TableReader<'a, 'i> {
    /// A reader of `map`, at `path`, accepting the keys of `spec`.
    pub(super) fn new(
        path: String,
        map: &'a DeTable<'i>,
        span: Option<Range<usize>>,
        spec: &'static TableKeys,
    ) -> Self {
        TableReader {
            path,
            map,
            span,
            spec,
            asked: Vec::new(),
        }
    }

    /// The dotted key path of key `k` of this table.
    pub(super) fn key_path(&self, k: &str) -> String {
        join_key(&self.path, k)
    }

    /// The value of key `k`, which the table must accept.
    pub(super) fn get(&mut self, k: &'static str) -> Option<&'a SpannedValue<'i>> {
        assert!(
            self.spec.accepts(k),
            "internal: [{}] reads '{k}', which its key list does not name",
            self.path
        );
        if !self.asked.contains(&k) {
            self.asked.push(k);
        }
        self.map.get(k)
    }

    /// Whether key `k` is given.
    pub(super) fn has(&mut self, k: &'static str) -> bool {
        self.get(k).is_some()
    }

    /// The span of key `k`'s value, if given.
    pub(super) fn span_of(&self, k: &str) -> Option<Range<usize>> {
        self.map.get(k).map(|v| v.span())
    }

    /// The keys of the sub-table (or array of tables) `k`.
    pub(super) fn sub_table_keys(&self, k: &str) -> &'static TableKeys {
        match self.spec.sub_table(k) {
            Some(spec) => spec,
            None => panic!("internal: [{}] does not list '{k}' as a table", self.path),
        }
    }

    /// The value of the required key `k`; reports it as missing when absent (`what` says
    /// what it expects).
    pub(super) fn get_required(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        what: &str,
    ) -> Option<&'a SpannedValue<'i>> {
        let v = self.get(k);
        if v.is_none() {
            self.report_missing(problems, k, what);
        }
        v
    }

    /// Report the required key `k` as missing; `what` says what it expects.
    pub(super) fn report_missing(&self, problems: &mut Problems, k: &str, what: &str) {
        problems.push(
            self.span.clone(),
            self.key_path(k),
            format!("missing required key ({what})"),
        );
    }

    /// A required quantity of dimension `dim`, in SI units.
    pub(super) fn quantity(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        dim: Dimension,
    ) -> Option<f64> {
        match self.get(k) {
            Some(v) => values::quantity(problems, &self.key_path(k), v, dim),
            None => {
                self.report_missing(problems, k, &values::expected_form(dim));
                None
            }
        }
    }

    /// An optional quantity of dimension `dim`, in SI units (no report when absent).
    pub(super) fn optional_quantity(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        dim: Dimension,
    ) -> Option<f64> {
        let v = self.get(k)?;
        values::quantity(problems, &self.key_path(k), v, dim)
    }

    /// An optional boolean.
    pub(super) fn optional_bool(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
    ) -> Option<bool> {
        self.optional_of_kind(problems, k, "true or false", |v| match v {
            DeValue::Boolean(b) => Some(*b),
            _ => None,
        })
    }

    /// An optional string.
    pub(super) fn optional_str(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
    ) -> Option<&'a str> {
        self.optional_of_kind(problems, k, "a string", |v| match v {
            DeValue::String(s) => Some(s.as_ref()),
            _ => None,
        })
    }

    /// An optional value that `pick` takes from the TOML value; any other kind is
    /// reported as not the `expected` one.
    fn optional_of_kind<T>(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        expected: &str,
        pick: impl FnOnce(&'a DeValue<'i>) -> Option<T>,
    ) -> Option<T> {
        let v = self.get(k)?;
        let picked = pick(v.get_ref());
        if picked.is_none() {
            problems.push(
                Some(v.span()),
                self.key_path(k),
                format!("expected {expected}, found {}", kind_of(v.get_ref())),
            );
        }
        picked
    }

    /// An optional integer of at least `min`.
    pub(super) fn optional_integer(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        min: i64,
    ) -> Option<i64> {
        let v = self.get(k)?;
        let key = self.key_path(k);
        let n = values::integer(problems, &key, v)?;
        if n < min {
            problems.push(
                Some(v.span()),
                key,
                format!("must be at least {min}, found {n}"),
            );
            return None;
        }
        Some(n)
    }

    /// An optional string that is one of the `words`, as the value paired with it.
    pub(super) fn optional_word<T: Copy>(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        words: &[(&str, T)],
    ) -> Option<T> {
        let s = self.optional_str(problems, k)?;
        match words.iter().find(|(w, _)| *w == s) {
            Some((_, t)) => Some(*t),
            None => {
                let list: Vec<String> = words.iter().map(|(w, _)| format!("\"{w}\"")).collect();
                problems.push(
                    self.span_of(k),
                    self.key_path(k),
                    format!("unknown value \"{s}\", expected {}", list.join(" or ")),
                );
                None
            }
        }
    }

    /// The sub-table `k`; reports it when it is not a table, or missing and `required`.
    pub(super) fn sub_table(
        &mut self,
        problems: &mut Problems,
        k: &'static str,
        required: bool,
    ) -> Option<TableReader<'a, 'i>> {
        let spec = self.sub_table_keys(k);
        let key = self.key_path(k);
        match self.get(k) {
            None => {
                if required {
                    problems.push(
                        self.span.clone(),
                        key.clone(),
                        format!("missing required table [{key}]"),
                    );
                }
                None
            }
            Some(v) => match v.get_ref() {
                DeValue::Table(t) => Some(TableReader::new(key, t, Some(v.span()), spec)),
                other => {
                    problems.push(
                        Some(v.span()),
                        key.clone(),
                        format!("expected a table [{key}], found {}", kind_of(other)),
                    );
                    None
                }
            },
        }
    }

    /// Report every key the table does not accept: a removed key with why it was
    /// removed, any other with the nearest known key and the list of known keys.
    pub(super) fn reject_unknown_keys(self, problems: &mut Problems) {
        let known = self.spec.names();
        for (k, _) in self.map.iter() {
            let name: &str = k.get_ref();
            if self.spec.accepts(name) {
                // A key accepted but never read would be silently ignored.
                #[cfg(any(test, debug_assertions))]
                assert!(
                    self.asked.contains(&name),
                    "internal: [{}] accepts '{name}' but did not read it",
                    self.path
                );
                continue;
            }
            if let Some(why) = self.spec.removal_reason(name) {
                problems.push(Some(k.span()), self.key_path(name), why);
                continue;
            }
            let where_ = if self.path.is_empty() {
                "at the top level".to_string()
            } else {
                format!("in [{}]", self.path)
            };
            let mut reason = format!("unknown key '{name}' {where_}");
            if let Some(s) = closest(name, &known) {
                reason.push_str(&format!("; did you mean '{s}'?"));
            }
            reason.push_str(&format!(" (known keys: {})", known.join(", ")));
            problems.push(Some(k.span()), self.key_path(name), reason);
        }
    }

    /// Report key `k` with `reason` when `ok` is false.
    pub(super) fn ensure(
        &self,
        problems: &mut Problems,
        ok: bool,
        k: &str,
        reason: impl Into<String>,
    ) {
        if !ok {
            problems.push(self.span_of(k), self.key_path(k), reason);
        }
    }

    /// Report key `k` unless its value `v` (when read) is positive; `unit` for the message.
    pub(super) fn check_positive(
        &self,
        problems: &mut Problems,
        k: &str,
        v: Option<f64>,
        unit: &str,
    ) {
        self.check_bound(problems, k, v, |x| x > 0.0, "must be positive", unit);
    }

    /// Report key `k` if its value `v` (when read) is negative; `unit` for the message.
    pub(super) fn check_non_negative(
        &self,
        problems: &mut Problems,
        k: &str,
        v: Option<f64>,
        unit: &str,
    ) {
        self.check_bound(problems, k, v, |x| x >= 0.0, "must not be negative", unit);
    }

    /// Report key `k` as "`rule`, found <v in `unit`>" unless its value `v` (when read)
    /// `holds`.
    fn check_bound(
        &self,
        problems: &mut Problems,
        k: &str,
        v: Option<f64>,
        holds: impl Fn(f64) -> bool,
        rule: &str,
        unit: &str,
    ) {
        if let Some(x) = v {
            let reason = format!("{rule}, found {}", format_in(x, unit));
            self.ensure(problems, holds(x), k, reason);
        }
    }

    /// Report the angle `k` unless its value `v` (rad, when read) lies in [0, 90) deg;
    /// a bare number (radians) gets a hint to write the unit.
    pub(super) fn check_angle_below_90(&self, problems: &mut Problems, k: &str, v: Option<f64>) {
        let Some(x) = v else { return };
        let deg = x.to_degrees();
        if (0.0..90.0).contains(&deg) {
            return;
        }
        let bare = self
            .map
            .get(k)
            .is_some_and(|v| matches!(v.get_ref(), DeValue::Integer(_) | DeValue::Float(_)));
        let hint = if bare {
            format!(
                " (a bare number is in radians: write e.g. \"{} deg\")",
                format_in(x, "")
            )
        } else {
            String::new()
        };
        problems.push(
            self.span_of(k),
            self.key_path(k),
            format!(
                "must be in [0, 90) deg, found {}{hint}",
                format_in(x, "deg")
            ),
        );
    }
}

/// The known key nearest to `name` by edit distance, if near enough.
fn closest<'k>(name: &str, keys: &[&'k str]) -> Option<&'k str> {
    let lower = name.to_lowercase();
    keys.iter()
        .map(|k| (edit_distance(&lower, &k.to_lowercase()), *k))
        .filter(|(d, k)| *d <= 2.max(k.len() / 4))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// Levenshtein distance between `a` and `b`, in characters.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_and_suggestion() {
        assert_eq!(edit_distance("sigma_hh", "sigma_h"), 1);
        assert_eq!(
            closest("poison_ratio", &["poisson_ratio", "density"]),
            Some("poisson_ratio")
        );
        assert_eq!(closest("zzz", &["poisson_ratio"]), None);
    }
}
