//! Key paths into a case's TOML tree: `stress.sigma_H`, `schedule[0].rate`,
//! `schedule.rate`.
//!
//! A path is segments separated by `.`, each a key (letters, digits, `_`, `-`) with an
//! optional array index `[n]` (counting from 0). A segment that names an array of tables
//! without an index (`schedule.rate`) stands for every element that has the rest of the
//! path with a non-zero value: the injection stages of a schedule, not its shut-ins.
//!
//! Aliases: `rock.E`, `rock.nu` and `rock.T` are `rock.youngs_modulus`,
//! `rock.poisson_ratio` and `rock.tensile_strength`.

use std::fmt;

use blockfrac_case::units::parse_quantity;
use toml::{Table, Value};

/// Short names accepted for case keys.
const ALIASES: [(&str, &str); 3] = [
    ("rock.E", "rock.youngs_modulus"),
    ("rock.nu", "rock.poisson_ratio"),
    ("rock.T", "rock.tensile_strength"),
];

/// One segment of a path: a key, with an index when it names one element of an array.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Segment {
    key: String,
    index: Option<usize>,
}

/// A parsed key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPath {
    /// The path as the case spells it (aliases resolved), e.g. `stress.sigma_H`.
    text: String,
    segments: Vec<Segment>,
}

/// One step of a concrete location in the tree.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A concrete location: every array index given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    steps: Vec<Step>,
}

