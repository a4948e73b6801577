//! Reading a record from CSV.
//!
//! # Layout
//! The first line that is neither empty nor a comment (a line starting with `#`) is the
//! header. It names the columns `time`, `pressure` and `rate` in any order (case and spaces,
//! `_` and `-` ignored; `injectionRate`, `injection_rate`, `flowrate` and `q` are accepted
//! for the rate, `t` and `p` for time and pressure, as in the FORGE records). Other columns
//! are ignored. A unit may follow a name in brackets or parentheses: `pressure [psi]`,
//! `pressure (MPa)`, `rate [L/min]`, `time (min)`, `time [h]` (the table is in
//! [`crate::units`]). Every row has as many fields as the header.
//!
//! # Separator
//! Fields are separated by a comma, a semicolon or a tab: of the three, the one that splits
//! the header line into the most fields (outside double quotes), ties in the order `,` `;`
//! tab, so that a header of one column is read as comma-separated. Numbers use a decimal
//! point (`12.5`; `12,5` is not a number).
//!
//! # Time
//! The time column is either all numbers or all ISO 8601 timestamps, as its first sample
//! says:
//! - numbers are in the unit of the header or of [`CsvUnits::time`], seconds without one;
//! - timestamps `2022-04-19T14:03:07`, `2022-04-19 14:03:07`, `2022-04-19T14:03:07.250Z`,
//!   `2022-04-19T16:03:07+02:00` (a space or `T` between date and time, an optional fraction
//!   of a second, an optional offset `Z`, `+hh:mm`, `-hh:mm`, `+hhmm` or `+hh`) become the
//!   seconds since the first sample, each with its own offset, so that samples either side of
//!   an offset change subtract correctly; a timestamp without an offset is taken as written.
//!   A unit in the header or given for such a column is not used (`time (UTC)` is accepted).
//!
//! # Errors
//! Errors name the line (1-based, the header is line 1) and, for a field, the column by its
//! position (1-based) and header cell:
//! ```text
//! line 7, column 1 (time): `14:03:xx` is neither a number nor an ISO 8601 timestamp
//! ```

mod timestamp;

use std::path::Path;

use crate::units::{self, Quantity};
use crate::{Column, Location, Record, XlotError};

/// Units for the columns whose header gives none (see [`crate::units`] for the table). A
/// unit given here and a different one in the header is an error; the same unit in both
/// is accepted.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CsvUnits {
    /// Unit of the time column, e.g. `"s"`, `"min"` or `"h"`. Without it and without a unit in
    /// the header, seconds. Not used when the column holds timestamps.
    pub time: Option<String>,
    /// Unit of the pressure column, e.g. `"psi"`, `"MPa"`, `"bar"`. Required when the header
    /// has none.
    pub pressure: Option<String>,
    /// Unit of the rate column, e.g. `"cc/s"`, `"L/min"`, `"bbl/min"`. Required when the
    /// header has none.
    pub rate: Option<String>,
}

/// Read a record from a CSV file (see [`parse_csv`] for the format).
pub fn read_csv(path: impl AsRef<Path>, units: &CsvUnits) -> Result<Record, XlotError> {
    read_csv_with_units(path, units).map(|(r, _)| r)
}

/// [`read_csv`], also returning the units the columns were read in (from the header, from
/// `units`, or seconds by default and for timestamps for time), every field `Some`.
pub fn read_csv_with_units(
    path: impl AsRef<Path>,
    units: &CsvUnits,
) -> Result<(Record, CsvUnits), XlotError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| XlotError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_csv_with_units(&text, units)
}

/// Split a header cell into its normalised name and its unit, if any: `pressure [psi]` is
/// `("pressure", Some("psi"))`.
fn split_header(cell: &str) -> (String, Option<String>) {
    let cell = cell.trim();
    let (name, unit) = match (cell.find(['[', '(']), cell.chars().last()) {
        (Some(open), Some(']' | ')')) => {
            let unit = cell[open + 1..cell.len() - 1].trim().to_string();
            (&cell[..open], (!unit.is_empty()).then_some(unit))
        }
        _ => (cell, None),
    };
    let name = name
        .chars()
        .filter(|c| !(c.is_whitespace() || *c == '_' || *c == '-'))
        .collect::<String>()
        .to_lowercase();
    (name, unit)
}

fn quantity_of(name: &str) -> Option<Quantity> {
    match name {
        "time" | "t" => Some(Quantity::Time),
        "pressure" | "p" => Some(Quantity::Pressure),
        "rate" | "injectionrate" | "flowrate" | "q" => Some(Quantity::Rate),
        _ => None,
    }
}

fn column_name(q: Quantity) -> &'static str {
    match q {
        Quantity::Time => "time",
        Quantity::Pressure => "pressure",
        Quantity::Rate => "rate",
    }
}

