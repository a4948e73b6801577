//! The coarse level's border: coarse functions appended after the factored ones when
//! opened joints split coarse nodes, so that a pass that breaks a few joints updates the
//! coarse level in a fraction of a refactorisation.
//!
//! # The coarse space with a border
//!
//! Every coarse function is the indicator of a set of block nodes (one per displacement
//! component): the *base* functions are the coarse nodes of the factored grouping; a
//! *border* function is a group of block nodes that opened joints have split off a set
//! that already has a function (its *parent*, a base coarse node or an earlier border
//! set). The sets nest, so the functions span exactly the indicators of the current
//! groups: the space the refactored coarse level would have.
//!
//! # Why the factor stays valid
//!
//! The base block `A_oo = P_o^T A P_o` is the factored matrix: the joints that opened
//! since the factorisation were tied, so their nodes are in one base set, where a
//! spring between them cancels whatever its stiffness. (A joint that closes, or a partly
//! open joint whose ties change, changes `A_oo`: the coarse level is then refactored.)
//!
//! # The bordered factor
//!
//! With `B = P_o^T A P_e` (base against border) and `C = P_e^T A P_e`, the coarse matrix
//! is `[[L L^T, B], [B^T, C]] = L_f L_f^T` with
//! `L_f = [[L, 0], [Z^T, L_S]]`, `Z = L^{-1} B`, `L_S L_S^T = C - Z^T Z`:
//! the border unknowns are eliminated last. `Z`'s columns are sparse (a forward solve
//! of a column that is nonzero at one vertex touches only the supernodes on its paths to
//! the roots). A border unknown is appended by one sparse forward solve and one row of
//! `L_S`; a solve is the base forward solve, `Z^T`, the two small triangular solves with
//! `L_S`, `Z`, the base backward solve. The preconditioner stays symmetric positive
//! definite: it is `(L_f L_f^T)^{-1}` as long as the pivots of `L_S` are positive (a
//! pivot that is not, relative to its diagonal, asks for a refactorisation instead).
//!
//! A coarse dof of a border set is fixed when any of its block-node dofs is, as for the
//! base.

use std::sync::Arc;

use rayon::prelude::*;

use super::super::operator::{contact_weight, Operator};
use super::factor::Factor;
use crate::model::BlockModel;

/// Most border unknowns: past it the coarse level is refactored (the border's share of
/// every coarse solve, `Z` and `L_S`, grows with it).
pub const MAX_BORDER: usize = 600;

/// Smallest pivot of `L_S` squared, relative to the diagonal of `C` it comes from,
/// accepted; below it the border unknown is (numerically) in the span of the others and
/// the coarse level is refactored.
const MIN_PIVOT: f64 = 1e-8;

/// A new border unknown's column: `L^{-1} B_e` (dense over the base unknowns) and its
/// entries of `C` (`(border unknown, value)`, ascending).
type Column = (Vec<f64>, Vec<(u32, f64)>);

/// One appended batch of border sets: their nodes, unknowns, `Z` columns and `L_S` rows.
struct Batch {
    /// Nodes of the batch's set `k`: `nodes[ptr[k]..ptr[k + 1]]`, ascending.
    ptr: Vec<usize>,
    nodes: Vec<u32>,
    /// Border unknown of each set's displacement components (`u32::MAX`: fixed).
    dofs: Vec<[u32; 3]>,
    /// First border unknown of the batch.
    first: usize,
    /// `Z`'s columns of the batch's unknowns, sparse: rows `z_rows[z_ptr[e]..z_ptr[e +
    /// 1]]` (base unknowns), values `z_vals`.
    z_ptr: Vec<usize>,
    z_rows: Vec<u32>,
    z_vals: Vec<f64>,
    /// `L_S`'s rows of the batch's unknowns, each over all the unknowns up to its own
    /// (row `first + i` at `ls[ls_ptr[i]..ls_ptr[i + 1]]`, its diagonal last).
    ls_ptr: Vec<usize>,
    ls: Vec<f64>,
}

