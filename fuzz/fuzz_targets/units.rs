//! The unit parser (`blockfrac_case::units`): any text gives a finite SI value or an error,
//! never a panic, and `parse_as` agrees with `parse_quantity`.
#![no_main]

use blockfrac_case::units::{parse_as, parse_quantity, parse_unit, Dimension};
use libfuzzer_sys::fuzz_target;

const DIMS: [Dimension; 8] = [
    Dimension::DIMENSIONLESS,
    Dimension::LENGTH,
    Dimension::TIME,
    Dimension::ANGLE,
    Dimension::PRESSURE,
    Dimension::STIFFNESS,
    Dimension::VOLUME_RATE,
    Dimension::VISCOSITY,
];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let expected = DIMS[usize::from(pick) % DIMS.len()];
    let q = parse_quantity(text);
    if let Ok(q) = &q {
        assert!(q.value.is_finite(), "{text:?} gave {}", q.value);
    }
    match (&q, parse_as(text, expected)) {
        (Ok(q), Ok(v)) => assert_eq!(q.value.to_bits(), v.to_bits(), "{text:?}"),
        (Err(a), Err(b)) => {
            let _ = (a.to_string(), b.to_string());
        }
        (Ok(q), Err(e)) => {
            assert_ne!(
                q.dim, expected,
                "{text:?}: parse_as refused its own dimension: {e}"
            );
            let _ = e.to_string();
        }
        (Err(e), Ok(v)) => panic!("{text:?}: parse_quantity failed ({e}) but parse_as gave {v}"),
    }
    if let Ok((f, _)) = parse_unit(text) {
        assert!(!f.is_nan(), "{text:?}: factor NaN");
    }
});
