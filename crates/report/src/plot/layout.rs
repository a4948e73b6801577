//! Where a chart's legend and text labels go, so that they cover no data, no pick and no
//! other label.
//!
//! Everything is in the pixels of the plot area (the rectangle inside the axes): `x` to the
//! right, `y` down, the origin at its upper-left corner. The chart marks the pixels its data
//! cover in an [`Occupancy`] (curves rasterised along every segment, points as discs) and
//! hands the boxes of its picks (the marker circles) separately.
//!
//! **Legend** ([`place_legend`]): a box of the legend's size is tried in the four corners,
//! [`INSET`] px inside the frame. A corner is *free* when the box, grown by [`CLEARANCE`] px,
//! holds no data pixel and meets no pick box. Of the free corners the least crowded wins
//! (fewest data pixels and picks within [`NEIGHBOURHOOD`] px of the box), ties in the order
//! upper right, upper left, lower right, lower left. When no corner is free the chart makes
//! room: the vertical ranges are extended upwards by a *headroom*, a fraction `f` of the
//! plot height, so that every data point and pick lies in the lower `1 - f` of the plot and
//! the legend goes in the emptied band, in the upper corner that had fewer data in its half.
//!
//! **Labels** ([`place_labels`]): each label has candidate boxes in order of preference
//! (for a pick, [`label_candidates`]: eight directions around the marker, on three rings of
//! growing distance). Labels are placed one after the other; each takes the first candidate
//! of least cost, the cost being first the number of hard conflicts (a box leaving the plot
//! area, meeting the legend, a pick or a label already placed), then the number of data
//! pixels it covers. A label away from its marker is joined to it by a thin leader line.

/// Gap between the legend box and the frame of the plot area, px.
pub const INSET: f64 = 10.0;
/// Free margin kept around data and picks by the legend and the labels, px.
pub const CLEARANCE: f64 = 4.0;
/// Distance within which data and picks make a free corner "crowded", px.
pub const NEIGHBOURHOOD: f64 = 40.0;
/// Largest headroom, as a fraction of the plot height: a legend taller than this is allowed
/// to overlap (only a legend of many entries on a small panel needs more).
pub const MAX_HEADROOM: f64 = 0.6;

/// A rectangle in the pixels of the plot area (`x` right, `y` down), `x0 <= x1`, `y0 <= y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PxRect {
    /// Left edge, px.
    pub x0: f64,
    /// Top edge, px.
    pub y0: f64,
    /// Right edge, px.
    pub x1: f64,
    /// Bottom edge, px.
    pub y1: f64,
}

impl PxRect {
    /// The rectangle with corners `(x0, y0)` (upper left) and `(x1, y1)` (lower right).
    pub const fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Self { x0, y0, x1, y1 }
    }

    /// The rectangle of `size` (width, height) with its upper-left corner at `(x, y)`.
    pub fn at(x: f64, y: f64, size: (f64, f64)) -> Self {
        Self::new(x, y, x + size.0, y + size.1)
    }

    /// Width, px.
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height, px.
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    /// The rectangle grown by `d` px on every side.
    pub fn grown(&self, d: f64) -> Self {
        Self::new(self.x0 - d, self.y0 - d, self.x1 + d, self.y1 + d)
    }

    /// Whether the two rectangles share an area (touching edges do not count).
    pub fn overlaps(&self, other: &PxRect) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }

    /// Whether `other` lies inside this rectangle (edges included).
    pub fn contains(&self, other: &PxRect) -> bool {
        self.x0 <= other.x0 && other.x1 <= self.x1 && self.y0 <= other.y0 && other.y1 <= self.y1
    }

    /// Distance from the point `(x, y)` to the rectangle, px (0 inside).
    pub fn distance_to(&self, x: f64, y: f64) -> f64 {
        let dx = (self.x0 - x).max(x - self.x1).max(0.0);
        let dy = (self.y0 - y).max(y - self.y1).max(0.0);
        dx.hypot(dy)
    }
}

/// The pixels of a plot area that show data, one flag per pixel.
#[derive(Clone, Debug)]
pub struct Occupancy {
    width: usize,
    height: usize,
    cells: Vec<bool>,
}

impl Occupancy {
    /// An empty plot area of `width` x `height` px.
    pub fn new(width: u32, height: u32) -> Self {
        let (width, height) = (width as usize, height as usize);
        Self {
            width,
            height,
            cells: vec![false; width * height],
        }
    }

    /// Width, px.
    pub fn width(&self) -> f64 {
        self.width as f64
    }

