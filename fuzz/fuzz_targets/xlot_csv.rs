//! The XLOT CSV reader (`blockfrac_xlot::parse_csv_with_units`): any text gives a record or
//! an error, never a panic. A record it accepts is valid and is interpreted too (the path
//! `blockfrac xlot` takes), which must not panic either.
#![no_main]

use blockfrac_xlot::{interpret, parse_csv_with_units, CsvUnits, Options};
use libfuzzer_sys::fuzz_target;

/// Units the caller may give, chosen by the first byte.
fn units(pick: u8) -> CsvUnits {
    let s = |x: &str| Some(x.to_string());
    match pick % 4 {
        0 => CsvUnits::default(),
        1 => CsvUnits {
            time: None,
            pressure: s("psi"),
            rate: s("cc/s"),
        },
        2 => CsvUnits {
            time: s("min"),
            pressure: s("MPa"),
            rate: s("bbl/min"),
        },
        _ => CsvUnits {
            time: s("s"),
            pressure: s("bar"),
            rate: s("L/min"),
        },
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let Ok((record, used)) = parse_csv_with_units(text, &units(pick)) else {
        return;
    };
    assert!(used.time.is_some() && used.pressure.is_some() && used.rate.is_some());
    record.validate().expect("a parsed record is valid");
    let _ = interpret(&record, &Options::default());
});
