//! The leak-off test plots and the placement of legends and labels: each plot writes a PNG of
//! the documented size that decodes; inconsistent inputs are errors; the legend takes a corner
//! free of data and picks (or a band opened above the data); labels meet neither each other
//! nor the legend.

use std::path::Path;

use blockfrac_report::{
    g_function_plot, label_candidates, place_labels, place_legend, record_plot, sqrt_time_plot,
    Closure, Corner, DisplayUnit, GFunctionPlot, Occupancy, PlotPick, PxRect, RecordPlot,
    ReportError, SqrtTimePlot, StraightLine, CLEARANCE, HEIGHT, INSET, WIDTH,
};

/// Check the PNG signature and read the IHDR size by hand, then decode with `png`; the
/// image's `(width, height)`.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    let (width, height) = (be(16), be(20));
    let mut reader = png::Decoder::new(std::io::Cursor::new(&bytes))
        .read_info()
        .unwrap();
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgb).unwrap();
    assert_eq!((info.width, info.height), (width, height));
    // Something was drawn.
    let drawn = rgb[..info.buffer_size()]
        .iter()
        .filter(|&&b| b != 255)
        .count();
    assert!(drawn > 10_000, "{drawn} non-white bytes");
    (width, height)
}

/// A two-cycle record (s, Pa, m3/s): breakdown in the first cycle, reopening in the second.
fn record() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..=1000 {
        let t = f64::from(i);
        let (p, q) = if t < 10.0 {
            (2.0, 0.0)
        } else if t < 200.0 {
            (2.0 + (t - 10.0) * 0.1, 40.0)
        } else if t < 300.0 {
            (17.0 + 4.0 * (-(t - 200.0) / 15.0).exp(), 40.0)
        } else if t < 700.0 {
            (15.5 - 5.5 * (1.0 - (-(t - 300.0) / 150.0).exp()), 0.0)
        } else if t < 900.0 {
            (10.5 + (t - 700.0) * 0.02, 40.0)
        } else {
            (12.0 - (t - 900.0) * 0.02, 0.0)
        };
        out.0.push(t);
        out.1.push(p * 1e6);
        out.2.push(q * 1e-3 / 60.0);
    }
    out
}

#[test]
fn record_plot_writes_a_png_of_the_documented_size() {
    let dir = tempfile::tempdir().unwrap();
    let (t, p, q) = record();
    let picks = [
        PlotPick {
            name: "FBP",
            time: 200.0,
            pressure: 21.0e6,
        },
        PlotPick {
            name: "ISIP",
            time: 300.0,
            pressure: 15.5e6,
        },
        PlotPick {
            name: "Pr",
            time: 780.0,
            pressure: 12.1e6,
        },
    ];
    for (name, rate, unit) in [
        ("mpa.png", &q[..], DisplayUnit::MPA),
        ("psi-no-rate.png", &[][..], DisplayUnit::PSI),
    ] {
        let path = dir.path().join(name);
        let plot = RecordPlot {
            title: "XLOT record",
            time: &t,
            pressure: &p,
            rate,
            cycles: &[(10.0, 300.0), (700.0, 900.0)],
            picks: &picks,
            pressure_unit: unit,
            rate_unit: DisplayUnit::L_PER_MIN,
        };
        record_plot(&path, &plot).unwrap();
        assert_eq!(png_size(&path), (WIDTH, HEIGHT), "{name}");
    }
}

#[test]
fn record_plot_rejects_inconsistent_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.png");
    let (t, p, q) = record();
    let good = RecordPlot {
        title: "",
        time: &t,
        pressure: &p,
        rate: &q,
        cycles: &[],
        picks: &[],
        pressure_unit: DisplayUnit::MPA,
        rate_unit: DisplayUnit::L_PER_S,
    };
    for bad in [
        RecordPlot {
            pressure: &p[1..],
            ..good
        },
        RecordPlot {
            rate: &q[..3],
            ..good
        },
        RecordPlot {
            pressure_unit: DisplayUnit::new("MPa", 0.0),
            ..good
        },
    ] {
        let err = record_plot(&path, &bad).unwrap_err();
        assert!(matches!(err, ReportError::Invalid { .. }), "{err}");
    }
    assert!(!path.exists());
}

/// A decline linear in `sqrt(t - t_si)` down to closure at 12 s^0.5, flatter after.
fn sqrt_decline() -> (Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..200).map(|i| (f64::from(i) * 2.0).sqrt()).collect();
    let p = x
        .iter()
        .map(|&s| {
            if s < 12.0 {
                15.5e6 - 0.3e6 * s
            } else {
                11.9e6 - 0.15e6 * (s - 12.0)
            }
        })
        .collect();
    (x, p)
}

