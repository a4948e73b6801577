//! PNG line charts: pressure and rate records, XLOT picks, solver histories.
//!
//! Drawn with `plotters` into an RGB buffer and encoded with `png`, then written atomically
//! (see [`write_atomically`]). Text uses DejaVu Sans, embedded in the crate
//! (`assets/DejaVuSans.ttf`, licence in `assets/LICENSE-DejaVu.txt`), so charts render the
//! same on a machine without system fonts or fontconfig.
//!
//! Data are taken as they come: points with a NaN or infinite coordinate (or one beyond
//! +-1e300) are skipped, a line being broken there rather than joined across the gap; an
//! empty series draws nothing but keeps its legend entry; a range of equal values is widened
//! so that it can be drawn. Axis ranges enclose all drawn points and markers with a 5 %
//! margin on each side (and, when the legend needs it, a headroom above).
//!
//! The legend and the labels are kept off the data and the picks, by the same code for every
//! chart ([`line_chart`], [`stacked_charts`], [`record_plot`], [`sqrt_time_plot`],
//! [`g_function_plot`]): [`place_legend`] takes a corner free of data and picks, or opens a
//! band above the data by extending the vertical ranges; [`place_labels`] puts each pick
//! label beside its marker, clear of the other labels, the picks and the legend, on as few
//! data as it can.

use std::path::Path;
use std::sync::OnceLock;

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::{write_atomically, ReportError};

mod fracture;
mod layout;
mod xlot;

pub use fracture::{fracture_plot, FractureMap, FracturePatch};
pub use layout::{
    label_candidates, place_labels, place_legend, Corner, LegendPlace, Occupancy, PxRect,
    CLEARANCE, INSET, MAX_HEADROOM, NEIGHBOURHOOD,
};
pub use xlot::{
    g_function_plot, record_plot, sqrt_time_plot, Closure, DisplayUnit, GFunctionPlot, PlotPick,
    RecordPlot, SqrtTimePlot, StraightLine,
};

/// Width of a chart (px).
pub const WIDTH: u32 = 1200;
/// Height of a single chart written by [`line_chart`] (px).
pub const HEIGHT: u32 = 800;
/// Height of each panel written by [`stacked_charts`] (px).
pub const PANEL_HEIGHT: u32 = 450;

/// The font family every text of a chart uses; the embedded font is registered under it.
const FONT: &str = "sans-serif";
/// DejaVu Sans 2.37 (Bitstream Vera licence, see `assets/LICENSE-DejaVu.txt`).
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The house style of a chart's axes and grid: tick labels at 16 px, axis descriptions
/// at 20 px, faint grid lines.
fn house_style<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged,
    Y: Ranged,
    DB: DrawingBackend,
{
    mesh.label_style((FONT, 16))
        .axis_desc_style((FONT, 20))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
}

/// Fraction of the data span added on each side of an axis range.
const MARGIN: f64 = 0.05;
/// Coordinates larger than this in magnitude are skipped like NaN: an axis range must have
/// a finite span (plotters' tick search does not end on an infinite one).
const LIMIT: f64 = 1e300;

/// The Okabe-Ito palette (distinguishable with the common colour-vision deficiencies),
/// yellow last as it is faint on white. [`SeriesStyle::colour`] indexes it modulo its length.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineKind {
    /// A solid line through the points.
    Line,
    /// A dashed line through the points (e.g. a reference or an analytical solution).
    Dashed,
    /// A filled circle at each point, no line (e.g. measurements).
    Points,
}

/// The look of a series: line kind and colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeriesStyle {
    /// Line, dashed line or points.
    pub kind: LineKind,
    /// Index into a fixed colour-blind-safe palette of 8 colours (taken modulo 8).
    pub colour: usize,
}

impl SeriesStyle {
    /// A solid line of palette colour `colour`.
    pub const fn line(colour: usize) -> Self {
        Self {
            kind: LineKind::Line,
            colour,
        }
    }

    /// A dashed line of palette colour `colour`.
    pub const fn dashed(colour: usize) -> Self {
        Self {
            kind: LineKind::Dashed,
            colour,
        }
    }

    /// Markers only, of palette colour `colour`.
    pub const fn points(colour: usize) -> Self {
        Self {
            kind: LineKind::Points,
            colour,
        }
    }
}

/// Which vertical axis a series is drawn against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum YAxis {
    /// The left axis, labelled [`Axes::y_label`] (the default).
    #[default]
    Left,
    /// The right axis, labelled [`Axes::y2_label`], which must then be set.
    Right,
}

