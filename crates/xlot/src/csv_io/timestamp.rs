//! ISO 8601 timestamps of a time column.
//!
//! Accepted: `YYYY-MM-DDThh:mm:ss`, with a space (or `t`) instead of `T`, an optional
//! fraction of a second `.f...` (any number of digits) and an optional offset `Z`, `+hh:mm`,
//! `-hh:mm`, `+hhmm` or `+hh`. A timestamp without an offset is taken as written, as if it
//! were UTC. The instant is
//! $$ t = 86400\,d(Y, M, D) + 3600\,h + 60\,m + s - \text{offset}, $$
//! with $d$ the days from 1970-01-01 of the proleptic Gregorian calendar ([`days_from_civil`]),
//! so that two timestamps on either side of an offset change subtract correctly.

/// An instant: whole seconds since 1970-01-01T00:00:00Z and the fraction of a second, kept
/// apart so that differences keep the fraction's digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Instant {
    /// Whole seconds since 1970-01-01T00:00:00Z.
    secs: i64,
    /// Fraction of a second, in [0, 1).
    frac: f64,
}

impl Instant {
    /// Seconds from `earlier` to `self` (negative when `self` is before).
    pub(crate) fn seconds_since(self, earlier: Instant) -> f64 {
        (self.secs - earlier.secs) as f64 + (self.frac - earlier.frac)
    }
}

/// Days from 1970-01-01 to the date `y-m-d` of the proleptic Gregorian calendar (negative
/// before 1970), for `1 <= m <= 12` and `1 <= d <= 31` (H. Hinnant's `days_from_civil`: the
/// year is counted from March, so that the leap day ends it).
pub(crate) fn days_from_civil(y: i64, m: u32, d: u32) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y.rem_euclid(400); // [0, 399]
    let mp = i64::from((m + 9) % 12); // March = 0
    let doy = (153 * mp + 2) / 5 + i64::from(d) - 1; // [0, 365]
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy; // [0, 146096]
    era * 146_097 + doe - 719_468
}

/// Days in month `m` of year `y`.
fn days_in_month(y: i64, m: u32) -> u32 {
    match m {
        4 | 6 | 9 | 11 => 30,
        2 if (y % 4 == 0 && y % 100 != 0) || y % 400 == 0 => 29,
        2 => 28,
        _ => 31,
    }
}

/// A cursor over the bytes of a timestamp.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    /// The next `n` bytes as a decimal number, if they are all digits.
    fn digits(&mut self, n: usize) -> Option<u32> {
        let s = self.bytes.get(self.at..self.at + n)?;
        if !s.iter().all(u8::is_ascii_digit) {
            return None;
        }
        self.at += n;
        Some(s.iter().fold(0, |v, &b| 10 * v + u32::from(b - b'0')))
    }

    /// Consume the next byte if it is one of `set`, returning it.
    fn eat(&mut self, set: &[u8]) -> Option<u8> {
        let b = *self.bytes.get(self.at)?;
        set.contains(&b).then(|| {
            self.at += 1;
            b
        })
    }

    fn done(&self) -> bool {
        self.at == self.bytes.len()
    }
}

