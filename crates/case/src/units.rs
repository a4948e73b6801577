//! Physical quantities with units: `"30 MPa"`, `"0.5 L/s"`, `"3 bbl/min"`, `"1 cP"`,
//! `"1.5 MPa m^0.5"`.
//!
//! A quantity is a number followed by a unit expression. The expression is a product of
//! terms, each a unit symbol with an optional exponent. A whole exponent may follow the
//! symbol directly or after `^` (`m3`, `m^3`, `s-1`, `m^-1`); a half needs the `^`, as a
//! decimal or a fraction (`m^0.5`, `m^-1.5`, `m^1/2`, `m^(1/2)`), or is written as a
//! square root (`sqrt(m)`, `√m`). Exponents are whole or half numbers of at most 12 in
//! size. Terms are separated by `*`, `.`, `·` or white space (juxtaposition); a single
//! `/` puts every term after it in the denominator (`kg/m3`, `Pa.s`, `J/m2`, `MPa/m`,
//! `kg/m s` = kg m^-1 s^-1, `MN/m^1.5`). At most one `/` is allowed, so `a/b/c` is
//! refused as ambiguous; the `/` of a fraction exponent (`m^1/2`) is not a division.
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
//! A fracture toughness (stress intensity) is a pressure times the square root of a
//! length: `"1.5 MPa m^0.5"`, `"1.5 MPa sqrt(m)"`, `"1500 psi in^0.5"`, `"1.5 MN/m^1.5"`.
//! Carter's leak-off coefficient is a length over the square root of a time:
//! `"3e-6 m/s^0.5"`, `"3e-6 m s^-0.5"`, `"3e-6 m/sqrt(s)"`, `"1e-4 ft/min^0.5"`.
//!
//! Dimensions are exponents of kg, m, s and rad. Treating the radian as a base
//! dimension is deliberate: an angle key refuses `"35 m"`, and a dimensionless key
//! refuses `"35 deg"`. Values are converted to SI (kg, m, s, rad) once, here.

use std::fmt;

/// The dimension of a quantity: exponents of kg, m, s and rad, each a whole or half
/// number (a fracture toughness is Pa m^0.5 = kg m^-0.5 s^-2).
///
/// Build one with [`Dimension::new`] (whole exponents), take one of the named constants,
/// or multiply them (`Dimension::PRESSURE * Dimension::LENGTH`).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// Twice the exponents of kg, m, s and rad, so that halves are whole numbers.
    twice: [i8; 4],
}

impl Dimension {
    /// The dimension kg^mass m^length s^time rad^angle (whole exponents).
    pub const fn new(mass: i8, length: i8, time: i8, angle: i8) -> Self {
        Dimension::from_twice(
            mass.saturating_mul(2),
            length.saturating_mul(2),
            time.saturating_mul(2),
            angle.saturating_mul(2),
        )
    }

    /// The dimension of twice the exponents given (`from_twice(2, -1, -4, 0)` is
    /// kg m^-0.5 s^-2).
    const fn from_twice(mass: i8, length: i8, time: i8, angle: i8) -> Self {
        Dimension {
            twice: [mass, length, time, angle],
        }
    }

    /// The exponents of kg, m, s and rad (each a whole or half number).
    pub fn exponents(self) -> [f64; 4] {
        self.twice.map(|t| f64::from(t) / 2.0)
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
    /// Fracture toughness (stress intensity), Pa m^0.5 = kg m^-0.5 s^-2.
    pub const TOUGHNESS: Dimension = Dimension::from_twice(2, -1, -4, 0);
    /// Carter's leak-off coefficient, m/s^0.5 = m s^-0.5.
    pub const LEAK_OFF_COEFFICIENT: Dimension = Dimension::from_twice(0, 2, -1, 0);

    const NAMED: [(Dimension, &'static str, &'static str); 17] = [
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
        (Dimension::TOUGHNESS, "a fracture toughness", "MPa m^0.5"),
        (
            Dimension::LEAK_OFF_COEFFICIENT,
            "a leak-off coefficient",
            "m/s^0.5",
        ),
    ];

    /// A phrase naming the dimension, e.g. `"a pressure"`, or `"a quantity in kg m^-1 s^-2"`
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

    /// This dimension (of a symbol: whole exponents) to the power `twice / 2`.
    fn pow_halves(self, twice: i32) -> Dimension {
        // A symbol's doubled exponents are even, so the halving is exact.
        let scale = |t: i8| {
            let v = (i32::from(t) * twice / 2).clamp(i32::from(i8::MIN), i32::from(i8::MAX));
            // Clamped to the range of i8 just above.
            v as i8
        };
        Dimension {
            twice: self.twice.map(scale),
        }
    }
}

impl std::ops::Mul for Dimension {
    type Output = Dimension;

