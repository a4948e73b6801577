//! 3D Delaunay triangulation of points inside an axis-aligned box, by Bowyer-Watson
//! insertion with Shewchuk's exact predicates (`robust`).
//!
//! The eight box corners are triangulated first (they are co-spherical, so any
//! triangulation of them is Delaunay); every other point must lie in the closed box.
//! Points on a box face or edge are handled exactly: a cavity face on the hull that is
//! coplanar with the new point is not coned (it would give a flat tetrahedron), so the
//! hull stays the box and the triangulation of each face is the 2D Delaunay
//! triangulation of the points on it. Conflict is *strict* insphere (`insphere == 0`
//! is not in conflict), which keeps every cavity star-shaped even for co-spherical
//! points. Points are inserted in Morton order and located by a visibility walk from the
//! last created tetrahedron. Adjacency lives in flat arrays; the hot loop does not
//! allocate once its buffers have grown.

use crate::TET_FACES;

/// No neighbour (a hull face).
pub(crate) const NONE: u32 = u32::MAX;

#[inline]
fn c3(p: [f64; 3]) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Exact orientation with the mesh convention: positive iff
/// `(b-a) x (c-a) . (d-a) > 0`.
#[inline]
pub(crate) fn orient(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    // Exactly zero when the four share a coordinate (points on one box face): skip the
    // slow exact stage of the predicate for this very common case.
    for k in 0..3 {
        if a[k] == b[k] && b[k] == c[k] && c[k] == d[k] {
            return 0.0;
        }
    }
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Exact insphere for a positively oriented (mesh convention) tetrahedron: positive iff
/// `e` is strictly inside its circumsphere.
#[inline]
pub(crate) fn insphere(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3]) -> f64 {
    -robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e))
}

/// A Delaunay triangulation under construction.
pub(crate) struct Delaunay {
    /// Points, m (the first eight are the box corners).
    pub pts: Vec<[f64; 3]>,
    /// Tetrahedra (dead slots are reused).
    pub tets: Vec<[u32; 4]>,
    /// Neighbour across the face opposite each vertex, or [`NONE`].
    pub nbr: Vec<[u32; 4]>,
    dead: Vec<bool>,
    free: Vec<u32>,
    stamp: Vec<u32>,
    epoch: u32,
    cavity: Vec<u32>,
    bfaces: Vec<(u32, u8)>,
    edges: Vec<(u64, u32, u8)>,
    bdata: Vec<([u32; 3], u32, u8)>,
    table: Vec<(u64, u32, u8)>,
    used: Vec<usize>,
    last: u32,
    walk_counter: u32,
}

impl Delaunay {
    /// Start with the box `[lo, hi]` cut into six tetrahedra (Kuhn).
    pub(crate) fn new_box(lo: [f64; 3], hi: [f64; 3], capacity: usize) -> Self {
        let mut pts = Vec::with_capacity(capacity + 8);
        for i in 0..8 {
            pts.push([
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]);
        }
        let mut tets = Vec::with_capacity(7 * capacity + 16);
        for perm in [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ] {
            let mut v = [0u32; 4];
            let mut c = 0u32;
            for (k, &ax) in perm.iter().enumerate() {
                c |= 1 << ax;
                v[k + 1] = c;
            }
            let mut t = v;
            if orient(
                pts[t[0] as usize],
                pts[t[1] as usize],
                pts[t[2] as usize],
                pts[t[3] as usize],
            ) < 0.0
            {
                t.swap(0, 1);
            }
            tets.push(t);
        }
        let nbr = adjacency(&tets);
        let n = tets.len();
        Delaunay {
            pts,
            tets,
            nbr,
            dead: vec![false; n],
            free: Vec::new(),
            stamp: vec![0; n],
            epoch: 0,
            cavity: Vec::new(),
            bfaces: Vec::new(),
            edges: Vec::new(),
            bdata: Vec::new(),
            table: Vec::new(),
            used: Vec::new(),
            last: 0,
            walk_counter: 0,
        }
    }

