//! The fracture map: a fracture seen normal to its mean plane, each of its faces filled
//! with the colour of its aperture, the well's outline over it, a colour bar beside.
//!
//! The caller projects: [`FracturePatch`] corners and the well's outline come in the
//! plane's coordinates (m). Both axes get the same scale (a circle stays round), the range
//! enclosing the faces and the well with a 5 % margin. The colours run from dark blue
//! (the smallest aperture drawn) to yellow (the largest), a perceptually ordered scale
//! readable in grey; a map without faces draws the well and says "no fracture". A face
//! or a well point that cannot be drawn (a NaN, infinite or beyond 1e300, as in every
//! chart of this module) is left out.

use std::path::Path;

use plotters::prelude::*;

use super::{house_style, range, render, tick_label, usable, Area, DrawResult, FONT};
use crate::ReportError;

/// One face of a fracture in the plane's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FracturePatch {
    /// The corners, m.
    pub corners: [(f64, f64); 3],
    /// The value its colour shows (an aperture, in the colour bar's unit).
    pub value: f64,
}

/// What [`fracture_plot`] draws.
#[derive(Clone, Copy, Debug)]
pub struct FractureMap<'a> {
    /// The title.
    pub title: &'a str,
    /// The horizontal and vertical axes' descriptions (directions in the plane, m).
    pub x_label: &'a str,
    /// See `x_label`.
    pub y_label: &'a str,
    /// The colour bar's description (quantity and unit of [`FracturePatch::value`]).
    pub value_label: &'a str,
    /// The fracture's faces.
    pub faces: &'a [FracturePatch],
    /// The well's outline in the plane, m (a closed polygon; empty: none drawn).
    pub well: &'a [(f64, f64)],
}

/// Width and height of the map (px).
const SIZE: (u32, u32) = (1100, 900);
/// Width of the colour bar's area (px).
const BAR_AREA: u32 = 190;