    /// Height, px.
    pub fn height(&self) -> f64 {
        self.height as f64
    }

    /// The whole plot area.
    pub fn bounds(&self) -> PxRect {
        PxRect::new(0.0, 0.0, self.width(), self.height())
    }

    /// Mark the pixel holding `(x, y)`; points outside the area or not finite are ignored.
    pub fn mark_point(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) || x < 0.0 || y < 0.0 {
            return;
        }
        let (i, j) = (x as usize, y as usize);
        if i < self.width && j < self.height {
            self.cells[j * self.width + i] = true;
        }
    }

    /// Mark the pixels of a disc of radius `r` px around `(x, y)`.
    pub fn mark_disc(&mut self, x: f64, y: f64, r: f64) {
        if !(x.is_finite() && y.is_finite() && r.is_finite()) {
            return;
        }
        let n = r.ceil().clamp(0.0, 64.0) as i32;
        for dj in -n..=n {
            for di in -n..=n {
                let (dx, dy) = (f64::from(di), f64::from(dj));
                if dx.hypot(dy) <= r {
                    self.mark_point(x + dx, y + dy);
                }
            }
        }
    }

    /// Mark the pixels along the segments joining consecutive `points`, one sample per pixel
    /// of length; a segment with a non-finite end is skipped.
    pub fn mark_polyline(&mut self, points: &[(f64, f64)]) {
        if let [(x, y)] = points {
            self.mark_point(*x, *y);
        }
        let cap = 4.0 * (self.width + self.height) as f64;
        for w in points.windows(2) {
            let ((xa, ya), (xb, yb)) = (w[0], w[1]);
            if !(xa.is_finite() && ya.is_finite() && xb.is_finite() && yb.is_finite()) {
                continue;
            }
            let n = (xb - xa).abs().max((yb - ya).abs()).ceil().clamp(1.0, cap) as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                self.mark_point(xa + t * (xb - xa), ya + t * (yb - ya));
            }
        }
    }

    /// The number of marked pixels in `r` (clipped to the area).
    pub fn count(&self, r: PxRect) -> usize {
        let clip = |lo: f64, hi: f64, n: usize| {
            let lo = lo.floor().clamp(0.0, n as f64) as usize;
            let hi = hi.ceil().clamp(0.0, n as f64) as usize;
            lo..hi
        };
        let (cols, rows) = (clip(r.x0, r.x1, self.width), clip(r.y0, r.y1, self.height));
        rows.map(|j| {
            self.cells[j * self.width + cols.start..j * self.width + cols.end]
                .iter()
                .filter(|&&c| c)
                .count()
        })
        .sum()
    }
}

/// A corner of the plot area.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    /// Upper right.
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Lower left.
    LowerLeft,
}

impl Corner {
    /// The four corners in order of preference.
    pub const ALL: [Corner; 4] = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ];

    /// The box of `size` (width, height) px in this corner of a plot area of `plot` (width,
    /// height) px, [`INSET`] px inside the frame.
    pub fn legend_box(self, plot: (f64, f64), size: (f64, f64)) -> PxRect {
        let (w, h) = plot;
        let x = match self {
            Corner::UpperLeft | Corner::LowerLeft => INSET,
            Corner::UpperRight | Corner::LowerRight => w - INSET - size.0,
        };
        let y = match self {
            Corner::UpperLeft | Corner::UpperRight => INSET,
            Corner::LowerLeft | Corner::LowerRight => h - INSET - size.1,
        };
        PxRect::at(x, y, size)
    }
}

/// Where the legend goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegendPlace {
    /// The corner of the plot area.
    pub corner: Corner,
    /// The fraction of the plot height to add above the data (0 when a corner was free): the
    /// chart extends its vertical ranges `lo..hi` to `lo..lo + (hi - lo) / (1 - headroom)`.
    pub headroom: f64,
    /// The legend box, in the pixels of the plot area once the headroom is made.
    pub rect: PxRect,
}

