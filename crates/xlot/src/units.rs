//! The small unit table of the CSV reader: factors to SI (s, Pa, m3/s).
//!
//! Units are matched case-insensitively and ignoring spaces (`MPa`, `mpa`, `cc/s`, `CC/S`,
//! `m3/s`, `m^3/s`, `m³/s`): in field records milli-pascals and other case-only distinctions
//! never occur. Pressures are absolute: a gauge (`psig`) unit is not accepted, because its
//! atmospheric offset is not known here.

/// What a column measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Time, to s.
    Time,
    /// Pressure, to Pa (absolute).
    Pressure,
    /// Volumetric rate, to m3/s.
    Rate,
}

/// One US oil barrel, m3 (42 US gallons).
const BBL: f64 = 0.158_987_294_928;
/// One US gallon, m3.
const GAL: f64 = 3.785_411_784e-3;
/// One pound-force per square inch, Pa.
pub const PSI: f64 = 6_894.757_293_168_361;

const TIME: &[(&str, f64)] = &[
    ("s", 1.0),
    ("sec", 1.0),
    ("second", 1.0),
    ("seconds", 1.0),
    ("ms", 1e-3),
    ("min", 60.0),
    ("minute", 60.0),
    ("minutes", 60.0),
    ("mins", 60.0),
    ("h", 3600.0),
    ("hr", 3600.0),
    ("hrs", 3600.0),
    ("hour", 3600.0),
    ("hours", 3600.0),
];

const PRESSURE: &[(&str, f64)] = &[
    ("pa", 1.0),
    ("kpa", 1e3),
    ("mpa", 1e6),
    ("gpa", 1e9),
    ("bar", 1e5),
    ("psi", PSI),
    ("psia", PSI),
    ("atm", 101_325.0),
];

const RATE: &[(&str, f64)] = &[
    ("m3/s", 1.0),
    ("m3/min", 1.0 / 60.0),
    ("m3/h", 1.0 / 3600.0),
    ("l/s", 1e-3),
    ("l/min", 1e-3 / 60.0),
    ("cc/s", 1e-6),
    ("cm3/s", 1e-6),
    ("ml/s", 1e-6),
    ("cc/min", 1e-6 / 60.0),
    ("cm3/min", 1e-6 / 60.0),
    ("ml/min", 1e-6 / 60.0),
    ("bbl/min", BBL / 60.0),
    ("bpm", BBL / 60.0),
    ("gal/min", GAL / 60.0),
    ("gpm", GAL / 60.0),
];

fn table(q: Quantity) -> &'static [(&'static str, f64)] {
    match q {
        Quantity::Time => TIME,
        Quantity::Pressure => PRESSURE,
        Quantity::Rate => RATE,
    }
}

/// The unit string in its matching form: lower case, no spaces, `^3` and `³` as `3`.
pub fn normalise(unit: &str) -> String {
    unit.chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_lowercase()
        .replace("^3", "3")
        .replace('³', "3")
}

/// The factor that converts a value in `unit` to SI (s, Pa or m3/s), or `None` when the unit
/// is not in the table for that quantity. For example `factor(Quantity::Pressure, "psi")` is
/// 6894.757... (Pa per psi).
pub fn factor(q: Quantity, unit: &str) -> Option<f64> {
    let u = normalise(unit);
    table(q)
        .iter()
        .find(|(name, _)| *name == u)
        .map(|&(_, f)| f)
}

/// The units known for a quantity, comma-separated, for error messages.
pub fn known(q: Quantity) -> String {
    table(q)
        .iter()
        .map(|(n, _)| match *n {
            "pa" => "Pa",
            "kpa" => "kPa",
            "mpa" => "MPa",
            "gpa" => "GPa",
            "l/s" => "L/s",
            "l/min" => "L/min",
            "ml/s" => "mL/s",
            "ml/min" => "mL/min",
            other => other,
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_against_definitions() {
        // 1 psi = 0.45359237 kg * 9.80665 m/s2 / (0.0254 m)^2.
        let psi = 0.453_592_37 * 9.806_65 / (0.0254f64 * 0.0254);
        assert!((factor(Quantity::Pressure, "psi").unwrap() - psi).abs() < 1e-9);
        assert_eq!(factor(Quantity::Pressure, "MPa"), Some(1e6));
        assert_eq!(factor(Quantity::Pressure, " mpa "), Some(1e6));
        assert_eq!(factor(Quantity::Rate, "cc/s"), Some(1e-6));
        assert_eq!(factor(Quantity::Rate, "cm^3/s"), Some(1e-6));
        assert_eq!(factor(Quantity::Rate, "L/min"), Some(1e-3 / 60.0));
        // 1 bbl = 42 gal of 231 in3.
        let bbl = 42.0 * 231.0 * 0.0254f64.powi(3);
        assert!((factor(Quantity::Rate, "bbl/min").unwrap() - bbl / 60.0).abs() < 1e-12);
        assert_eq!(factor(Quantity::Time, "min"), Some(60.0));
        assert_eq!(factor(Quantity::Time, "mins"), Some(60.0));
        assert_eq!(factor(Quantity::Time, "h"), Some(3600.0));
        assert_eq!(factor(Quantity::Time, "hrs"), Some(3600.0));
        assert_eq!(factor(Quantity::Time, "psi"), None);
        assert_eq!(factor(Quantity::Pressure, "psig"), None);
        assert!(known(Quantity::Pressure).contains("MPa"));
    }
}
