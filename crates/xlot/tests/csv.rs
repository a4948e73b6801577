//! The CSV reader: column names and units, and clear errors for bad input.

use blockfrac_xlot::units::PSI;
use blockfrac_xlot::{
    parse_csv, parse_csv_with_units, read_csv, Column, CsvUnits, Location, Record, XlotError,
};

/// `n` data rows `t, p, q` with `t = i`, `p = 1000 + i`, `q = 2`.
fn rows(n: usize) -> String {
    (0..n)
        .map(|i| format!("{i},{},2\n", 1000 + i))
        .collect::<String>()
}

fn units(p: Option<&str>, q: Option<&str>) -> CsvUnits {
    CsvUnits {
        time: None,
        pressure: p.map(Into::into),
        rate: q.map(Into::into),
    }
}

#[test]
fn units_in_the_header_any_order_extra_columns() {
    // Columns in another order, an ignored column, units in brackets and parentheses.
    let mut text =
        String::from("# a comment line\nrate (L/min), depth [m], Time [min], pressure [psi]\n");
    for i in 0..12 {
        text.push_str(&format!("6, 1674.6, {}, {}\n", i, 2000 + i));
    }
    let (r, used) = parse_csv_with_units(&text, &CsvUnits::default()).unwrap();
    assert_eq!(
        used,
        CsvUnits {
            time: Some("min".into()),
            pressure: Some("psi".into()),
            rate: Some("L/min".into())
        }
    );
    assert_eq!(r.len(), 12);
    assert_eq!(r.time[3], 180.0);
    assert!((r.pressure[1] - 2001.0 * PSI).abs() < 1e-6);
    assert!((r.rate[0] - 1e-4).abs() < 1e-18);
}

#[test]
fn forge_names_with_units_given() {
    // The FORGE order: rate, pressure, time.
    let mut text = String::from("injectionRate,pressure,time\n");
    for i in 0..12 {
        text.push_str(&format!("5.2,{},{}\n", 2360.7 + i as f64, 0.125 * i as f64));
    }
    let r = parse_csv(&text, &units(Some("psi"), Some("cc/s"))).unwrap();
    assert!((r.rate[0] - 5.2e-6).abs() < 1e-18);
    assert!((r.pressure[0] - 2360.7 * PSI).abs() < 1e-6);
    assert_eq!(r.time[2], 0.25);
    // The same unit in the header and given is accepted.
    let text = text.replacen("pressure,", "pressure [PSI],", 1);
    assert!(parse_csv(&text, &units(Some("psi"), Some("cc/s"))).is_ok());
}