#[test]
fn sqrt_time_plot_writes_a_png_with_or_without_closure() {
    let dir = tempfile::tempdir().unwrap();
    let (x, p) = sqrt_decline();
    let line = StraightLine {
        intercept: 15.5e6,
        slope: -0.3e6,
        from: 3.0,
        to: 9.0,
    };
    for (name, line, closure) in [
        (
            "reached.png",
            Some(line),
            Closure::Reached {
                at: 12.0,
                pressure: 11.9e6,
            },
        ),
        (
            "not-reached.png",
            Some(line),
            Closure::NotReached { below: 10.7e6 },
        ),
        ("no-line.png", None, Closure::NotReached { below: 10.7e6 }),
    ] {
        let path = dir.path().join(name);
        let plot = SqrtTimePlot {
            title: "Shut-in decline",
            sqrt_time: &x,
            pressure: &p,
            line,
            closure,
            pressure_unit: DisplayUnit::MPA,
        };
        sqrt_time_plot(&path, &plot).unwrap();
        assert_eq!(png_size(&path), (WIDTH, HEIGHT), "{name}");
    }
    let path = dir.path().join("bad.png");
    let bad = SqrtTimePlot {
        title: "",
        sqrt_time: &x[1..],
        pressure: &p,
        line: None,
        closure: Closure::NotReached { below: 1.0 },
        pressure_unit: DisplayUnit::MPA,
    };
    assert!(matches!(
        sqrt_time_plot(&path, &bad),
        Err(ReportError::Invalid { .. })
    ));
}

#[test]
fn g_function_plot_writes_a_png_with_or_without_closure() {
    let dir = tempfile::tempdir().unwrap();
    let g: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.02).collect();
    let m = |g: f64| if g < 2.0 { 1.5e6 } else { 0.8e6 };
    let p: Vec<f64> = g
        .iter()
        .map(|&g| {
            if g < 2.0 {
                15.5e6 - 1.5e6 * g
            } else {
                12.5e6 - 0.8e6 * (g - 2.0)
            }
        })
        .collect();
    let d: Vec<f64> = g.iter().map(|&g| m(g)).collect();
    let gd: Vec<f64> = g.iter().map(|&g| g * m(g)).collect();
    let plot = GFunctionPlot {
        title: "G-function",
        g: &g,
        pressure: &p,
        dp_dg: &d,
        g_dp_dg: &gd,
        tangent_slope: Some(1.5e6),
        closure: Closure::Reached {
            at: 2.0,
            pressure: 12.5e6,
        },
        pressure_unit: DisplayUnit::MPA,
    };
    for (name, plot) in [
        ("reached.png", plot),
        (
            "not-reached.png",
            GFunctionPlot {
                closure: Closure::NotReached { below: 9.3e6 },
                tangent_slope: None,
                pressure_unit: DisplayUnit::PSI,
                ..plot
            },
        ),
        (
            "pressure-only.png",
            GFunctionPlot {
                dp_dg: &[],
                g_dp_dg: &[],
                ..plot
            },
        ),
    ] {
        let path = dir.path().join(name);
        g_function_plot(&path, &plot).unwrap();
        assert_eq!(png_size(&path), (WIDTH, HEIGHT), "{name}");
    }
    let path = dir.path().join("bad.png");
    let bad = GFunctionPlot {
        g_dp_dg: &gd[..10],
        ..plot
    };
    assert!(matches!(
        g_function_plot(&path, &bad),
        Err(ReportError::Invalid { .. })
    ));
}

#[test]
fn pressure_labels_carry_the_display_unit() {
    assert_eq!(DisplayUnit::MPA.format(21.3e6), "21.3 MPa");
    assert_eq!(DisplayUnit::PSI.format(21.3e6), "3089 psi");
    assert_eq!(DisplayUnit::MPA.format(0.523e6), "0.523 MPa");
    assert_eq!(DisplayUnit::KPA.format(0.0), "0.0 kPa");
    assert!((DisplayUnit::L_PER_MIN.show(1e-3) - 60.0).abs() < 1e-12);
}

/// A plot area of 1000 x 600 px and a legend of 200 x 80 px.
const PLOT: (u32, u32) = (1000, 600);
const LEGEND: (f64, f64) = (200.0, 80.0);

/// Mark a dense cloud of points over `r`.
fn fill(occupancy: &mut Occupancy, r: PxRect) {
    let mut y = r.y0;
    while y < r.y1 {
        let mut x = r.x0;
        while x < r.x1 {
            occupancy.mark_point(x, y);
            x += 5.0;
        }
        y += 5.0;
    }
}

/// The legend box `place` chose covers no marked pixel and no pick.
fn assert_clear(occupancy: &Occupancy, rect: PxRect, picks: &[PxRect]) {
    assert_eq!(occupancy.count(rect.grown(CLEARANCE)), 0, "{rect:?}");
    assert!(picks.iter().all(|p| !p.overlaps(&rect)), "{rect:?}");
    assert!(occupancy.bounds().contains(&rect), "{rect:?}");
}

