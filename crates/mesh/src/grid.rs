//! A uniform grid of buckets for neighbour queries among points (linked lists in flat
//! arrays): the mesher's protection spheres and samples, and the fracture front's fit in
//! `blockfrac-sim`.
//!
//! Items are numbered 0, 1, 2, ... in the order they are inserted. A point outside the
//! grid's box falls in the nearest boundary bucket, so queries near it still find it.
//! Coordinates in metres.

/// A uniform grid of buckets over a box.
pub struct Grid {
    lo: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    head: Vec<u32>,
    next: Vec<u32>,
}

impl Grid {
    /// An empty grid over the box `lo`-`hi` with cubic buckets of side `cell` (m, > 0).
    pub fn new(lo: [f64; 3], hi: [f64; 3], cell: f64) -> Self {
        let dims = [0, 1, 2].map(|d| (((hi[d] - lo[d]) / cell).ceil() as usize).max(1));
        Grid {
            lo,
            cell,
            dims,
            head: vec![u32::MAX; dims[0] * dims[1] * dims[2]],
            next: Vec::new(),
        }
    }

    #[inline]
    fn coord(&self, p: [f64; 3], d: usize) -> usize {
        (((p[d] - self.lo[d]) / self.cell).floor().max(0.0) as usize).min(self.dims[d] - 1)
    }

    /// Insert item `id` at `p`; `id` must be the number of items inserted before it.
    pub fn insert(&mut self, id: u32, p: [f64; 3]) {
        let c =
            self.coord(p, 0) + self.dims[0] * (self.coord(p, 1) + self.dims[1] * self.coord(p, 2));
        debug_assert_eq!(id as usize, self.next.len());
        self.next.push(self.head[c]);
        self.head[c] = id;
    }

    /// Calls `f(id)` for every item whose bucket meets the cube of half-side `r` (m)
    /// around `p` (a superset of the items within `r` of `p`, in no particular order);
    /// stops early when `f` returns false. Returns false if stopped.
    pub fn any_within(&self, p: [f64; 3], r: f64, mut f: impl FnMut(u32) -> bool) -> bool {
        let lo = [0, 1, 2].map(|d| self.coord([p[0] - r, p[1] - r, p[2] - r], d));
        let hi = [0, 1, 2].map(|d| self.coord([p[0] + r, p[1] + r, p[2] + r], d));
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    let mut id = self.head[i + self.dims[0] * (j + self.dims[1] * k)];
                    while id != u32::MAX {
                        if !f(id) {
                            return false;
                        }
                        id = self.next[id as usize];
                    }
                }
            }
        }
        true
    }

    /// The items whose bucket meets the cube of half-side `r` (m) around `p`, ascending.
    pub fn near(&self, p: [f64; 3], r: f64) -> Vec<u32> {
        let mut out = Vec::new();
        self.any_within(p, r, |i| {
            out.push(i);
            true
        });
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point within `r` of the query is found, against a brute-force search, with
    /// points inside and outside the grid's box.
    #[test]
    fn near_finds_every_point_within_reach() {
        let mut grid = Grid::new([0.0; 3], [1.0; 3], 0.13);
        let mut pts = Vec::new();
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 1.4 - 0.2
        };
        for i in 0..2000 {
            let p = [rnd(), rnd(), rnd()];
            grid.insert(i, p);
            pts.push(p);
        }
        for q in 0..50 {
            let p = pts[q * 37];
            let r = 0.05 + 0.01 * q as f64;
            let found = grid.near(p, r);
            let within: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| {
                    let d = (0..3)
                        .map(|a| (pts[i as usize][a] - p[a]).powi(2))
                        .sum::<f64>();
                    d <= r * r
                })
                .collect();
            assert!(within.iter().all(|i| found.binary_search(i).is_ok()));
            assert!(found.windows(2).all(|w| w[0] < w[1]));
        }
    }
}