#[test]
fn a_column_without_unit_is_named() {
    let text = format!("time,pressure,rate\n{}", rows(12));
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(
            e,
            XlotError::MissingUnit {
                column: "pressure",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("`pressure` needs a unit"), "{e}");
    let e = parse_csv(&text, &units(Some("MPa"), None)).unwrap_err();
    assert!(
        matches!(e, XlotError::MissingUnit { column: "rate", .. }),
        "{e}"
    );
    // Time defaults to seconds.
    let r = parse_csv(&text, &units(Some("MPa"), Some("m3/s"))).unwrap();
    assert_eq!(r.time[5], 5.0);
    assert_eq!(r.pressure[0], 1000e6);
}

#[test]
fn unknown_and_conflicting_units() {
    let text = format!("time,pressure [psig],rate [cc/s]\n{}", rows(12));
    let e = parse_csv(&text, &CsvUnits::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown unit `psig`") && e.contains("MPa"),
        "{e}"
    );
    let text = format!("time,pressure [psi],rate [cc/s]\n{}", rows(12));
    let e = parse_csv(&text, &units(Some("MPa"), None)).unwrap_err();
    assert!(
        matches!(
            e,
            XlotError::UnitConflict {
                column: "pressure",
                ..
            }
        ),
        "{e}"
    );
    let e = parse_csv(&text, &units(None, Some("furlongs"))).unwrap_err();
    assert!(e.to_string().contains("`furlongs`"), "{e}");
}

#[test]
fn bad_rows_name_line_and_column() {
    let header = "time [s],pressure [MPa],rate [L/s]\n";
    // Line 1 is the header: the 5th data row (i = 4) is line 6.
    let text = format!("{header}{}", rows(12)).replace("4,1004,2", "4,1oo4,2");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 6, column 2 (pressure [MPa]): `1oo4` is not a number"
    );
    let text = format!("{header}{}", rows(12)).replace("7,1007,2", "7,1007,");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(
            e,
            XlotError::BadNumber {
                at: Location::Line(9),
                column: Column::Csv { position: 3, .. },
                ..
            }
        ),
        "{e}"
    );
    let text = format!("{header}{}", rows(12)).replace("3,1003,2", "3,1003");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(
            e,
            XlotError::Csv {
                at: Location::Line(5),
                ..
            }
        ),
        "{e}"
    );
    let text = format!("{header}{}", rows(12)).replace("9,1009,2", "7,1009,2");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(
            e,
            XlotError::TimeNotIncreasing {
                at: Location::Line(11),
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("line 11, column 1 (time [s]): non-monotonic time, 7 s"),
        "{e}"
    );
    let text = format!("{header}{}", rows(12)).replace("2,1002,2", "2,NaN,2");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 4, column 2 (pressure [MPa]): value NaN is not finite"
    );
}

#[test]
fn missing_duplicate_columns_short_and_missing_files() {
    let e = parse_csv(
        &format!("time,pressure [psi]\n{}", rows(12)),
        &CsvUnits::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, XlotError::MissingColumn { column: "rate", .. }),
        "{e}"
    );
    assert!(e.to_string().contains("found: time, pressure [psi]"), "{e}");
    let e = parse_csv(
        &format!(
            "time,pressure [psi],rate [cc/s],injectionRate\n{}",
            rows(12)
        ),
        &CsvUnits::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, XlotError::DuplicateColumn { column: "rate", .. }),
        "{e}"
    );
    let e = parse_csv(
        &format!("time,pressure [psi],rate [cc/s]\n{}", rows(4)),
        &CsvUnits::default(),
    )
    .unwrap_err();
    assert!(matches!(e, XlotError::TooFewSamples { n: 4, .. }), "{e}");
    let e = parse_csv("", &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(e, XlotError::MissingColumn { column: "time", .. }),
        "{e}"
    );
    let e = read_csv("/nonexistent/record.csv", &CsvUnits::default()).unwrap_err();
    assert!(
        e.to_string().starts_with("/nonexistent/record.csv: "),
        "{e}"
    );
}

/// `rows(n)` with `,` replaced by `sep` and a header of units.
fn separated(sep: &str, n: usize) -> String {
    format!("time [s],pressure [psi],rate [cc/s]\n{}", rows(n)).replace(',', sep)
}

