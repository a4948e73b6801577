//! The coarse level of the two-level preconditioner: continuum finite elements on the
//! mesh vertices.
//!
//! The stiff joint springs act only between coincident nodes, so the displacement fields
//! that the joints do not resist are exactly the continuous ones: one displacement per
//! *coarse node*, shared by all block nodes at a vertex that are tied together by active
//! (spring-carrying) sub-contacts ([`ties`]: every one of an active joint but a partly
//! open joint's open ones; the mechanics counts a joint held frictionless as not
//! active here, since it is soft in shear). Where joints have broken open, a vertex splits into several
//! coarse nodes (one per group of blocks still tied together). The prolongation
//! `P` copies a coarse node's displacement to each of its block nodes, and the coarse
//! matrix `A_c = P^T A P` is the assembled block stiffness (the springs of active
//! sub-contacts cancel in it exactly) plus the residual springs of open sub-contacts
//! between the groups they separate. It is factored once; when opened joints split coarse
//! nodes, the groups split off are appended as border functions ([`Coarse::updated`],
//! `border.rs`) instead of refactoring, and it is refactored when the factored block
//! itself changes (a joint closed, a partly open joint's ties changed) or the border is
//! full.
//!
//! # Factorisation and solve
//!
//! 1. Ordering: geometric nested dissection of the coarse nodes (each node's free dofs
//!    kept together, separators last), and `A_c` assembled directly in that order.
//! 2. faer's supernodal Cholesky `A_c = L L^T` ([`FAER_TASKS`] tasks), in single
//!    precision (double if a pivot is lost in single, `factor.rs`).
//! 3. The factor copied into packed single-precision panels, and solved by this module
//!    in double precision, the elimination tree split into [`FAER_TASKS`] independent
//!    groups of subtrees solved in parallel, then their common ancestors.
//!
//! The code: this file (the coarse space, its ties, grouping and assembly),
//! `ordering.rs` (the nested dissection), `factor.rs` (the supernodal factor and its
//! solves), `border.rs` (the functions appended without refactoring). Measurements behind these choices: `docs/notes/2026-12-24-coarse-level.md`.

mod border;
mod factor;
mod ordering;
#[cfg(test)]
mod tests;

pub use factor::{CoarseError, FAER_TASKS};

use std::sync::Arc;

use faer::Par;

use super::operator::{contact_weight, Operator};
use crate::model::BlockModel;
use border::{Base, Border, Change};
use factor::{Csc, Factor};

pub use border::MAX_BORDER;
use ordering::nested_dissection;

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
    factor: Arc<Factor>,
    /// The functions appended since the factorisation (`border.rs`).
    border: Border,
    /// Time spent in the factorisation (assembly, ordering, factor), or in the update
    /// that made this coarse level, s.
    pub factor_seconds: f64,
}

/// What [`Coarse::updated`] found.
pub enum Update {
    /// The coarse level is that of the new ties already.
    Same,
    /// The coarse level with a border appended for the new groups.
    Updated(Box<Coarse>),
    /// It must be refactored: groups merged, the border would be too large, or a pivot
    /// of the border was not positive.
    Refactor,
}

impl std::fmt::Debug for Coarse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Coarse")
            .field("count", &self.count)
            .field("nfree", &self.nfree)
            .field("border", &self.border.unknowns())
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
            factor: Arc::new(factor),
            border: Border::default(),
            factor_seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// The coarse level of the ties `ties` without refactoring, where opened joints
    /// only split coarse nodes: the groups split off appended as border functions
    /// (`border.rs`). The operator `op` must be the current one; the caller refactors
    /// instead when a joint closed or a partly open joint's ties changed (those change
    /// the factored block).
    pub fn updated(&self, model: &BlockModel, op: &Operator, ties: &[u8]) -> Update {
        let t0 = std::time::Instant::now();
        let groups = Self::grouping(model, ties);
        let base = Base {
            node_coarse: &self.node_coarse,
            free_index: &self.free_index,
            nfree: self.nfree,
            count: self.count,
            factor: &self.factor,
        };
        let sets = match self.border.change(&base, &groups) {
            Change::None => return Update::Same,
            Change::Refactor => return Update::Refactor,
            Change::Split(sets) => sets,
        };
        match self.border.extended(model, op, &base, sets) {
            None => Update::Refactor,
            Some(border) => Update::Updated(Box::new(Coarse {
                node_coarse: self.node_coarse.clone(),
                ties: ties.to_vec(),
                count: self.count,
                free_index: self.free_index.clone(),
                nfree: self.nfree,
                factor: Arc::clone(&self.factor),
                border,
                factor_seconds: t0.elapsed().as_secs_f64(),
            })),
        }
    }

    /// Whether functions were appended since the factorisation.
    pub fn has_border(&self) -> bool {
        self.border.unknowns() > 0
    }

    /// Number of border unknowns (appended since the factorisation).
    pub fn border_unknowns(&self) -> usize {
        self.border.unknowns()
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

    /// Number of free coarse unknowns (the factored ones and the border's).
    pub fn unknowns(&self) -> usize {
        self.nfree + self.border.unknowns()
    }

    /// Number of stored entries of the Cholesky factor (each column from its diagonal
    /// down, explicit zeros of the supernodes included).
    pub fn factor_entries(&self) -> usize {
        self.factor.entries()
    }

    /// `z += P A_c^{-1} P^T r` (restrict, solve, prolong); `work` is scratch (resized
    /// as needed).
    pub fn add_correction(&self, r: &[f64], z: &mut [f64], work: &mut Vec<f64>) {
        let m = self.border.unknowns();
        work.clear();
        work.resize(self.nfree + m + self.factor.scratch_len(), 0.0);
        let (x, rest) = work.split_at_mut(self.nfree);
        let (g, scratch) = rest.split_at_mut(m);
        for (n, &c) in self.node_coarse.iter().enumerate() {
            for a in 0..3 {
                let f = self.free_index[3 * c as usize + a];
                if f != u32::MAX {
                    x[f as usize] += r[3 * n + a];
                }
            }
        }
        if m == 0 {
            self.factor.solve_in_place(x, scratch);
        } else {
            self.border.restrict(r, g);
            self.factor.forward_in_place(x, scratch);
            self.border.solve_between(x, g);
            self.factor.backward_in_place(x, scratch);
            self.border.prolong(g, z);
        }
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