    #[inline]
    fn p(&self, v: u32) -> [f64; 3] {
        self.pts[v as usize]
    }

    #[inline]
    fn face_outside(&self, t: u32, f: usize, q: [f64; 3]) -> f64 {
        let v = self.tets[t as usize];
        let fv = TET_FACES[f];
        orient(self.p(v[fv[0]]), self.p(v[fv[1]]), self.p(v[fv[2]]), q)
    }

    fn locate(&mut self, q: [f64; 3]) -> Result<u32, String> {
        let mut t = self.last;
        if self.dead[t as usize] {
            t = (0..self.tets.len() as u32)
                .find(|&i| !self.dead[i as usize])
                .ok_or("empty triangulation")?;
        }
        let limit = 50 * self.tets.len() + 1000;
        'walk: for _ in 0..limit {
            self.walk_counter = self.walk_counter.wrapping_add(1);
            let k = (self.walk_counter % 4) as usize;
            for j in 0..4 {
                let f = (j + k) % 4;
                if self.face_outside(t, f, q) > 0.0 {
                    let n = self.nbr[t as usize][f];
                    if n == NONE {
                        return Err(format!("point {q:?} outside the box"));
                    }
                    t = n;
                    continue 'walk;
                }
            }
            return Ok(t);
        }
        Err("point location did not terminate".into())
    }

    #[inline]
    fn conflict(&self, t: u32, q: [f64; 3]) -> bool {
        let v = self.tets[t as usize];
        insphere(self.p(v[0]), self.p(v[1]), self.p(v[2]), self.p(v[3]), q) > 0.0
    }

    fn alloc(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            self.dead[t as usize] = false;
            t
        } else {
            self.tets.push([0; 4]);
            self.nbr.push([NONE; 4]);
            self.dead.push(false);
            self.stamp.push(0);
            (self.tets.len() - 1) as u32
        }
    }

    /// Insert point `q` (inside the closed box); returns its index.
    pub(crate) fn insert(&mut self, q: [f64; 3]) -> Result<u32, String> {
        let t0 = self.locate(q)?;
        if !self.conflict(t0, q) {
            return Err(format!("duplicate point {q:?}"));
        }
        let pi = self.pts.len() as u32;
        self.pts.push(q);
        self.epoch = self.epoch.wrapping_add(2);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|s| *s = u32::MAX);
            self.epoch = 2;
        }
        let in_cav = self.epoch;
        let not_cav = self.epoch + 1;
        self.cavity.clear();
        self.bfaces.clear();
        self.cavity.push(t0);
        self.stamp[t0 as usize] = in_cav;
        let mut i = 0;
        while i < self.cavity.len() {
            let c = self.cavity[i];
            i += 1;
            for f in 0..4 {
                let n = self.nbr[c as usize][f];
                if n == NONE {
                    if self.face_outside(c, f, q) != 0.0 {
                        self.bfaces.push((c, f as u8));
                    }
                    continue;
                }
                let s = self.stamp[n as usize];
                if s == in_cav {
                    continue;
                }
                if s != not_cav && self.conflict(n, q) {
                    self.stamp[n as usize] = in_cav;
                    self.cavity.push(n);
                } else {
                    self.stamp[n as usize] = not_cav;
                    self.bfaces.push((c, f as u8));
                }
            }
        }
        // Record the boundary faces before any slot is reused.
        self.bdata.clear();
        for &(c, f) in &self.bfaces {
            let v = self.tets[c as usize];
            let fv = TET_FACES[f as usize];
            let outside = self.nbr[c as usize][f as usize];
            let k = if outside == NONE {
                0
            } else {
                self.nbr[outside as usize]
                    .iter()
                    .position(|&x| x == c)
                    .ok_or("broken adjacency")? as u8
            };
            self.bdata
                .push(([v[fv[0]], v[fv[2]], v[fv[1]]], outside, k));
        }
        // Free the cavity, then cone every boundary face to q.
        for i in 0..self.cavity.len() {
            let c = self.cavity[i];
            self.dead[c as usize] = true;
            self.free.push(c);
        }
        self.edges.clear();
        let mut last = self.last;
        for i in 0..self.bdata.len() {
            let (f, outside, k) = self.bdata[i];
            let t = self.alloc();
            let tv = [f[0], f[1], f[2], pi];
            self.tets[t as usize] = tv;
            self.nbr[t as usize] = [NONE, NONE, NONE, outside];
            if outside != NONE {
                self.nbr[outside as usize][k as usize] = t;
            }
            // Faces opposite local vertices 0, 1, 2 contain q and the other two.
            for (lf, (e0, e1)) in [
                (0u8, (tv[1], tv[2])),
                (1, (tv[0], tv[2])),
                (2, (tv[0], tv[1])),
            ] {
                let key = ((e0.min(e1) as u64) << 32) | e0.max(e1) as u64;
                self.edges.push((key, t, lf));
            }
            last = t;
        }
        // Match the new faces through q by their edge (small open-addressing table).
        let cap = (4 * self.edges.len()).next_power_of_two().max(16);
        if self.table.len() < cap {
            self.table.resize(cap, (u64::MAX, 0, 0));
        }
        let mask = cap - 1;
        for k in 0..self.edges.len() {
            let (key, t, f) = self.edges[k];
            let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask;
            loop {
                let slot = self.table[h];
                if slot.0 == u64::MAX {
                    self.table[h] = (key, t, f);
                    self.used.push(h);
                    break;
                }
                if slot.0 == key {
                    if slot.1 == NONE {
                        return Err("non-manifold cavity".into());
                    }
                    self.nbr[t as usize][f as usize] = slot.1;
                    self.nbr[slot.1 as usize][slot.2 as usize] = t;
                    self.table[h].1 = NONE;
                    break;
                }
                h = (h + 1) & mask;
            }
        }
        for &h in &self.used {
            self.table[h] = (u64::MAX, 0, 0);
        }
        self.used.clear();
        self.last = last;
        Ok(pi)
    }

    /// Live tetrahedra (vertex indices into `pts`).
    pub(crate) fn live_tets(&self) -> Vec<[u32; 4]> {
        self.tets
            .iter()
            .zip(&self.dead)
            .filter(|(_, &d)| !d)
            .map(|(t, _)| *t)
            .collect()
    }
}