/// One curve of a chart.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// The legend entry; an empty name has none.
    pub name: &'a str,
    /// The points `(x, y)` in the order they are joined, in the units of the axis labels.
    /// Points with a non-finite coordinate (or one beyond +-1e300) are skipped and break
    /// the line.
    pub points: &'a [(f64, f64)],
    /// Line kind and colour.
    pub style: SeriesStyle,
    /// The axis the `y` values belong to.
    pub axis: YAxis,
}

impl<'a> Series<'a> {
    /// A series on the left axis.
    pub fn new(name: &'a str, points: &'a [(f64, f64)], style: SeriesStyle) -> Self {
        Self {
            name,
            points,
            style,
            axis: YAxis::Left,
        }
    }

    /// The same series, drawn against the right axis.
    pub fn on_right(self) -> Self {
        Self {
            axis: YAxis::Right,
            ..self
        }
    }
}

/// A labelled point on the left axis, e.g. an XLOT pick such as `"FBP"` at (time, pressure).
/// A marker with a non-finite coordinate is skipped.
#[derive(Clone, Copy, Debug)]
pub struct Marker<'a> {
    /// The text written beside the point.
    pub label: &'a str,
    /// Abscissa, in the units of [`Axes::x_label`].
    pub x: f64,
    /// Ordinate, in the units of [`Axes::y_label`].
    pub y: f64,
}

/// Title and axis labels of a chart (put the units in the labels, e.g. `"p [MPa]"`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Axes {
    /// The caption above the chart.
    pub title: String,
    /// The horizontal axis label.
    pub x_label: String,
    /// The left axis label.
    pub y_label: String,
    /// The right axis label; the right axis is drawn only when this is set, and series on
    /// [`YAxis::Right`] require it.
    pub y2_label: Option<String>,
}

impl Axes {
    /// Axes with a title and two labels, no right axis.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            y2_label: None,
        }
    }

    /// The same axes with a right axis labelled `label`.
    pub fn with_y2(self, label: &str) -> Self {
        Self {
            y2_label: Some(label.into()),
            ..self
        }
    }
}

/// Draw one chart of `WIDTH` x `HEIGHT` px (1200 x 800) into the PNG file `path`: the
/// series with a legend, the markers with their labels, axis labels and ticks.
///
/// # Errors
/// [`ReportError::Invalid`] if a series is on the right axis while `axes.y2_label` is
/// `None`; [`ReportError::Plot`] if drawing fails; [`ReportError::Io`] if the file cannot be
/// written (the previous file at `path`, if any, is then left as it was).
pub fn line_chart(
    path: &Path,
    axes: &Axes,
    series: &[Series],
    markers: &[Marker],
) -> Result<(), ReportError> {
    check_axes(path, axes, series)?;
    let x_range = range(x_values(series, markers));
    render(path, (WIDTH, HEIGHT), |root| {
        draw_panel(root, &Panel::new(axes, series, markers), x_range)
    })
}

/// Draw panels one above the other into the PNG file `path`, `WIDTH` px wide and
/// `PANEL_HEIGHT` px (450) per panel, all sharing one `x` range (that of all their data), e.g.
/// pressure-time on top and rate-time below.
///
/// # Errors
/// [`ReportError::Invalid`] if `panels` is empty or a series is on the right axis of a panel
/// without `y2_label`; otherwise as [`line_chart`].
pub fn stacked_charts(
    path: &Path,
    panels: &[(Axes, Vec<Series>, Vec<Marker>)],
) -> Result<(), ReportError> {
    if panels.is_empty() {
        return Err(ReportError::Invalid {
            path: path.display().to_string(),
            reason: "no panels to draw".into(),
        });
    }
    for (axes, series, _) in panels {
        check_axes(path, axes, series)?;
    }
    let x_range = range(
        panels
            .iter()
            .flat_map(|(_, series, markers)| x_values(series, markers)),
    );
    let n = u32::try_from(panels.len()).unwrap_or(u32::MAX);
    let height = PANEL_HEIGHT.saturating_mul(n);
    render(path, (WIDTH, height), |root| {
        let areas = root.split_evenly((panels.len(), 1));
        for (area, (axes, series, markers)) in areas.iter().zip(panels) {
            draw_panel(area, &Panel::new(axes, series, markers), x_range)?;
        }
        Ok(())
    })
}