    /// The dimension of a product: the exponents add.
    fn mul(self, o: Dimension) -> Dimension {
        let mut twice = self.twice;
        for (t, u) in twice.iter_mut().zip(o.twice) {
            *t = t.saturating_add(u);
        }
        Dimension { twice }
    }
}

impl fmt::Display for Dimension {
    /// SI base units, e.g. `kg m^-1 s^-2`, `kg m^-0.5 s^-2`; `1` if dimensionless.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = ["kg", "m", "s", "rad"]
            .iter()
            .zip(self.twice)
            .filter(|(_, t)| *t != 0)
            .map(|(s, t)| match t {
                2 => s.to_string(),
                t if t % 2 == 0 => format!("{s}^{}", t / 2),
                t => format!("{s}^{}", f64::from(t) / 2.0),
            })
            .collect();
        if parts.is_empty() {
            f.write_str("1")
        } else {
            f.write_str(&parts.join(" "))
        }
    }
}

impl fmt::Debug for Dimension {
    /// `Dimension(kg m^-1 s^-2)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Dimension({self})")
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
    let mut pos = 0;
    while let Some(c) = unit[pos..].chars().next() {
        if c.is_whitespace() {
            pos += c.len_utf8();
            continue;
        }
        if c == '*' || c == '.' || c == '·' {
            if need_term {
                return Err(syntax("two separators in a row"));
            }
            if unit[..pos].trim().is_empty() {
                return Err(syntax("a unit cannot start with a multiplication sign"));
            }
            need_term = true;
            pos += c.len_utf8();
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
            pos += 1;
            continue;
        }
        if c == '1' && denominator_follows(&unit[pos..]) && dim == Dimension::DIMENSIONLESS {
            // "1/Pa": a leading 1 as numerator.
            pos += 1;
            continue;
        }
        let term = read_term(&unit[pos..]).map_err(|e| match e {
            TermError::Syntax(reason) => syntax(&reason),
            TermError::Unknown(symbol) => UnitError::UnknownUnit {
                symbol,
                text: text.to_string(),
            },
        })?;
        pos += term.len;
        let twice = if denominator { -term.twice } else { term.twice };
        factor *= pow_halves(term.factor, twice);
        dim = dim * term.dim.pow_halves(twice);
        need_term = false;
    }
    if need_term {
        return Err(syntax("the unit ends with a separator"));
    }
    Ok((factor, dim))
}

/// The largest exponent, in size, of one term.
const MAX_EXPONENT: i32 = 12;

/// One term of a unit expression: a symbol (possibly prefixed) and its exponent.
struct Term {
    /// The symbol's factor to SI.
    factor: f64,
    /// The symbol's dimension.
    dim: Dimension,
    /// Twice the exponent.
    twice: i32,
    /// Bytes of the expression the term takes.
    len: usize,
}

/// Why a term cannot be read.
enum TermError {
    /// Malformed, with the reason.
    Syntax(String),
    /// A symbol not in the table.
    Unknown(String),
}

/// `x^(twice / 2)`.
fn pow_halves(x: f64, twice: i32) -> f64 {
    if twice % 2 == 0 {
        x.powi(twice / 2)
    } else {
        x.sqrt().powi(twice)
    }
}

/// Bytes of leading white space.
fn white_space(s: &str) -> usize {
    s.len() - s.trim_start().len()
}

/// Read the term at the start of `s`: `m`, `m3`, `m^-1`, `m^0.5`, `m^1/2`, `m^(1/2)`,
/// or a square root `sqrt(m)`, `sqrt(in)`, `√m`, `√(m)`.
fn read_term(s: &str) -> Result<Term, TermError> {
    let root = if let Some(rest) = s.strip_prefix('√') {
        Some(s.len() - rest.len())
    } else if s.starts_with("sqrt") && s[4..].trim_start().starts_with('(') {
        Some(4)
    } else {
        None
    };
    let Some(mut i) = root else {
        return read_power(s);
    };
    i += white_space(&s[i..]);
    let paren = s[i..].starts_with('(');
    if paren {
        i += 1;
        i += white_space(&s[i..]);
    }
    let inner = read_power(&s[i..])?;
    i += inner.len;
    if paren {
        i += white_space(&s[i..]);
        if !s[i..].starts_with(')') {
            return Err(TermError::Syntax(
                "a square root 'sqrt(' needs its closing ')'".to_string(),
            ));
        }
        i += 1;
    }
    if inner.twice % 2 != 0 {
        return Err(TermError::Syntax(format!(
            "the square root of '{}' is not a whole or half power",
            s[..i].trim()
        )));
    }
    Ok(Term {
        twice: inner.twice / 2,
        len: i,
        ..inner
    })
}

