//! The coarse level of the two-level preconditioner: continuum finite elements on the
//! mesh vertices.
//!
//! The stiff joint springs act only between coincident nodes, so the displacement fields
//! that the joints do not resist are exactly the continuous ones: one displacement per
//! *coarse node*, shared by all block nodes at a vertex that are tied together by active
//! (spring-carrying) sub-contacts ([`ties`]: every one of an active joint but a partly
//! open joint's open ones). Where joints have broken open, a vertex splits into several
//! coarse nodes (one per group of blocks still tied together). The prolongation
//! `P` copies a coarse node's displacement to each of its block nodes, and the coarse
//! matrix `A_c = P^T A P` is the assembled block stiffness (the springs of active
//! sub-contacts cancel in it exactly) plus the residual springs of open sub-contacts
//! between the groups they separate. It is factored once and refactored only when the coarse
//! topology changes.
//!
//! # Factorisation and solve
//!
//! 1. Ordering: geometric nested dissection of the coarse nodes (each node's free dofs
//!    kept together, separators last), and `A_c` assembled directly in that order.
//! 2. faer's supernodal Cholesky `A_c = L L^T` ([`FAER_TASKS`] tasks).
//! 3. The factor copied into packed single-precision panels, and solved by this module
//!    in double precision, the elimination tree split into [`FAER_TASKS`] independent
//!    groups of subtrees solved in parallel, then their common ancestors.
//!
//! Measured on the paper model (79,941 blocks; 15,816 coarse nodes, 47,445 unknowns),
//! medians of three criterion runs each, alternated side by side on the shared 2-core
//! machine (loaded by another job throughout, so the absolute times are up to twice
//! those of a quiet machine), against faer's defaults (AMD ordering, `sp_cholesky`,
//! faer's own double-precision solve):
//!
//! | | AMD + faer | nested dissection + this solve |
//! |---|---|---|
//! | factor entries (faer's storage) | 45.3 M | 26.9 M |
//! | factor size (what each triangular solve streams) | 362 MB (f64) | 90 MB (22.5 M packed entries, f32) |
//! | `sum_j c_j^2` (factorisation work, `c_j` column counts) | 6.9e10 | 2.4e10 |
//! | `coarse_factor` (assembly, ordering, factorisation) | 2.95 s | 1.35 s |
//! | `coarse_solve` (`add_correction`) | 69.8 ms | 29.0 ms |
//! | `preconditioner_apply` (two block-Jacobi sweeps, two operator products, one coarse solve) | 178 ms | 145 ms |
//!
//! What was tried and left: faer's solve on the nested-dissection factor (39 ms against
//! 25 ms for this one, both on one thread), faer's `Par::rayon(2)` in its solve (no
//! faster: it parallelises inside each supernode's small dense products, not across
//! the tree), double-precision entries in this solve (33 ms against 25 ms), cuts along
//! the 10 diagonal directions besides x, y and z (1.5 % fewer entries, three times the
//! ordering time), other supernode relaxations (within 4 % either way). The two tasks
//! of the solve only pay when a core is free: the fastest two-task solves measured took
//! 15 ms, against 25 ms on one thread.
//!
//! Single precision does not change the CG iterations: the paper model's excavation
//! solve takes 19 iterations (final ratio 8.805e-7) with f32 and with f64 entries, and
//! 25 with either (ratio 7.48e-7) with the 24,785 joints within 0.3 m of the axis
//! open, which leaves blocks held only by residual springs.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};
use rayon::prelude::*;

use super::operator::{contact_weight, Operator};
use crate::model::BlockModel;

/// The number of parallel tasks faer's factorisation and the coarse solves are split
/// into, fixed for determinism (the work is then the same for 1 or N threads).
pub const FAER_TASKS: usize = 2;

/// Errors of the coarse factorisation.
#[derive(Debug, thiserror::Error)]
pub enum CoarseError {
    /// The coarse matrix is singular or not positive definite: some part of the model
    /// is not held against rigid motion.
    #[error("the coarse stiffness is not positive definite ({0}): a block or group of blocks is free to move rigidly (check the supports and the broken joints)")]
    NotPositiveDefinite(String),
}

/// The factored coarse problem and the node-to-coarse map.
pub struct Coarse {
    /// Coarse node of every block node.
    pub node_coarse: Vec<u32>,
    /// The sub-contacts that tie their nodes, per joint (bit `c` for sub-contact `c`,
    /// [`ties`]).
    pub ties: Vec<u8>,
    /// Number of coarse nodes.
    pub count: usize,
    /// For each coarse dof (3 per coarse node), its index in the elimination order of
    /// the factor, or `u32::MAX` if fixed.
    free_index: Vec<u32>,
    nfree: usize,
    factor: Factor,
    /// Time spent in the factorisation (assembly, ordering, factor), s.
    pub factor_seconds: f64,
}

impl std::fmt::Debug for Coarse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Coarse")
            .field("count", &self.count)
            .field("nfree", &self.nfree)
            .finish_non_exhaustive()
    }
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[i as usize];
        parent[i as usize] = parent[p as usize];
        i = p;
    }
    i
}

/// The sub-contacts of each joint that tie their nodes in the coarse level (bit `c` for
/// sub-contact `c`): every one of an active joint (`active[j]`, it carries its springs)
/// but those its open mask `open[j]` opens (a partly open joint,
/// [`super::operator::contact_is_open`]), none of an open one. The springs of the
/// others join the groups they separate, weighted as the operator weighs them.
pub fn ties(active: &[bool], open: &[u8]) -> Vec<u8> {
    active
        .iter()
        .zip(open)
        .map(|(&a, &o)| if a { 7 & !o } else { 0 })
        .collect()
}

