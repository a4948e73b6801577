//! Property tests of the unit parser (`blockfrac_case::units`): a value written with any
//! unit expression the module documents (whole and half exponents) reads back as the
//! value times the unit's factor to SI; `parse_as` agrees with `parse_quantity`; no text
//! makes it panic.
//!
//! The expected factors come from the units' definitions, written here independently of
//! the parser's table (the US gallon as 231 in3, the psi from the pound and g, ...).

use std::f64::consts::PI;

use blockfrac_case::units::{parse_as, parse_quantity, parse_unit, Dimension, UnitError};
use proptest::prelude::*;

/// One symbol of the module docs' table: text, factor to SI, dimension as exponents of
/// (kg, m, s, rad), and whether it takes the SI prefixes.
struct Symbol {
    text: &'static str,
    factor: f64,
    dim: [i32; 4],
    prefixable: bool,
}

const POUND: f64 = 0.453_592_37; // kg, by definition
const INCH: f64 = 0.0254; // m, by definition
const G0: f64 = 9.806_65; // m/s2, standard gravity

fn symbols() -> Vec<Symbol> {
    let s = |text, factor, dim, prefixable| Symbol {
        text,
        factor,
        dim,
        prefixable,
    };
    let pressure = [1, -1, -2, 0];
    let volume = [0, 3, 0, 0];
    let rate = [0, 3, -1, 0];
    let psi = POUND * G0 / (INCH * INCH);
    let gallon = 231.0 * INCH * INCH * INCH;
    vec![
        s("m", 1.0, [0, 1, 0, 0], true),
        s("ft", 12.0 * INCH, [0, 1, 0, 0], false),
        s("in", INCH, [0, 1, 0, 0], false),
        s("g", 1e-3, [1, 0, 0, 0], true),
        s("lb", POUND, [1, 0, 0, 0], false),
        s("s", 1.0, [0, 0, 1, 0], true),
        s("min", 60.0, [0, 0, 1, 0], false),
        s("h", 3600.0, [0, 0, 1, 0], false),
        s("d", 86_400.0, [0, 0, 1, 0], false),
        s("day", 86_400.0, [0, 0, 1, 0], false),
        s("Pa", 1.0, pressure, true),
        s("bar", 1e5, pressure, true),
        s("psi", psi, pressure, false),
        s("ksi", 1e3 * psi, pressure, false),
        s("atm", 101_325.0, pressure, false),
        s("L", 1e-3, volume, true),
        s("l", 1e-3, volume, true),
        s("cc", 1e-6, volume, false),
        s("gal", gallon, volume, false),
        s("bbl", 42.0 * gallon, volume, false),
        s("bpm", 42.0 * gallon / 60.0, rate, false),
        s("gpm", gallon / 60.0, rate, false),
        s("P", 0.1, [1, -1, -1, 0], true),
        s("N", 1.0, [1, 1, -2, 0], true),
        s("J", 1.0, [1, 2, -2, 0], true),
        s("rad", 1.0, [0, 0, 0, 1], true),
        s("deg", PI / 180.0, [0, 0, 0, 1], false),
        s("°", PI / 180.0, [0, 0, 0, 1], false),
    ]
}

/// The SI prefixes the module docs list for SI symbols (`µ` is the micro sign U+00B5,
/// `μ` the Greek mu U+03BC; both are accepted).
const PREFIXES: [(&str, f64); 12] = [
    ("T", 1e12),
    ("G", 1e9),
    ("M", 1e6),
    ("k", 1e3),
    ("h", 1e2),
    ("c", 1e-2),
    ("m", 1e-3),
    ("u", 1e-6),
    ("µ", 1e-6),
    ("μ", 1e-6),
    ("n", 1e-9),
    ("p", 1e-12),
];

/// A term of a unit expression: symbol index, prefix index (used only if the symbol takes
/// prefixes), exponent and how the exponent is written.
#[derive(Clone, Debug)]
struct Term {
    symbol: usize,
    prefix: Option<usize>,
    exponent: i32,
    caret: bool,
}

/// A unit expression: terms, where the `/` goes (terms from it on are in the
/// denominator), the separator between terms, and whether an empty numerator is written
/// `1/`.
#[derive(Clone, Debug)]
struct Unit {
    terms: Vec<Term>,
    slash: Option<usize>,
    separator: &'static str,
    one_over: bool,
}