/// One bar pair of a tornado chart: the change of an output when one parameter goes to
/// its lowest and to its highest value, the others at the base.
#[derive(Clone, Copy, Debug)]
pub struct TornadoBar<'a> {
    /// The parameter, e.g. `"stress.sigma_H (36 - 44 MPa)"`.
    pub label: &'a str,
    /// The output's change at the parameter's lowest value (units of the x label).
    pub low: f64,
    /// The output's change at its highest value.
    pub high: f64,
}

/// Draw a tornado chart into the PNG file `path` (`WIDTH` px wide, 90 px per bar plus
/// the margins): for each entry, from the top in the order given (sort them by swing
/// first), a bar from 0 to `low` and one from 0 to `high` in two colours, labelled at
/// the left; a vertical line at 0 (the base case). Non-finite changes draw no bar.
///
/// # Errors
/// [`ReportError::Invalid`] if `bars` is empty; otherwise as [`line_chart`].
pub fn tornado_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    bars: &[TornadoBar],
) -> Result<(), ReportError> {
    if bars.is_empty() {
        return Err(ReportError::Invalid {
            path: path.display().to_string(),
            reason: "no bars to draw".into(),
        });
    }
    let x = range(
        bars.iter()
            .flat_map(|b| [b.low, b.high])
            .chain(std::iter::once(0.0)),
    );
    let n = bars.len();
    let height = 200
        + 90 * u32::try_from(n)
            .unwrap_or(u32::MAX / 90)
            .min(u32::MAX / 90 - 3);
    render(path, (WIDTH, height), |root| {
        let mut chart = ChartBuilder::on(root)
            .margin(20)
            .caption(title, (FONT, 28))
            .x_label_area_size(60)
            .y_label_area_size(380)
            .build_cartesian_2d(x.0..x.1, 0.0..n as f64)?;
        let labels: Vec<String> = bars.iter().map(|b| b.label.to_string()).collect();
        let bar_label = |y: &f64| {
            // A label at the middle of each bar pair (counted from the top).
            let k = (n as f64 - y - 0.5).round();
            if (n as f64 - y - 0.5 - k).abs() < 1e-6 && k >= 0.0 {
                labels.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(x_label)
            .x_labels(10)
            .x_label_formatter(&tick_label)
            .y_labels(n * 2 + 1)
            .y_label_formatter(&bar_label)
            .disable_y_mesh();
        house_style(&mut mesh).draw()?;
        for (colour, name, pick, offset) in [
            (PALETTE[0], "parameter at its lowest value", 0usize, 0.52),
            (PALETTE[1], "parameter at its highest value", 1usize, 0.18),
        ] {
            let rects: Vec<Rectangle<(f64, f64)>> = bars
                .iter()
                .enumerate()
                .filter_map(|(i, b)| {
                    let v = if pick == 0 { b.low } else { b.high };
                    usable(v).then(|| {
                        let top = n as f64 - i as f64;
                        Rectangle::new(
                            [(0.0, top - offset), (v, top - offset - 0.3)],
                            colour.filled(),
                        )
                    })
                })
                .collect();
            chart.draw_series(rects)?.label(name).legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 24, y + 6)], colour.filled())
            });
        }
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (0.0, n as f64)],
            BLACK.stroke_width(2),
        )))?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FONT, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
        Ok(())
    })
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;
type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;
type DrawResult = Result<(), DrawError>;

/// Series on the right axis need a right axis.
fn check_axes(path: &Path, axes: &Axes, series: &[Series]) -> Result<(), ReportError> {
    if axes.y2_label.is_some() {
        return Ok(());
    }
    match series.iter().find(|s| s.axis == YAxis::Right) {
        Some(s) => Err(ReportError::Invalid {
            path: path.display().to_string(),
            reason: format!(
                "series '{}' is on the right axis but chart '{}' has no y2_label",
                s.name, axes.title
            ),
        }),
        None => Ok(()),
    }
}

/// Draw into a white RGB buffer of `size`, then encode it as PNG and write it atomically.
fn render<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), ReportError>
where
    F: FnOnce(&Area) -> DrawResult,
{
    let plot_error = |message: String| ReportError::Plot {
        path: path.display().to_string(),
        message,
    };
    register_font().map_err(plot_error)?;
    let (w, h) = size;
    let mut buffer = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, size).into_drawing_area();
        draw(&root).map_err(|e| plot_error(e.to_string()))?;
        root.present().map_err(|e| plot_error(e.to_string()))?;
    }
    write_atomically(path, |out| {
        let mut encoder = png::Encoder::new(out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let png_error = |e: png::EncodingError| match e {
            png::EncodingError::IoError(source) => ReportError::Io {
                path: path.display().to_string(),
                source,
            },
            other => plot_error(format!("PNG encoder: {other}")),
        };
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(&buffer).map_err(png_error)?;
        writer.finish().map_err(png_error)
    })
}