/// Parse an ISO 8601 timestamp (formats in the module doc), `None` when `text` is not one or
/// names no valid date and time (month 13, 30 February, 24:00:00, an offset over 23:59).
pub(crate) fn parse(text: &str) -> Option<Instant> {
    let mut c = Cursor {
        bytes: text.as_bytes(),
        at: 0,
    };
    let year = c.digits(4)?;
    c.eat(b"-")?;
    let month = c.digits(2)?;
    c.eat(b"-")?;
    let day = c.digits(2)?;
    c.eat(b"Tt ")?;
    let hour = c.digits(2)?;
    c.eat(b":")?;
    let minute = c.digits(2)?;
    c.eat(b":")?;
    let second = c.digits(2)?;
    let mut frac = 0.0;
    if c.eat(b".").is_some() {
        let start = c.at;
        while c.digits(1).is_some() {}
        let digits = text.get(start..c.at).filter(|d| !d.is_empty())?;
        frac = format!("0.{digits}").parse().ok()?;
    }
    let mut offset = 0i64;
    if c.eat(b"Zz").is_none() {
        if let Some(sign) = c.eat(b"+-") {
            let oh = c.digits(2)?;
            let om = if c.eat(b":").is_some() {
                c.digits(2)?
            } else {
                c.digits(2).unwrap_or(0)
            };
            if oh > 23 || om > 59 {
                return None;
            }
            offset = i64::from(oh * 3600 + om * 60);
            if sign == b'-' {
                offset = -offset;
            }
        }
    }
    let y = i64::from(year);
    let valid = c.done()
        && (1..=12).contains(&month)
        && day >= 1
        && day <= days_in_month(y, month)
        && hour <= 23
        && minute <= 59
        && second <= 59;
    if !valid {
        return None;
    }
    let secs = 86_400 * days_from_civil(y, month, day)
        + i64::from(hour * 3600 + minute * 60 + second)
        - offset;
    Some(Instant { secs, frac })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_days() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(1969, 12, 31), -1);
        assert_eq!(days_from_civil(2000, 3, 1), 11_017);
        // 2022-04-19 is 19101 days after 1970-01-01 (1650326400 s).
        assert_eq!(days_from_civil(2022, 4, 19), 19_101);
        // Leap days: 2000 is a leap year, 1900 and 2100 are not.
        assert_eq!(
            days_from_civil(2000, 3, 1) - days_from_civil(2000, 2, 28),
            2
        );
        assert_eq!(
            days_from_civil(2100, 3, 1) - days_from_civil(2100, 2, 28),
            1
        );
        assert_eq!(
            days_from_civil(1900, 3, 1) - days_from_civil(1900, 2, 28),
            1
        );
        // Consecutive dates over four centuries are one day apart.
        let mut prev = days_from_civil(1899, 12, 31);
        for y in 1900..2300 {
            for m in 1..=12 {
                for d in 1..=days_in_month(y, m) {
                    let n = days_from_civil(y, m, d);
                    assert_eq!(n, prev + 1, "{y}-{m}-{d}");
                    prev = n;
                }
            }
        }
    }

    #[test]
    fn forms_and_offsets() {
        let t = |s: &str| parse(s).unwrap_or_else(|| panic!("{s}"));
        let base = t("2022-04-19T14:03:07");
        assert_eq!(base.secs, 1_650_376_987);
        assert_eq!(base.frac, 0.0);
        assert_eq!(t("2022-04-19 14:03:07"), base);
        assert_eq!(t("2022-04-19t14:03:07z"), base);
        assert_eq!(t("2022-04-19T14:03:07Z"), base);
        assert_eq!(t("2022-04-19T14:03:07+00:00"), base);
        assert_eq!(t("2022-04-19T14:03:07.250Z").seconds_since(base), 0.25);
        // 16:03:07 at +02:00 and 07:33:07 at -06:30 are 14:03:07 UTC.
        assert_eq!(t("2022-04-19T16:03:07+02:00"), base);
        assert_eq!(t("2022-04-19T16:03:07+0200"), base);
        assert_eq!(t("2022-04-19T16:03:07+02"), base);
        assert_eq!(t("2022-04-19T07:33:07-06:30"), base);
        assert_eq!(t("2022-04-20 00:00:00").seconds_since(base), 35_813.0);
    }

    #[test]
    fn not_timestamps() {
        for s in [
            "",
            "12.5",
            "2022-04-19",
            "14:03:07",
            "2022-04-19T14:03",
            "2022-04-19T14:03:xx",
            "2022-04-19T14:03:07.",
            "2022-04-19T14:03:07.5.5",
            "2022-04-19T14:03:07 Z",
            "2022-04-19T14:03:07+2:00",
            "2022-04-19T14:03:07+02:0",
            "2022-04-19T14:03:07+24:00",
            "2022-04-19T24:00:00",
            "2022-04-19T14:60:00",
            "2022-04-19T14:03:60",
            "2022-13-01T00:00:00",
            "2022-00-01T00:00:00",
            "2022-02-29T00:00:00",
            "2022-04-31T00:00:00",
            "2022-04-00T00:00:00",
            "22-04-19T14:03:07",
            "2022/04/19 14:03:07",
            "2022-04-19T14:03:07é",
            "２022-04-19T14:03:07",
        ] {
            assert_eq!(parse(s), None, "{s}");
        }
        assert!(parse("2024-02-29T00:00:00").is_some());
    }
}