fn read(text: &str) -> Record {
    parse_csv(text, &CsvUnits::default()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn comma_semicolon_and_tab_separated_read_the_same() {
    let comma = read(&separated(",", 12));
    assert_eq!(comma.time[7], 7.0);
    assert!((comma.pressure[7] - 1007.0 * PSI).abs() < 1e-6);
    assert_eq!(comma.rate[7], 2e-6);
    assert_eq!(read(&separated(";", 12)), comma);
    assert_eq!(read(&separated("\t", 12)), comma);
    // Blank and comment lines before the header, quoted header cells, spaces around the
    // separator, CRLF line ends.
    let text = format!(
        "\r\n# logger export\r\n\r\n\"time [s]\";\"pressure [psi]\";\"rate [cc/s]\"\r\n{}",
        rows(12).replace(',', " ; ").replace('\n', "\r\n")
    );
    assert_eq!(read(&text), comma);
    // The separator is the header's: commas inside the semicolon-separated cells are not
    // decimal commas but part of the field, which is then not a number.
    let text = separated(";", 12).replace("5;1005;2", "5;1005,5;2");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 7, column 2 (pressure [psi]): `1005,5` is not a number"
    );
    // A row split by another separator than the header's has too few fields.
    let text = separated(";", 12).replace("5;1005;2", "5,1005,2");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(
            e,
            XlotError::Csv {
                at: Location::Line(7),
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn minutes_and_hours_in_the_header_or_given() {
    let seconds = read(&separated(",", 12));
    for (header, f) in [
        ("time (min)", 60.0),
        ("time [min]", 60.0),
        ("Time [minutes]", 60.0),
        ("time [h]", 3600.0),
        ("time (hr)", 3600.0),
        ("time (hrs)", 3600.0),
    ] {
        let text = separated(";", 12).replacen("time [s]", header, 1);
        let (r, used) = parse_csv_with_units(&text, &CsvUnits::default()).unwrap();
        for i in 0..12 {
            assert_eq!(r.time[i], seconds.time[i] * f, "{header}");
        }
        assert_eq!(r.pressure, seconds.pressure);
        assert_eq!(
            used.time.as_deref(),
            Some(&header[6..header.len() - 1]),
            "{header}"
        );
    }
    let text = separated("\t", 12).replacen("time [s]", "time", 1);
    let given = CsvUnits {
        time: Some("min".into()),
        ..CsvUnits::default()
    };
    let r = parse_csv(&text, &given).unwrap();
    assert_eq!(r.time[5], 300.0);
}

/// A record with the time column `times` (one row each), p = 1000 + i psi, q = 2 cc/s.
fn stamped(header: &str, times: &[&str]) -> String {
    let mut text = format!("{header},pressure [psi],rate [cc/s]\n");
    for (i, t) in times.iter().enumerate() {
        text.push_str(&format!("{t},{},2\n", 1000 + i));
    }
    text
}

#[test]
fn iso_timestamps_give_seconds_since_the_first_sample() {
    let expected = [
        0.0, 0.25, 1.0, 2.5, 60.0, 3600.0, 7200.0, 7201.0, 7201.75, 86_400.0, 86_400.5,
    ];
    let times = [
        "2022-04-19T14:03:07",
        "2022-04-19T14:03:07.250",
        "2022-04-19T14:03:08Z",
        // The same instant in another offset, and with a space for the T.
        "2022-04-19T16:03:09.5+02:00",
        "2022-04-19 14:04:07",
        "2022-04-19 15:03:07.000Z",
        "2022-04-19T10:33:07-05:30",
        "2022-04-19T16:03:08",
        "2022-04-19T16:03:08.75",
        // Past a month end, with an offset without a colon.
        "2022-04-20T15:03:07+0100",
        "2022-04-20T14:03:07.5z",
    ];
    for header in ["time", "time (UTC)", "Time [s]"] {
        let (r, used) =
            parse_csv_with_units(&stamped(header, &times), &CsvUnits::default()).unwrap();
        assert_eq!(r.time, expected, "{header}");
        assert_eq!(used.time.as_deref(), Some("s"));
        assert!((r.pressure[3] - 1003.0 * PSI).abs() < 1e-6);
    }
    // Semicolons, and a space inside the timestamp next to the separator's spaces.
    let text = stamped("time", &times).replace(',', " ; ");
    assert_eq!(read(&text).time, expected);

    // Either side of a change of offset (summer to winter time at 03:00 CEST): 02:59:59 at
    // +02:00 and 02:00:00 at +01:00 are one second apart, in a leap year's February too.
    let times = [
        "2022-10-30T02:59:58+02:00",
        "2022-10-30T02:59:59+02:00",
        "2022-10-30T02:00:00+01:00",
        "2022-10-30T02:00:01+01:00",
        "2024-02-28T23:59:59Z",
        "2024-02-29T00:00:00Z",
        "2024-03-01T00:00:00Z",
        "2024-03-01T00:00:01Z",
        "2024-03-01T00:00:02Z",
        "2024-03-01T00:00:03Z",
    ];
    let r = read(&stamped("time", &times));
    assert_eq!(&r.time[..4], [0.0, 1.0, 2.0, 3.0]);
    assert_eq!(r.time[5] - r.time[4], 1.0);
    assert_eq!(r.time[6] - r.time[5], 86_400.0);
    // The same instant after an offset change is not a later sample.
    let mut times = vec!["2022-10-30T02:30:00+02:00", "2022-10-30T01:30:00+01:00"];
    times.extend(["2022-10-30T01:30:01+01:00"; 8]);
    let e = parse_csv(&stamped("time", &times), &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 3, column 1 (time): non-monotonic time, 0 s is not after the previous sample's 0 s (time must increase strictly)"
    );
}

#[test]
fn bad_time_and_bad_number_name_line_and_column() {
    // Time as the second column, semicolon-separated; the 6th sample is line 7.
    let mut text = String::from("pressure [psi];time;rate [cc/s]\n");
    for i in 0..12 {
        let s = if i == 5 {
            "xx".into()
        } else {
            format!("{i:02}")
        };
        text.push_str(&format!("{};2022-04-19T14:03:{s};2\n", 1000 + i));
    }
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 7, column 2 (time): `2022-04-19T14:03:xx` is neither a number nor an ISO 8601 timestamp"
    );
    assert!(
        matches!(
            &e,
            XlotError::BadTime {
                at: Location::Line(7),
                column: Column::Csv { position: 2, header },
                ..
            } if header == "time"
        ),
        "{e}"
    );
    // A bad first time, a bad time in a numeric column, an impossible date.
    for (bad, line) in [("0", 2), ("4", 6)] {
        for cell in ["14:03:07", "1.5 s", "", "2022-02-30T00:00:00"] {
            let text = format!("time [s],pressure [psi],rate [cc/s]\n{}", rows(12)).replacen(
                &format!("\n{bad},"),
                &format!("\n{cell},"),
                1,
            );
            let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("line {line}, column 1 (time [s]): `{cell}` is neither a number nor an ISO 8601 timestamp")
            );
        }
    }
    // A bad pressure in a timestamped, tab-separated record.
    let times: Vec<String> = (0..12)
        .map(|i| format!("2022-04-19 14:03:{i:02}"))
        .collect();
    let times: Vec<&str> = times.iter().map(String::as_str).collect();
    let text = stamped("time", &times)
        .replace(',', "\t")
        .replace("\t1008\t", "\t1oo8\t");
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 10, column 2 (pressure [psi]): `1oo8` is not a number"
    );
}

#[test]
fn numbers_and_timestamps_mixed_is_an_error() {
    let mut times: Vec<String> = (0..12)
        .map(|i| format!("2022-04-19T14:03:{i:02}Z"))
        .collect();
    times[8] = "8".into();
    let times: Vec<&str> = times.iter().map(String::as_str).collect();
    let e = parse_csv(&stamped("time", &times), &CsvUnits::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 10, column 1 (time): `8` is a number, but the first sample's time (line 2) is an ISO 8601 timestamp; the time column must be all numbers or all ISO 8601 timestamps"
    );
    assert!(
        matches!(
            e,
            XlotError::MixedTime {
                at: Location::Line(10),
                first_line: 2,
                ..
            }
        ),
        "{e}"
    );
    // A timestamp among numbers, after a comment line (line numbers count it).
    let text = format!(
        "# export\ntime [s],pressure [psi],rate [cc/s]\n{}",
        rows(12)
    )
    .replacen("\n3,", "\n2022-04-19T14:03:03,", 1);
    let e = parse_csv(&text, &CsvUnits::default()).unwrap_err();
    assert!(
        matches!(
            &e,
            XlotError::MixedTime {
                at: Location::Line(6),
                column: Column::Csv { position: 1, .. },
                kind: "an ISO 8601 timestamp",
                first: "a number",
                first_line: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().starts_with("line 6, column 1 (time [s]): "),
        "{e}"
    );
}