/// Register the embedded font once per process under [`FONT`].
fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("the embedded font DejaVuSans.ttf could not be parsed".into())
    }
}

/// A shaded range of `x` behind the curves with a label at its top or bottom (e.g. an
/// injection cycle), in the units of the `x` axis.
#[derive(Clone, Debug)]
struct Band {
    from: f64,
    to: f64,
    label: String,
}

/// Everything one panel draws. [`line_chart`] and [`stacked_charts`] fill `axes`, `series`
/// and `markers`; the XLOT plots also shade bands, draw vertical lines and write notes.
struct Panel<'p> {
    axes: &'p Axes,
    series: &'p [Series<'p>],
    markers: &'p [Marker<'p>],
    /// Shaded `x` ranges, drawn behind the curves.
    bands: &'p [Band],
    /// Dashed black vertical lines at these `x` (e.g. a closure at `G_c`), over the height of
    /// the data.
    vlines: &'p [f64],
    /// Lines of text written in the legend box, below its entries.
    notes: &'p [String],
}

impl<'p> Panel<'p> {
    /// A panel of curves and markers only.
    fn new(axes: &'p Axes, series: &'p [Series<'p>], markers: &'p [Marker<'p>]) -> Self {
        Self {
            axes,
            series,
            markers,
            bands: &[],
            vlines: &[],
            notes: &[],
        }
    }
}

/// Radius of a pick's circle, px.
const MARKER_RADIUS: f64 = 6.0;
/// Font size of pick labels and band labels, px.
const LABEL_FONT: f64 = 18.0;
/// Font size of the legend, px.
const LEGEND_FONT: f64 = 16.0;
/// Inner padding of the legend box, px.
const LEGEND_PAD: f64 = 8.0;
/// Width of a legend swatch, px, and gap between swatch and text.
const SWATCH: (f64, f64) = (28.0, 8.0);

/// The swatch of a legend entry.
#[derive(Clone, Copy)]
enum Swatch {
    Line(RGBColor),
    Dashed(RGBColor),
    Points(RGBColor),
    /// A note: text only.
    Text,
}

/// Settings shared by the real chart and the scratch chart that measures its plot area, so
/// that both have the same layout.
fn chart_builder<'a, 'b, 'c>(
    area: &'a Area<'c>,
    axes: &'b Axes,
) -> ChartBuilder<'a, 'b, BitMapBackend<'c>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(20)
        .caption(&axes.title, (FONT, 28))
        .x_label_area_size(60)
        .y_label_area_size(100);
    if axes.y2_label.is_some() {
        builder.right_y_label_area_size(100);
    }
    builder
}

/// The plot area (inside the axes) of a chart of `axes` filling an area of `size` px, as
/// `(x0, y0, x1, y1)` px from the area's upper-left corner: built once on a scratch buffer,
/// as the caption's height depends on the font.
fn plot_area(size: (u32, u32), axes: &Axes) -> Result<(i32, i32, i32, i32), DrawError> {
    let mut scratch = vec![255u8; size.0 as usize * size.1 as usize * 3];
    let root = BitMapBackend::with_buffer(&mut scratch, size).into_drawing_area();
    let chart = chart_builder(&root, axes).build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    let (x, y) = chart.plotting_area().get_pixel_range();
    Ok((x.start, y.start, x.end, y.end))
}

/// Maps data on the left axis to the pixels of the plot area (`y` down).
#[derive(Clone, Copy)]
struct ToPixels {
    x: (f64, f64),
    y: (f64, f64),
    size: (f64, f64),
}

impl ToPixels {
    fn at(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            (x - self.x.0) / (self.x.1 - self.x.0) * self.size.0,
            (self.y.1 - y) / (self.y.1 - self.y.0) * self.size.1,
        )
    }
}