/// Read a symbol with its optional exponent at the start of `s`.
fn read_power(s: &str) -> Result<Term, TermError> {
    let sym_len: usize = s
        .chars()
        .take_while(|c| c.is_alphabetic() || *c == '°')
        .map(char::len_utf8)
        .sum();
    if sym_len == 0 {
        let c = s.chars().next().unwrap_or(' ');
        return Err(TermError::Syntax(format!("unexpected character '{c}'")));
    }
    let sym = &s[..sym_len];
    let (twice, exp_len) = read_exponent(&s[sym_len..], sym)?;
    let (factor, dim) = resolve(sym).ok_or_else(|| TermError::Unknown(sym.to_string()))?;
    Ok(Term {
        factor,
        dim,
        twice,
        len: sym_len + exp_len,
    })
}

/// Read the exponent after the symbol `sym` at the start of `s`: (twice the exponent,
/// bytes taken). No exponent is 1. A whole exponent may follow directly (`m3`, `s-1`);
/// after a `^` it may also be a half, as a decimal (`^0.5`) or a fraction (`^1/2`),
/// optionally in parentheses (`^(-1/2)`).
fn read_exponent(s: &str, sym: &str) -> Result<(i32, usize), TermError> {
    let b = s.as_bytes();
    let digit_at = |i: usize| b.get(i).is_some_and(u8::is_ascii_digit);
    let mut i = 0;
    let caret = b.first() == Some(&b'^');
    if caret {
        i += 1;
    }
    let paren = caret && b.get(i) == Some(&b'(');
    if paren {
        i += 1;
    }
    let start = i;
    if matches!(b.get(i), Some(b'-' | b'+')) {
        i += 1;
    }
    let digits = i;
    while digit_at(i) {
        i += 1;
    }
    if caret && i > digits && matches!(b.get(i), Some(b'.' | b'/')) && digit_at(i + 1) {
        // The fraction of a half: "0.5", "1/2".
        i += 1;
        while digit_at(i) {
            i += 1;
        }
    }
    // Only ASCII bytes were taken, so the slice is on char boundaries.
    let written = &s[start..i];
    if paren {
        if b.get(i) != Some(&b')') {
            return Err(TermError::Syntax(format!(
                "the exponent '^({written}' on '{sym}' needs its closing ')'"
            )));
        }
        i += 1;
    }
    if written.is_empty() {
        if caret {
            return Err(TermError::Syntax(format!(
                "'^' after '{sym}' needs an exponent (a whole number, or a half such as 0.5 or 1/2)"
            )));
        }
        return Ok((2, 0));
    }
    match twice_exponent(written) {
        Some(t) if t != 0 && t.abs() <= 2 * MAX_EXPONENT => Ok((t, i)),
        _ => Err(TermError::Syntax(format!(
            "bad exponent '{written}' on '{sym}' (an exponent is a non-zero whole or half \
             number of at most {MAX_EXPONENT}: 3, -1, 0.5, 1/2)"
        ))),
    }
}