/// The SI factor of a column from its header unit and the caller's unit, and that unit.
fn column_factor(
    q: Quantity,
    header: Option<&str>,
    given: Option<&str>,
) -> Result<(f64, String), XlotError> {
    let column = column_name(q);
    let unit = match (header, given) {
        (Some(h), Some(g)) if units::normalise(h) != units::normalise(g) => {
            return Err(XlotError::UnitConflict {
                column,
                header: h.to_string(),
                given: g.to_string(),
            })
        }
        (Some(u), _) | (None, Some(u)) => u,
        (None, None) if q == Quantity::Time => "s",
        (None, None) => {
            return Err(XlotError::MissingUnit {
                column,
                example: if q == Quantity::Pressure {
                    "psi"
                } else {
                    "cc/s"
                },
            })
        }
    };
    let f = units::factor(q, unit).ok_or_else(|| XlotError::UnknownUnit {
        column,
        unit: unit.to_string(),
        known: units::known(q),
    })?;
    Ok((f, unit.to_string()))
}

/// The field separator of `text`: of `,`, `;` and tab, the one that splits the header line
/// (the first line neither empty nor a `#` comment) into the most fields outside double
/// quotes; ties go to the first in that order.
fn detect_delimiter(text: &str) -> u8 {
    let header = text
        .split(['\n', '\r'])
        .map(|l| l.trim_start_matches('\u{feff}'))
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    let count = |d: u8| {
        let mut quoted = false;
        header
            .bytes()
            .filter(|&b| {
                if b == b'"' {
                    quoted = !quoted;
                }
                b == d && !quoted
            })
            .count()
    };
    let mut best = (b',', count(b','));
    for d in [b';', b'\t'] {
        let n = count(d);
        if n > best.1 {
            best = (d, n);
        }
    }
    best.0
}

/// A time field: a number in the column's unit, or an ISO 8601 timestamp.
#[derive(Debug, Clone, Copy)]
enum TimeField {
    Number(f64),
    Stamp(timestamp::Instant),
}

impl TimeField {
    fn parse(text: &str) -> Option<Self> {
        match text.parse::<f64>() {
            Ok(v) => Some(TimeField::Number(v)),
            Err(_) => timestamp::parse(text).map(TimeField::Stamp),
        }
    }

    fn kind(self) -> &'static str {
        match self {
            TimeField::Number(_) => "a number",
            TimeField::Stamp(_) => "an ISO 8601 timestamp",
        }
    }
}

/// Parse a record from CSV text, converting each column to SI with the unit of its header or
/// of `units`.
///
/// The header names the columns `time`, `pressure` and `rate`, each with an optional unit
/// (`pressure [psi]`, `time (min)`). Fields are separated by a comma, a semicolon or a tab,
/// whichever splits the header into the most fields (ties in that order); numbers use a
/// decimal point. The time column is all numbers, in its unit (seconds without one), or all
/// ISO 8601 timestamps (`2022-04-19T14:03:07.250Z`, `2022-04-19 16:03:07+02:00`), read as
/// seconds since the first sample. Lines starting with `#` are comments.
///
/// Errors name the line (1-based, the header is line 1) and the column: a missing column, a
/// column without a unit, an unknown unit, a field that is not a number or not finite, a time
/// that is neither a number nor a timestamp, a time column mixing both, a row with the wrong
/// number of fields, a time that does not increase.
pub fn parse_csv(text: &str, units: &CsvUnits) -> Result<Record, XlotError> {
    parse_csv_with_units(text, units).map(|(r, _)| r)
}