/// Where to put a legend of `size` (width, height) px so that it covers no data pixel of
/// `occupancy` and meets none of the `picks` boxes.
///
/// The box is tried in the four corners, [`INSET`] px inside the frame. A corner is *free*
/// when the box, grown by [`CLEARANCE`] px, holds no data pixel and meets no pick box. Of the
/// free corners the least crowded wins (fewest data pixels, and picks counted 100 each,
/// within [`NEIGHBOURHOOD`] px of the box), ties in the order upper right, upper left, lower
/// right, lower left. When no corner is free, the returned headroom `f` (at most
/// [`MAX_HEADROOM`]) is the fraction of the plot height that the chart adds above its
/// vertical ranges, so that the data and picks lie in the lower `1 - f` of the plot and the
/// legend goes in the emptied band, in the upper corner whose half of the plot holds fewer
/// data.
pub fn place_legend(occupancy: &Occupancy, size: (f64, f64), picks: &[PxRect]) -> LegendPlace {
    let plot = (occupancy.width(), occupancy.height());
    let near_picks = |r: &PxRect| picks.iter().filter(|p| p.overlaps(r)).count();
    let best = Corner::ALL
        .iter()
        .map(|&corner| (corner, corner.legend_box(plot, size)))
        .filter(|(_, r)| {
            let grown = r.grown(CLEARANCE);
            occupancy.bounds().contains(r) && occupancy.count(grown) == 0 && near_picks(&grown) == 0
        })
        .min_by_key(|(_, r)| {
            let near = r.grown(NEIGHBOURHOOD);
            occupancy.count(near) + 100 * near_picks(&near)
        });
    if let Some((corner, rect)) = best {
        return LegendPlace {
            corner,
            headroom: 0.0,
            rect,
        };
    }
    // No free corner: a band at the top, emptied by extending the vertical ranges.
    let headroom = if plot.1 > 0.0 {
        ((size.1 + INSET + 2.0 * CLEARANCE) / plot.1).min(MAX_HEADROOM)
    } else {
        0.0
    };
    let (w, h) = plot;
    let left = occupancy.count(PxRect::new(0.0, 0.0, w / 2.0, h / 2.0))
        + 100
            * picks
                .iter()
                .filter(|p| p.x0 < w / 2.0 && p.y0 < h / 2.0)
                .count();
    let right = occupancy.count(PxRect::new(w / 2.0, 0.0, w, h / 2.0))
        + 100
            * picks
                .iter()
                .filter(|p| p.x1 > w / 2.0 && p.y0 < h / 2.0)
                .count();
    let corner = if right <= left {
        Corner::UpperRight
    } else {
        Corner::UpperLeft
    };
    LegendPlace {
        corner,
        headroom,
        rect: corner.legend_box(plot, size),
    }
}

/// Candidate boxes for a label of `size` (width, height) px beside a pick marker of radius
/// `radius` px at `anchor`, in order of preference: up-right (the usual place), up, up-left,
/// right, left, down-right, down, down-left, first just outside the marker, then on two rings
/// farther out.
pub fn label_candidates(anchor: (f64, f64), size: (f64, f64), radius: f64) -> Vec<PxRect> {
    let (mx, my) = anchor;
    let (w, h) = size;
    let mut out = Vec::with_capacity(24);
    for d in [radius + 4.0, radius + 24.0, radius + 48.0] {
        let e = d * std::f64::consts::FRAC_1_SQRT_2;
        for (x, y) in [
            (mx + e, my - e - h),
            (mx - w / 2.0, my - d - h),
            (mx - e - w, my - e - h),
            (mx + d, my - h / 2.0),
            (mx - d - w, my - h / 2.0),
            (mx + e, my + e),
            (mx - w / 2.0, my + d),
            (mx - e - w, my + e),
        ] {
            out.push(PxRect::at(x, y, size));
        }
    }
    out
}

/// Place labels one after the other, each in one of its `candidates` (in order of
/// preference), avoiding the `avoid` boxes (legend, picks), the labels placed before it and,
/// where it can, the data of `occupancy`. `None` for a label without candidates.
///
/// Each label takes the first candidate of least cost, the cost being first the number of
/// hard conflicts of the box grown by [`CLEARANCE`] (leaving the plot area, meeting an
/// `avoid` box or a label already placed), then the number of data pixels it covers.
pub fn place_labels(
    occupancy: &Occupancy,
    candidates: &[Vec<PxRect>],
    avoid: &[PxRect],
) -> Vec<Option<PxRect>> {
    let bounds = occupancy.bounds();
    let mut placed: Vec<PxRect> = Vec::with_capacity(candidates.len());
    let mut out = Vec::with_capacity(candidates.len());
    for list in candidates {
        let best = list
            .iter()
            .enumerate()
            .min_by_key(|(i, r)| {
                let grown = r.grown(CLEARANCE);
                let hard = usize::from(!bounds.contains(r))
                    + avoid.iter().filter(|a| a.overlaps(&grown)).count()
                    + placed.iter().filter(|p| p.overlaps(&grown)).count();
                (hard, occupancy.count(grown), *i)
            })
            .map(|(_, r)| *r);
        if let Some(r) = best {
            placed.push(r);
        }
        out.push(best);
    }
    out
}