/// The points of `s` in the coordinates of the left axis, `y_range`: right-axis values
/// are mapped linearly from `y2_range` onto it, so that every series goes through the primary
/// coordinates; the right axis only shows the ticks of its range.
fn on_left(s: &Series, y_range: (f64, f64), y2_range: (f64, f64)) -> Vec<(f64, f64)> {
    match s.axis {
        YAxis::Left => s.points.to_vec(),
        YAxis::Right => s
            .points
            .iter()
            .map(|&(x, y)| {
                let t = (y - y2_range.0) / (y2_range.1 - y2_range.0);
                (x, y_range.0 + t * (y_range.1 - y_range.0))
            })
            .collect(),
    }
}

/// The pixels of the plot area that the series and the vertical lines cover, at the ranges
/// of `px` (left axis) and `y2_range` (right axis).
fn covered(
    series: &[Series],
    vlines: &[[(f64, f64); 2]],
    px: ToPixels,
    y2_range: (f64, f64),
) -> Occupancy {
    let mut occupancy = Occupancy::new(px.size.0.max(0.0) as u32, px.size.1.max(0.0) as u32);
    for s in series {
        for run in runs(&on_left(s, px.y, y2_range)) {
            let run: Vec<(f64, f64)> = run.into_iter().map(|p| px.at(p)).collect();
            match s.style.kind {
                LineKind::Points => run
                    .iter()
                    .for_each(|&(x, y)| occupancy.mark_disc(x, y, 3.0)),
                LineKind::Line | LineKind::Dashed => occupancy.mark_polyline(&run),
            }
        }
    }
    for ends in vlines {
        occupancy.mark_polyline(&ends.map(|p| px.at(p)));
    }
    occupancy
}

/// The text size `(width, height)` px of `text` in `font`, at least the font size high.
fn text_size(area: &Area, text: &str, font: &TextStyle) -> Result<(f64, f64), DrawError> {
    let (w, h) = area.estimate_text_size(text, font)?;
    Ok((f64::from(w), f64::from(h).max(font.font.get_size())))
}

