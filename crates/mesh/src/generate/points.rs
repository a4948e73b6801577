//! The graded point cloud: box corners and edges, the borehole wall (columns of points
//! on a regular N-gonal prism), the optional embedded plane, the six box faces and the
//! interior, all in the well frame.
//!
//! Surfaces that must appear as faces of the Delaunay triangulation (the wall and the
//! plane) are *protected*: every other point is kept strictly outside the circumsphere
//! (centred on the triangle, radius its circumradius) of each of their triangles, with a
//! margin, so that each such triangle has an empty sphere and is a face of every
//! Delaunay triangulation of the cloud. Box faces need no protection: their points are
//! exactly coplanar and the box is the hull.

use super::delaunay;
use super::rng::Rng;
use crate::grid::Grid;
use crate::quality::{cross, dot, norm, sub};
use std::f64::consts::TAU;

/// What a point is, which decides how it may move during smoothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Box corner or edge point, a point of a trace of the plane on a face, or a plane
    /// point: never moves.
    Fixed,
    /// A borehole wall point: never moves.
    Wall,
    /// A point on a box face (axis of its normal): moves in-plane only.
    Face(u8),
    /// An interior point: moves freely.
    Interior,
}

/// Margin of the protection spheres (relative to the radius).
const PROTECT_MARGIN: f64 = 0.08;
/// Conflict distance of two points, relative to the mean of their target edge lengths.
pub(crate) const BETA: f64 = 0.78;
/// Minimum distance from a box face, the plane or the wall, relative to the local
/// target edge length.
pub(crate) const GAMMA: f64 = 0.45;

/// The target edge length field, in the well frame (validated: lengths positive and
/// finite, `normal` a unit vector).
#[derive(Clone, Debug)]
pub(crate) enum Field {
    /// Graded from the borehole wall: `h(r) = min(far, wall + (far - wall) (r - a) /
    /// grading)`, `r` the distance from the axis (the [`Geom`] fields `a`, `wall`, `far`,
    /// `grading`).
    Borehole,
    /// The same edge length everywhere, m.
    Uniform(f64),
    /// Refined around a disc: `h = min(far, fine + (far - fine) d / grading)`, `d` the
    /// distance from the disc (centre, unit normal, radius), m.
    /// Also at most `tip + (far - tip) d_rim / grading`, `d_rim` the distance from the
    /// rim circle.
    Disc {
        centre: [f64; 3],
        normal: [f64; 3],
        radius: f64,
        fine: f64,
        tip: f64,
        far: f64,
        grading: f64,
    },
}

/// The geometry in the well frame, and the size field.
#[derive(Clone, Debug)]
pub(crate) struct Geom {
    /// Half sizes of the box in x and y, m.
    pub hx: f64,
    /// Half size in y, m.
    pub hy: f64,
    /// Height, m.
    pub hz: f64,
    /// Whether the box has the borehole (the wall prism is built and carved).
    pub hole: bool,
    /// Borehole radius, m (0 without the hole).
    pub a: f64,
    /// Far-field edge of the borehole field, m.
    pub far: f64,
    /// Wall edge, m (the borehole field's smallest edge).
    pub wall: f64,
    /// Grading distance of the borehole field, m.
    pub grading: f64,
    /// The target edge length field.
    pub field: Field,
    /// Smallest target edge anywhere, m.
    pub h_min: f64,
    /// Largest target edge anywhere, m.
    pub h_max: f64,
    /// Lipschitz constant of the target edge length (its largest slope), dimensionless.
    pub lip: f64,
    /// Unit in-plane direction of the embedded plane (well frame), if any; its normal.
    pub plane: Option<([f64; 2], [f64; 3])>,
}

