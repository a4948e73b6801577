//! Physical quantities with units: `"30 MPa"`, `"0.5 L/s"`, `"3 bbl/min"`, `"1 cP"`.
//!
//! A quantity is a number followed by a unit expression. The expression is a product of
//! terms, each a unit symbol with an optional integer exponent (`m3`, `m^3`, `s-1`,
//! `m^-1`). Terms are separated by `*`, `.`, `·` or white space (juxtaposition); a single
//! `/` puts every term after it in the denominator (`kg/m3`, `Pa.s`, `J/m2`, `MPa/m`,
//! `kg/m s` = kg m^-1 s^-1). At most one `/` is allowed, so `a/b/c` is refused as
//! ambiguous.
//!
//! Symbols: SI symbols take the prefixes `T G M k h c m u µ n p` (`kPa`, `GPa`, `mm`,
//! `um`, `µm`, `ms`, `mL`, `cP`, `mPa`); the other symbols take none. A symbol that is in
//! the table as written is never split into a prefix (so `min` is the minute, `h` the
//! hour, `d` the day, `cc` the cubic centimetre).
//!
//! | quantity | symbols |
//! |---|---|
//! | length | `m` (prefixable), `ft`, `in` |
//! | mass | `g` (prefixable: `kg`), `lb` |
//! | time | `s` (prefixable: `ms`), `min`, `h`, `d`, `day` |
//! | pressure | `Pa`, `bar` (prefixable), `psi`, `ksi`, `atm` |
//! | volume | `L`, `l` (prefixable: `mL`), `cc`, `gal` (US), `bbl` (42 US gal) |
//! | volume rate | `bpm` (bbl/min), `gpm` (US gal/min) |
//! | viscosity | `P` (poise, prefixable: `cP`) |
//! | force, energy | `N`, `J` (prefixable) |
//! | angle | `rad` (prefixable), `deg`, `°` |
//!
//! Dimensions are exponents of kg, m, s and rad. Treating the radian as a base
//! dimension is deliberate: an angle key refuses `"35 m"`, and a dimensionless key
//! refuses `"35 deg"`. Values are converted to SI (kg, m, s, rad) once, here.

use std::fmt;

/// The dimension of a quantity: integer exponents of kg, m, s and rad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// Exponent of mass (kg).
    pub mass: i8,
    /// Exponent of length (m).
    pub length: i8,
    /// Exponent of time (s).
    pub time: i8,
    /// Exponent of plane angle (rad).
    pub angle: i8,
}

impl Dimension {
    const fn new(mass: i8, length: i8, time: i8, angle: i8) -> Self {
        Dimension {
            mass,
            length,
            time,
            angle,
        }
    }
    /// No dimension (a pure number, e.g. Poisson's ratio).
    pub const DIMENSIONLESS: Dimension = Dimension::new(0, 0, 0, 0);
    /// Length, m.
    pub const LENGTH: Dimension = Dimension::new(0, 1, 0, 0);
    /// Mass, kg.
    pub const MASS: Dimension = Dimension::new(1, 0, 0, 0);
    /// Time, s.
    pub const TIME: Dimension = Dimension::new(0, 0, 1, 0);
    /// Plane angle, rad.
    pub const ANGLE: Dimension = Dimension::new(0, 0, 0, 1);
    /// Pressure or stress, Pa = kg m^-1 s^-2.
    pub const PRESSURE: Dimension = Dimension::new(1, -1, -2, 0);
    /// Stiffness per unit area (joint stiffness), Pa/m = kg m^-2 s^-2.
    pub const STIFFNESS: Dimension = Dimension::new(1, -2, -2, 0);
    /// Volume, m3.
    pub const VOLUME: Dimension = Dimension::new(0, 3, 0, 0);
    /// Volume rate, m3/s.
    pub const VOLUME_RATE: Dimension = Dimension::new(0, 3, -1, 0);
    /// Dynamic viscosity, Pa.s = kg m^-1 s^-1.
    pub const VISCOSITY: Dimension = Dimension::new(1, -1, -1, 0);
    /// Density, kg/m3.
    pub const DENSITY: Dimension = Dimension::new(1, -3, 0, 0);
    /// Compressibility, 1/Pa = kg^-1 m s^2.
    pub const COMPRESSIBILITY: Dimension = Dimension::new(-1, 1, 2, 0);
    /// Energy per unit area (fracture energy), J/m2 = kg s^-2.
    pub const ENERGY_PER_AREA: Dimension = Dimension::new(1, 0, -2, 0);
    /// Force, N = kg m s^-2.
    pub const FORCE: Dimension = Dimension::new(1, 1, -2, 0);
    /// Energy, J = kg m2 s^-2.
    pub const ENERGY: Dimension = Dimension::new(1, 2, -2, 0);