/// One chart filling `area`: caption, mesh, optional right axis, bands, series, vertical
/// lines, markers and their labels, legend. The legend and the labels are placed by
/// [`layout`] so that they cover no data, no pick and no other label.
fn draw_panel(area: &Area, panel: &Panel, x_range: (f64, f64)) -> DrawResult {
    let Panel {
        axes,
        series,
        markers,
        bands,
        vlines,
        notes,
    } = *panel;
    let data_y = range(
        series
            .iter()
            .filter(|s| s.axis == YAxis::Left)
            .flat_map(|s| finite(s.points).map(|p| p.1))
            .chain(finite_markers(markers).map(|m| m.y)),
    );
    let data_y2 = range(
        series
            .iter()
            .filter(|s| s.axis == YAxis::Right)
            .flat_map(|s| finite(s.points).map(|p| p.1)),
    );
    let vline_ends: Vec<[(f64, f64); 2]> = vlines
        .iter()
        .filter(|x| usable(**x))
        .map(|&x| [(x, data_y.0), (x, data_y.1)])
        .collect();

    // Layout, in the pixels of the plot area at the data's ranges.
    let (ax0, ay0, ax1, ay1) = plot_area(area.dim_in_pixel(), axes)?;
    let plot_size = (f64::from(ax1 - ax0), f64::from(ay1 - ay0));
    let px = ToPixels {
        x: x_range,
        y: data_y,
        size: plot_size,
    };
    let occupancy = covered(series, &vline_ends, px, data_y2);
    let pick_box = |(x, y): (f64, f64)| PxRect::new(x, y, x, y).grown(MARKER_RADIUS + 2.0);
    let picks: Vec<PxRect> = finite_markers(markers)
        .map(|m| pick_box(px.at((m.x, m.y))))
        .collect();

    let legend_font: TextStyle = (FONT, LEGEND_FONT).into_text_style(area);
    let mut entries: Vec<(Swatch, String, (f64, f64))> = Vec::new();
    for s in series.iter().filter(|s| !s.name.is_empty()) {
        let colour = PALETTE[s.style.colour % PALETTE.len()];
        let swatch = match s.style.kind {
            LineKind::Line => Swatch::Line(colour),
            LineKind::Dashed => Swatch::Dashed(colour),
            LineKind::Points => Swatch::Points(colour),
        };
        entries.push((
            swatch,
            s.name.to_string(),
            text_size(area, s.name, &legend_font)?,
        ));
    }
    for note in notes {
        entries.push((
            Swatch::Text,
            note.clone(),
            text_size(area, note, &legend_font)?,
        ));
    }
    let row = LEGEND_FONT + 6.0;
    let legend_size = (
        entries
            .iter()
            .map(|(swatch, _, (w, _))| match swatch {
                Swatch::Text => *w,
                _ => SWATCH.0 + SWATCH.1 + w,
            })
            .fold(0.0, f64::max)
            + 2.0 * LEGEND_PAD,
        entries.len() as f64 * row + 2.0 * LEGEND_PAD - 6.0,
    );
    let legend = (!entries.is_empty()).then(|| place_legend(&occupancy, legend_size, &picks));
    let headroom = legend.map_or(0.0, |l| l.headroom);
    let extend = |(lo, hi): (f64, f64)| (lo, lo + (hi - lo) / (1.0 - headroom));
    let (y_range, y2_range) = (extend(data_y), extend(data_y2));

    let mut chart = chart_builder(area, axes)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?
        .set_secondary_coord(x_range.0..x_range.1, y2_range.0..y2_range.1);
    // Always a dual-coordinate chart: the secondary coordinates must be attached before the
    // primary mesh is drawn, or the primary labels would take the right label area too. The
    // right axis is drawn only with a `y2_label` (the area is reserved only then).
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axes.x_label.as_str())
        .y_desc(axes.y_label.as_str())
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label);
    house_style(&mut mesh).draw()?;
    if let Some(label) = &axes.y2_label {
        chart
            .configure_secondary_axes()
            .y_desc(label.as_str())
            .y_labels(8)
            .y_label_formatter(&tick_label)
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 20))
            .draw()?;
    }

    let band_colour = PALETTE[5].mix(0.18);
    chart.draw_series(
        bands
            .iter()
            .filter(|b| usable(b.from) && usable(b.to))
            .filter_map(|b| {
                let (lo, hi) = (
                    b.from.min(b.to).max(x_range.0),
                    b.from.max(b.to).min(x_range.1),
                );
                (lo < hi).then(|| {
                    Rectangle::new([(lo, y_range.0), (hi, y_range.1)], band_colour.filled())
                })
            }),
    )?;

    for s in series {
        let colour = PALETTE[s.style.colour % PALETTE.len()];
        let points = on_left(s, y_range, y2_range);
        let line = colour.stroke_width(2);
        match s.style.kind {
            LineKind::Line => {
                chart.draw_series(runs(&points).into_iter().map(|r| PathElement::new(r, line)))?;
            }
            LineKind::Dashed => {
                chart.draw_series(
                    runs(&points)
                        .into_iter()
                        .flat_map(|r| DashedLineSeries::new(r, 12, 6, line)),
                )?;
            }
            LineKind::Points => {
                chart.draw_series(finite(&points).map(|&p| Circle::new(p, 3, colour.filled())))?;
            }
        }
    }
    for ends in &vline_ends {
        chart.draw_series(DashedLineSeries::new(
            ends.to_vec(),
            8,
            6,
            BLACK.mix(0.7).stroke_width(2),
        ))?;
    }
    chart.draw_series(
        finite_markers(markers)
            .map(|m| Circle::new((m.x, m.y), MARKER_RADIUS as i32, BLACK.stroke_width(2))),
    )?;

    // Labels, in the pixels of the final ranges: the picks' first, then the bands'.
    let px = ToPixels { y: y_range, ..px };
    let label_font: TextStyle = (FONT, LABEL_FONT).into_text_style(area);
    let mut texts: Vec<(String, Option<(f64, f64)>)> = Vec::new();
    let mut candidates: Vec<Vec<PxRect>> = Vec::new();
    for m in finite_markers(markers).filter(|m| !m.label.is_empty()) {
        let anchor = px.at((m.x, m.y));
        let size = text_size(area, m.label, &label_font)?;
        candidates.push(label_candidates(anchor, size, MARKER_RADIUS));
        texts.push((m.label.to_string(), Some(anchor)));
    }
    for b in bands
        .iter()
        .filter(|b| usable(b.from) && usable(b.to) && !b.label.is_empty())
    {
        let size = text_size(area, &b.label, &label_font)?;
        let lo = px.at((b.from.min(b.to).max(x_range.0), 0.0)).0;
        let hi = px.at((b.from.max(b.to).min(x_range.1), 0.0)).0;
        let x = ((lo + hi - size.0) / 2.0).clamp(4.0, (plot_size.0 - size.0 - 4.0).max(4.0));
        let rows = (0..4).flat_map(|k| {
            let dy = f64::from(k) * (size.1 + 4.0);
            [4.0 + dy, plot_size.1 - 4.0 - size.1 - dy]
        });
        candidates.push(rows.map(|y| PxRect::at(x, y, size)).collect());
        texts.push((b.label.clone(), None));
    }
    let occupancy = covered(series, &vline_ends, px, y2_range);
    let mut avoid: Vec<PxRect> = finite_markers(markers)
        .map(|m| pick_box(px.at((m.x, m.y))))
        .collect();
    avoid.extend(legend.map(|l| l.rect));
    let placed = place_labels(&occupancy, &candidates, &avoid);
    let offset = (f64::from(ax0), f64::from(ay0));
    let to_area =
        |(x, y): (f64, f64)| ((x + offset.0).round() as i32, (y + offset.1).round() as i32);
    for ((text, anchor), rect) in texts.iter().zip(&placed) {
        let Some(rect) = rect else { continue };
        if let Some((mx, my)) = *anchor {
            // A leader line when the label is away from its marker.
            if rect.distance_to(mx, my) > MARKER_RADIUS + 12.0 {
                let cx = mx.clamp(rect.x0, rect.x1);
                let cy = my.clamp(rect.y0, rect.y1);
                let (dx, dy) = (cx - mx, cy - my);
                let d = dx.hypot(dy);
                let start = (mx + dx / d * MARKER_RADIUS, my + dy / d * MARKER_RADIUS);
                area.draw(&PathElement::new(
                    vec![to_area(start), to_area((cx, cy))],
                    BLACK.mix(0.6).stroke_width(1),
                ))?;
            }
        }
        area.draw(&Text::new(
            text.clone(),
            to_area((rect.x0, rect.y0)),
            label_font.clone(),
        ))?;
    }

    if let Some(place) = legend {
        draw_legend(area, &place.rect, offset, &entries, &legend_font)?;
    }
    Ok(())
}