/// The border of a coarse level (module docs). Empty after a factorisation.
#[derive(Clone, Default)]
pub(super) struct Border {
    batches: Vec<Arc<Batch>>,
    /// Number of border unknowns.
    m: usize,
    /// Innermost coarse function of every block node: its base coarse node (`< count`),
    /// or `count + k` for border set `k`. Empty while there is no border.
    atom: Vec<u32>,
    /// The function a border set was split from (`< count`: base; else `count + k`).
    parent: Vec<u32>,
    /// Border unknowns of every border set, in set order.
    set_dofs: Vec<[u32; 3]>,
}

/// What a change of the ties asks of the coarse level.
pub(super) enum Change {
    /// The groups are those of the current functions: nothing to do.
    None,
    /// New border sets (each a list of block nodes, ascending, with its parent).
    Split(Vec<(Vec<u32>, u32)>),
    /// Groups merged, or the border would be too large: refactor.
    Refactor,
}

/// What the border's arithmetic needs from its coarse level.
pub(super) struct Base<'a> {
    pub node_coarse: &'a [u32],
    pub free_index: &'a [u32],
    pub nfree: usize,
    pub count: usize,
    pub factor: &'a Factor,
}

impl Border {
    /// Number of border unknowns.
    pub(super) fn unknowns(&self) -> usize {
        self.m
    }

    /// The innermost function of block node `n` (base coarse node `node_coarse[n]` when
    /// there is no border).
    fn atom_of(&self, node_coarse: &[u32], n: usize) -> u32 {
        if self.atom.is_empty() {
            node_coarse[n]
        } else {
            self.atom[n]
        }
    }

