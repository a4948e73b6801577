//! The elimination order of the coarse nodes: geometric nested dissection (each node's
//! free dofs kept together, separators last), a pure function of the mesh, so that the
//! factor is the same on every run and thread count.

/// Leaves of the nested dissection: subgraphs of at most this many nodes are ordered
/// as they come (by node index); 8 gives the fewest factor entries on the paper model.
const ND_LEAF: usize = 8;

/// Cut positions tried along each axis, as fractions of the nodes, 0.15 to 0.85 (far
/// fewer factor entries than cutting at the median only).
const ND_CUTS: [f64; 9] = [
    0.15, 0.2375, 0.325, 0.4125, 0.5, 0.5875, 0.675, 0.7625, 0.85,
];

/// Subgraphs at least this big are dissected in parallel (below it the task overhead
/// outweighs the work).
const ND_PARALLEL: usize = 1000;

/// Geometric nested dissection of the coarse-node graph: the elimination order of
/// `nodes` (ascending), each separator after the two parts it separates.
///
/// A part is cut by a plane normal to x, y or z, tried at the fractions [`ND_CUTS`] of
/// its nodes; the separator is a minimum vertex cover of the cut edges (König, from a
/// maximum matching), and the cut kept minimises `|S| / (f_1 f_2)` (`f_i`: fractions
/// of the nodes left on either side), which prefers small separators but not at any
/// imbalance. Cuts away from the middle matter on the paper model: the mesh is refined
/// around the well, and the best cuts pass beside the refined core.
///
/// A pure function of its input (sorts break ties by node index), so the factor is the
/// same on every run and thread count.
pub(super) fn nested_dissection(
    nodes: &[u32],
    pos: &[[f64; 3]],
    ptr: &[usize],
    adj: &[u32],
) -> Vec<u32> {
    // The subgraph induced by `nodes`, renumbered 0..m.
    let mut local = vec![u32::MAX; pos.len()];
    for (k, &n) in nodes.iter().enumerate() {
        local[n as usize] = k as u32;
    }
    let mut part = Part {
        ids: nodes.to_vec(),
        pos: nodes.iter().map(|&n| pos[n as usize]).collect(),
        ptr: vec![0],
        adj: Vec::new(),
    };
    for &n in nodes {
        part.adj.extend(
            adj[ptr[n as usize]..ptr[n as usize + 1]]
                .iter()
                .map(|&q| local[q as usize])
                .filter(|&q| q != u32::MAX),
        );
        part.ptr.push(part.adj.len() as u32);
    }
    part.dissect()
}

/// A subgraph in nested dissection: the global ids of its nodes (ascending), their
/// positions, and its adjacency in local numbering (CSR).
struct Part {
    ids: Vec<u32>,
    pos: Vec<[f64; 3]>,
    ptr: Vec<u32>,
    adj: Vec<u32>,
}

/// Side of a node in a cut.
const LEFT: u8 = 0;
const RIGHT: u8 = 1;
const SEPARATOR: u8 = 2;

impl Part {
    fn nbrs(&self, i: usize) -> &[u32] {
        &self.adj[self.ptr[i] as usize..self.ptr[i + 1] as usize]
    }

    /// The elimination order of the part's nodes (global ids).
    fn dissect(self) -> Vec<u32> {
        let m = self.ids.len();
        if m <= ND_LEAF {
            return self.ids;
        }
        let Some(side) = self.best_cut() else {
            return self.ids;
        };
        let (left, right) = (self.sub(&side, LEFT), self.sub(&side, RIGHT));
        let (mut order, right) = if m >= ND_PARALLEL {
            rayon::join(|| left.dissect(), || right.dissect())
        } else {
            (left.dissect(), right.dissect())
        };
        order.extend(right);
        order.extend(
            side.iter()
                .zip(&self.ids)
                .filter(|(&s, _)| s == SEPARATOR)
                .map(|(_, &id)| id),
        );
        order
    }

    /// The subgraph of the nodes on `which` side.
    fn sub(&self, side: &[u8], which: u8) -> Part {
        let mut local = vec![u32::MAX; side.len()];
        let mut part = Part {
            ids: Vec::new(),
            pos: Vec::new(),
            ptr: vec![0],
            adj: Vec::new(),
        };
        for (i, &s) in side.iter().enumerate() {
            if s == which {
                local[i] = part.ids.len() as u32;
                part.ids.push(self.ids[i]);
                part.pos.push(self.pos[i]);
            }
        }
        for (i, &s) in side.iter().enumerate() {
            if s == which {
                part.adj.extend(
                    self.nbrs(i)
                        .iter()
                        .map(|&q| local[q as usize])
                        .filter(|&q| q != u32::MAX),
                );
                part.ptr.push(part.adj.len() as u32);
            }
        }
        part
    }