/// [`parse_csv`], also returning the units the columns were read in, every field `Some`
/// (`s` for a time column of timestamps).
pub fn parse_csv_with_units(text: &str, units: &CsvUnits) -> Result<(Record, CsvUnits), XlotError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .delimiter(detect_delimiter(text))
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let csv_error = |e: csv::Error| XlotError::Csv {
        at: Location::Line(e.position().map_or(1, |p| p.line())),
        message: e.to_string(),
    };
    let header = reader.headers().map_err(csv_error)?.clone();
    // Column index, header cell and header unit of time, pressure and rate.
    let mut cols: [Option<(usize, String, Option<String>)>; 3] = [None, None, None];
    let order = [Quantity::Time, Quantity::Pressure, Quantity::Rate];
    for (i, cell) in header.iter().enumerate() {
        let (name, unit) = split_header(cell);
        let Some(q) = quantity_of(&name) else {
            continue;
        };
        let k = order.iter().position(|&o| o == q).unwrap_or(0);
        if let Some((_, first, _)) = &cols[k] {
            return Err(XlotError::DuplicateColumn {
                column: column_name(q),
                first: first.clone(),
                second: cell.trim().to_string(),
            });
        }
        cols[k] = Some((i, cell.trim().to_string(), unit));
    }
    let found = header.iter().collect::<Vec<_>>().join(", ");
    let mut index = [0usize; 3];
    let mut columns: [Column; 3] = std::array::from_fn(|k| Column::Record(column_name(order[k])));
    let mut header_units: [Option<String>; 3] = Default::default();
    let given = [&units.time, &units.pressure, &units.rate];
    for k in 0..3 {
        let Some((i, cell, unit)) = &cols[k] else {
            return Err(XlotError::MissingColumn {
                column: column_name(order[k]),
                found,
            });
        };
        index[k] = *i;
        columns[k] = Column::Csv {
            position: i + 1,
            header: cell.clone(),
        };
        header_units[k].clone_from(unit);
    }
    // The SI factor and unit of a column. The time column's are only needed (and their
    // errors only reported) when it holds numbers.
    let unit_of =
        |k: usize| column_factor(order[k], header_units[k].as_deref(), given[k].as_deref());
    let mut factor = [1.0f64; 3];
    let mut used: [String; 3] = Default::default();
    for k in 1..3 {
        (factor[k], used[k]) = unit_of(k)?;
    }

    let mut values: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut lines = Vec::new();
    // The first sample's time and line.
    let mut first: Option<(TimeField, u64)> = None;
    for row in reader.records() {
        let row = row.map_err(csv_error)?;
        let line = row.position().map_or(0, |p| p.line());
        let at = Location::Line(line);
        let field = |k: usize| row.get(index[k]).unwrap_or("");
        let text = field(0);
        let t = TimeField::parse(text).ok_or_else(|| XlotError::BadTime {
            at,
            column: columns[0].clone(),
            text: text.to_string(),
        })?;
        let (t0, first_line) = match first {
            Some(f) => f,
            None => {
                if let TimeField::Number(_) = t {
                    (factor[0], used[0]) = unit_of(0)?;
                } else {
                    used[0] = "s".into();
                }
                *first.insert((t, line))
            }
        };
        let time = match (t0, t) {
            (TimeField::Number(_), TimeField::Number(v)) => v * factor[0],
            (TimeField::Stamp(t0), TimeField::Stamp(t)) => t.seconds_since(t0),
            _ => {
                return Err(XlotError::MixedTime {
                    at,
                    column: columns[0].clone(),
                    text: text.to_string(),
                    kind: t.kind(),
                    first: t0.kind(),
                    first_line,
                })
            }
        };
        values[0].push(time);
        for k in 1..3 {
            let text = field(k);
            let v: f64 = text.parse().map_err(|_| XlotError::BadNumber {
                at,
                column: columns[k].clone(),
                text: text.to_string(),
            })?;
            values[k].push(v * factor[k]);
        }
        lines.push(line);
    }
    if first.is_none() {
        used[0] = unit_of(0)?.1;
    }
    let [time, pressure, rate] = values;
    let record = Record::new(time, pressure, rate).map_err(|e| relocate(e, &lines, &columns))?;
    let [time, pressure, rate] = used.map(Some);
    Ok((
        record,
        CsvUnits {
            time,
            pressure,
            rate,
        },
    ))
}

/// A record error at a sample and a record column, moved to the CSV line of that sample and
/// the CSV column of that quantity (`columns` in the order time, pressure, rate).
fn relocate(e: XlotError, lines: &[u64], columns: &[Column; 3]) -> XlotError {
    let line = |at: Location| match at {
        Location::Sample(i) => lines.get(i).map_or(at, |&l| Location::Line(l)),
        other => other,
    };
    let column = |c: Column| match c {
        Column::Record(name) => ["time", "pressure", "rate"]
            .iter()
            .position(|&n| n == name)
            .map_or(Column::Record(name), |k| columns[k].clone()),
        other => other,
    };
    match e {
        XlotError::NotFinite {
            at,
            column: c,
            value,
        } => XlotError::NotFinite {
            at: line(at),
            column: column(c),
            value,
        },
        XlotError::TimeNotIncreasing {
            at,
            column: c,
            time,
            previous,
        } => XlotError::TimeNotIncreasing {
            at: line(at),
            column: column(c),
            time,
            previous,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_cells() {
        assert_eq!(
            split_header(" pressure [psi] "),
            ("pressure".into(), Some("psi".into()))
        );
        assert_eq!(
            split_header("Injection Rate (L/min)"),
            ("injectionrate".into(), Some("L/min".into()))
        );
        assert_eq!(
            split_header("injectionRate"),
            ("injectionrate".into(), None)
        );
        assert_eq!(split_header("time []"), ("time".into(), None));
    }

    #[test]
    fn delimiter_from_the_header() {
        assert_eq!(detect_delimiter("time,pressure,rate\n1;2;3\n"), b',');
        assert_eq!(
            detect_delimiter("# a; b; c; d\n\ntime;pressure;rate\n"),
            b';'
        );
        assert_eq!(
            detect_delimiter("\u{feff}time\tpressure [psi]\trate\r\n"),
            b'\t'
        );
        // Most fields wins; ties go to the comma, then the semicolon.
        assert_eq!(detect_delimiter("t;p,x;q\n"), b';');
        assert_eq!(detect_delimiter("t;p,q\n"), b',');
        assert_eq!(detect_delimiter("t;p\tq\n"), b';');
        assert_eq!(detect_delimiter("time\n"), b',');
        assert_eq!(detect_delimiter(""), b',');
        // Separators inside double quotes do not count.
        assert_eq!(
            detect_delimiter("\"rate, total [L/s]\";\"p, gauge\";t\n"),
            b';'
        );
    }
}
