//! PNG charts: the file is a valid PNG of the documented size, shows what was drawn, and bad
//! data (empty, NaN, infinite, all equal) or a bad path give a chart or an error, never a panic.

use std::path::Path;

use blockfrac_report::{
    line_chart, stacked_charts, tornado_chart, Axes, Marker, ReportError, Series, SeriesStyle,
    TornadoBar, HEIGHT, PANEL_HEIGHT, WIDTH,
};

/// Palette colours 0 and 1 (Okabe-Ito blue and vermillion).
const BLUE: [u8; 3] = [0, 114, 178];
const VERMILLION: [u8; 3] = [213, 94, 0];

/// An RGB image read back from a PNG file.
struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Image {
    /// Check the signature and the IHDR chunk by hand, then decode with `png`.
    fn read(path: &Path) -> Image {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&bytes[12..16], b"IHDR", "first chunk");
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        let (width, height) = (be(16), be(20));

        let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgb).unwrap();
        assert_eq!((info.width, info.height), (width, height));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        rgb.truncate(info.buffer_size());
        Image { width, height, rgb }
    }

    /// The pixels of rows `rows`.
    fn pixels(&self, rows: std::ops::Range<u32>) -> impl Iterator<Item = [u8; 3]> + '_ {
        let w = self.width as usize * 3;
        self.rgb[rows.start as usize * w..rows.end as usize * w]
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
    }

    fn count(&self, rows: std::ops::Range<u32>, colour: [u8; 3]) -> usize {
        self.pixels(rows).filter(|&p| p == colour).count()
    }

    fn non_white(&self, rows: std::ops::Range<u32>) -> usize {
        self.pixels(rows).filter(|&p| p != [255; 3]).count()
    }
}

/// Points `(x, y)` of a series.
type Curve = Vec<(f64, f64)>;

/// Run `f` on a thread and fail if it has not finished within `secs`: plotters' tick search
/// never ends on a non-finite axis range, so a regression in the filtering of bad data would
/// otherwise hang the test run instead of failing it.
fn within(secs: u64, f: impl FnOnce() + Send + 'static) {
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::spawn(move || {
        f();
        let _ = tx.send(());
    });
    if let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
        rx.recv_timeout(std::time::Duration::from_secs(secs))
    {
        panic!("did not finish within {secs} s");
    }
    if let Err(panic) = handle.join() {
        std::panic::resume_unwind(panic);
    }
}

/// A breakdown-like pressure record (MPa against s) and a rate step (L/min against s).
fn record() -> (Curve, Curve) {
    let pressure = (0..=600)
        .map(|i| {
            let t = f64::from(i);
            let p = if t < 300.0 {
                5.0 + 0.08 * t
            } else {
                18.0 + 11.0 * (-(t - 300.0) / 60.0).exp()
            };
            (t, p)
        })
        .collect();
    let rate = vec![
        (0.0, 0.0),
        (10.0, 0.0),
        (10.0, 40.0),
        (450.0, 40.0),
        (450.0, 0.0),
    ];
    (pressure, rate)
}

fn pressure_axes() -> Axes {
    Axes::new("XLOT record", "t [s]", "p [MPa]")
}

#[test]
fn line_chart_writes_a_png_that_shows_the_data_text_and_markers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pressure.png");
    let (pressure, _) = record();
    let markers = [
        Marker {
            label: "LOP",
            x: 250.0,
            y: 25.0,
        },
        Marker {
            label: "FBP",
            x: 300.0,
            y: 29.0,
        },
    ];
    line_chart(
        &path,
        &pressure_axes(),
        &[Series::new("p", &pressure, SeriesStyle::line(0))],
        &markers,
    )
    .unwrap();

    let image = Image::read(&path);
    assert_eq!((image.width, image.height), (WIDTH, HEIGHT));
    assert!(std::fs::metadata(&path).unwrap().len() > 10_000);
    // The curve in palette colour 0, a few hundred px long at 2 px width.
    assert!(image.count(0..HEIGHT, BLUE) > 1000, "curve pixels");
    // The caption (the top band, above the plot area) is rendered text.
    assert!(image.non_white(0..45) > 200, "caption pixels");
    // No file besides the chart: the temporary file was renamed.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1);
}