impl Geom {
    /// Target edge length at `p`, m.
    #[inline]
    pub fn h(&self, p: [f64; 3]) -> f64 {
        match self.field {
            Field::Borehole => {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                self.h_r(r)
            }
            Field::Uniform(h) => h,
            Field::Disc {
                centre,
                normal,
                radius,
                fine,
                tip,
                far,
                grading,
            } => {
                let d = sub(p, centre);
                let dn = dot(d, normal);
                let rho = (dot(d, d) - dn * dn).max(0.0).sqrt();
                let e = (rho - radius).max(0.0);
                let dist = (dn * dn + e * e).sqrt();
                let rim = (dn * dn + (rho - radius).powi(2)).sqrt();
                (fine + (far - fine) * dist / grading)
                    .min(tip + (far - tip) * rim / grading)
                    .min(far)
            }
        }
    }

    /// Target edge length at distance `r` from the axis, for the borehole field, m.
    #[inline]
    pub fn h_r(&self, r: f64) -> f64 {
        let s = ((r - self.a) / self.grading).max(0.0);
        (self.wall + (self.far - self.wall) * s).min(self.far)
    }

    /// Target edge length at the point `(t, z)` of the embedded plane (in-plane direction
    /// `u`), m.
    #[inline]
    fn h_plane(&self, u: [f64; 2], t: f64, z: f64) -> f64 {
        match self.field {
            Field::Borehole => self.h_r(t.abs()),
            _ => self.h([t * u[0], t * u[1], z]),
        }
    }

    /// Is `q` at least `m` away from the borehole wall (always, without the hole)?
    #[inline]
    fn clear_of_wall(&self, q: [f64; 3], m: f64) -> bool {
        !self.hole || (q[0] * q[0] + q[1] * q[1]).sqrt() >= self.a + m
    }

    fn lo(&self) -> [f64; 3] {
        [-self.hx, -self.hy, 0.0]
    }

    fn hi(&self) -> [f64; 3] {
        [self.hx, self.hy, self.hz]
    }

    /// Distance from `p` to the plane (infinite if none), m.
    fn plane_dist(&self, p: [f64; 3]) -> f64 {
        match self.plane {
            Some((_, n)) => dot(n, p).abs(),
            None => f64::INFINITY,
        }
    }
}

/// Protection spheres of a surface's triangles.
struct Spheres {
    centers: Vec<[f64; 3]>,
    radii: Vec<f64>,
    rmax: f64,
    grid: Grid,
}

impl Spheres {
    fn new(g: &Geom, cell: f64) -> Self {
        Spheres {
            centers: Vec::new(),
            radii: Vec::new(),
            rmax: 0.0,
            grid: Grid::new(g.lo(), g.hi(), cell),
        }
    }

    fn add(&mut self, c: [f64; 3], r: f64) {
        self.grid.insert(self.centers.len() as u32, c);
        self.centers.push(c);
        self.radii.push(r);
        self.rmax = self.rmax.max(r);
    }

    /// True if `p` is outside every sphere (enlarged by the margin).
    fn clear(&self, p: [f64; 3]) -> bool {
        if self.centers.is_empty() {
            return true;
        }
        let reach = self.rmax * (1.0 + PROTECT_MARGIN);
        self.grid.any_within(p, reach, |i| {
            let c = self.centers[i as usize];
            let r = self.radii[i as usize] * (1.0 + PROTECT_MARGIN);
            let d = sub(p, c);
            dot(d, d) >= r * r
        })
    }
}

/// Circumcentre and circumradius of a 3D triangle.
pub(crate) fn circumcircle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> ([f64; 3], f64) {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let n = cross(ab, ac);
    let nn = dot(n, n);
    // center - a = (|ac|^2 (n x ab) + |ab|^2 (ac x n)) / (2 |n|^2)
    let t1 = cross(n, ab);
    let t2 = cross(ac, n);
    let (lac, lab) = (dot(ac, ac), dot(ab, ab));
    let o = [0, 1, 2].map(|d| a[d] + (lac * t1[d] + lab * t2[d]) / (2.0 * nn));
    (o, norm(sub(o, a)))
}