    /// Compare the groups of block nodes `groups` (`Coarse::grouping` of the current
    /// ties) with the current functions' sets. A split of a set whose function has a
    /// fixed component asks for a refactorisation: the part that keeps the function
    /// may be free where the function is not.
    pub(super) fn change(&self, base: &Base, groups: &[u32]) -> Change {
        let node_coarse = base.node_coarse;
        let ngroups = groups.iter().map(|&g| g as usize + 1).max().unwrap_or(0);
        // The atom of every group (from its first node), and the check that a group
        // lies in one atom (else groups have merged).
        let mut group_atom = vec![u32::MAX; ngroups];
        for (n, &g) in groups.iter().enumerate() {
            let a = self.atom_of(node_coarse, n);
            let ga = &mut group_atom[g as usize];
            if *ga == u32::MAX {
                *ga = a;
            } else if *ga != a {
                return Change::Refactor;
            }
        }
        // Groups are numbered in order of their first node, so the first group seen in
        // an atom keeps it; the others split off.
        let natoms = node_coarse
            .iter()
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0)
            + self.parent.len();
        let mut keeper = vec![u32::MAX; natoms];
        let mut split: Vec<Option<usize>> = vec![None; ngroups];
        let mut sets: Vec<(Vec<u32>, u32)> = Vec::new();
        for (g, &a) in group_atom.iter().enumerate() {
            if keeper[a as usize] == u32::MAX {
                keeper[a as usize] = g as u32;
            } else {
                split[g] = Some(sets.len());
                sets.push((Vec::new(), a));
            }
        }
        if sets.is_empty() {
            return Change::None;
        }
        let count = base.count as u32;
        let partly_fixed = |p: u32| {
            if p < count {
                (0..3).any(|a| base.free_index[3 * p as usize + a] == u32::MAX)
            } else {
                self.set_dofs[(p - count) as usize].contains(&u32::MAX)
            }
        };
        if sets.iter().any(|(_, p)| partly_fixed(*p)) {
            return Change::Refactor;
        }
        for (n, &g) in groups.iter().enumerate() {
            if let Some(k) = split[g as usize] {
                sets[k].0.push(n as u32);
            }
        }
        if self.m + 3 * sets.len() > MAX_BORDER {
            return Change::Refactor;
        }
        Change::Split(sets)
    }

    /// The border with `sets` appended (each with its parent function), or `None` when a
    /// pivot is not positive (refactor instead).
    pub(super) fn extended(
        &self,
        model: &BlockModel,
        op: &Operator,
        base: &Base,
        sets: Vec<(Vec<u32>, u32)>,
    ) -> Option<Border> {
        let count = base.count as u32;
        let mut next = self.clone();
        if next.atom.is_empty() {
            next.atom = base.node_coarse.to_vec();
        }
        let first_set = next.parent.len();
        let first = next.m;
        let mut ptr = vec![0];
        let mut nodes = Vec::new();
        let mut dofs = Vec::with_capacity(sets.len());
        for (k, (set, parent)) in sets.into_iter().enumerate() {
            let id = count + (first_set + k) as u32;
            let mut d = [u32::MAX; 3];
            for (a, da) in d.iter_mut().enumerate() {
                if set.iter().all(|&n| op.free[3 * n as usize + a]) {
                    *da = next.m as u32;
                    next.m += 1;
                }
            }
            for &n in &set {
                next.atom[n as usize] = id;
            }
            next.parent.push(parent);
            next.set_dofs.push(d);
            dofs.push(d);
            nodes.extend_from_slice(&set);
            ptr.push(nodes.len());
        }
        // The new unknowns' columns: (set, component).
        let cols: Vec<(usize, usize)> = dofs
            .iter()
            .enumerate()
            .flat_map(|(k, d)| {
                (0..3)
                    .filter(move |&a| d[a] != u32::MAX)
                    .map(move |a| (k, a))
            })
            .collect();
        let index = Index::new(model.node_positions.len(), op);
        let columns: Vec<Column> = cols
            .par_iter()
            .map(|&(k, a)| {
                let set = &nodes[ptr[k]..ptr[k + 1]];
                let applied = apply_indicator(op, &index, set, a);
                let mut b = vec![0.0; base.nfree];
                let mut c = Vec::new();
                for &(d, v) in &applied {
                    let (n, comp) = (d as usize / 3, d as usize % 3);
                    let f = base.free_index[3 * base.node_coarse[n] as usize + comp];
                    if f != u32::MAX {
                        b[f as usize] += v;
                    }
                    // Every border set containing the node: its atom and the atom's
                    // ancestors among the border sets.
                    let mut at = next.atom[n];
                    while at >= count {
                        let s = (at - count) as usize;
                        let e = next.set_dofs[s][comp];
                        if e != u32::MAX {
                            c.push((e, v));
                        }
                        at = next.parent[s];
                    }
                }
                let mut scratch = vec![0.0; base.factor.max_rows()];
                base.factor.forward_sparse(&mut b, &mut scratch);
                c.sort_unstable_by_key(|&(e, _)| e);
                (b, c)
            })
            .collect();
        let mut batch = Batch {
            ptr,
            nodes,
            dofs,
            first,
            z_ptr: vec![0],
            z_rows: Vec::new(),
            z_vals: Vec::new(),
            ls_ptr: vec![0],
            ls: Vec::new(),
        };
        for (i, (z, c)) in columns.iter().enumerate() {
            let e = first + i;
            // Row e of S = C - Z^T Z over the unknowns 0..=e, then of L_S.
            let mut s = vec![0.0; e + 1];
            for &(k, v) in c {
                if (k as usize) <= e {
                    s[k as usize] += v;
                }
            }
            let diag = s[e];
            for (k, sk) in s[..e].iter_mut().enumerate() {
                *sk -= next.z_dot(Some(&batch), k, z);
            }
            s[e] -= z.iter().map(|v| v * v).sum::<f64>();
            // Forward substitution with the rows of L_S above.
            for k in 0..e {
                let row = next.ls_row(Some(&batch), k);
                let t: f64 = row[..k].iter().zip(&s[..k]).map(|(l, x)| l * x).sum();
                s[k] = (s[k] - t) / row[k];
            }
            let pivot = s[e] - s[..e].iter().map(|x| x * x).sum::<f64>();
            // Not positive (or NaN): refactor.
            if pivot.partial_cmp(&(MIN_PIVOT * diag.abs())) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            s[e] = pivot.sqrt();
            batch.ls.extend_from_slice(&s);
            batch.ls_ptr.push(batch.ls.len());
            for (r, &v) in z.iter().enumerate() {
                if v != 0.0 {
                    batch.z_rows.push(r as u32);
                    batch.z_vals.push(v);
                }
            }
            batch.z_ptr.push(batch.z_rows.len());
        }
        next.batches.push(Arc::new(batch));
        Some(next)
    }

    /// The batch holding border unknown `e` (of the border, or of `pending`, the batch
    /// being built) and `e`'s index in it.
    fn locate<'b>(&'b self, pending: Option<&'b Batch>, e: usize) -> (&'b Batch, usize) {
        let b = match pending {
            Some(p) if e >= p.first => p,
            _ => self
                .batches
                .iter()
                .rev()
                .find(|b| b.first <= e)
                .expect("every border unknown is in a batch"),
        };
        (b, e - b.first)
    }

    /// The sparse column `e` of `Z`: its rows (base unknowns) and values.
    fn z_col<'b>(&'b self, pending: Option<&'b Batch>, e: usize) -> (&'b [u32], &'b [f64]) {
        let (b, i) = self.locate(pending, e);
        let r = b.z_ptr[i]..b.z_ptr[i + 1];
        (&b.z_rows[r.clone()], &b.z_vals[r])
    }

    /// `z_e . x` for the sparse column `e` of `Z` and a dense `x`.
    fn z_dot(&self, pending: Option<&Batch>, e: usize, x: &[f64]) -> f64 {
        let (rows, vals) = self.z_col(pending, e);
        rows.iter().zip(vals).map(|(&r, v)| v * x[r as usize]).sum()
    }

    /// Row `e` of `L_S` (its entries 0..=e).
    fn ls_row<'b>(&'b self, pending: Option<&'b Batch>, e: usize) -> &'b [f64] {
        let (b, i) = self.locate(pending, e);
        &b.ls[b.ls_ptr[i]..b.ls_ptr[i + 1]]
    }

    /// Every (block-node dof, border unknown) pair of the border's functions: `P_e`'s
    /// entries (all ones).
    fn dof_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.batches.iter().flat_map(|b| {
            b.dofs.iter().enumerate().flat_map(move |(k, d)| {
                b.nodes[b.ptr[k]..b.ptr[k + 1]].iter().flat_map(move |&n| {
                    (0..3)
                        .filter(|&a| d[a] != u32::MAX)
                        .map(move |a| (3 * n as usize + a, d[a] as usize))
                })
            })
        })
    }

    /// The border's unknowns of the residual `r`: `g_e = sum over the set's nodes of r`.
    pub(super) fn restrict(&self, r: &[f64], g: &mut [f64]) {
        for (d, e) in self.dof_pairs() {
            g[e] += r[d];
        }
    }

    /// `z += P_e y`.
    pub(super) fn prolong(&self, y: &[f64], z: &mut [f64]) {
        for (d, e) in self.dof_pairs() {
            z[d] += y[e];
        }
    }

    /// The bordered solve between the base's forward and backward eliminations: `x` is
    /// `L^{-1} f` on entry and `L^{-T}`'s right-hand side on exit; `g` holds the border's
    /// right-hand side on entry and its solution `y` on exit.
    pub(super) fn solve_between(&self, x: &mut [f64], g: &mut [f64]) {
        // g -= Z^T x, then L_S v = g.
        for e in 0..self.m {
            let t = self.z_dot(None, e, x);
            let row = self.ls_row(None, e);
            let s: f64 = row[..e].iter().zip(&g[..e]).map(|(l, v)| l * v).sum();
            g[e] = (g[e] - t - s) / row[e];
        }
        // L_S^T y = v.
        for e in (0..self.m).rev() {
            let row = self.ls_row(None, e);
            g[e] /= row[e];
            let ye = g[e];
            for (gk, l) in g[..e].iter_mut().zip(&row[..e]) {
                *gk -= l * ye;
            }
        }
        // x -= Z y.
        for (e, &ye) in g[..self.m].iter().enumerate() {
            let (rows, vals) = self.z_col(None, e);
            for (&r, v) in rows.iter().zip(vals) {
                x[r as usize] -= v * ye;
            }
        }
    }
}