/// Neighbour arrays of a tetrahedral mesh (face opposite vertex `i` -> tet), [`NONE`] on
/// the boundary. Faces shared by more than two tets are not expected.
pub(crate) fn adjacency(tets: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let mut faces: Vec<([u32; 3], u32, u8)> = Vec::with_capacity(tets.len() * 4);
    for (t, v) in tets.iter().enumerate() {
        for f in 0..4 {
            let mut k = [v[(f + 1) % 4], v[(f + 2) % 4], v[(f + 3) % 4]];
            k.sort_unstable();
            faces.push((k, t as u32, f as u8));
        }
    }
    faces.sort_unstable_by_key(|x| x.0);
    let mut nbr = vec![[NONE; 4]; tets.len()];
    let mut i = 0;
    while i < faces.len() {
        if i + 1 < faces.len() && faces[i + 1].0 == faces[i].0 {
            let (a, b) = (faces[i], faces[i + 1]);
            nbr[a.1 as usize][a.2 as usize] = b.1;
            nbr[b.1 as usize][b.2 as usize] = a.1;
            i += 2;
        } else {
            i += 1;
        }
    }
    nbr
}

/// Points (m) and tetrahedra indexing them.
pub(crate) type PointsAndTets = (Vec<[f64; 3]>, Vec<[u32; 4]>);