/// The legend box at `rect` (plot-area pixels, shifted by `offset` into the area): a white
/// box with a grey frame, one row per entry (swatch and name, or a note's text alone).
fn draw_legend(
    area: &Area,
    rect: &PxRect,
    offset: (f64, f64),
    entries: &[(Swatch, String, (f64, f64))],
    font: &TextStyle,
) -> DrawResult {
    let at = |x: f64, y: f64| ((x + offset.0).round() as i32, (y + offset.1).round() as i32);
    area.draw(&Rectangle::new(
        [at(rect.x0, rect.y0), at(rect.x1, rect.y1)],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [at(rect.x0, rect.y0), at(rect.x1, rect.y1)],
        BLACK.mix(0.4),
    ))?;
    let row = LEGEND_FONT + 6.0;
    let left_text = font.pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (swatch, text, _)) in entries.iter().enumerate() {
        let y = rect.y0 + LEGEND_PAD + (k as f64 + 0.5) * row - 3.0;
        let x = rect.x0 + LEGEND_PAD;
        let (a, b) = (at(x, y), at(x + SWATCH.0, y));
        match *swatch {
            Swatch::Line(c) => area.draw(&PathElement::new(vec![a, b], c.stroke_width(2)))?,
            Swatch::Dashed(c) => {
                area.draw(&DashedPathElement::new(vec![a, b], 9, 6, c.stroke_width(2)))?;
            }
            Swatch::Points(c) => {
                area.draw(&Circle::new(at(x + SWATCH.0 / 2.0, y), 4, c.filled()))?
            }
            Swatch::Text => {}
        }
        let tx = match swatch {
            Swatch::Text => x,
            _ => x + SWATCH.0 + SWATCH.1,
        };
        area.draw(&Text::new(text.clone(), at(tx, y), left_text.clone()))?;
    }
    Ok(())
}

/// The points with both coordinates usable (finite, see [`LIMIT`]).
fn finite(points: &[(f64, f64)]) -> impl Iterator<Item = &(f64, f64)> {
    points.iter().filter(|&&(x, y)| usable(x) && usable(y))
}

/// The markers with both coordinates usable.
fn finite_markers<'m, 'a>(markers: &'m [Marker<'a>]) -> impl Iterator<Item = &'m Marker<'a>> {
    markers.iter().filter(|m| usable(m.x) && usable(m.y))
}

/// All `x` of the usable points and markers.
fn x_values<'s>(series: &'s [Series], markers: &'s [Marker]) -> impl Iterator<Item = f64> + 's {
    series
        .iter()
        .flat_map(|s| finite(s.points).map(|p| p.0))
        .chain(finite_markers(markers).map(|m| m.x))
}