    const NAMED: [(Dimension, &'static str, &'static str); 15] = [
        (Dimension::DIMENSIONLESS, "dimensionless", ""),
        (Dimension::LENGTH, "a length", "m"),
        (Dimension::MASS, "a mass", "kg"),
        (Dimension::TIME, "a time", "s"),
        (Dimension::ANGLE, "an angle", "deg"),
        (Dimension::PRESSURE, "a pressure", "MPa"),
        (Dimension::STIFFNESS, "a stiffness per unit area", "GPa/m"),
        (Dimension::VOLUME, "a volume", "m3"),
        (Dimension::VOLUME_RATE, "a volume rate", "L/s"),
        (Dimension::VISCOSITY, "a viscosity", "cP"),
        (Dimension::DENSITY, "a density", "kg/m3"),
        (Dimension::COMPRESSIBILITY, "a compressibility", "1/GPa"),
        (
            Dimension::ENERGY_PER_AREA,
            "an energy per unit area",
            "J/m2",
        ),
        (Dimension::FORCE, "a force", "N"),
        (Dimension::ENERGY, "an energy", "J"),
    ];

    /// A phrase naming the dimension, e.g. `"a pressure"`, or `"a quantity in kg m^-1 s^-1"`
    /// for a dimension without a name.
    pub fn describe(self) -> String {
        match Self::NAMED.iter().find(|(d, _, _)| *d == self) {
            Some((_, name, _)) => (*name).to_string(),
            None => format!("a quantity in {self}"),
        }
    }

    /// A typical unit of this dimension for examples in messages (`"MPa"` for a
    /// pressure); the SI base units if the dimension has no name; empty if dimensionless.
    pub fn example_unit(self) -> String {
        match Self::NAMED.iter().find(|(d, _, _)| *d == self) {
            Some((_, _, unit)) => (*unit).to_string(),
            None => self.to_string(),
        }
    }

    fn mul(self, o: Dimension) -> Dimension {
        Dimension::new(
            self.mass.saturating_add(o.mass),
            self.length.saturating_add(o.length),
            self.time.saturating_add(o.time),
            self.angle.saturating_add(o.angle),
        )
    }

    fn pow(self, e: i8) -> Dimension {
        Dimension::new(
            self.mass.saturating_mul(e),
            self.length.saturating_mul(e),
            self.time.saturating_mul(e),
            self.angle.saturating_mul(e),
        )
    }
}

impl fmt::Display for Dimension {
    /// SI base units, e.g. `kg m^-1 s^-2`; `1` if dimensionless.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = [
            ("kg", self.mass),
            ("m", self.length),
            ("s", self.time),
            ("rad", self.angle),
        ]
        .iter()
        .filter(|(_, e)| *e != 0)
        .map(|(s, e)| {
            if *e == 1 {
                s.to_string()
            } else {
                format!("{s}^{e}")
            }
        })
        .collect();
        if parts.is_empty() {
            f.write_str("1")
        } else {
            f.write_str(&parts.join(" "))
        }
    }
}

/// A value in SI units with its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    /// The value in SI base units (kg, m, s, rad).
    pub value: f64,
    /// Its dimension.
    pub dim: Dimension,
}