#[test]
fn data_in_the_upper_left_keep_the_legend_out_of_that_corner() {
    let mut occupancy = Occupancy::new(PLOT.0, PLOT.1);
    fill(&mut occupancy, PxRect::new(0.0, 0.0, 400.0, 250.0));
    let place = place_legend(&occupancy, LEGEND, &[]);
    assert_ne!(place.corner, Corner::UpperLeft);
    assert_eq!(place.headroom, 0.0);
    assert_clear(&occupancy, place.rect, &[]);

    // Data along the top edge as well: the legend goes down, to the emptier lower corner.
    fill(&mut occupancy, PxRect::new(0.0, 0.0, 1000.0, 120.0));
    fill(&mut occupancy, PxRect::new(0.0, 400.0, 300.0, 600.0));
    let place = place_legend(&occupancy, LEGEND, &[]);
    assert_eq!(place.corner, Corner::LowerRight);
    assert_clear(&occupancy, place.rect, &[]);
}

#[test]
fn a_pick_inside_a_candidate_box_excludes_that_box() {
    let occupancy = Occupancy::new(PLOT.0, PLOT.1);
    let upper_right = Corner::UpperRight.legend_box((1000.0, 600.0), LEGEND);
    assert_eq!(
        place_legend(&occupancy, LEGEND, &[]).corner,
        Corner::UpperRight,
        "the first choice on an empty plot"
    );
    // The FBP of a record under today's upper-right legend.
    let (cx, cy) = (upper_right.x0 + 60.0, upper_right.y0 + 40.0);
    let fbp = PxRect::new(cx - 8.0, cy - 8.0, cx + 8.0, cy + 8.0);
    let place = place_legend(&occupancy, LEGEND, &[fbp]);
    assert_ne!(place.corner, Corner::UpperRight);
    assert_clear(&occupancy, place.rect, &[fbp]);
    // A pick just outside the box but within its clearance excludes it too.
    let near = PxRect::new(
        upper_right.x0 - 2.0 - 16.0,
        upper_right.y0 + 30.0,
        upper_right.x0 - 2.0,
        upper_right.y0 + 46.0,
    );
    assert_ne!(
        place_legend(&occupancy, LEGEND, &[near]).corner,
        Corner::UpperRight
    );
}

#[test]
fn with_every_corner_taken_the_legend_gets_a_band_above_the_data() {
    let mut occupancy = Occupancy::new(PLOT.0, PLOT.1);
    // A curve through all four corners.
    occupancy.mark_polyline(&[(0.0, 0.0), (1000.0, 600.0)]);
    occupancy.mark_polyline(&[(0.0, 600.0), (1000.0, 0.0)]);
    let place = place_legend(&occupancy, LEGEND, &[]);
    assert!(matches!(
        place.corner,
        Corner::UpperRight | Corner::UpperLeft
    ));
    // Once the data are squeezed into the lower 1 - headroom of the plot, the top band
    // holds the whole legend box with its clearance.
    let band = place.headroom * f64::from(PLOT.1);
    assert!(
        band >= place.rect.y1 + CLEARANCE,
        "band {band} px, legend to {} px",
        place.rect.y1
    );
    assert!((place.rect.y0 - INSET).abs() < 1e-9);
}

#[test]
fn labels_of_close_picks_do_not_overlap_each_other_or_the_legend() {
    let mut occupancy = Occupancy::new(PLOT.0, PLOT.1);
    // A pressure curve with three picks 20 px apart along it.
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|i| {
            let x = f64::from(i) * 10.0;
            (x, 500.0 - 0.4 * x)
        })
        .collect();
    occupancy.mark_polyline(&curve);
    let anchors = [(500.0, 300.0), (520.0, 292.0), (540.0, 284.0)];
    let size = (110.0, 20.0);
    let legend = PxRect::new(560.0, 200.0, 760.0, 280.0);
    let picks: Vec<PxRect> = anchors
        .iter()
        .map(|&(x, y)| PxRect::new(x - 8.0, y - 8.0, x + 8.0, y + 8.0))
        .collect();
    let mut avoid = picks.clone();
    avoid.push(legend);
    let candidates: Vec<Vec<PxRect>> = anchors
        .iter()
        .map(|&a| label_candidates(a, size, 6.0))
        .collect();
    let placed: Vec<PxRect> = place_labels(&occupancy, &candidates, &avoid)
        .into_iter()
        .map(Option::unwrap)
        .collect();
    for (i, a) in placed.iter().enumerate() {
        assert!(!a.overlaps(&legend), "label {i} on the legend: {a:?}");
        assert!(picks.iter().all(|p| !p.overlaps(a)), "label {i} on a pick");
        assert_eq!(occupancy.count(*a), 0, "label {i} on the curve");
        for b in &placed[i + 1..] {
            assert!(!a.overlaps(b), "{a:?} {b:?}");
        }
    }
    // A label with no room for a candidate is still given one (the least bad).
    assert_eq!(
        place_labels(&occupancy, &[vec![], candidates[0].clone()], &[]).len(),
        2
    );
}