fn term(n_symbols: usize) -> impl Strategy<Value = Term> {
    (
        0..n_symbols,
        proptest::option::of(0..PREFIXES.len()),
        prop_oneof![-3..=-1i32, 1..=3i32],
        any::<bool>(),
    )
        .prop_map(|(symbol, prefix, exponent, caret)| Term {
            symbol,
            prefix,
            exponent,
            caret,
        })
}

fn unit(n_symbols: usize) -> impl Strategy<Value = Unit> {
    (
        proptest::collection::vec(term(n_symbols), 1..4),
        any::<Option<prop::sample::Index>>(),
        prop::sample::select(vec![" ", "*", ".", "·", " * ", "  "]),
        any::<bool>(),
    )
        .prop_map(|(terms, slash, separator, one_over)| Unit {
            slash: slash.map(|i| i.index(terms.len())),
            terms,
            separator,
            one_over,
        })
}

impl Unit {
    /// The text of the expression and its factor to SI and dimension, from the table.
    fn render(&self, table: &[Symbol]) -> (String, f64, [i32; 4]) {
        let mut text = String::new();
        let mut factor = 1.0;
        let mut dim = [0; 4];
        for (k, t) in self.terms.iter().enumerate() {
            let denominator = self.slash.is_some_and(|s| k >= s);
            if Some(k) == self.slash {
                if k == 0 && self.one_over {
                    text.push('1');
                }
                text.push('/');
            } else if k > 0 {
                text.push_str(self.separator);
            }
            let s = &table[t.symbol];
            let mut f = s.factor;
            if let (Some(p), true) = (t.prefix, s.prefixable) {
                text.push_str(PREFIXES[p].0);
                f *= PREFIXES[p].1;
            }
            text.push_str(s.text);
            if t.exponent != 1 {
                if t.caret {
                    text.push('^');
                }
                text.push_str(&t.exponent.to_string());
            }
            let e = if denominator { -t.exponent } else { t.exponent };
            factor *= f.powi(e);
            for (d, sd) in dim.iter_mut().zip(s.dim) {
                *d += e * sd;
            }
        }
        (text, factor, dim)
    }
}

fn dimension(d: [i32; 4]) -> Dimension {
    // Small exponents (at most 3 terms of |exponent| <= 3 of base exponents <= 3).
    let c = |x: i32| i8::try_from(x).expect("small exponent");
    Dimension::new(c(d[0]), c(d[1]), c(d[2]), c(d[3]))
}

/// A finite value of moderate magnitude, written in one of Rust's float formats.
fn number() -> impl Strategy<Value = (f64, String)> {
    (-1.0e6..1.0e6f64, -6..6i32, 0..3usize).prop_map(|(m, e, style)| {
        let v = m * 10f64.powi(e);
        let text = match style {
            0 => format!("{v}"),
            1 => format!("{v:e}"),
            _ => format!("{v:E}"),
        };
        // Every format above reads back as the same f64.
        (text.parse::<f64>().unwrap(), text)
    })
}