/// Whether sub-contact `c` ties its nodes in the tie mask `tie` ([`ties`]).
fn tied(tie: u8, c: usize) -> bool {
    tie >> c & 1 == 1
}

impl Coarse {
    /// Build and factor the coarse problem. `active[j]` says whether joint `j` carries
    /// its springs (ties its coincident nodes, but at the operator's open sub-contacts:
    /// [`ties`]).
    pub fn new(model: &BlockModel, op: &Operator, active: &[bool]) -> Result<Coarse, CoarseError> {
        Self::with_springs(model, op, &op.joint_k, &ties(active, &op.contact_open))
    }

    /// [`Coarse::new`] with the joints' springs `joint_k` (N/m, one 3 x 3 sub-contact
    /// matrix per joint) in place of the operator's: the coarse problem of an earlier
    /// active set, whose open joints' springs the operator no longer holds (a resumed
    /// run rebuilds the coarse level it had, [`crate::mech::Mechanics::resume`]).
    pub fn with_springs(
        model: &BlockModel,
        op: &Operator,
        joint_k: &[[f64; 9]],
        ties: &[u8],
    ) -> Result<Coarse, CoarseError> {
        let t0 = std::time::Instant::now();
        // faer splits its work by the number of tasks it is told, and by default that is
        // the pool's thread count: fix it, so that the factor (and every result) is the
        // same whatever `--threads` says.
        faer::set_global_parallelism(Par::rayon(FAER_TASKS));
        let node_coarse = Self::grouping(model, ties);
        let (free_index, nfree, a) = Self::assemble(model, op, joint_k, ties, &node_coarse);
        let factor = Factor::new(&a, nfree)?;
        Ok(Coarse {
            count: free_index.len() / 3,
            node_coarse,
            ties: ties.to_vec(),
            free_index,
            nfree,
            factor,
            factor_seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// Order the free coarse dofs for elimination (nested dissection of the coarse
    /// nodes, a node's free dofs consecutive) and assemble `A_c` in that order: the
    /// index of every coarse dof (`u32::MAX` if fixed), their number, and the lower
    /// triangle of `A_c`.
    fn assemble(
        model: &BlockModel,
        op: &Operator,
        joint_k: &[[f64; 9]],
        ties: &[u8],
        node_coarse: &[u32],
    ) -> (Vec<u32>, usize, Csc) {
        let count = node_coarse
            .iter()
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0);
        // A coarse dof is fixed when any of its block-node dofs is.
        let mut fixed = vec![false; 3 * count];
        let mut pos = vec![[0.0; 3]; count];
        for (n, &c) in node_coarse.iter().enumerate() {
            pos[c as usize] = model.node_positions[n];
            for a in 0..3 {
                if !op.free[3 * n + a] {
                    fixed[3 * c as usize + a] = true;
                }
            }
        }
        let (ptr, adj) = Self::graph(model, node_coarse, count, ties);
        let unknown: Vec<u32> = (0..count as u32)
            .filter(|&c| (0..3).any(|a| !fixed[3 * c as usize + a]))
            .collect();
        let order = nested_dissection(&unknown, &pos, &ptr, &adj);
        let mut free_index = vec![u32::MAX; 3 * count];
        let mut rank = vec![u32::MAX; count];
        let mut nfree = 0usize;
        for (k, &c) in order.iter().enumerate() {
            rank[c as usize] = k as u32;
            for a in 0..3 {
                if !fixed[3 * c as usize + a] {
                    free_index[3 * c as usize + a] = nfree as u32;
                    nfree += 1;
                }
            }
        }
        let a = Assembly::new(&order, &rank, &ptr, &adj).assemble(
            model,
            op,
            (joint_k, ties),
            node_coarse,
            &rank,
            &free_index,
        );
        (free_index, nfree, a)
    }

    /// The coarse node of every block node: the groups of coincident nodes tied by
    /// active sub-contacts (union-find; union by the smaller index and numbering in node
    /// order make it independent of the visit order).
    pub fn grouping(model: &BlockModel, ties: &[u8]) -> Vec<u32> {
        let nn = model.node_positions.len();
        let mut parent: Vec<u32> = (0..nn as u32).collect();
        for (j, jt) in model.joints.iter().enumerate() {
            for (_, c) in jt
                .contacts
                .iter()
                .enumerate()
                .filter(|(c, _)| tied(ties[j], *c))
            {
                let (a, b) = (
                    find(&mut parent, c.nodes[0].0),
                    find(&mut parent, c.nodes[1].0),
                );
                if a != b {
                    let (lo, hi) = (a.min(b), a.max(b));
                    parent[hi as usize] = lo;
                }
            }
        }
        let mut node_coarse = vec![u32::MAX; nn];
        let mut root_id = vec![u32::MAX; nn];
        let mut count = 0u32;
        for (n, nc) in node_coarse.iter_mut().enumerate() {
            let r = find(&mut parent, n as u32) as usize;
            if root_id[r] == u32::MAX {
                root_id[r] = count;
                count += 1;
            }
            *nc = root_id[r];
        }
        node_coarse
    }

    /// The coarse-node graph of `A_c` (CSR, sorted, without self loops): the nodes of a
    /// block are coupled by its stiffness, and the coarse nodes an open joint separates
    /// by its residual springs.
    fn graph(
        model: &BlockModel,
        node_coarse: &[u32],
        count: usize,
        ties: &[u8],
    ) -> (Vec<usize>, Vec<u32>) {
        let mut edges: Vec<u64> = Vec::with_capacity(12 * model.blocks.len());
        let mut push = |p: u32, q: u32| {
            if p != q {
                edges.push(u64::from(p) << 32 | u64::from(q));
                edges.push(u64::from(q) << 32 | u64::from(p));
            }
        };
        for b in 0..model.blocks.len() {
            let c: [u32; 4] = std::array::from_fn(|i| node_coarse[4 * b + i]);
            for i in 0..4 {
                for j in i + 1..4 {
                    push(c[i], c[j]);
                }
            }
        }
        for (j, jt) in model.joints.iter().enumerate() {
            for (_, c) in jt
                .contacts
                .iter()
                .enumerate()
                .filter(|(c, _)| !tied(ties[j], *c))
            {
                push(node_coarse[c.nodes[0].idx()], node_coarse[c.nodes[1].idx()]);
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let mut ptr = vec![0usize; count + 1];
        for &e in &edges {
            ptr[(e >> 32) as usize + 1] += 1;
        }
        for i in 0..count {
            ptr[i + 1] += ptr[i];
        }
        let adj = edges.iter().map(|&e| e as u32).collect();
        (ptr, adj)
    }

    /// Number of free coarse unknowns.
    pub fn unknowns(&self) -> usize {
        self.nfree
    }

    /// Number of stored entries of the Cholesky factor (each column from its diagonal
    /// down, explicit zeros of the supernodes included).
    pub fn factor_entries(&self) -> usize {
        self.factor.values.len()
    }

    /// `z += P A_c^{-1} P^T r` (restrict, solve, prolong); `work` is scratch (resized
    /// as needed).
    pub fn add_correction(&self, r: &[f64], z: &mut [f64], work: &mut Vec<f64>) {
        work.clear();
        work.resize(self.nfree + self.factor.scratch_len(), 0.0);
        let (x, scratch) = work.split_at_mut(self.nfree);
        for (n, &c) in self.node_coarse.iter().enumerate() {
            for a in 0..3 {
                let f = self.free_index[3 * c as usize + a];
                if f != u32::MAX {
                    x[f as usize] += r[3 * n + a];
                }
            }
        }
        self.factor.solve_in_place(x, scratch);
        for (n, &c) in self.node_coarse.iter().enumerate() {
            for a in 0..3 {
                let f = self.free_index[3 * c as usize + a];
                if f != u32::MAX {
                    z[3 * n + a] += x[f as usize];
                }
            }
        }
    }
}

/// The lower triangle of `A_c` in elimination order, assembled as 3 x 3 node blocks
/// (one per coupled pair of coarse nodes) and then expanded to its free dofs.
struct Assembly {
    /// For each node (by rank), the ranks of the nodes coupled to it from below
    /// (itself first, then the higher ranks, ascending): `lower[lower_ptr[k]..]`.
    lower_ptr: Vec<usize>,
    lower: Vec<u32>,
    /// The 3 x 3 block of every entry of `lower`, row-major (`[3 a + b]`: row dof `a`
    /// of the lower node, column dof `b` of the upper one).
    blocks: Vec<[f64; 9]>,
}

/// The assembled coarse matrix (lower triangle, CSC, sorted rows).
struct Csc {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl Assembly {
    fn new(order: &[u32], rank: &[u32], ptr: &[usize], adj: &[u32]) -> Assembly {
        let mut lower_ptr = Vec::with_capacity(order.len() + 1);
        let mut lower = Vec::new();
        lower_ptr.push(0);
        for (k, &c) in order.iter().enumerate() {
            lower.push(k as u32);
            let start = lower.len();
            lower.extend(
                adj[ptr[c as usize]..ptr[c as usize + 1]]
                    .iter()
                    .map(|&q| rank[q as usize])
                    .filter(|&r| r != u32::MAX && r > k as u32),
            );
            lower[start..].sort_unstable();
            lower_ptr.push(lower.len());
        }
        let blocks = vec![[0.0; 9]; lower.len()];
        Assembly {
            lower_ptr,
            lower,
            blocks,
        }
    }

    /// Add the 3 x 3 block `m` (`m(a, b)` for row dof `a` of node rank `p`, column dof
    /// `b` of node rank `q`) to the lower triangle; the upper part (`p < q`) is skipped
    /// (the matrix is symmetric).
    fn add(&mut self, p: u32, q: u32, m: impl Fn(usize, usize) -> f64) {
        if p == u32::MAX || q == u32::MAX || p < q {
            return;
        }
        let (s, e) = (self.lower_ptr[q as usize], self.lower_ptr[q as usize + 1]);
        let at = s + self.lower[s..e]
            .binary_search(&p)
            .expect("coupled nodes are in the graph");
        let blk = &mut self.blocks[at];
        for a in 0..3 {
            for b in 0..3 {
                blk[3 * a + b] += m(a, b);
            }
        }
    }

    fn assemble(
        mut self,
        model: &BlockModel,
        op: &Operator,
        (joint_k, ties): (&[[f64; 9]], &[u8]),
        node_coarse: &[u32],
        rank: &[u32],
        free_index: &[u32],
    ) -> Csc {
        for (b, k) in op.block_k.iter().enumerate() {
            let r: [u32; 4] = std::array::from_fn(|i| rank[node_coarse[4 * b + i] as usize]);
            for i in 0..4 {
                for j in 0..4 {
                    self.add(r[i], r[j], |a, c| k[12 * (3 * i + a) + 3 * j + c]);
                }
            }
        }
        // Springs to the ground (the casing), on each node's group.
        for (n, g) in &op.ground {
            let r = rank[node_coarse[*n as usize] as usize];
            self.add(r, r, |a, b| g[3 * a + b]);
        }
        // Springs between different coarse nodes (only the sub-contacts that do not tie
        // their nodes, open joints' residual springs and partly open joints' open
        // sub-contacts, can join two groups): `P^T S P` couples the two groups, with the
        // operator's weight (1, exactly, for an open joint's).
        for (j, jt) in model.joints.iter().enumerate() {
            let s = &joint_k[j];
            for (c, contact) in jt.contacts.iter().enumerate() {
                if tied(ties[j], c) {
                    continue;
                }
                let g = contact.nodes.map(|n| node_coarse[n.idx()] as usize);
                if g[0] == g[1] {
                    continue;
                }
                let r = g.map(|g| rank[g]);
                let w = contact_weight(op.contact_open[j], c);
                for (gi, gj, sign) in [(0, 0, 1.0), (1, 1, 1.0), (1, 0, -1.0), (0, 1, -1.0)] {
                    self.add(r[gi], r[gj], |a, b| sign * w * s[3 * a + b]);
                }
            }
        }
        // Expand to the free dofs. Node ranks and dof indices increase together, so the
        // rows of every column come out sorted.
        let nnodes = self.lower_ptr.len() - 1;
        let mut dofs = vec![[u32::MAX; 3]; nnodes];
        for (d, &f) in free_index.iter().enumerate() {
            if f != u32::MAX {
                let k = rank[d / 3];
                dofs[k as usize][d % 3] = f;
            }
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        for k in 0..nnodes {
            for b in 0..3 {
                if dofs[k][b] == u32::MAX {
                    continue;
                }
                for at in self.lower_ptr[k]..self.lower_ptr[k + 1] {
                    let p = self.lower[at] as usize;
                    for (a, &f) in dofs[p].iter().enumerate() {
                        if f != u32::MAX && (p != k || a >= b) {
                            row_idx.push(f as usize);
                            values.push(self.blocks[at][3 * a + b]);
                        }
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        Csc {
            col_ptr,
            row_idx,
            values,
        }
    }
}

/// Leaves of the nested dissection: subgraphs of at most this many nodes are ordered
/// as they come (by node index). Measured on the paper model: 8 nodes gives the fewest
/// factor entries (16: +0.7 %, 32: +3 %, 64: +7 %; minimum degree inside the leaves
/// instead: no better).
const ND_LEAF: usize = 8;

/// Cut positions tried along each axis, as fractions of the nodes, 0.15 to 0.85.
/// Measured on the paper model: cutting at the median only leaves 37.6 M factor
/// entries, these nine cuts 26.9 M (seven: 27.7 M; nine from 0.05 to 0.95: 27.7 M).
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
/// around the well, and the best cuts pass beside the refined core. Measured on the
/// paper model, against the one-sided boundary of the cut as separator: 38.5 M entries
/// to 32.5 M at the same cuts; against scoring cuts by `|S| / min(f_1, f_2)`: 34.8 M
/// to 27.9 M.
///
/// A pure function of its input (sorts break ties by node index), so the factor is the
/// same on every run and thread count.
fn nested_dissection(nodes: &[u32], pos: &[[f64; 3]], ptr: &[usize], adj: &[u32]) -> Vec<u32> {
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

/// Storage type of the factor's entries.
type Stored = f32;

/// The Cholesky factor `L` of `A_c = L L^T`, supernodal: supernode `s` is the columns
/// `begin[s]..begin[s + 1]`, a dense lower-triangular diagonal block over the rows
/// `rows[rows_ptr[s]..rows_ptr[s + 1]]` below it. Each column is stored packed from its
/// diagonal down (`values[val_ptr[s]..]`, column after column; 22.5 M entries on the
/// paper model, against 26.9 M in faer's square diagonal blocks).
///
/// The entries are stored in single precision and the solves computed in double. The
/// solve mostly streams the factor through, so halving its bytes pays (25 ms against
/// 33 ms with f64 entries, one thread), and the preconditioner stays symmetric positive
/// definite: it is `(L' L'^T)^{-1}` for the rounded factor `L'`, applied in double
/// precision.
struct Factor {
    n: usize,
    begin: Vec<usize>,
    rows_ptr: Vec<usize>,
    rows: Vec<u32>,
    val_ptr: Vec<usize>,
    values: Vec<Stored>,
    schedule: Schedule,
    /// Longest column of a supernode, diagonal block included.
    max_rows: usize,
}

/// The split of the elimination tree into [`FAER_TASKS`] groups of independent
/// subtrees, solved in parallel, and the top (their ancestors), solved after them
/// (forward) or before them (backward).
struct Schedule {
    /// The supernodes of each group, and of the top, ascending.
    groups: Vec<Vec<u32>>,
    top: Vec<u32>,
    /// Group of every column, or [`TOP`].
    owner: Vec<u8>,
}

const TOP: u8 = u8::MAX;

impl Factor {
    fn new(a: &Csc, n: usize) -> Result<Factor, CoarseError> {
        let err = |e: &dyn std::fmt::Debug| CoarseError::NotPositiveDefinite(format!("{e:?}"));
        if n == 0 {
            return Ok(Factor {
                n,
                begin: vec![0],
                rows_ptr: vec![0],
                rows: Vec::new(),
                val_ptr: vec![0],
                values: Vec::new(),
                schedule: Schedule {
                    groups: vec![Vec::new(); FAER_TASKS],
                    top: Vec::new(),
                    owner: Vec::new(),
                },
                max_rows: 0,
            });
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &a.col_ptr, None, &a.row_idx);
        // The matrix is already in elimination order, but it is passed as a custom
        // (identity) permutation: with `SymmetricOrdering::Identity` faer 0.24 reads the
        // pattern as the upper triangle whatever side it is told.
        let identity: Vec<usize> = (0..n).collect();
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Custom(PermRef::new_checked(&identity, &identity, n)),
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|e| err(&e))?;
        let par = Par::rayon(FAER_TASKS);
        let mut l = vec![0.0f64; symbolic.len_val()];
        let mut mem =
            MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
        symbolic
            .factorize_numeric_llt(
                &mut l,
                SparseColMatRef::new(sym, &a.values),
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| err(&e))?;
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            unreachable!("the supernodal factorisation is forced")
        };
        let ns = sn.n_supernodes();
        let mut begin = Vec::with_capacity(ns + 1);
        let mut rows_ptr = vec![0];
        let mut rows = Vec::new();
        let mut val_ptr = vec![0];
        let mut values = Vec::new();
        let mut max_rows = 0;
        for s in 0..ns {
            let sup = sn.supernode(s);
            let (start, pattern) = (sup.start(), sup.pattern());
            let w = sn.supernode_end()[s] - start;
            let p = pattern.len();
            begin.push(start);
            rows.extend(pattern.iter().map(|&r| r as u32));
            rows_ptr.push(rows.len());
            max_rows = max_rows.max(w + p);
            let panel = &l[sn.col_ptr_for_val()[s]..sn.col_ptr_for_val()[s + 1]];
            for j in 0..w {
                values.extend(
                    panel[j * (w + p) + j..(j + 1) * (w + p)]
                        .iter()
                        .map(|&v| v as Stored),
                );
            }
            val_ptr.push(values.len());
        }
        begin.push(n);
        let mut f = Factor {
            n,
            begin,
            rows_ptr,
            rows,
            val_ptr,
            values,
            schedule: Schedule {
                groups: Vec::new(),
                top: Vec::new(),
                owner: Vec::new(),
            },
            max_rows,
        };
        f.schedule = f.split();
        Ok(f)
    }

    fn supernodes(&self) -> usize {
        self.begin.len() - 1
    }

    /// Split the supernodal elimination tree: starting from its roots, the heaviest
    /// subtree (by stored entries) is opened (its root moved to the top, its children
    /// become candidates) until the candidates, dealt heaviest first to the lightest
    /// group, fill the groups to within 5 % of each other's share (or 64 roots have
    /// been opened). Ties go by index, so the split is a function of the structure.
    fn split(&self) -> Schedule {
        let ns = self.supernodes();
        let mut col_super = vec![0u32; self.n];
        for s in 0..ns {
            col_super[self.begin[s]..self.begin[s + 1]].fill(s as u32);
        }
        let parent: Vec<u32> = (0..ns)
            .map(|s| {
                self.rows[self.rows_ptr[s]..self.rows_ptr[s + 1]]
                    .first()
                    .map_or(u32::MAX, |&r| col_super[r as usize])
            })
            .collect();
        let mut weight: Vec<usize> = (0..ns)
            .map(|s| self.val_ptr[s + 1] - self.val_ptr[s])
            .collect();
        let mut children = vec![Vec::new(); ns];
        let mut candidates = Vec::new();
        for s in 0..ns {
            // Parents come after their children.
            if parent[s] == u32::MAX {
                candidates.push(s as u32);
            } else {
                weight[parent[s] as usize] += weight[s];
                children[parent[s] as usize].push(s as u32);
            }
        }
        let mut top = Vec::new();
        let deal = |candidates: &[u32]| {
            let mut sorted = candidates.to_vec();
            sorted.sort_unstable_by(|&x, &y| {
                weight[y as usize].cmp(&weight[x as usize]).then(x.cmp(&y))
            });
            let mut load = [0usize; FAER_TASKS];
            let mut assign = vec![Vec::new(); FAER_TASKS];
            for s in sorted {
                let g = (0..FAER_TASKS)
                    .min_by_key(|&g| (load[g], g))
                    .expect("tasks");
                load[g] += weight[s as usize];
                assign[g].push(s);
            }
            let total: usize = load.iter().sum();
            let max = load.iter().copied().max().unwrap_or(0);
            (
                assign,
                max as f64 * FAER_TASKS as f64 <= 1.05 * total as f64,
            )
        };
        for _ in 0..64 {
            let (_, balanced) = deal(&candidates);
            if balanced {
                break;
            }
            let (k, &h) = candidates
                .iter()
                .enumerate()
                .max_by(|(_, &x), (_, &y)| {
                    weight[x as usize].cmp(&weight[y as usize]).then(y.cmp(&x))
                })
                .expect("an unbalanced split has candidates");
            if children[h as usize].is_empty() {
                break;
            }
            candidates.swap_remove(k);
            top.push(h);
            candidates.extend(&children[h as usize]);
        }
        let (assign, _) = deal(&candidates);
        let mut owner = vec![TOP; self.n];
        let mut groups = Vec::with_capacity(FAER_TASKS);
        for (g, roots) in assign.iter().enumerate() {
            // All the supernodes of the subtrees: mark the roots' columns, then every
            // supernode whose parent is marked (parents come after children, so walk
            // down from the top).
            let mut member = vec![false; ns];
            for &r in roots {
                member[r as usize] = true;
            }
            for s in (0..ns).rev() {
                if parent[s] != u32::MAX && member[parent[s] as usize] {
                    member[s] = true;
                }
            }
            let list: Vec<u32> = (0..ns as u32).filter(|&s| member[s as usize]).collect();
            for &s in &list {
                owner[self.begin[s as usize]..self.begin[s as usize + 1]].fill(g as u8);
            }
            groups.push(list);
        }
        top.sort_unstable();
        Schedule { groups, top, owner }
    }

    /// Length of the scratch [`Factor::solve_in_place`] needs.
    fn scratch_len(&self) -> usize {
        FAER_TASKS * (self.n + self.max_rows)
    }

    /// Solve `L L^T x = b` in place (`x`: `b` on entry); `scratch` of at least
    /// [`Factor::scratch_len`].
    fn solve_in_place(&self, x: &mut [f64], scratch: &mut [f64]) {
        let n = self.n;
        let sch = &self.schedule;
        let mut tasks: Vec<(&mut [f64], &mut [f64])> = scratch[..FAER_TASKS * (n + self.max_rows)]
            .chunks_mut(n + self.max_rows)
            .map(|c| c.split_at_mut(n))
            .collect();
        // Forward, `L y = b`: the groups on private copies (their own columns, and what
        // they subtract from the top's), then the top.
        tasks.par_iter_mut().enumerate().for_each(|(g, (y, tmp))| {
            for ((yi, &xi), &o) in y.iter_mut().zip(x.iter()).zip(&sch.owner) {
                *yi = if o == g as u8 { xi } else { 0.0 };
            }
            for &s in &sch.groups[g] {
                self.forward(s as usize, y, tmp);
            }
        });
        for (i, xi) in x.iter_mut().enumerate() {
            let o = sch.owner[i];
            if o == TOP {
                for (y, _) in &tasks {
                    *xi += y[i];
                }
            } else {
                *xi = tasks[o as usize].0[i];
            }
        }
        let (_, tmp) = &mut tasks[0];
        for &s in &sch.top {
            self.forward(s as usize, x, tmp);
        }
        // Backward, `L^T x = y`: the top, then the groups on copies.
        for &s in sch.top.iter().rev() {
            self.backward(s as usize, x, tmp);
        }
        tasks.par_iter_mut().enumerate().for_each(|(g, (y, tmp))| {
            y.copy_from_slice(x);
            for &s in sch.groups[g].iter().rev() {
                self.backward(s as usize, y, tmp);
            }
        });
        for (i, xi) in x.iter_mut().enumerate() {
            let o = sch.owner[i];
            if o != TOP {
                *xi = tasks[o as usize].0[i];
            }
        }
    }

    /// The columns of supernode `s`: the range, the rows below, and the packed values.
    fn supernode(&self, s: usize) -> (usize, usize, &[u32], &[Stored]) {
        let rows = &self.rows[self.rows_ptr[s]..self.rows_ptr[s + 1]];
        let vals = &self.values[self.val_ptr[s]..self.val_ptr[s + 1]];
        (self.begin[s], self.begin[s + 1], rows, vals)
    }

    /// Forward elimination with supernode `s`: `x_s = L_ss^{-1} x_s`, then
    /// `x_rows -= L_rs x_s`. `v` is scratch for `[x_s; x_rows]`.
    fn forward(&self, s: usize, x: &mut [f64], v: &mut [f64]) {
        let (c0, c1, rows, vals) = self.supernode(s);
        let (w, p) = (c1 - c0, rows.len());
        let v = &mut v[..w + p];
        v[..w].copy_from_slice(&x[c0..c1]);
        v[w..].fill(0.0);
        // Column j is `vals[col(j)..]`, from its diagonal down (`w + p - j` entries).
        let col = |j: usize| j * (w + p) - j * j.saturating_sub(1) / 2;
        let mut j = 0;
        while j < w {
            let b = (w - j).min(BLOCK);
            // The b x b diagonal block, then all the rows below it at once.
            for k in 0..b {
                let c = &vals[col(j + k)..];
                let xk = v[j + k] / f64::from(c[0]);
                v[j + k] = xk;
                for m in k + 1..b {
                    v[j + m] -= f64::from(c[m - k]) * xk;
                }
            }
            let len = w + p - j - b;
            if b == BLOCK {
                let c: [&[Stored]; BLOCK] =
                    std::array::from_fn(|k| &vals[col(j + k) + BLOCK - k..][..len]);
                let xb: [f64; BLOCK] = std::array::from_fn(|k| v[j + k]);
                axpy_block(&mut v[j + b..], c, xb);
            } else {
                for k in 0..b {
                    let c = &vals[col(j + k) + b - k..][..len];
                    let xk = v[j + k];
                    for (vi, &l) in v[j + b..].iter_mut().zip(c) {
                        *vi -= f64::from(l) * xk;
                    }
                }
            }
            j += b;
        }
        x[c0..c1].copy_from_slice(&v[..w]);
        for (&r, &t) in rows.iter().zip(&v[w..]) {
            x[r as usize] += t;
        }
    }

    /// Backward substitution with supernode `s`: `x_s -= L_rs^T x_rows`, then
    /// `x_s = L_ss^{-T} x_s`. `v` is scratch for `[x_s; x_rows]`.
    fn backward(&self, s: usize, x: &mut [f64], v: &mut [f64]) {
        let (c0, c1, rows, vals) = self.supernode(s);
        let (w, p) = (c1 - c0, rows.len());
        let v = &mut v[..w + p];
        v[..w].copy_from_slice(&x[c0..c1]);
        for (t, &r) in v[w..].iter_mut().zip(rows) {
            *t = x[r as usize];
        }
        let col = |j: usize| j * (w + p) - j * j.saturating_sub(1) / 2;
        // The same blocks as the forward pass, last first.
        let mut j = w / BLOCK * BLOCK;
        if j == w && w > 0 {
            j -= BLOCK;
        }
        loop {
            let b = (w - j).min(BLOCK);
            // All the rows below the block at once, then its b x b diagonal block.
            let len = w + p - j - b;
            let mut d = [0.0; BLOCK];
            if b == BLOCK {
                let c: [&[Stored]; BLOCK] =
                    std::array::from_fn(|k| &vals[col(j + k) + BLOCK - k..][..len]);
                d = dot_block(&v[j + b..], c);
            } else {
                for (k, dk) in d.iter_mut().enumerate().take(b) {
                    *dk = dot(&vals[col(j + k) + b - k..][..len], &v[j + b..]);
                }
            }
            for k in (0..b).rev() {
                let c = &vals[col(j + k)..];
                let mut t = v[j + k] - d[k];
                for m in k + 1..b {
                    t -= f64::from(c[m - k]) * v[j + m];
                }
                v[j + k] = t / f64::from(c[0]);
            }
            if j == 0 {
                break;
            }
            j -= BLOCK;
        }
        x[c0..c1].copy_from_slice(&v[..w]);
    }
}

/// Columns processed together by the solves: the rows below a block of columns are
/// swept once for all of them. Measured (paper model, one thread, forward + backward):
/// one column at a time 35 ms, 4: 30 ms, 8: 25 ms, 16: 25 ms.
const BLOCK: usize = 8;

/// `v -= sum_k c_k x_k` over a block of columns (vectorised along `v`).
#[inline]
fn axpy_block(v: &mut [f64], c: [&[Stored]; BLOCK], x: [f64; BLOCK]) {
    let n = v.len();
    let c: [&[Stored]; BLOCK] = std::array::from_fn(|k| &c[k][..n]);
    for (i, vi) in v.iter_mut().enumerate() {
        let mut t = 0.0;
        for k in 0..BLOCK {
            t += f64::from(c[k][i]) * x[k];
        }
        *vi -= t;
    }
}

/// `[c_k . v]` for a block of columns, each in two interleaved partial sums (the zip
/// over all the columns is what the compiler vectorises along `v`).
#[inline]
fn dot_block(v: &[f64], c: [&[Stored]; BLOCK]) -> [f64; BLOCK] {
    let n = v.len();
    let n2 = n / 2 * 2;
    let [c0, c1, c2, c3, c4, c5, c6, c7] = c.map(|c| &c[..n2]);
    let mut acc = [[0.0f64; 2]; BLOCK];
    for ((((((((vv, a0), a1), a2), a3), a4), a5), a6), a7) in v[..n2]
        .chunks_exact(2)
        .zip(c0.chunks_exact(2))
        .zip(c1.chunks_exact(2))
        .zip(c2.chunks_exact(2))
        .zip(c3.chunks_exact(2))
        .zip(c4.chunks_exact(2))
        .zip(c5.chunks_exact(2))
        .zip(c6.chunks_exact(2))
        .zip(c7.chunks_exact(2))
    {
        for l in 0..2 {
            acc[0][l] += f64::from(a0[l]) * vv[l];
            acc[1][l] += f64::from(a1[l]) * vv[l];
            acc[2][l] += f64::from(a2[l]) * vv[l];
            acc[3][l] += f64::from(a3[l]) * vv[l];
            acc[4][l] += f64::from(a4[l]) * vv[l];
            acc[5][l] += f64::from(a5[l]) * vv[l];
            acc[6][l] += f64::from(a6[l]) * vv[l];
            acc[7][l] += f64::from(a7[l]) * vv[l];
        }
    }
    std::array::from_fn(|k| {
        let mut s = acc[k][0] + acc[k][1];
        for i in n2..n {
            s += f64::from(c[k][i]) * v[i];
        }
        s
    })
}

/// `a . b`, in four interleaved partial sums.
#[inline]
fn dot(a: &[Stored], b: &[f64]) -> f64 {
    let n = a.len();
    let n4 = n / 4 * 4;
    let mut acc = [0.0f64; 4];
    for (x, y) in a[..n4].chunks_exact(4).zip(b[..n4].chunks_exact(4)) {
        for l in 0..4 {
            acc[l] += f64::from(x[l]) * y[l];
        }
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for i in n4..n {
        s += f64::from(a[i]) * b[i];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mech::operator::is_partly_open;
    use crate::mech::Mechanics;
    use crate::testing::{mech_input, model_of, small_borehole};
    use faer::linalg::solvers::Solve;

    /// The small borehole model with the joints within 0.15 m of the well axis open (so
    /// that vertices split and residual springs join coarse nodes), its mechanics and
    /// the active flags.
    fn setup() -> (BlockModel, Mechanics, Vec<bool>) {
        let model = model_of(&small_borehole()).expect("model");
        let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
        let input = mech_input(100.0, stress0, 20e6);
        let open: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.centroid[0].hypot(j.centroid[1]) < 0.15)
            .collect();
        assert!(open.iter().any(|&o| o) && !open.iter().all(|&o| o));
        let mech = Mechanics::new(&model, &input, &open).expect("mechanics");
        (model, mech, open.iter().map(|&o| !o).collect())
    }

    /// `y = A x` from the lower triangle.
    fn sym_mul(a: &Csc, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        for j in 0..x.len() {
            for k in a.col_ptr[j]..a.col_ptr[j + 1] {
                let i = a.row_idx[k];
                y[i] += a.values[k] * x[j];
                if i != j {
                    y[j] += a.values[k] * x[i];
                }
            }
        }
        y
    }

    fn max_abs(x: &[f64]) -> f64 {
        x.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// `A_c v = P^T A P v` (to 1e-9) with open joints, partly open ones (the operator's
    /// weight on their open sub-contacts) and springs to the ground.
    #[test]
    fn coarse_matrix_is_the_galerkin_product() {
        let (model, mut mech, active) = setup();
        // Springs to the ground (as the casing's) on a few nodes: symmetric 3 x 3.
        let ground = [3usize, 41, 400, 401, 2001]
            .iter()
            .map(|&n| {
                let m: [f64; 9] = std::array::from_fn(|i| {
                    let (a, b) = (i / 3, i % 3);
                    1e9 * (1.0 + (a + b) as f64 + if a == b { 5.0 } else { 0.0 })
                });
                (n as u32, m)
            })
            .collect();
        mech.op.set_ground(ground);
        // Partly open joints around the open ones: one or two open sub-contacts, whose
        // residual springs (the operator's weight on them) must join the groups they
        // separate.
        for (j, jt) in model.joints.iter().enumerate() {
            let r = jt.centroid[0].hypot(jt.centroid[1]);
            if active[j] && (0.15..0.25).contains(&r) {
                mech.op.contact_open[j] = [1, 2, 4, 3, 6][j % 5];
            }
        }
        let op = mech.operator();
        let tie = ties(&active, &op.contact_open);
        assert!(
            tie.iter().any(|&t| is_partly_open(t)),
            "no partly open joint"
        );
        let node_coarse = Coarse::grouping(&model, &tie);
        let knots = model
            .node_knot
            .iter()
            .map(|k| k.0 as usize + 1)
            .max()
            .unwrap();
        let count = node_coarse.iter().map(|&c| c as usize + 1).max().unwrap();
        assert!(count > knots, "the open joints split vertices");
        let (free_index, nfree, a) = Coarse::assemble(&model, op, &op.joint_k, &tie, &node_coarse);
        let v: Vec<f64> = (0..nfree).map(|i| (0.7 * i as f64).sin()).collect();
        let y = sym_mul(&a, &v);
        // P^T A P v.
        let dof = |d: usize| free_index[3 * node_coarse[d / 3] as usize + d % 3];
        let u: Vec<f64> = (0..op.len())
            .map(|d| {
                if dof(d) == u32::MAX {
                    0.0
                } else {
                    v[dof(d) as usize]
                }
            })
            .collect();
        let mut au = vec![0.0; op.len()];
        op.apply(&u, &mut au);
        let mut y_ref = vec![0.0; nfree];
        for (d, &f) in au.iter().enumerate() {
            if dof(d) != u32::MAX {
                y_ref[dof(d) as usize] += f;
            }
        }
        let diff: Vec<f64> = y.iter().zip(&y_ref).map(|(a, b)| a - b).collect();
        assert!(
            max_abs(&diff) <= 1e-9 * max_abs(&y_ref),
            "{} vs {}",
            max_abs(&diff),
            max_abs(&y_ref)
        );
    }

    /// Against faer's own double-precision factorisation (AMD ordering) of the same
    /// matrix, in the energy norm (what matters for a preconditioner). With the joints
    /// around the well open, blocks held only by residual springs make `A_c` so
    /// ill-conditioned that even the double-precision residual is 6e-9 of `b`; the
    /// single-precision entries then leave an energy-norm error of 4e-5.
    #[test]
    fn solve_matches_a_double_precision_factorisation() {
        let (model, mech, active) = setup();
        let op = mech.operator();
        let coarse = Coarse::new(&model, op, &active).expect("factor");
        let (_, n, a) =
            Coarse::assemble(&model, op, &op.joint_k, &coarse.ties, &coarse.node_coarse);
        assert_eq!(n, coarse.unknowns());
        let b: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin()).collect();
        let mut x = b.clone();
        let mut scratch = vec![0.0; coarse.factor.scratch_len()];
        coarse.factor.solve_in_place(&mut x, &mut scratch);
        let sym = faer::sparse::SymbolicSparseColMat::new_checked(
            n,
            n,
            a.col_ptr.clone(),
            None,
            a.row_idx.clone(),
        );
        let llt = faer::sparse::SparseColMat::new(sym, a.values.clone())
            .sp_cholesky(Side::Lower)
            .expect("positive definite");
        let mut x_ref = b.clone();
        llt.solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut x_ref, n, 1));
        let e: Vec<f64> = x.iter().zip(&x_ref).map(|(x, r)| x - r).collect();
        let energy = |v: &[f64]| {
            let av = sym_mul(&a, v);
            v.iter().zip(&av).map(|(v, av)| v * av).sum::<f64>().sqrt()
        };
        let ratio = energy(&e) / energy(&x_ref);
        assert!(ratio < 1e-3, "energy-norm error {ratio:.3e}");
    }

    #[test]
    fn solve_is_independent_of_the_thread_count() {
        let (model, mech, active) = setup();
        let op = mech.operator();
        let r: Vec<f64> = (0..op.len()).map(|d| (0.37 * d as f64).sin()).collect();
        let run = |threads: usize| {
            crate::testing::with_threads(threads, || {
                let coarse = Coarse::new(&model, op, &active).expect("factor");
                let mut z = vec![0.0; op.len()];
                coarse.add_correction(&r, &mut z, &mut Vec::new());
                z.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            })
        };
        assert!(run(1) == run(2), "1 and 2 threads differ");
    }

    #[test]
    fn nested_dissection_orders_every_node_once() {
        let (model, mech, active) = setup();
        let tie = ties(&active, &mech.operator().contact_open);
        let node_coarse = Coarse::grouping(&model, &tie);
        let count = node_coarse.iter().map(|&c| c as usize + 1).max().unwrap();
        let mut pos = vec![[0.0; 3]; count];
        for (n, &c) in node_coarse.iter().enumerate() {
            pos[c as usize] = model.node_positions[n];
        }
        let (ptr, adj) = Coarse::graph(&model, &node_coarse, count, &tie);
        // Every third node, as if the others were fixed.
        let nodes: Vec<u32> = (0..count as u32).filter(|c| c % 3 != 1).collect();
        let mut order = nested_dissection(&nodes, &pos, &ptr, &adj);
        assert_eq!(order, nested_dissection(&nodes, &pos, &ptr, &adj));
        order.sort_unstable();
        assert_eq!(order, nodes);
    }
}