#[test]
fn markers_and_titles_change_the_picture() {
    let dir = tempfile::tempdir().unwrap();
    let (pressure, _) = record();
    let series = [Series::new("p", &pressure, SeriesStyle::line(0))];
    let bare = dir.path().join("bare.png");
    let marked = dir.path().join("marked.png");
    let untitled = dir.path().join("untitled.png");
    let fbp = [Marker {
        label: "FBP",
        x: 300.0,
        y: 29.0,
    }];
    line_chart(&bare, &pressure_axes(), &series, &[]).unwrap();
    line_chart(&marked, &pressure_axes(), &series, &fbp).unwrap();
    let mut axes = pressure_axes();
    axes.title.clear();
    line_chart(&untitled, &axes, &series, &[]).unwrap();

    let (bare, marked, untitled) = (
        Image::read(&bare),
        Image::read(&marked),
        Image::read(&untitled),
    );
    let black = |i: &Image| i.count(0..HEIGHT, [0, 0, 0]);
    assert!(
        black(&marked) > black(&bare) + 50,
        "marker circle and label"
    );
    assert_eq!(untitled.non_white(0..20), 0, "no caption");
    assert!(bare.non_white(0..45) > 200, "caption");
}

#[test]
fn stacked_charts_draw_each_panel_in_its_own_band() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("xlot.png");
    let (pressure, rate) = record();
    let panels = vec![
        (
            pressure_axes(),
            vec![Series::new("p", &pressure, SeriesStyle::line(0))],
            vec![Marker {
                label: "FBP",
                x: 300.0,
                y: 29.0,
            }],
        ),
        (
            Axes::new("Injection rate", "t [s]", "q [L/min]"),
            vec![Series::new("q", &rate, SeriesStyle::dashed(1))],
            vec![],
        ),
    ];
    stacked_charts(&path, &panels).unwrap();

    let image = Image::read(&path);
    assert_eq!((image.width, image.height), (WIDTH, 2 * PANEL_HEIGHT));
    let (top, bottom) = (0..PANEL_HEIGHT, PANEL_HEIGHT..2 * PANEL_HEIGHT);
    assert!(image.count(top.clone(), BLUE) > 500);
    assert_eq!(image.count(bottom.clone(), BLUE), 0);
    assert!(image.count(bottom, VERMILLION) > 500);
    assert_eq!(image.count(top, VERMILLION), 0);
}

#[test]
fn a_right_axis_series_is_drawn_and_needs_a_y2_label() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dual.png");
    let (pressure, rate) = record();
    let series = [
        Series::new("p", &pressure, SeriesStyle::line(0)),
        Series::new("q", &rate, SeriesStyle::points(1)).on_right(),
    ];
    let err = line_chart(&path, &pressure_axes(), &series, &[]).unwrap_err();
    assert!(matches!(err, ReportError::Invalid { .. }), "{err}");
    assert!(err.to_string().contains("y2_label"), "{err}");
    assert!(!path.exists());

    line_chart(&path, &pressure_axes().with_y2("q [L/min]"), &series, &[]).unwrap();
    let image = Image::read(&path);
    assert!(image.count(0..HEIGHT, VERMILLION) > 100, "rate markers");
}

#[test]
fn empty_nan_infinite_and_constant_data_give_a_chart() {
    within(120, || {
        let dir = tempfile::tempdir().unwrap();
        let nan = [(f64::NAN, 1.0), (1.0, f64::NAN), (f64::NAN, f64::NAN)];
        let inf = [
            (0.0, f64::INFINITY),
            (f64::NEG_INFINITY, 1.0),
            (1.0, f64::MAX),
        ];
        let gappy = [
            (0.0, 1.0),
            (1.0, 2.0),
            (2.0, f64::NAN),
            (3.0, 1.5),
            (4.0, 3.0),
        ];
        let huge = [(0.0, -1e300), (1.0, 1e300), (2.0, 1e308), (-f64::MAX, 0.0)];
        let flat = [(2.0, 7.0), (2.0, 7.0)];
        let zero = [(0.0, 0.0)];
        let bad_markers = [
            Marker {
                label: "NaN",
                x: f64::NAN,
                y: 0.0,
            },
            Marker {
                label: "inf",
                x: 0.0,
                y: f64::INFINITY,
            },
        ];
        let cases: Vec<(&str, Vec<Series>, &[Marker])> = vec![
            ("nothing", vec![], &[]),
            (
                "empty",
                vec![Series::new("e", &[], SeriesStyle::line(0))],
                &[],
            ),
            (
                "nan",
                vec![Series::new("nan", &nan, SeriesStyle::dashed(2))],
                &[],
            ),
            (
                "inf",
                vec![Series::new("inf", &inf, SeriesStyle::points(3))],
                &bad_markers,
            ),
            (
                "gappy",
                vec![Series::new("g", &gappy, SeriesStyle::dashed(4))],
                &[],
            ),
            (
                "huge",
                vec![Series::new("h", &huge, SeriesStyle::dashed(6))],
                &[],
            ),
            (
                "flat",
                vec![Series::new("f", &flat, SeriesStyle::line(5))],
                &[],
            ),
            (
                "zero",
                vec![Series::new("", &zero, SeriesStyle::points(99))],
                &[],
            ),
            (
                "only-markers",
                vec![],
                &[Marker {
                    label: "ISIP",
                    x: 3.0,
                    y: 3.0,
                }],
            ),
        ];
        for (name, series, markers) in cases {
            let path = dir.path().join(format!("{name}.png"));
            let axes = pressure_axes().with_y2("q [L/min]");
            line_chart(&path, &axes, &series, markers).unwrap_or_else(|e| panic!("{name}: {e}"));
            let image = Image::read(&path);
            assert_eq!((image.width, image.height), (WIDTH, HEIGHT), "{name}");
            // Axes, ticks and labels are drawn even without data.
            assert!(image.non_white(0..HEIGHT) > 2000, "{name}");

            let panels = vec![(axes, series, markers.to_vec())];
            stacked_charts(&path, &panels).unwrap_or_else(|e| panic!("{name} stacked: {e}"));
        }
    });
}