/// Why a quantity string could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// The string does not start with a number.
    #[error("'{0}' does not start with a number")]
    NoNumber(String),
    /// The number is infinite or not a number after conversion.
    #[error("'{0}' is not a finite number")]
    NotFinite(String),
    /// A unit symbol that is not in the table.
    #[error("unknown unit '{symbol}' in '{text}' (known: m, ft, in, Pa, bar, psi, ksi, atm, L, cc, gal, bbl, bpm, gpm, s, min, h, day, P, g, lb, N, J, deg, rad, with SI prefixes such as k, M, G, m, u, c on SI symbols)")]
    UnknownUnit {
        /// The symbol as written.
        symbol: String,
        /// The whole quantity string.
        text: String,
    },
    /// The unit expression is malformed.
    #[error("cannot read the unit of '{text}': {reason}")]
    Syntax {
        /// The whole quantity string.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// The quantity has another dimension than the one expected.
    #[error("'{text}' is {}, expected {} (e.g. \"{}\")", found.describe(), expected.describe(), example(text, *expected))]
    WrongDimension {
        /// The whole quantity string.
        text: String,
        /// Its dimension.
        found: Dimension,
        /// The dimension the key expects.
        expected: Dimension,
    },
}

/// An example of the expected form, reusing the number the user wrote.
fn example(text: &str, expected: Dimension) -> String {
    let number = split_number(text.trim())
        .map(|(n, _)| n.trim().to_string())
        .unwrap_or_else(|| "1".to_string());
    let unit = expected.example_unit();
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

/// SI prefixes allowed on SI symbols.
const PREFIXES: [(&str, f64); 12] = [
    ("T", 1e12),
    ("G", 1e9),
    ("M", 1e6),
    ("k", 1e3),
    ("h", 1e2),
    ("c", 1e-2),
    ("m", 1e-3),
    ("u", 1e-6),
    ("µ", 1e-6), // U+00B5 micro sign
    ("μ", 1e-6), // U+03BC greek small letter mu
    ("n", 1e-9),
    ("p", 1e-12),
];

/// One pound-force per square inch, Pa (0.45359237 kg * 9.80665 m/s2 / 0.0254^2 m2).
pub const PSI: f64 = 0.453_592_37 * 9.806_65 / (0.0254 * 0.0254);
/// One US gallon, m3 (231 in3).
pub const US_GALLON: f64 = 3.785_411_784e-3;
/// One oilfield barrel, m3 (42 US gallons).
pub const BARREL: f64 = 42.0 * US_GALLON;

/// Look a symbol up: (factor to SI, dimension, takes SI prefixes).
fn symbol(sym: &str) -> Option<(f64, Dimension, bool)> {
    use Dimension as D;
    let r = match sym {
        "m" => (1.0, D::LENGTH, true),
        "ft" => (0.3048, D::LENGTH, false),
        "in" => (0.0254, D::LENGTH, false),
        "g" => (1e-3, D::MASS, true),
        "lb" => (0.453_592_37, D::MASS, false),
        "s" => (1.0, D::TIME, true),
        "min" => (60.0, D::TIME, false),
        "h" => (3600.0, D::TIME, false),
        "d" | "day" | "days" => (86_400.0, D::TIME, false),
        "Pa" => (1.0, D::PRESSURE, true),
        "bar" => (1e5, D::PRESSURE, true),
        "psi" => (PSI, D::PRESSURE, false),
        "ksi" => (1e3 * PSI, D::PRESSURE, false),
        "atm" => (101_325.0, D::PRESSURE, false),
        "L" | "l" => (1e-3, D::VOLUME, true),
        "cc" => (1e-6, D::VOLUME, false),
        "gal" => (US_GALLON, D::VOLUME, false),
        "bbl" => (BARREL, D::VOLUME, false),
        "bpm" => (BARREL / 60.0, D::VOLUME_RATE, false),
        "gpm" => (US_GALLON / 60.0, D::VOLUME_RATE, false),
        "P" => (0.1, D::VISCOSITY, true),
        "N" => (1.0, D::FORCE, true),
        "J" => (1.0, D::ENERGY, true),
        "rad" => (1.0, D::ANGLE, true),
        "deg" | "°" => (std::f64::consts::PI / 180.0, D::ANGLE, false),
        _ => return None,
    };
    Some(r)
}

/// Resolve a symbol, possibly prefixed: (factor to SI, dimension).
fn resolve(sym: &str) -> Option<(f64, Dimension)> {
    if let Some((f, d, _)) = symbol(sym) {
        return Some((f, d));
    }
    for (p, pf) in PREFIXES {
        if let Some(rest) = sym.strip_prefix(p) {
            if let Some((f, d, true)) = symbol(rest) {
                return Some((pf * f, d));
            }
        }
    }
    None
}

/// Split a leading decimal number (sign, digits, point, exponent) from the rest.
/// Returns `None` if there is no number at the start.
fn split_number(s: &str) -> Option<(&str, &str)> {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let mut digits = 0;
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'_') {
        digits += usize::from(b[i] != b'_');
        i += 1;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'_') {
            digits += usize::from(b[i] != b'_');
            i += 1;
        }
    }
    if digits == 0 {
        return None;
    }
    // An exponent only if 'e' is followed by digits (so "2 eV" or "5e" stay units).
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let start = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > start {
            i = j;
        }
    }
    // All bytes up to i are ASCII, so i is a char boundary.
    Some((&s[..i], &s[i..]))
}