/// Anchors of the colour scale (viridis at 0, 1/4, 1/2, 3/4, 1).
const SCALE: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// The colour of `t` in [0, 1] (clamped) on the scale.
fn scale_colour(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (SCALE.len() - 1) as f64;
    let i = (x.floor() as usize).min(SCALE.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (SCALE[i], SCALE[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Draw `map` into the PNG `path` (written atomically).
pub fn fracture_plot(path: &Path, map: &FractureMap) -> Result<(), ReportError> {
    let drawable = |p: &(f64, f64)| usable(p.0) && usable(p.1);
    let faces: Vec<&FracturePatch> = map
        .faces
        .iter()
        .filter(|f| usable(f.value) && f.corners.iter().all(drawable))
        .collect();
    let well: Vec<(f64, f64)> = map.well.iter().copied().filter(drawable).collect();
    let points = || {
        faces
            .iter()
            .flat_map(|f| f.corners)
            .chain(well.iter().copied())
    };
    let (x, y) = (range(points().map(|p| p.0)), range(points().map(|p| p.1)));
    // The same scale on both axes: the shorter range widened about its middle, to the
    // plot area's proportions.
    let (pw, ph) = (f64::from(SIZE.0 - BAR_AREA - 120), f64::from(SIZE.1 - 160));
    let per_px = ((x.1 - x.0) / pw).max((y.1 - y.0) / ph);
    let widen = |r: (f64, f64), px: f64| {
        let mid = 0.5 * (r.0 + r.1);
        (mid - 0.5 * per_px * px, mid + 0.5 * per_px * px)
    };
    let (x, y) = (widen(x, pw), widen(y, ph));
    let (lo, hi) = faces
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |r, f| {
            (r.0.min(f.value), r.1.max(f.value))
        });
    // The colour bar's top: a single value still spans a unit.
    let top = if hi > lo { hi } else { lo + 1.0 };
    render(path, SIZE, |root| {
        let (left, right) = root.split_horizontally(SIZE.0 - BAR_AREA);
        let caption = if faces.is_empty() {
            format!("{} (no fracture)", map.title)
        } else {
            map.title.to_string()
        };
        let mut chart = ChartBuilder::on(&left)
            .margin(20)
            .caption(caption, (FONT, 26))
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(map.x_label)
            .y_desc(map.y_label)
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label);
        house_style(&mut mesh).draw()?;
        chart.draw_series(faces.iter().map(|f| {
            let c = scale_colour((f.value - lo) / (top - lo));
            Polygon::new(f.corners.to_vec(), c.filled())
        }))?;
        if !well.is_empty() {
            let mut outline = well.clone();
            outline.push(well[0]);
            chart.draw_series(std::iter::once(Polygon::new(
                well.clone(),
                RGBColor(120, 120, 120).mix(0.35).filled(),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                outline,
                BLACK.stroke_width(2),
            )))?;
        }
        if !faces.is_empty() {
            draw_bar(&right, lo, top, map.value_label)?;
        }
        Ok(())
    })
}

/// The colour bar from `lo` to `top` (`top > lo`), labelled `label`.
fn draw_bar(area: &Area, lo: f64, top: f64, label: &str) -> DrawResult {
    let mut bar = ChartBuilder::on(area)
        .margin_top(80)
        .margin_bottom(80)
        .margin_right(20)
        .y_label_area_size(90)
        .caption(label, (FONT, 18))
        .build_cartesian_2d(0.0..1.0, lo..top)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_label_formatter(&tick_label)
        .label_style((FONT, 16))
        .draw()?;
    const STEPS: usize = 100;
    let h = (top - lo) / STEPS as f64;
    bar.draw_series((0..STEPS).map(|k| {
        let v = lo + h * k as f64;
        Rectangle::new(
            [(0.0, v), (1.0, v + h)],
            scale_colour(k as f64 / (STEPS - 1) as f64).filled(),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An RGB pixel.
    type Rgb = (u8, u8, u8);

    /// The size of an RGB PNG and its pixels.
    fn pixels(path: &Path) -> ((u32, u32), Vec<Rgb>) {
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(path).expect("png"),
        ));
        let mut reader = decoder.read_info().expect("png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("png frame");
        let px = buf.chunks_exact(3).map(|c| (c[0], c[1], c[2])).collect();
        ((info.width, info.height), px)
    }

    /// The scale runs from its first to its last anchor and is clamped outside [0, 1].
    #[test]
    fn the_scale_runs_from_dark_blue_to_yellow() {
        assert_eq!(scale_colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(scale_colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(scale_colour(2.0), scale_colour(1.0));
        assert_eq!(scale_colour(f64::NAN), scale_colour(0.0));
        assert_eq!(scale_colour(0.5), RGBColor(33, 145, 140));
    }

    /// A square of two faces, the smaller aperture on one and the larger on the other:
    /// each is filled with its end of the scale, over equal areas.
    #[test]
    fn each_face_is_filled_with_its_aperture_colour() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("fracture.png");
        let faces = [
            FracturePatch {
                corners: [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0)],
                value: 0.1,
            },
            FracturePatch {
                corners: [(1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)],
                value: 0.5,
            },
        ];
        let map = FractureMap {
            title: "fracture",
            x_label: "x, m",
            y_label: "z, m",
            value_label: "aperture, mm",
            faces: &faces,
            well: &[],
        };
        fracture_plot(&path, &map).expect("plot");
        let (size, px) = pixels(&path);
        assert_eq!(size, SIZE);
        let count = |c: RGBColor| px.iter().filter(|&&p| p == (c.0, c.1, c.2)).count();
        let (n0, n1) = (count(scale_colour(0.0)), count(scale_colour(1.0)));
        // Each face covers about a quarter of the plot area (over 100,000 px); the
        // colour bar's end steps add a few hundred.
        assert!(n0 > 50_000 && n1 > 50_000, "{n0} and {n1} pixels");
        let ratio = n0 as f64 / n1 as f64;
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "equal faces, {n0} against {n1} pixels"
        );
    }

    /// A map without faces still writes the well.
    #[test]
    fn a_map_without_faces_draws_the_well() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("fracture.png");
        let well = [(-0.15, -1.0), (0.15, -1.0), (0.15, 1.0), (-0.15, 1.0)];
        let map = FractureMap {
            title: "fracture",
            x_label: "x, m",
            y_label: "z, m",
            value_label: "aperture, mm",
            faces: &[],
            well: &well,
        };
        fracture_plot(&path, &map).expect("plot");
        assert!(path.exists());
    }
}