#[test]
fn an_unwritable_path_is_an_error_and_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let (pressure, _) = record();
    let series = [Series::new("p", &pressure, SeriesStyle::line(0))];

    let missing = dir.path().join("no-such-folder").join("p.png");
    let err = line_chart(&missing, &pressure_axes(), &series, &[]).unwrap_err();
    assert!(matches!(err, ReportError::Io { .. }), "{err}");
    assert!(err.to_string().contains("p.png"), "{err}");

    // A folder where the file should go: the rename fails after the PNG was written.
    let folder = dir.path().join("taken.png");
    std::fs::create_dir(&folder).unwrap();
    let panels = vec![(pressure_axes(), series.to_vec(), vec![])];
    let err = stacked_charts(&folder, &panels).unwrap_err();
    assert!(matches!(err, ReportError::Io { .. }), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("taken.png")]);
}

#[test]
fn no_panels_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("none.png");
    let err = stacked_charts(&path, &[]).unwrap_err();
    assert!(matches!(err, ReportError::Invalid { .. }), "{err}");
    assert!(!path.exists());
}

/// A tornado chart: 90 px a bar pair; the lowest-value bar (blue) and the highest-value
/// bar (vermillion) on the sides of zero their signs say, the first entry at the top;
/// non-finite changes draw nothing; no bars is an error.
#[test]
fn tornado_bars_go_the_way_of_their_sign() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("t.png");
    let bars = [
        TornadoBar {
            label: "first",
            low: -2.0,
            high: 3.0,
        },
        TornadoBar {
            label: "second",
            low: 1.0,
            high: f64::NAN,
        },
    ];
    tornado_chart(&path, "swing", "change, MPa", &bars).unwrap();
    let img = Image::read(&path);
    assert_eq!((img.width, img.height), (WIDTH, 200 + 2 * 90));
    // Mean column of a colour in a band of rows.
    let mean_x = |rows: std::ops::Range<u32>, colour: [u8; 3]| {
        let w = img.width as usize;
        let (mut n, mut sum) = (0usize, 0usize);
        for (k, p) in img.pixels(rows.clone()).enumerate() {
            if p == colour {
                n += 1;
                sum += k % w;
            }
        }
        (n, sum.checked_div(n).unwrap_or(0))
    };
    let half = img.height / 2;
    let (nb, xb) = mean_x(0..half, BLUE);
    let (nv, xv) = mean_x(0..half, VERMILLION);
    assert!(nb > 500 && nv > 500, "{nb} {nv}");
    assert!(
        xb < xv,
        "the first entry's low bar (-2) is left of its high bar (+3)"
    );
    // The second entry, lower down: a blue bar (+1), no vermillion bar (NaN) but the
    // legend's swatch in the lower right.
    let (nb2, xb2) = mean_x(half..img.height - 60, BLUE);
    assert!(nb2 > 500 && xb2 > xb, "{nb2} {xb2} {xb}");
    let legend = mean_x(half..img.height, VERMILLION).0;
    assert!(
        legend < 1000,
        "a vermillion bar was drawn for NaN: {legend} px"
    );
    assert!(matches!(
        tornado_chart(&path, "t", "x", &[]),
        Err(ReportError::Invalid { .. })
    ));
}