/// Morton (Z-order) key of `p` within `[lo, hi]`, 21 bits per axis.
fn morton(p: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> u64 {
    fn spread(mut x: u64) -> u64 {
        x &= 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    let mut k = 0;
    for d in 0..3 {
        let s = ((p[d] - lo[d]) / (hi[d] - lo[d]).max(1e-300)).clamp(0.0, 1.0);
        k |= spread((s * 2_097_151.0) as u64) << d;
    }
    k
}

/// Delaunay triangulation of `points` (all inside the closed box `[lo, hi]`, no point
/// equal to a box corner unless it *is* one, no duplicates). Returns tetrahedra indexing
/// `points` (positively oriented); box corners that are not in `points` are appended at
/// the end of the returned point list (the first return value), and tets touching them
/// are kept: the caller decides.
pub(crate) fn triangulate_box(
    points: &[[f64; 3]],
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<PointsAndTets, String> {
    let mut dt = Delaunay::new_box(lo, hi, points.len());
    let corners: Vec<[f64; 3]> = dt.pts.clone();
    // map from input index to triangulation index
    let mut order: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, &p)| (morton(p, lo, hi), i as u32))
        .collect();
    order.sort_unstable();
    let mut map = vec![u32::MAX; points.len()];
    for &(_, i) in &order {
        let p = points[i as usize];
        if let Some(c) = corners.iter().position(|&c| c == p) {
            map[i as usize] = c as u32;
            continue;
        }
        map[i as usize] = dt.insert(p)?;
    }
    // Renumber: input points first, then unused corners.
    let mut inv = vec![u32::MAX; dt.pts.len()];
    for (i, &m) in map.iter().enumerate() {
        inv[m as usize] = i as u32;
    }
    let mut out = points.to_vec();
    for (c, cp) in corners.iter().enumerate() {
        if inv[c] == u32::MAX {
            inv[c] = out.len() as u32;
            out.push(*cp);
        }
    }
    let tets = dt
        .live_tets()
        .into_iter()
        .map(|t| t.map(|v| inv[v as usize]))
        .collect();
    Ok((out, tets))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predicate_signs() {
        let a = [0.0, 0.0, 0.0];
        let b = [1.0, 0.0, 0.0];
        let c = [0.0, 1.0, 0.0];
        let d = [0.0, 0.0, 1.0];
        assert!(orient(a, b, c, d) > 0.0);
        assert!(insphere(a, b, c, d, [0.2, 0.2, 0.2]) > 0.0);
        assert!(insphere(a, b, c, d, [2.0, 2.0, 2.0]) < 0.0);
    }

    #[test]
    fn random_points_fill_the_box() {
        let mut r = super::super::rng::Rng::new(3, 0);
        let mut pts = Vec::new();
        for _ in 0..2000 {
            pts.push([r.f64(), r.f64(), r.f64()]);
        }
        // Points on faces and edges too.
        for i in 0..50 {
            let s = i as f64 / 50.0;
            pts.push([s, 0.0, r.f64()]);
            pts.push([1.0, r.f64(), s]);
            pts.push([s, 1.0, 1.0]);
        }
        let (p, t) = triangulate_box(&pts, [0.0; 3], [1.0; 3]).unwrap();
        let vol: f64 = t
            .iter()
            .map(|v| {
                let q = v.map(|i| p[i as usize]);
                assert!(orient(q[0], q[1], q[2], q[3]) > 0.0);
                crate::quality::tet_volume(&q)
            })
            .sum();
        assert!((vol - 1.0).abs() < 1e-12, "{vol}");
        // Delaunay: no vertex strictly inside any circumsphere of a neighbour's tet.
        let nbr = adjacency(&t);
        for (i, v) in t.iter().enumerate() {
            for &n in &nbr[i] {
                if n == NONE {
                    continue;
                }
                let opp = t[n as usize]
                    .iter()
                    .find(|x| !v.contains(x))
                    .copied()
                    .unwrap();
                let q = v.map(|k| p[k as usize]);
                assert!(insphere(q[0], q[1], q[2], q[3], p[opp as usize]) <= 0.0);
            }
        }
    }
}