/// Twice the exponent written as `3`, `-1`, `0.5`, `-1.5` or `1/2`, if it is a whole or
/// half number.
fn twice_exponent(written: &str) -> Option<i32> {
    let small = |x: i64| i32::try_from(x).ok();
    if let Some((n, d)) = written.split_once('/') {
        let (n, d): (i64, i64) = (n.parse().ok()?, d.parse().ok()?);
        let twice_n = n.checked_mul(2)?;
        return (d != 0 && twice_n % d == 0).then(|| small(twice_n / d))?;
    }
    if written.contains('.') {
        let x: f64 = written.parse().ok()?;
        let t = 2.0 * x;
        // Bounded before the cast.
        return (t.fract() == 0.0 && t.abs() <= 1e6).then_some(t as i32);
    }
    small(written.parse::<i64>().ok()?.checked_mul(2)?)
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

    /// A fracture toughness in every form a user may write it, and in the SI base units
    /// it is displayed in.
    #[test]
    fn toughness_forms() {
        let psi_sqrt_in = PSI * 0.0254_f64.sqrt();
        assert!((psi_sqrt_in - 1098.84).abs() < 0.005, "{psi_sqrt_in}");
        for (text, si) in [
            ("1.5 MPa m^0.5", 1.5e6),
            ("1.5 MPa.m^0.5", 1.5e6),
            ("1.5 MPa*m^0.5", 1.5e6),
            ("1.5 MPa·m^0.5", 1.5e6),
            ("1.5 MPa m^1/2", 1.5e6),
            ("1.5 MPa m^(1/2)", 1.5e6),
            ("1.5 MPa m^(0.5)", 1.5e6),
            ("1.5 MPa sqrt(m)", 1.5e6),
            ("1.5 MPa sqrt( m )", 1.5e6),
            ("1.5 MPa √m", 1.5e6),
            ("1.5 MPa√(m)", 1.5e6),
            ("1.5e6 Pa m^0.5", 1.5e6),
            ("1.5 MN/m^1.5", 1.5e6),
            ("1.5 MN/m^3/2", 1.5e6),
            ("1.5 MN m^-1.5", 1.5e6),
            ("1.5 MN m^(-3/2)", 1.5e6),
            ("1500 kPa m^0.5", 1.5e6),
            ("1 MPa mm^0.5", 1e6 * 1e-3_f64.sqrt()),
            ("1500 psi in^0.5", 1500.0 * psi_sqrt_in),
            ("1500 psi sqrt(in)", 1500.0 * psi_sqrt_in),
            ("1.4 ksi in^0.5", 1400.0 * psi_sqrt_in),
            ("1.4 ksi*in^1/2", 1400.0 * psi_sqrt_in),
            ("1 kg m^-0.5 s^-2", 1.0),
        ] {
            check(text, Dimension::TOUGHNESS, si);
        }
        // Whole exponents in the forms of a half still read.
        check("2 m^4/2", Dimension::LENGTH * Dimension::LENGTH, 2.0);
        check("2 m^(2)", Dimension::LENGTH * Dimension::LENGTH, 2.0);
        check("2 m^2.0", Dimension::LENGTH * Dimension::LENGTH, 2.0);
        check("2 sqrt(m2)", Dimension::LENGTH, 2.0);
    }

    /// Carter's leak-off coefficient in the forms a user may write it: metres over the
    /// square root of a time (1 ft/min^0.5 = 0.3048 / sqrt(60) m/s^0.5).
    #[test]
    fn leak_off_coefficient_forms() {
        let ft_per_sqrt_min = 0.3048 / 60f64.sqrt();
        assert!(
            (ft_per_sqrt_min - 0.039_35).abs() < 1e-5,
            "{ft_per_sqrt_min}"
        );
        for (text, si) in [
            ("3e-6 m/s^0.5", 3e-6),
            ("3e-6 m s^-0.5", 3e-6),
            ("3e-6 m*s^-1/2", 3e-6),
            ("3e-6 m/s^(1/2)", 3e-6),
            ("3e-6 m/sqrt(s)", 3e-6),
            ("3 um/s^0.5", 3e-6),
            ("3 mm/s^0.5", 3e-3),
            ("1e-4 ft/min^0.5", 1e-4 * ft_per_sqrt_min),
            ("2 m/min^0.5", 2.0 / 60f64.sqrt()),
        ] {
            check(text, Dimension::LEAK_OFF_COEFFICIENT, si);
        }
        assert_eq!(Dimension::LEAK_OFF_COEFFICIENT.to_string(), "m s^-0.5");
        assert_eq!(
            Dimension::LEAK_OFF_COEFFICIENT.describe(),
            "a leak-off coefficient"
        );
        assert_eq!(
            Dimension::LEAK_OFF_COEFFICIENT * Dimension::LEAK_OFF_COEFFICIENT * Dimension::TIME,
            Dimension::LENGTH * Dimension::LENGTH
        );
        // A velocity is not a leak-off coefficient.
        let e = parse_as("3e-6 m/s", Dimension::LEAK_OFF_COEFFICIENT).unwrap_err();
        assert!(
            e.to_string().contains("expected a leak-off coefficient"),
            "{e}"
        );
    }

    #[test]
    fn half_exponents_display_and_read_back() {
        assert_eq!(Dimension::TOUGHNESS.to_string(), "kg m^-0.5 s^-2");
        assert_eq!(Dimension::TOUGHNESS.exponents(), [1.0, -0.5, -2.0, 0.0]);
        assert_eq!(Dimension::PRESSURE.to_string(), "kg m^-1 s^-2");
        assert_eq!(Dimension::LENGTH.exponents(), [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(Dimension::TOUGHNESS.describe(), "a fracture toughness");
        assert_eq!(
            format!("{:?}", Dimension::TOUGHNESS),
            "Dimension(kg m^-0.5 s^-2)"
        );
        assert_eq!(
            Dimension::TOUGHNESS * Dimension::TOUGHNESS,
            Dimension::PRESSURE * Dimension::PRESSURE * Dimension::LENGTH
        );
        // The SI form a value is written back in (as a sweep does) reads back exactly.
        for si in [1.5e6_f64, 1_098.842_9, 0.1] {
            let text = format!("{si:?} {}", Dimension::TOUGHNESS);
            assert_eq!(
                parse_as(&text, Dimension::TOUGHNESS).map(f64::to_bits),
                Ok(si.to_bits()),
                "{text}"
            );
        }
        let e = parse_as("3 m^0.5", Dimension::LENGTH).unwrap_err();
        assert!(e.to_string().contains("a quantity in m^0.5"), "{e}");
        let e = parse_as("3 m^-1.5", Dimension::LENGTH).unwrap_err();
        assert!(e.to_string().contains("a quantity in m^-1.5"), "{e}");
    }

    #[test]
    fn toughness_errors() {
        let e = parse_as("1.5 MPa", Dimension::TOUGHNESS).unwrap_err();
        assert_eq!(
            e.to_string(),
            "'1.5 MPa' is a pressure, expected a fracture toughness (e.g. \"1.5 MPa m^0.5\")"
        );
        let e = parse_as("1.5 MPa m^0.5", Dimension::PRESSURE).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("'1.5 MPa m^0.5' is a fracture toughness, expected a pressure"),
            "{e}"
        );
        for bad in [
            "1 m^0.3",
            "1 m^1/3",
            "1 m^1/0",
            "1 m^0.0",
            "1 m^12.5",
            "1 m^25/2",
            "1 m^(1/2",
            "1 m^()",
            "1 m^.5",
            "1 m0.5",
            "1 sqrt(m",
            "1 sqrt()",
            "1 sqrt(m^0.5)",
            "1 √",
            "1 MPa m^0.5.5",
            "1 MPa/m^1/2/s",
        ] {
            assert!(
                matches!(parse_quantity(bad), Err(UnitError::Syntax { .. })),
                "{bad}: {:?}",
                parse_quantity(bad)
            );
        }
        let e = parse_quantity("1 m^0.3").unwrap_err().to_string();
        assert!(e.contains("bad exponent '0.3' on 'm'"), "{e}");
        assert!(matches!(
            parse_quantity("1 sqrt(furlong)"),
            Err(UnitError::UnknownUnit { .. })
        ));
        // Without its parenthesis, "sqrt" is no more than an unknown symbol.
        assert!(matches!(
            parse_quantity("1 sqrt m"),
            Err(UnitError::UnknownUnit { .. })
        ));
    }

    #[test]
    fn never_panics_on_odd_text() {
        for t in [
            "µ",
            "1 µ",
            "1 °°",
            "1 ^",
            "1 m^-",
            "1 m^+",
            "1 m-0",
            "1 1",
            "1 1/",
            "1/",
            "-",
            "+.",
            "1 ·",
            "1 .m",
            "1 *m",
            "١ m",
            "1 m\u{0}",
            "1e",
            "1e+",
            "1 e5",
            "1 sqrt(",
            "1 √",
            "1 √√m",
            "1 m^(",
            "1 m^(1/",
            "1 m^1/",
            "1 m^1.",
            "1 m^(-)",
            "√",
        ] {
            let _ = parse_quantity(t);
            let _ = parse_as(t, Dimension::LENGTH);
        }
        let huge = ["1 m^99999999999999999999/2", "1 m^1/99999999999999999999"];
        for t in huge.into_iter().chain(["1 m^1e300", "1 sqrt(m))"]) {
            assert!(parse_quantity(t).is_err(), "{t}");
        }
    }
}