/// The point cloud and what is known about it.
pub(crate) struct Cloud {
    /// Points, m (well frame).
    pub pts: Vec<[f64; 3]>,
    /// Kind of each point.
    pub kind: Vec<Kind>,
    /// Wall triangles (vertex indices), in no particular orientation.
    pub wall_tris: Vec<[u32; 3]>,
    /// Plane triangles (vertex indices), if a plane was requested.
    pub plane_tris: Vec<[u32; 3]>,
    /// Number of wall segments around the hole.
    pub segments: usize,
    /// xy of the wall columns (the hole polygon), m.
    pub polygon: Vec<[f64; 2]>,
    grid: Grid,
    wall_sph: Spheres,
    plane_sph: Spheres,
    dedup: std::collections::HashMap<[u64; 3], u32>,
}

impl Cloud {
    fn add(&mut self, p: [f64; 3], k: Kind) -> u32 {
        let key = p.map(f64::to_bits);
        if let Some(&i) = self.dedup.get(&key) {
            return i;
        }
        let i = self.pts.len() as u32;
        self.dedup.insert(key, i);
        self.grid.insert(i, p);
        self.pts.push(p);
        self.kind.push(k);
        i
    }

    /// No existing point closer than the conflict distance.
    fn free_of_points(&self, g: &Geom, q: [f64; 3], hq: f64) -> bool {
        let reach = BETA * hq / (1.0 - 0.5 * BETA * g.lip).max(0.2);
        self.grid.any_within(q, reach, |i| {
            let x = self.pts[i as usize];
            let r = BETA * 0.5 * (hq + g.h(x));
            let d = sub(q, x);
            dot(d, d) >= r * r
        })
    }

    fn protected_ok(&self, g: &Geom, q: [f64; 3]) -> bool {
        let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
        (r > g.a + self.wall_sph.rmax * 2.5 || self.wall_sph.clear(q))
            && (g.plane_dist(q) > self.plane_sph.rmax * 1.2 || self.plane_sph.clear(q))
    }
}

/// One end of a piece of the embedded plane: its coordinate `t` along the plane's
/// in-plane direction, its exact (x, y), and the wall column it is, if it is one.
struct PlaneEnd {
    t: f64,
    xy: [f64; 2],
    col: Option<usize>,
}

/// Interior points of a graded segment from `p0` to `p1` (endpoints excluded).
fn segment(g: &Geom, p0: [f64; 3], p1: [f64; 3]) -> Vec<[f64; 3]> {
    let len = norm(sub(p1, p0));
    const SUB: usize = 400;
    let at = |s: f64| [0, 1, 2].map(|d| p0[d] + s * (p1[d] - p0[d]));
    let mut cum = vec![0.0; SUB + 1];
    for i in 0..SUB {
        let s = (i as f64 + 0.5) / SUB as f64;
        cum[i + 1] = cum[i] + len / SUB as f64 / g.h(at(s));
    }
    let n = (cum[SUB].round() as usize).max(1);
    let mut out = Vec::new();
    let mut j = 0;
    for k in 1..n {
        let target = cum[SUB] * k as f64 / n as f64;
        while cum[j + 1] < target {
            j += 1;
        }
        let s = (j as f64 + (target - cum[j]) / (cum[j + 1] - cum[j])) / SUB as f64;
        out.push(at(s));
    }
    out
}

/// Build the whole cloud, in order: box corners, the wall (with the hole), the box edges,
/// the plane (if any), the box faces, the interior. Each stage sees the points of the
/// stages before it (to keep its distances from them), so the order is part of the
/// result.
pub(crate) fn build(g: &Geom, seed: u64) -> Result<Cloud, String> {
    let mut cl = Cloud::empty(g);
    add_corners(&mut cl, g);
    // One stream for the wall and then the plane.
    let mut rng = Rng::new(seed, 1);
    let cols = if g.hole {
        add_wall(&mut cl, g, &mut rng)
    } else {
        Vec::new()
    };
    let crossings = plane_crossings(g);
    add_box_edges(&mut cl, g, &crossings);
    if let Some((u, _)) = g.plane {
        add_plane(&mut cl, g, u, &crossings, &cols, &mut rng)?;
    }
    sample_box_faces(&mut cl, g, seed);
    sample_interior(&mut cl, g, seed);
    Ok(cl)
}