    /// The side of every node in the best of the tried cuts, or `None` if every cut
    /// leaves one side empty.
    fn best_cut(&self) -> Option<Vec<u8>> {
        let m = self.ids.len();
        let mut best: Option<(f64, Vec<u8>)> = None;
        let mut sorted: Vec<u32> = (0..m as u32).collect();
        let mut side = vec![LEFT; m];
        let mut cover = Cover::default();
        for axis in 0..3 {
            sorted.sort_unstable_by(|&x, &y| {
                self.pos[x as usize][axis]
                    .total_cmp(&self.pos[y as usize][axis])
                    .then(x.cmp(&y))
            });
            for frac in ND_CUTS {
                let split = ((m as f64 * frac) as usize).clamp(1, m - 1);
                for (k, &i) in sorted.iter().enumerate() {
                    side[i as usize] = if k < split { LEFT } else { RIGHT };
                }
                let s = cover.separate(self, &mut side);
                let l = side.iter().filter(|&&x| x == LEFT).count();
                let r = m - s - l;
                if l == 0 || r == 0 {
                    continue;
                }
                let score = s as f64 * (m * m) as f64 / (l * r) as f64;
                if best.as_ref().is_none_or(|(b, _)| score < *b) {
                    best = Some((score, side.clone()));
                }
            }
        }
        best.map(|(_, side)| side)
    }
}

/// Scratch of the minimum vertex cover of a cut (reused across the cuts tried).
#[derive(Default)]
struct Cover {
    /// Boundary nodes on the left and right, and the cut edges from the left ones
    /// (CSR into `right`).
    left: Vec<u32>,
    right: Vec<u32>,
    ptr: Vec<u32>,
    adj: Vec<u32>,
    /// Index into `right` of every node (`u32::MAX` if not a right boundary node).
    right_index: Vec<u32>,
    match_left: Vec<u32>,
    match_right: Vec<u32>,
    seen: Vec<u32>,
    stack: Vec<(u32, u32)>,
    queue: Vec<u32>,
    reach_left: Vec<bool>,
    reach_right: Vec<bool>,
}

impl Cover {
    /// Move a minimum vertex cover of the edges between `LEFT` and `RIGHT` nodes to
    /// the separator: no edge joins the two sides afterwards, and the separator is as
    /// small as such a set of boundary nodes can be (König's theorem). Returns its
    /// size.
    fn separate(&mut self, part: &Part, side: &mut [u8]) -> usize {
        let m = side.len();
        self.left.clear();
        self.right.clear();
        self.right_index.clear();
        self.right_index.resize(m, u32::MAX);
        for i in 0..m {
            if side[i] == RIGHT && part.nbrs(i).iter().any(|&q| side[q as usize] == LEFT) {
                self.right_index[i] = self.right.len() as u32;
                self.right.push(i as u32);
            }
        }
        self.ptr.clear();
        self.ptr.push(0);
        self.adj.clear();
        for i in 0..m {
            if side[i] == LEFT {
                let start = self.adj.len();
                self.adj.extend(
                    part.nbrs(i)
                        .iter()
                        .filter(|&&q| side[q as usize] == RIGHT)
                        .map(|&q| self.right_index[q as usize]),
                );
                if self.adj.len() > start {
                    self.left.push(i as u32);
                    self.ptr.push(self.adj.len() as u32);
                }
            }
        }
        let (nl, nr) = (self.left.len(), self.right.len());
        // Maximum matching by augmenting paths (depth first, iterative).
        self.match_left.clear();
        self.match_left.resize(nl, u32::MAX);
        self.match_right.clear();
        self.match_right.resize(nr, u32::MAX);
        self.seen.clear();
        self.seen.resize(nr, u32::MAX);
        for root in 0..nl as u32 {
            self.stack.clear();
            self.stack.push((root, self.ptr[root as usize]));
            while let Some(&(u, e)) = self.stack.last() {
                if e == self.ptr[u as usize + 1] {
                    self.stack.pop();
                    continue;
                }
                self.stack.last_mut().expect("not empty").1 += 1;
                let v = self.adj[e as usize];
                if self.seen[v as usize] == root {
                    continue;
                }
                self.seen[v as usize] = root;
                let w = self.match_right[v as usize];
                if w != u32::MAX {
                    self.stack.push((w, self.ptr[w as usize]));
                    continue;
                }
                // Augment: every left node on the stack takes the right node it went
                // to, the last one `v`.
                let mut v = v;
                for &(u, _) in self.stack.iter().rev() {
                    let prev = self.match_left[u as usize];
                    self.match_left[u as usize] = v;
                    self.match_right[v as usize] = u;
                    v = prev;
                }
                break;
            }
        }
        // König: with Z the nodes reachable from the unmatched left nodes by
        // alternating paths, the cover is (left \ Z) + (right & Z).
        self.reach_left.clear();
        self.reach_left.resize(nl, false);
        self.reach_right.clear();
        self.reach_right.resize(nr, false);
        self.queue.clear();
        for u in 0..nl {
            if self.match_left[u] == u32::MAX {
                self.reach_left[u] = true;
                self.queue.push(u as u32);
            }
        }
        let mut head = 0;
        while head < self.queue.len() {
            let u = self.queue[head] as usize;
            head += 1;
            for e in self.ptr[u]..self.ptr[u + 1] {
                let v = self.adj[e as usize] as usize;
                if !self.reach_right[v] {
                    self.reach_right[v] = true;
                    let w = self.match_right[v];
                    if w != u32::MAX && !self.reach_left[w as usize] {
                        self.reach_left[w as usize] = true;
                        self.queue.push(w);
                    }
                }
            }
        }
        let mut size = 0;
        for (u, &i) in self.left.iter().enumerate() {
            if !self.reach_left[u] {
                side[i as usize] = SEPARATOR;
                size += 1;
            }
        }
        for (v, &i) in self.right.iter().enumerate() {
            if self.reach_right[v] {
                side[i as usize] = SEPARATOR;
                size += 1;
            }
        }
        size
    }
}