/// For every block node, the sub-contacts at it (`3 j + c` for sub-contact `c` of joint
/// `j`), and the springs to the ground by node.
struct Index<'a> {
    ptr: Vec<u32>,
    contacts: Vec<u32>,
    ground: &'a [(u32, [f64; 9])],
}

impl<'a> Index<'a> {
    fn new(nodes: usize, op: &'a Operator) -> Index<'a> {
        let mut ptr = vec![0u32; nodes + 1];
        for pair in &op.contacts {
            for nn in pair {
                for &n in nn {
                    ptr[n as usize + 1] += 1;
                }
            }
        }
        for i in 0..nodes {
            ptr[i + 1] += ptr[i];
        }
        let mut fill = ptr.clone();
        let mut contacts = vec![0u32; ptr[nodes] as usize];
        for (j, pair) in op.contacts.iter().enumerate() {
            for (c, nn) in pair.iter().enumerate() {
                for &n in nn {
                    contacts[fill[n as usize] as usize] = (3 * j + c) as u32;
                    fill[n as usize] += 1;
                }
            }
        }
        Index {
            ptr,
            contacts,
            ground: &op.ground,
        }
    }
}

/// `A e` for `e` the indicator of block nodes `set` (ascending) in displacement
/// component `a`: `(dof, value)` pairs, a dof possibly repeated.
fn apply_indicator(op: &Operator, index: &Index, set: &[u32], a: usize) -> Vec<(u32, f64)> {
    let inside = |n: u32| set.binary_search(&n).is_ok();
    let mut out = Vec::new();
    for &n in set {
        let (b, i) = (n as usize / 4, n as usize % 4);
        let k = &op.block_k[b];
        for i2 in 0..4 {
            for a2 in 0..3 {
                let v = k[12 * (3 * i2 + a2) + 3 * i + a];
                if v != 0.0 {
                    out.push(((3 * (4 * b + i2) + a2) as u32, v));
                }
            }
        }
        for &jc in
            &index.contacts[index.ptr[n as usize] as usize..index.ptr[n as usize + 1] as usize]
        {
            let (j, c) = (jc as usize / 3, jc as usize % 3);
            let [p, q] = op.contacts[j][c];
            // Each spring once: from the node of the set on it (both: it cancels).
            let (ip, iq) = (inside(p), inside(q));
            if ip && iq {
                continue;
            }
            let d = if ip { 1.0 } else { -1.0 };
            let w = contact_weight(op.contact_open[j], c);
            let s = &op.joint_k[j];
            for a2 in 0..3 {
                let v = w * s[3 * a2 + a] * d;
                if v != 0.0 {
                    out.push((3 * p + a2 as u32, v));
                    out.push((3 * q + a2 as u32, -v));
                }
            }
        }
        if let Ok(g) = index.ground.binary_search_by_key(&n, |g| g.0) {
            let m = &index.ground[g].1;
            for a2 in 0..3 {
                out.push((3 * n + a2 as u32, m[3 * a2 + a]));
            }
        }
    }
    out
}