fn relative_error(got: f64, want: f64) -> f64 {
    if want == 0.0 {
        got.abs()
    } else {
        ((got - want) / want).abs()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// `"<value> <unit>"` reads as `value * factor` (to 1e-12 relative) with the unit's
    /// dimension, for every documented symbol, prefix, exponent form and separator.
    #[test]
    fn value_with_any_documented_unit_reads_back_in_si(
        (value, number) in number(),
        u in unit(symbols().len()),
        space in prop::sample::select(vec!["", " ", "  "]),
        pad in prop::sample::select(vec!["", " ", "\t"]),
    ) {
        let table = symbols();
        let (unit_text, factor, dim) = u.render(&table);
        // Without a space, a leading `1/` would be read as digits of the number.
        let space = if unit_text.starts_with('1') && space.is_empty() { " " } else { space };
        let text = format!("{pad}{number}{space}{unit_text}{pad}");
        let q = parse_quantity(&text).map_err(|e| TestCaseError::fail(format!("{text:?}: {e}")))?;
        let want = value * factor;
        prop_assert_eq!(q.dim, dimension(dim), "{:?}", text);
        prop_assert!(
            relative_error(q.value, want) <= 1e-12,
            "{:?}: {} vs {} (relative {:e})", text, q.value, want, relative_error(q.value, want)
        );
        // The unit alone has the same factor and dimension.
        let (f, d) = parse_unit(&unit_text).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(d, dimension(dim));
        prop_assert!(relative_error(f, factor) <= 1e-12, "{:?}: {} vs {}", unit_text, f, factor);
        // parse_as: the same value for the right dimension, WrongDimension for another.
        prop_assert_eq!(parse_as(&text, q.dim), Ok(q.value));
        let other = q.dim * Dimension::ANGLE;
        let refused = matches!(parse_as(&text, other), Err(UnitError::WrongDimension { .. }));
        prop_assert!(refused, "{:?} accepted as {}", text, other);
    }

    /// A half exponent on any documented symbol, in each form the module docs give
    /// (`^1.5`, `^3/2`, `^(3/2)`, and `sqrt(..)` or `√` for a half), after a pressure or
    /// in the denominator, reads as the symbol's factor to that power, with its
    /// dimension's exponents halved.
    #[test]
    fn half_exponents_read_back(
        (value, number) in number(),
        symbol in 0..symbols().len(),
        prefix in proptest::option::of(0..PREFIXES.len()),
        odd in prop::sample::select(vec![-5, -3, -1, 1, 3, 5]),
        form in 0..5usize,
        denominator in any::<bool>(),
    ) {
        let table = symbols();
        let s = &table[symbol];
        let mut sym = s.text.to_string();
        let mut f = s.factor;
        if let (Some(p), true) = (prefix, s.prefixable) {
            sym = format!("{}{sym}", PREFIXES[p].0);
            f *= PREFIXES[p].1;
        }
        let half = f64::from(odd) / 2.0;
        let term = match form {
            0 => format!("{sym}^{half}"),
            1 => format!("{sym}^{odd}/2"),
            2 => format!("{sym}^({odd}/2)"),
            _ if odd != 1 => format!("{sym}^({half})"),
            3 => format!("sqrt({sym})"),
            _ => format!("√{sym}"),
        };
        let text = format!("{number} Pa{}{term}", if denominator { "/" } else { " " });
        let q = parse_quantity(&text).map_err(|e| TestCaseError::fail(format!("{text:?}: {e}")))?;
        let e = if denominator { -half } else { half };
        let want = value * f.powf(e);
        prop_assert!(
            relative_error(q.value, want) <= 1e-12,
            "{:?}: {} vs {}", text, q.value, want
        );
        let pa = [1.0, -1.0, -2.0, 0.0];
        let mut dims = [0.0; 4];
        for ((d, p), sd) in dims.iter_mut().zip(pa).zip(s.dim) {
            *d = p + e * f64::from(sd);
        }
        prop_assert_eq!(q.dim.exponents(), dims, "{:?}", text);
        prop_assert_eq!(parse_as(&text, q.dim), Ok(q.value));
    }

    /// A bare number is taken as SI whatever dimension is expected.
    #[test]
    fn bare_number_is_si_for_any_dimension((value, number) in number(), mass in -2..3i8, length in -3..3i8) {
        let dim = Dimension::new(mass, length, 0, 0);
        prop_assert_eq!(parse_as(&number, dim), Ok(value));
    }

    /// Text made of the parser's own pieces (numbers, symbols, prefixes, exponents,
    /// separators, odd characters) gives a finite value or an error, never a panic.
    #[test]
    fn garbage_of_unit_pieces_never_panics(pieces in proptest::collection::vec(
        prop::sample::select(vec![
            "1", "0", "-", "+", ".", "e", "E", "_", "2.5e3", "1e400", " ", "\t", "/", "*", "·",
            "^", "^-", "-1", "3", "12", "99", "m", "k", "M", "µ", "μ", "°", "Pa", "psi", "s",
            "min", "h", "d", "bbl", "L", "l", "cc", "deg", "rad", "g", "in", "ft", "P", "N",
            "J", "1/", "(", ")", "#", "\u{0}", "١", "é", "∞", "NaN", "inf", "sqrt", "sqrt(", "√",
            "^(", "0.5", "1/2", "^0.5", "^1/2",
        ]),
        0..12,
    ), dim in 0..4usize) {
        let text: String = pieces.concat();
        let expected = [Dimension::DIMENSIONLESS, Dimension::PRESSURE, Dimension::LENGTH, Dimension::ANGLE][dim];
        if let Ok(q) = parse_quantity(&text) {
            prop_assert!(q.value.is_finite(), "{:?} -> {}", text, q.value);
        }
        if let Ok(v) = parse_as(&text, expected) {
            prop_assert!(v.is_finite());
        }
        let _ = parse_unit(&text);
    }

    /// Any string at all (arbitrary Unicode) never panics the parser.
    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        let _ = parse_quantity(&text);
        let _ = parse_as(&text, Dimension::PRESSURE);
        let _ = parse_unit(&text);
    }
}