impl Cloud {
    /// A cloud with no points, its bucket grids over the box of `g`.
    fn empty(g: &Geom) -> Self {
        let cell = (2.0 * g.h_min).max(g.h_max / 4.0);
        Cloud {
            pts: Vec::new(),
            kind: Vec::new(),
            wall_tris: Vec::new(),
            plane_tris: Vec::new(),
            segments: 0,
            polygon: Vec::new(),
            grid: Grid::new(g.lo(), g.hi(), cell),
            wall_sph: Spheres::new(g, cell),
            plane_sph: Spheres::new(g, cell),
            dedup: Default::default(),
        }
    }
}

impl Spheres {
    /// Add the protection sphere of each triangle `tris` (vertex indices into `pts`).
    fn add_triangles(&mut self, pts: &[[f64; 3]], tris: &[[u32; 3]]) {
        for t in tris {
            let (c, r) = circumcircle(pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
            self.add(c, r);
        }
    }
}

/// The eight corners of the box.
fn add_corners(cl: &mut Cloud, g: &Geom) {
    let (lo, hi) = (g.lo(), g.hi());
    for i in 0..8 {
        let p = [0, 1, 2].map(|d| if i & (1 << d) == 0 { lo[d] } else { hi[d] });
        cl.add(p, Kind::Fixed);
    }
}

/// The borehole wall: the hole polygon, its columns of points, the strip of triangles
/// between neighbouring columns and their protection spheres. Returns the point indices
/// of each column, bottom to top.
fn add_wall(cl: &mut Cloud, g: &Geom, rng: &mut Rng) -> Vec<Vec<u32>> {
    let poly = wall_polygon(g, rng);
    cl.segments = poly.len();
    let cols = add_wall_columns(cl, g, &poly, rng);
    stitch_wall_columns(cl, &cols);
    cl.wall_sph.add_triangles(&cl.pts, &cl.wall_tris);
    cl.polygon = poly;
    cols
}

/// The xy of the wall columns: a regular N-gon of radius `a` (`N >= 32`, even, sides
/// about the wall edge), symmetric about the axis, its first vertex on the plane's
/// in-plane direction if there is a plane (exactly, so the plane meets the wall at two
/// columns), else at a random angle.
fn wall_polygon(g: &Geom, rng: &mut Rng) -> Vec<[f64; 2]> {
    let n = {
        let n = ((TAU * g.a / g.wall).ceil() as usize).max(32);
        n + n % 2
    };
    let theta0 = match g.plane {
        Some((u, _)) => u[1].atan2(u[0]),
        None => rng.range(0.0, TAU / n as f64),
    };
    let mut poly = vec![[0.0; 2]; n];
    for i in 0..n / 2 {
        let th = theta0 + TAU * i as f64 / n as f64;
        let xy = if i == 0 {
            match g.plane {
                Some((u, _)) => [g.a * u[0], g.a * u[1]],
                None => [g.a * th.cos(), g.a * th.sin()],
            }
        } else {
            [g.a * th.cos(), g.a * th.sin()]
        };
        poly[i] = xy;
        poly[i + n / 2] = [-xy[0], -xy[1]];
    }
    poly
}

/// The points of each wall column, rows of near-equilateral triangles high (odd columns
/// shifted by half a row), the ends at `z = 0` and `z = hz`.
fn add_wall_columns(cl: &mut Cloud, g: &Geom, poly: &[[f64; 2]], rng: &mut Rng) -> Vec<Vec<u32>> {
    let chord = norm(sub(
        [poly[0][0], poly[0][1], 0.0],
        [poly[1][0], poly[1][1], 0.0],
    ));
    let rows = ((g.hz / (2.0 * chord / 3f64.sqrt())).round() as usize).max(1);
    let dz = g.hz / rows as f64;
    let mut cols = Vec::with_capacity(poly.len());
    for (i, xy) in poly.iter().enumerate() {
        let mut zs = vec![0.0];
        if i % 2 == 0 {
            zs.extend((1..rows).map(|k| k as f64 * dz));
        } else {
            zs.extend((0..rows).map(|k| (k as f64 + 0.5) * dz));
        }
        zs.push(g.hz);
        // A small random shift of each inner level breaks the exact co-sphericity of
        // the regular pattern (rectangles of four wall points) without changing the
        // structure; the columns stay exact vertical lines, the prism sides planes.
        for z in zs.iter_mut().skip(1) {
            if *z < g.hz {
                *z += rng.range(-0.08, 0.08) * dz;
            }
        }
        cols.push(
            zs.iter()
                .map(|&z| cl.add([xy[0], xy[1], z], Kind::Wall))
                .collect(),
        );
    }
    cols
}

/// The wall triangles: each pair of neighbouring columns joined bottom to top, each step
/// taking the Delaunay diagonal of the quad ahead.
fn stitch_wall_columns(cl: &mut Cloud, cols: &[Vec<u32>]) {
    let n = cols.len();
    for i in 0..n {
        let (ca, cb) = (&cols[i], &cols[(i + 1) % n]);
        let (mut ia, mut ib) = (0, 0);
        while ia + 1 < ca.len() || ib + 1 < cb.len() {
            let za = if ia + 1 < ca.len() {
                cl.pts[ca[ia + 1] as usize][2]
            } else {
                f64::INFINITY
            };
            let zb = if ib + 1 < cb.len() {
                cl.pts[cb[ib + 1] as usize][2]
            } else {
                f64::INFINITY
            };
            let take_a = if za.is_finite() && zb.is_finite() {
                // Both can advance: keep the Delaunay diagonal of the quad.
                let p = |v: u32| cl.pts[v as usize];
                let (c, r) = circumcircle(p(ca[ia]), p(cb[ib]), p(ca[ia + 1]));
                norm(sub(p(cb[ib + 1]), c)) > r
            } else {
                za.is_finite()
            };
            if take_a {
                cl.wall_tris.push([ca[ia], cb[ib], ca[ia + 1]]);
                ia += 1;
            } else {
                cl.wall_tris.push([ca[ia], cb[ib], cb[ib + 1]]);
                ib += 1;
            }
        }
    }
}

/// Where the plane's trace crosses the boundary of the box's xy square: `(xy, t)` for the
/// `+u` side then the `-u` side, `t` the coordinate along `u`, the xy snapped onto the
/// square's side it lies on. Empty without a plane.
fn plane_crossings(g: &Geom) -> Vec<([f64; 2], f64)> {
    let mut crossings = Vec::new();
    if let Some((u, _)) = g.plane {
        let l = (g.hx / u[0].abs().max(1e-300)).min(g.hy / u[1].abs().max(1e-300));
        for s in [1.0, -1.0] {
            let mut xy = [s * l * u[0], s * l * u[1]];
            if (xy[0].abs() - g.hx).abs() <= 1e-12 * g.hx {
                xy[0] = g.hx.copysign(xy[0]);
            }
            if (xy[1].abs() - g.hy).abs() <= 1e-12 * g.hy {
                xy[1] = g.hy.copysign(xy[1]);
            }
            crossings.push((xy, s * l));
        }
    }
    crossings
}

/// The graded points of the twelve box edges, the horizontal ones split where the plane
/// crosses them.
fn add_box_edges(cl: &mut Cloud, g: &Geom, crossings: &[([f64; 2], f64)]) {
    let sq = [[-g.hx, -g.hy], [g.hx, -g.hy], [g.hx, g.hy], [-g.hx, g.hy]];
    for z in [0.0, g.hz] {
        for k in 0..4 {
            let (p, q) = (sq[k], sq[(k + 1) % 4]);
            let mut stops = vec![p];
            for (x, _) in crossings {
                let on = if p[0] == q[0] {
                    x[0] == p[0]
                } else {
                    x[1] == p[1]
                };
                if on && *x != p && *x != q {
                    stops.push(*x);
                }
            }
            stops.push(q);
            for w in stops.windows(2) {
                let (a, b) = ([w[0][0], w[0][1], z], [w[1][0], w[1][1], z]);
                cl.add(a, Kind::Fixed);
                cl.add(b, Kind::Fixed);
                for s in segment(g, a, b) {
                    cl.add(s, Kind::Fixed);
                }
            }
        }
    }
    for c in sq {
        for s in segment(g, [c[0], c[1], 0.0], [c[0], c[1], g.hz]) {
            cl.add(s, Kind::Fixed);
        }
    }
}

/// The embedded plane (in-plane direction `u`): each piece's traces, interior points and
/// 2D Delaunay triangles, then the protection spheres of all its triangles.
fn add_plane(
    cl: &mut Cloud,
    g: &Geom,
    u: [f64; 2],
    crossings: &[([f64; 2], f64)],
    cols: &[Vec<u32>],
    rng: &mut Rng,
) -> Result<(), String> {
    for ends in &plane_pieces(g, crossings, &cl.polygon) {
        let mut two = plane_piece_traces(cl, g, u, ends, cols);
        sample_plane_piece(cl, g, u, ends, &mut two, rng);
        triangulate_plane_piece(cl, g, ends, &two)?;
    }
    cl.plane_sph.add_triangles(&cl.pts, &cl.plane_tris);
    Ok(())
}

/// The pieces of the plane, each a rectangle in (t, z), t the coordinate along u: with
/// the hole, the two halves from a wall column (first end) to a box side; without, the
/// whole chord between the two box sides.
fn plane_pieces(g: &Geom, crossings: &[([f64; 2], f64)], poly: &[[f64; 2]]) -> Vec<[PlaneEnd; 2]> {
    if g.hole {
        let n = poly.len();
        crossings
            .iter()
            .enumerate()
            .map(|(ci, &(xy, tl))| {
                let c = if ci == 0 { 0 } else { n / 2 };
                let wall = PlaneEnd {
                    t: tl.signum() * g.a,
                    xy: poly[c],
                    col: Some(c),
                };
                [
                    wall,
                    PlaneEnd {
                        t: tl,
                        xy,
                        col: None,
                    },
                ]
            })
            .collect()
    } else {
        let end = |(xy, t): ([f64; 2], f64)| PlaneEnd { t, xy, col: None };
        vec![[end(crossings[1]), end(crossings[0])]]
    }
}

/// The point of the piece `ends` (in-plane direction `u`) at `(t, z)`: exactly on an end's
/// vertical line at that end's `t`.
fn plane_point(ends: &[PlaneEnd; 2], u: [f64; 2], t: f64, z: f64) -> [f64; 3] {
    match ends.iter().find(|e| e.t == t) {
        Some(e) => [e.xy[0], e.xy[1], z],
        None => [t * u[0], t * u[1], z],
    }
}

/// The boundary of a plane piece as 2D points `(t, z)` with their cloud index: the wall
/// column at a wall end, the graded traces on the bottom and top faces and on the box side
/// at a box end.
fn plane_piece_traces(
    cl: &mut Cloud,
    g: &Geom,
    u: [f64; 2],
    ends: &[PlaneEnd; 2],
    cols: &[Vec<u32>],
) -> Vec<([f64; 2], u32)> {
    let map = |t: f64, z: f64| plane_point(ends, u, t, z);
    // t of a point of the trace at height z: with the hole, the piece lies on one
    // side of the axis.
    let sgn = ends[1].t.signum();
    let t_of = |s: [f64; 3]| {
        if g.hole {
            sgn * (s[0] * s[0] + s[1] * s[1]).sqrt()
        } else {
            s[0] * u[0] + s[1] * u[1]
        }
    };
    let mut two: Vec<([f64; 2], u32)> = Vec::new();
    for e in ends {
        if let Some(c) = e.col {
            for &v in &cols[c] {
                two.push(([e.t, cl.pts[v as usize][2]], v));
            }
        }
    }
    for z in [0.0, g.hz] {
        for e in ends.iter().filter(|e| e.col.is_none()) {
            let bi = cl.add([e.xy[0], e.xy[1], z], Kind::Fixed);
            two.push(([e.t, z], bi));
        }
        for s in segment(g, map(ends[0].t, z), map(ends[1].t, z)) {
            let t = t_of(s);
            let p = map(t, z);
            two.push(([t, z], cl.add(p, Kind::Fixed)));
        }
    }
    for e in ends.iter().filter(|e| e.col.is_none()) {
        for s in segment(g, map(e.t, 0.0), map(e.t, g.hz)) {
            two.push(([e.t, s[2]], cl.add(s, Kind::Fixed)));
        }
    }
    two
}

/// Poisson-disk sampling of the inside of a plane piece in 2D, seeded by its boundary
/// points `two`, to which the new points are appended.
fn sample_plane_piece(
    cl: &mut Cloud,
    g: &Geom,
    u: [f64; 2],
    ends: &[PlaneEnd; 2],
    two: &mut Vec<([f64; 2], u32)>,
    rng: &mut Rng,
) {
    let mut queue: std::collections::VecDeque<[f64; 2]> = two.iter().map(|x| x.0).collect();
    let (tmin, tmax) = (ends[0].t.min(ends[1].t), ends[0].t.max(ends[1].t));
    while let Some(p) = queue.pop_front() {
        let hp = g.h_plane(u, p[0], p[1]);
        for _ in 0..16 {
            let ang = rng.range(0.0, TAU);
            let d = rng.range(BETA * hp, 2.0 * BETA * hp);
            let q = [p[0] + d * ang.cos(), p[1] + d * ang.sin()];
            let hq = g.h_plane(u, q[0], q[1]);
            let m = GAMMA * hq;
            if q[0] < tmin + m || q[0] > tmax - m || q[1] < m || q[1] > g.hz - m {
                continue;
            }
            if g.hole && q[0].abs() < g.a + m {
                continue;
            }
            let q3 = plane_point(ends, u, q[0], q[1]);
            if !cl.free_of_points(g, q3, hq) || !cl.protected_ok(g, q3) {
                continue;
            }
            let id = cl.add(q3, Kind::Fixed);
            two.push((q, id));
            queue.push_back(q);
        }
    }
}

/// The 2D Delaunay triangles of a plane piece's points `two`, as the `w = 0` face of a 3D
/// box, appended to the cloud's plane triangles.
fn triangulate_plane_piece(
    cl: &mut Cloud,
    g: &Geom,
    ends: &[PlaneEnd; 2],
    two: &[([f64; 2], u32)],
) -> Result<(), String> {
    let (tmin, tmax) = (ends[0].t.min(ends[1].t), ends[0].t.max(ends[1].t));
    let pts3: Vec<[f64; 3]> = two.iter().map(|x| [x.0[0], x.0[1], 0.0]).collect();
    let (_, tets) = delaunay::triangulate_box(&pts3, [tmin, 0.0, 0.0], [tmax, g.hz, 1.0])
        .map_err(|e| format!("plane triangulation: {e}"))?;
    let np = pts3.len() as u32;
    for t in tets {
        for f in crate::TET_FACES {
            let tri = [t[f[0]], t[f[1]], t[f[2]]];
            if tri.iter().all(|&v| v < np && pts3[v as usize][2] == 0.0) {
                let tri = tri.map(|v| two[v as usize].1);
                cl.plane_tris.push(tri);
            }
        }
    }
    Ok(())
}

/// The six box faces: 2D Poisson-disk sampling in each, seeded by the points already on
/// it, each face with its own random stream.
fn sample_box_faces(cl: &mut Cloud, g: &Geom, seed: u64) {
    let (lo, hi) = (g.lo(), g.hi());
    for axis in 0..3 {
        for side in [lo[axis], hi[axis]] {
            let (e1, e2) = ((axis + 1) % 3, (axis + 2) % 3);
            let seeds: Vec<[f64; 3]> = cl.pts.iter().copied().filter(|p| p[axis] == side).collect();
            let mut queue: std::collections::VecDeque<[f64; 3]> = seeds.into();
            let mut frng = Rng::new(seed, 10 + 2 * axis as u64 + (side == hi[axis]) as u64);
            while let Some(p) = queue.pop_front() {
                let hp = g.h(p);
                for _ in 0..16 {
                    let ang = frng.range(0.0, TAU);
                    let d = frng.range(BETA * hp, 2.0 * BETA * hp);
                    let mut q = p;
                    q[e1] += d * ang.cos();
                    q[e2] += d * ang.sin();
                    q[axis] = side;
                    if face_ok(g, q, axis)
                        && cl.free_of_points(g, q, g.h(q))
                        && cl.protected_ok(g, q)
                    {
                        cl.add(q, Kind::Face(axis as u8));
                        queue.push_back(q);
                    }
                }
            }
        }
    }
}

/// The interior: 3D Poisson-disk sampling seeded by every point so far.
fn sample_interior(cl: &mut Cloud, g: &Geom, seed: u64) {
    let mut irng = Rng::new(seed, 20);
    let mut queue: std::collections::VecDeque<[f64; 3]> = cl.pts.iter().copied().collect();
    while let Some(p) = queue.pop_front() {
        let hp = g.h(p);
        for _ in 0..12 {
            let dir = irng.unit3();
            let d = irng.range(BETA * hp, 2.0 * BETA * hp);
            let q = [0, 1, 2].map(|k| p[k] + d * dir[k]);
            if interior_ok(g, q) && cl.free_of_points(g, q, g.h(q)) && cl.protected_ok(g, q) {
                cl.add(q, Kind::Interior);
                queue.push_back(q);
            }
        }
    }
}

/// May a face point (on the face with normal `axis`) be at `q`?
pub(crate) fn face_ok(g: &Geom, q: [f64; 3], axis: usize) -> bool {
    let h = g.h(q);
    let m = GAMMA * h;
    let (lo, hi) = (g.lo(), g.hi());
    for d in 0..3 {
        if d != axis && (q[d] < lo[d] + m || q[d] > hi[d] - m) {
            return false;
        }
    }
    g.clear_of_wall(q, m) && g.plane_dist(q) >= m
}

/// May an interior point be at `q`?
pub(crate) fn interior_ok(g: &Geom, q: [f64; 3]) -> bool {
    let h = g.h(q);
    let m = GAMMA * h;
    let (lo, hi) = (g.lo(), g.hi());
    for d in 0..3 {
        if q[d] < lo[d] + m || q[d] > hi[d] - m {
            return false;
        }
    }
    g.clear_of_wall(q, m) && g.plane_dist(q) >= m
}

impl Cloud {
    /// Is `q` clear of the protection spheres (for moved points)?
    pub(crate) fn position_ok(&self, g: &Geom, q: [f64; 3], kind: Kind) -> bool {
        let ok = match kind {
            Kind::Interior => interior_ok(g, q),
            Kind::Face(a) => face_ok(g, q, a as usize),
            _ => false,
        };
        ok && self.protected_ok(g, q)
    }
}