/// Parse a unit expression (the part after the number) into (factor to SI, dimension).
/// An empty expression is dimensionless with factor 1.
pub fn parse_unit(unit: &str) -> Result<(f64, Dimension), UnitError> {
    parse_unit_in(unit, unit)
}

fn parse_unit_in(unit: &str, text: &str) -> Result<(f64, Dimension), UnitError> {
    let syntax = |reason: &str| UnitError::Syntax {
        text: text.to_string(),
        reason: reason.to_string(),
    };
    let mut factor = 1.0_f64;
    let mut dim = Dimension::DIMENSIONLESS;
    let mut denominator = false;
    // Whether the previous token was an explicit separator ('*', '.', '/'), which
    // must be followed by a term.
    let mut need_term = false;
    let mut chars = unit.char_indices().peekable();
    while let Some(&(pos, c)) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
            continue;
        }
        if c == '*' || c == '.' || c == '·' {
            if need_term {
                return Err(syntax("two separators in a row"));
            }
            if pos == 0 || unit[..pos].trim().is_empty() {
                return Err(syntax("a unit cannot start with a multiplication sign"));
            }
            need_term = true;
            chars.next();
            continue;
        }
        if c == '/' {
            if denominator {
                return Err(syntax(
                    "more than one '/' is ambiguous; write e.g. \"kg/m3\" or \"kg/(m s)\" as \"kg/m s\"",
                ));
            }
            if need_term {
                return Err(syntax("two separators in a row"));
            }
            denominator = true;
            need_term = true;
            chars.next();
            continue;
        }
        if c == '1' && denominator_follows(&unit[pos..]) && dim == Dimension::DIMENSIONLESS {
            // "1/Pa": a leading 1 as numerator.
            chars.next();
            continue;
        }
        if !(c.is_alphabetic() || c == '°') {
            return Err(syntax(&format!("unexpected character '{c}'")));
        }
        // A symbol: letters (and ° / µ), then an optional exponent.
        let start = pos;
        let mut end = pos;
        while let Some(&(p, ch)) = chars.peek() {
            if ch.is_alphabetic() || ch == '°' {
                end = p + ch.len_utf8();
                chars.next();
            } else {
                break;
            }
        }
        let sym = &unit[start..end];
        let mut exp: i32 = 1;
        let mut caret = false;
        if let Some(&(_, '^')) = chars.peek() {
            caret = true;
            chars.next();
        }
        let mut exp_text = String::new();
        if let Some(&(_, ch)) = chars.peek() {
            if ch == '-' || ch == '+' {
                exp_text.push(ch);
                chars.next();
            }
        }
        while let Some(&(_, ch)) = chars.peek() {
            if ch.is_ascii_digit() {
                exp_text.push(ch);
                chars.next();
            } else {
                break;
            }
        }
        if caret && exp_text.is_empty() {
            return Err(syntax(&format!(
                "'^' after '{sym}' needs an integer exponent"
            )));
        }
        if !exp_text.is_empty() {
            exp = exp_text
                .parse::<i32>()
                .ok()
                .filter(|e| (-12..=12).contains(e) && *e != 0)
                .ok_or_else(|| syntax(&format!("bad exponent '{exp_text}' on '{sym}'")))?;
        }
        let (f, d) = resolve(sym).ok_or_else(|| UnitError::UnknownUnit {
            symbol: sym.to_string(),
            text: text.to_string(),
        })?;
        let e = if denominator { -exp } else { exp };
        // |e| <= 12, so the cast is exact.
        let e8 = e as i8;
        factor *= f.powi(e);
        dim = dim.mul(d.pow(e8));
        need_term = false;
    }
    if need_term {
        return Err(syntax("the unit ends with a separator"));
    }
    Ok((factor, dim))
}