/// The maximal runs of consecutive usable points: a line is broken at each other point.
fn runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|&(x, y)| !(usable(x) && usable(y)))
        .filter(|run| !run.is_empty())
        .map(<[_]>::to_vec)
        .collect()
}

/// An axis range `(lo, hi)` with `lo < hi` enclosing the usable `values` with a margin of
/// [`MARGIN`] times their span on each side. No values gives `(0, 1)`; equal values `v` give
/// `v -+ 5 % |v|` (`-0.5..0.5` for zero).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|&v| usable(v))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = if lo < hi {
        MARGIN * (hi - lo)
    } else if lo != 0.0 {
        MARGIN * lo.abs()
    } else {
        0.5
    };
    (lo - pad, hi + pad)
}

/// Whether a coordinate can be drawn: finite and at most [`LIMIT`] in magnitude.
fn usable(v: f64) -> bool {
    v.abs() <= LIMIT
}

/// A tick label: up to 4 significant digits without trailing zeros, or scientific notation
/// for magnitudes below 1e-3 or from 1e5 on.
fn tick_label(v: &f64) -> String {
    let v = *v;
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = trim_zeros(mantissa);
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    trim_zeros(&format!("{v:.decimals$}")).to_string()
}

/// `"1.500"` -> `"1.5"`, `"2.000"` -> `"2"`, `"10"` -> `"10"`.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_of_data_has_a_margin() {
        let (a, b) = range([1.0, 3.0, 2.0].into_iter());
        assert!(
            (a - 0.9).abs() < 1e-12 && (b - 3.1).abs() < 1e-12,
            "{a} {b}"
        );
    }

    #[test]
    fn range_skips_non_finite_values() {
        let (a, b) = range([f64::NAN, 0.0, f64::INFINITY, 10.0, f64::NEG_INFINITY].into_iter());
        assert!(
            (a + 0.5).abs() < 1e-12 && (b - 10.5).abs() < 1e-12,
            "{a} {b}"
        );
    }

    #[test]
    fn degenerate_ranges_are_widened() {
        assert_eq!(range(std::iter::empty()), (0.0, 1.0));
        assert_eq!(range([f64::NAN].into_iter()), (0.0, 1.0));
        assert_eq!(range([0.0, 0.0].into_iter()), (-0.5, 0.5));
        let (a, b) = range([-20.0; 3].into_iter());
        assert!(
            (a + 21.0).abs() < 1e-12 && (b + 19.0).abs() < 1e-12,
            "{a} {b}"
        );
        let (a, b) = range([1e-12].into_iter());
        assert!(a < 1e-12 && 1e-12 < b, "{a} {b}");
    }

    #[test]
    fn huge_values_are_skipped_and_ranges_stay_finite() {
        let (a, b) = range([-f64::MAX, -1e300, 1e300, f64::MAX].into_iter());
        assert!(
            (a + 1.1e300).abs() < 1e285 && (b - 1.1e300).abs() < 1e285,
            "{a} {b}"
        );
        assert!((b - a).is_finite());
        assert_eq!(range([f64::MAX, -f64::MAX].into_iter()), (0.0, 1.0));
    }

    #[test]
    fn lines_break_at_non_finite_points() {
        let p = [
            (0.0, 0.0),
            (1.0, f64::NAN),
            (2.0, 2.0),
            (3.0, 3.0),
            (f64::INFINITY, 0.0),
            (4.0, 4.0),
            (5.0, 1e301),
        ];
        assert_eq!(
            runs(&p),
            vec![
                vec![(0.0, 0.0)],
                vec![(2.0, 2.0), (3.0, 3.0)],
                vec![(4.0, 4.0)]
            ]
        );
        assert!(runs(&[(f64::NAN, f64::NAN)]).is_empty());
    }

    #[test]
    fn tick_labels_are_short() {
        let cases = [
            (0.0, "0"),
            (1.5, "1.5"),
            (2.0, "2"),
            (0.30000000000000004, "0.3"),
            (12.345678, "12.35"),
            (-250.0, "-250"),
            (0.00123, "0.00123"),
            (1.5e-4, "1.5e-4"),
            (2.0e7, "2e7"),
            (99999.0, "99999"),
        ];
        for (v, s) in cases {
            assert_eq!(tick_label(&v), s, "{v}");
        }
    }
}