impl fmt::Display for Location {
    /// As the case parser names keys: `schedule[0].rate`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.steps.iter().enumerate() {
            match s {
                Step::Key(k) => {
                    if i > 0 {
                        f.write_str(".")?;
                    }
                    f.write_str(k)?;
                }
                Step::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl KeyPath {
    /// Parse a path; the reason when it is malformed.
    pub fn parse(text: &str) -> Result<KeyPath, String> {
        let t = text.trim();
        let t = ALIASES
            .iter()
            .find(|(a, _)| *a == t)
            .map_or(t, |(_, full)| *full);
        if t.is_empty() {
            return Err("an empty key path".into());
        }
        let mut segments = Vec::new();
        for part in t.split('.') {
            let (key, index) = match part.split_once('[') {
                Some((k, rest)) => {
                    let n = rest
                        .strip_suffix(']')
                        .and_then(|n| n.parse::<usize>().ok())
                        .ok_or_else(|| {
                            format!("'{part}' in '{t}': an index is written [n], n from 0")
                        })?;
                    (k, Some(n))
                }
                None => (part, None),
            };
            if key.is_empty()
                || !key
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(format!(
                    "'{part}' in '{t}' is not a key (letters, digits, _ and -, segments separated by '.')"
                ));
            }
            segments.push(Segment {
                key: key.to_string(),
                index,
            });
        }
        Ok(KeyPath {
            text: t.to_string(),
            segments,
        })
    }

    /// The locations this path stands for in `table`. The last key need not exist
    /// (setting it adds it) unless the path goes through an array without an index,
    /// which selects the elements where the rest of the path is present and non-zero.
    pub fn locate(&self, table: &Table) -> Result<Vec<Location>, String> {
        let mut found = Vec::new();
        locate_in(
            table,
            &self.segments,
            Vec::new(),
            false,
            &self.text,
            &mut found,
        )?;
        // Through an array without an index: only the elements that have the value,
        // non-zero.
        let out: Vec<Location> = found
            .into_iter()
            .filter(|(loc, every)| !every || loc.get(table).is_some_and(non_zero))
            .map(|(loc, _)| loc)
            .collect();
        if out.is_empty() {
            return Err(format!(
                "'{}' selects nothing: no element has this key with a non-zero value",
                self.text
            ));
        }
        Ok(out)
    }
}

/// Collect the locations of `segs` under `table` (reached by `at`); `every` is set once
/// the path went through an array without an index.
fn locate_in(
    table: &Table,
    segs: &[Segment],
    mut at: Vec<Step>,
    every: bool,
    path: &str,
    out: &mut Vec<(Location, bool)>,
) -> Result<(), String> {
    let Some((seg, rest)) = segs.split_first() else {
        return Ok(());
    };
    let here = if at.is_empty() {
        "the top level".to_string()
    } else {
        format!("[{}]", Location { steps: at.clone() })
    };
    let value = table.get(&seg.key);
    at.push(Step::Key(seg.key.clone()));
    if rest.is_empty() && seg.index.is_none() {
        // The key itself: it may be added.
        if let Some(Value::Table(_)) = value {
            return Err(format!(
                "'{path}' names the table [{}], not a value",
                Location { steps: at }
            ));
        }
        out.push((Location { steps: at }, every));
        return Ok(());
    }
    let Some(value) = value else {
        return Err(format!(
            "unknown key path '{path}': the base case has no '{}' in {here}",
            seg.key
        ));
    };
    match (value, seg.index) {
        (Value::Array(items), Some(n)) => {
            let item = items.get(n).ok_or_else(|| {
                format!(
                    "'{path}': [{}] has {} elements, so no index {n}",
                    Location { steps: at.clone() },
                    items.len()
                )
            })?;
            at.push(Step::Index(n));
            if rest.is_empty() {
                out.push((Location { steps: at }, every));
                return Ok(());
            }
            match item {
                Value::Table(t) => locate_in(t, rest, at, every, path, out),
                _ => Err(format!(
                    "'{path}': {} is not a table",
                    Location { steps: at }
                )),
            }
        }
        (Value::Array(items), None) => {
            if rest.is_empty() {
                return Err(format!("'{path}' names an array, not a value"));
            }
            for (n, item) in items.iter().enumerate() {
                let Value::Table(t) = item else {
                    return Err(format!(
                        "'{path}': the elements of [{}] are not tables",
                        Location { steps: at.clone() }
                    ));
                };
                let mut steps = at.clone();
                steps.push(Step::Index(n));
                locate_in(t, rest, steps, true, path, out)?;
            }
            Ok(())
        }
        (Value::Table(t), None) => locate_in(t, rest, at, every, path, out),
        (_, Some(_)) => Err(format!(
            "'{path}': {} is not an array",
            Location { steps: at }
        )),
        (_, None) => Err(format!(
            "'{path}': {} is a value, not a table",
            Location { steps: at }
        )),
    }
}

/// Whether a case value is a number (or quantity string) other than zero.
fn non_zero(v: &Value) -> bool {
    match v {
        Value::Integer(i) => *i != 0,
        Value::Float(f) => *f != 0.0,
        Value::String(s) => parse_quantity(s).is_ok_and(|q| q.value != 0.0),
        _ => false,
    }
}

impl Location {
    /// The value at this location, if present.
    pub fn get<'t>(&self, table: &'t Table) -> Option<&'t Value> {
        let mut tbl = Some(table);
        let mut cur: Option<&Value> = None;
        for s in &self.steps {
            cur = match (s, tbl, cur) {
                (Step::Key(k), Some(t), _) => t.get(k),
                (Step::Index(n), _, Some(Value::Array(a))) => a.get(*n),
                _ => None,
            };
            tbl = match cur {
                Some(Value::Table(t)) => Some(t),
                _ => None,
            };
        }
        cur
    }

    /// Set the value at this location (the last key is added if absent). Locations come
    /// from [`KeyPath::locate`] on the same tree, so every step but the last exists.
    pub fn set(&self, table: &mut Table, value: Value) -> Result<(), String> {
        let Some((last, init)) = self.steps.split_last() else {
            return Err("an empty location".into());
        };
        let mut cur: &mut Value = match init.first() {
            Some(Step::Key(k)) => table
                .get_mut(k)
                .ok_or_else(|| format!("{self}: no '{k}'"))?,
            Some(Step::Index(_)) => return Err(format!("{self}: starts with an index")),
            None => {
                return match last {
                    Step::Key(k) => {
                        table.insert(k.clone(), value);
                        Ok(())
                    }
                    Step::Index(_) => Err(format!("{self}: starts with an index")),
                }
            }
        };
        for s in &init[1..] {
            cur = match (s, cur) {
                (Step::Key(k), Value::Table(t)) => {
                    t.get_mut(k).ok_or_else(|| format!("{self}: no '{k}'"))?
                }
                (Step::Index(n), Value::Array(a)) => {
                    a.get_mut(*n).ok_or_else(|| format!("{self}: no [{n}]"))?
                }
                _ => return Err(format!("{self}: the tree does not have this shape")),
            };
        }
        match (last, cur) {
            (Step::Key(k), Value::Table(t)) => {
                t.insert(k.clone(), value);
                Ok(())
            }
            (Step::Index(n), Value::Array(a)) if *n < a.len() => {
                a[*n] = value;
                Ok(())
            }
            _ => Err(format!("{self}: the tree does not have this shape")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> Table {
        r#"
            [stress]
            sigma_H = "40 MPa"
            [[schedule]]
            rate = "0.5 L/s"
            duration = "60 s"
            [[schedule]]
            rate = 0.0
            duration = "120 s"
            [[schedule]]
            rate = "0.5 L/s"
            duration = "40 s"
        "#
        .parse()
        .unwrap()
    }

    fn names(p: &str) -> Vec<String> {
        KeyPath::parse(p)
            .unwrap()
            .locate(&doc())
            .unwrap()
            .iter()
            .map(|l| l.to_string())
            .collect()
    }

    #[test]
    fn paths_name_tables_elements_and_every_injection_stage() {
        assert_eq!(names("stress.sigma_H"), ["stress.sigma_H"]);
        assert_eq!(names("stress.azimuth"), ["stress.azimuth"]);
        assert_eq!(names("schedule[1].rate"), ["schedule[1].rate"]);
        // Without an index: the stages with a non-zero rate (not the shut-in).
        assert_eq!(
            names("schedule.rate"),
            ["schedule[0].rate", "schedule[2].rate"]
        );
        assert_eq!(
            names("schedule.duration"),
            [
                "schedule[0].duration",
                "schedule[1].duration",
                "schedule[2].duration"
            ]
        );
    }

    #[test]
    fn bad_paths_say_what_is_wrong() {
        let err = |p: &str| {
            KeyPath::parse(p)
                .and_then(|k| k.locate(&doc()))
                .unwrap_err()
        };
        assert!(
            err("stres.sigma_H").contains("no 'stres'"),
            "{}",
            err("stres.sigma_H")
        );
        assert!(err("schedule[5].rate").contains("3 elements"));
        assert!(err("stress").contains("names the table"));
        assert!(err("stress.sigma_H.x").contains("is a value"));
        assert!(err("schedule.pressure").contains("selects nothing"));
        assert!(err("stress..x").contains("is not a key"));
        assert!(err("schedule[x].rate").contains("index"));
    }

    #[test]
    fn set_changes_only_the_location() {
        let mut d = doc();
        for loc in KeyPath::parse("schedule.rate").unwrap().locate(&d).unwrap() {
            loc.set(&mut d, Value::String("1 L/s".into())).unwrap();
        }
        let s = d["schedule"].as_array().unwrap();
        assert_eq!(s[0]["rate"].as_str(), Some("1 L/s"));
        assert_eq!(s[1]["rate"].as_float(), Some(0.0));
        assert_eq!(s[2]["rate"].as_str(), Some("1 L/s"));
        let loc = KeyPath::parse("rock.E").unwrap();
        assert_eq!(loc.to_string(), "rock.youngs_modulus");
        let az = &KeyPath::parse("stress.azimuth")
            .unwrap()
            .locate(&d)
            .unwrap()[0];
        assert!(az.get(&d).is_none());
        az.set(&mut d, Value::String("30 deg".into())).unwrap();
        assert_eq!(az.get(&d).and_then(Value::as_str), Some("30 deg"));
    }
}