/// Whether `s` is "1" followed (after spaces) by '/'.
fn denominator_follows(s: &str) -> bool {
    s.strip_prefix('1')
        .map(|r| r.trim_start().starts_with('/'))
        .unwrap_or(false)
}

/// Parse `"<number> <unit>"` into SI. A string with no unit is dimensionless.
pub fn parse_quantity(text: &str) -> Result<Quantity, UnitError> {
    let t = text.trim();
    let (num, unit) = split_number(t).ok_or_else(|| UnitError::NoNumber(text.to_string()))?;
    let num: String = num.chars().filter(|c| *c != '_').collect();
    let n: f64 = num
        .parse()
        .map_err(|_| UnitError::NoNumber(text.to_string()))?;
    let (f, dim) = parse_unit_in(unit, text)?;
    let value = n * f;
    if !value.is_finite() {
        return Err(UnitError::NotFinite(text.to_string()));
    }
    Ok(Quantity { value, dim })
}

/// Parse a quantity string expecting a dimension; returns the SI value.
///
/// A string without a unit is taken as SI (like a bare number in the case file).
pub fn parse_as(text: &str, expected: Dimension) -> Result<f64, UnitError> {
    let q = parse_quantity(text)?;
    let t = text.trim();
    let unitless = split_number(t)
        .map(|(_, u)| u.trim().is_empty())
        .unwrap_or(false);
    if q.dim == expected || unitless {
        Ok(q.value)
    } else {
        Err(UnitError::WrongDimension {
            text: text.to_string(),
            found: q.dim,
            expected,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    #[track_caller]
    fn check(text: &str, dim: Dimension, si: f64) {
        let q = parse_quantity(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(q.dim, dim, "{text}: dimension {}", q.dim);
        assert!(close(q.value, si), "{text}: {} != {si}", q.value);
        assert!(close(parse_as(text, dim).unwrap(), si));
    }

    #[test]
    fn pressures() {
        check("30 MPa", Dimension::PRESSURE, 30e6);
        check("1 Pa", Dimension::PRESSURE, 1.0);
        check("5 kPa", Dimension::PRESSURE, 5e3);
        check("20 GPa", Dimension::PRESSURE, 20e9);
        check("1 psi", Dimension::PRESSURE, 6894.757293168);
        check("4500 psi", Dimension::PRESSURE, 4500.0 * 6894.757293168361);
        check("2 ksi", Dimension::PRESSURE, 2000.0 * 6894.757293168361);
        check("1 bar", Dimension::PRESSURE, 1e5);
        check("10 mbar", Dimension::PRESSURE, 1e3);
        check("1 atm", Dimension::PRESSURE, 101325.0);
        check("3 hPa", Dimension::PRESSURE, 300.0);
        assert!((PSI - 6894.757293168).abs() < 1e-6);
    }

    #[test]
    fn lengths() {
        check("1 m", Dimension::LENGTH, 1.0);
        check("1 ft", Dimension::LENGTH, 0.3048);
        check("1 in", Dimension::LENGTH, 0.0254);
        check("2 km", Dimension::LENGTH, 2000.0);
        check("3 cm", Dimension::LENGTH, 0.03);
        check("4 mm", Dimension::LENGTH, 0.004);
        check("10 um", Dimension::LENGTH, 1e-5);
        check("10 µm", Dimension::LENGTH, 1e-5);
        check("10 μm", Dimension::LENGTH, 1e-5);
        check("7 nm", Dimension::LENGTH, 7e-9);
    }

    #[test]
    fn volumes_and_rates() {
        check("1 L", Dimension::VOLUME, 1e-3);
        check("1 l", Dimension::VOLUME, 1e-3);
        check("5 mL", Dimension::VOLUME, 5e-6);
        check("5 cc", Dimension::VOLUME, 5e-6);
        check("1 gal", Dimension::VOLUME, 3.785411784e-3);
        check("1 bbl", Dimension::VOLUME, 0.158987294928);
        check("2 m3", Dimension::VOLUME, 2.0);
        check("2 m^3", Dimension::VOLUME, 2.0);
        check("1 cm3", Dimension::VOLUME, 1e-6);
        check("0.5 L/s", Dimension::VOLUME_RATE, 5e-4);
        check(
            "3 bbl/min",
            Dimension::VOLUME_RATE,
            3.0 * 0.158987294928 / 60.0,
        );
        check("3 bpm", Dimension::VOLUME_RATE, 3.0 * 0.158987294928 / 60.0);
        check("1 gpm", Dimension::VOLUME_RATE, 3.785411784e-3 / 60.0);
        check("1e-6 m3/s", Dimension::VOLUME_RATE, 1e-6);
        check("1e-6 m3 s-1", Dimension::VOLUME_RATE, 1e-6);
        check("5.3 cc/s", Dimension::VOLUME_RATE, 5.3e-6);
        check("60 L/min", Dimension::VOLUME_RATE, 1e-3);
        check(
            "2 gal/min",
            Dimension::VOLUME_RATE,
            2.0 * 3.785411784e-3 / 60.0,
        );
    }

    #[test]
    fn times() {
        check("2 min", Dimension::TIME, 120.0);
        check("1 s", Dimension::TIME, 1.0);
        check("5 ms", Dimension::TIME, 5e-3);
        check("1 h", Dimension::TIME, 3600.0);
        check("1 day", Dimension::TIME, 86400.0);
        check("2 d", Dimension::TIME, 172800.0);
    }

    #[test]
    fn viscosity_density_stiffness_angles() {
        check("1 cP", Dimension::VISCOSITY, 1e-3);
        check("1 P", Dimension::VISCOSITY, 0.1);
        check("1 mPa.s", Dimension::VISCOSITY, 1e-3);
        check("1 mPa s", Dimension::VISCOSITY, 1e-3);
        check("1 mPa*s", Dimension::VISCOSITY, 1e-3);
        check("1 Pa·s", Dimension::VISCOSITY, 1.0);
        check("2500 kg/m3", Dimension::DENSITY, 2500.0);
        check("2.5 g/cc", Dimension::DENSITY, 2500.0);
        check("1 kg m-3", Dimension::DENSITY, 1.0);
        check("1 lb", Dimension::MASS, 0.45359237);
        check("20 GPa/m", Dimension::STIFFNESS, 20e9);
        check("1 psi/ft", Dimension::STIFFNESS, 6894.757293168361 / 0.3048);
        check("35 deg", Dimension::ANGLE, 35.0 * PI / 180.0);
        check("35 °", Dimension::ANGLE, 35.0 * PI / 180.0);
        check("35°", Dimension::ANGLE, 35.0 * PI / 180.0);
        check("1 rad", Dimension::ANGLE, 1.0);
        check("10 mrad", Dimension::ANGLE, 0.01);
        check("100 J/m2", Dimension::ENERGY_PER_AREA, 100.0);
        check("100 N/m", Dimension::ENERGY_PER_AREA, 100.0);
        check("0.5 1/GPa", Dimension::COMPRESSIBILITY, 0.5e-9);
        check("0.5 /GPa", Dimension::COMPRESSIBILITY, 0.5e-9);
        check("0.5 GPa-1", Dimension::COMPRESSIBILITY, 0.5e-9);
        check("1 kg/m s", Dimension::VISCOSITY, 1.0);
    }

    /// Regression (found by `tests/unit_properties.rs`): the module docs list the prefix
    /// `p` (pico) but the prefix table lacked it, so `"3 ps"` or `"1 pm"` were refused as
    /// unknown units. `p` cannot shadow `psi`: a symbol in the table as written is never
    /// split into a prefix.
    #[test]
    fn pico_prefix_as_documented() {
        check("3 ps", Dimension::TIME, 3e-12);
        check("1 pm", Dimension::LENGTH, 1e-12);
        check("2 pPa", Dimension::PRESSURE, 2e-12);
        check("1 psi", Dimension::PRESSURE, PSI);
    }

    #[test]
    fn numbers() {
        check("0.25", Dimension::DIMENSIONLESS, 0.25);
        check("  -3.5e2 Pa ", Dimension::PRESSURE, -350.0);
        check("+1E3 Pa", Dimension::PRESSURE, 1e3);
        check("30MPa", Dimension::PRESSURE, 30e6);
        check(".5 m", Dimension::LENGTH, 0.5);
        check("1_000 Pa", Dimension::PRESSURE, 1000.0);
        // A string without a unit is taken as SI for any expected dimension.
        assert_eq!(parse_as("40", Dimension::PRESSURE), Ok(40.0));
    }

    #[test]
    fn errors() {
        let e = parse_as("40 m", Dimension::PRESSURE).unwrap_err();
        assert_eq!(
            e.to_string(),
            "'40 m' is a length, expected a pressure (e.g. \"40 MPa\")"
        );
        assert!(matches!(
            parse_quantity("3 furlongs"),
            Err(UnitError::UnknownUnit { .. })
        ));
        assert!(matches!(parse_quantity("MPa"), Err(UnitError::NoNumber(_))));
        assert!(matches!(parse_quantity(""), Err(UnitError::NoNumber(_))));
        assert!(matches!(
            parse_quantity("1 kg/m/s"),
            Err(UnitError::Syntax { .. })
        ));
        assert!(matches!(
            parse_quantity("1 m//s"),
            Err(UnitError::Syntax { .. })
        ));
        assert!(matches!(
            parse_quantity("1 m/"),
            Err(UnitError::Syntax { .. })
        ));
        assert!(matches!(
            parse_quantity("1 m^"),
            Err(UnitError::Syntax { .. })
        ));
        assert!(matches!(
            parse_quantity("1 m99"),
            Err(UnitError::Syntax { .. })
        ));
        assert!(matches!(
            parse_quantity("1e400 Pa"),
            Err(UnitError::NotFinite(_))
        ));
        assert!(matches!(
            parse_quantity("1 m#"),
            Err(UnitError::Syntax { .. })
        ));
        // Non-prefixable symbols refuse prefixes.
        assert!(matches!(
            parse_quantity("1 kpsi"),
            Err(UnitError::UnknownUnit { .. })
        ));
        assert!(parse_as("35 deg", Dimension::DIMENSIONLESS).is_err());
        assert!(parse_as("35 m", Dimension::ANGLE).is_err());
    }

    #[test]
    fn unnamed_dimension_display() {
        let e = parse_as("3 m4", Dimension::LENGTH).unwrap_err();
        assert!(e.to_string().contains("a quantity in m^4"), "{e}");
    }

    #[test]
    fn never_panics_on_odd_text() {
        for t in [
            "µ", "1 µ", "1 °°", "1 ^", "1 m^-", "1 m^+", "1 m-0", "1 1", "1 1/", "1/", "-", "+.",
            "1 ·", "1 .m", "1 *m", "١ m", "1 m\u{0}", "1e", "1e+", "1 e5",
        ] {
            let _ = parse_quantity(t);
            let _ = parse_as(t, Dimension::LENGTH);
        }
    }
}
