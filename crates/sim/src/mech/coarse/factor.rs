//! The supernodal Cholesky factor of the coarse matrix, `A_c = L L^T`, and its solves.
//!
//! faer computes the factor ([`FAER_TASKS`] tasks) in single precision (in double if a
//! pivot is lost in single: a coarse matrix nearly singular in single precision); it is
//! then copied into packed single-precision panels and solved here in double precision,
//! the elimination tree split into [`FAER_TASKS`] independent groups of subtrees solved
//! in parallel, then their common ancestors. The preconditioner stays symmetric positive definite: it is
//! `(L' L'^T)^{-1}` for the rounded factor `L'`. The work is split the same whatever the
//! thread count, so the solves give the same bits on 1 or N threads.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};
use rayon::prelude::*;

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

/// The assembled coarse matrix (lower triangle, CSC, sorted rows).
pub(super) struct Csc {
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    pub(super) values: Vec<f64>,
}

/// Storage type of the factor's entries.
type Stored = f32;

/// The Cholesky factor `L` of `A_c = L L^T`, supernodal: supernode `s` is the columns
/// `begin[s]..begin[s + 1]`, a dense lower-triangular diagonal block over the rows
/// `rows[rows_ptr[s]..rows_ptr[s + 1]]` below it. Each column is stored packed from its
/// diagonal down (`values[val_ptr[s]..]`, column after column: fewer entries than faer's
/// square diagonal blocks).
///
/// The entries are stored in single precision and the solves computed in double. The
/// solve mostly streams the factor through, so halving its bytes pays, and the
/// preconditioner stays symmetric positive
/// definite: it is `(L' L'^T)^{-1}` for the rounded factor `L'`, applied in double
/// precision.
pub(super) struct Factor {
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

impl Factor {
    /// Number of stored entries (each column from its diagonal down, explicit zeros of
    /// the supernodes included).
    pub(super) fn entries(&self) -> usize {
        self.values.len()
    }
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
    pub(super) fn new(a: &Csc, n: usize) -> Result<Factor, CoarseError> {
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
        // The numeric factorisation of `values` (in the precision of its entries).
        macro_rules! numeric {
            ($t:ty, $values:expr) => {{
                let mut l = vec![<$t>::from(0u8); symbolic.len_val()];
                let mut mem = MemBuffer::new(
                    symbolic.factorize_numeric_llt_scratch::<$t>(par, Default::default()),
                );
                symbolic
                    .factorize_numeric_llt(
                        &mut l,
                        SparseColMatRef::new(sym, $values),
                        Side::Lower,
                        Default::default(),
                        par,
                        MemStack::new(&mut mem),
                        Default::default(),
                    )
                    // The factor's view borrows `l`: drop it before handing `l` back.
                    .map(|_| ())
                    .map(|()| l)
            }};
        }
        // In single precision, as the factor is kept (twice as fast as in double); in
        // double if a pivot is lost in single precision.
        let single: Vec<f32> = a.values.iter().map(|&v| v as f32).collect();
        let l: Vec<Stored> = match numeric!(f32, &single) {
            Ok(l) => l,
            Err(_) => numeric!(f64, &a.values)
                .map_err(|e| err(&e))?
                .into_iter()
                .map(|v| v as Stored)
                .collect(),
        };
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
                values.extend(panel[j * (w + p) + j..(j + 1) * (w + p)].iter().copied());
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
    pub(super) fn scratch_len(&self) -> usize {
        FAER_TASKS * (self.n + self.max_rows)
    }

    /// Solve `L L^T x = b` in place (`x`: `b` on entry); `scratch` of at least
    /// [`Factor::scratch_len`].
    pub(super) fn solve_in_place(&self, x: &mut [f64], scratch: &mut [f64]) {
        self.forward_in_place(x, scratch);
        self.backward_in_place(x, scratch);
    }

    /// The scratch of the solves, one `(copy of x, supernode scratch)` pair per task.
    fn tasks<'s>(&self, scratch: &'s mut [f64]) -> Vec<(&'s mut [f64], &'s mut [f64])> {
        let n = self.n;
        scratch[..FAER_TASKS * (n + self.max_rows)]
            .chunks_mut(n + self.max_rows)
            .map(|c| c.split_at_mut(n))
            .collect()
    }

    /// Forward elimination `L y = b` in place (`x`: `b` on entry, `y` on exit): the
    /// groups on private copies (their own columns, and what they subtract from the
    /// top's), then the top.
    pub(super) fn forward_in_place(&self, x: &mut [f64], scratch: &mut [f64]) {
        let sch = &self.schedule;
        let mut tasks = self.tasks(scratch);
        tasks.par_iter_mut().enumerate().for_each(|(g, (y, tmp))| {
            for ((yi, &xi), &o) in y.iter_mut().zip(x.iter()).zip(&sch.owner) {
                *yi = if o == g as u8 { xi } else { 0.0 };
            }
            forward_all(self, &sch.groups[g], y, tmp);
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
        forward_all(self, &sch.top, x, tmp);
    }

    /// Backward substitution `L^T x = y` in place (`x`: `y` on entry): the top, then the
    /// groups on copies.
    pub(super) fn backward_in_place(&self, x: &mut [f64], scratch: &mut [f64]) {
        let sch = &self.schedule;
        let mut tasks = self.tasks(scratch);
        let (_, tmp) = &mut tasks[0];
        backward_all(self, &sch.top, x, tmp);
        tasks.par_iter_mut().enumerate().for_each(|(g, (y, tmp))| {
            y.copy_from_slice(x);
            backward_all(self, &sch.groups[g], y, tmp);
        });
        for (i, xi) in x.iter_mut().enumerate() {
            let o = sch.owner[i];
            if o != TOP {
                *xi = tasks[o as usize].0[i];
            }
        }
    }

    /// Forward elimination `L y = b` in place for a sparse `b`, on one thread: the
    /// supernodes in elimination order, those whose columns are still all zero skipped
    /// (they change nothing). The work is that of the supernodes on the paths from
    /// `b`'s entries to the roots. `v` is scratch of at least [`Factor::max_rows`].
    pub(super) fn forward_sparse(&self, x: &mut [f64], v: &mut [f64]) {
        for s in 0..self.supernodes() {
            if x[self.begin[s]..self.begin[s + 1]]
                .iter()
                .all(|&t| t == 0.0)
            {
                continue;
            }
            self.forward(s, x, v);
        }
    }

    /// Longest column of a supernode, diagonal block included: the scratch
    /// [`Factor::forward_sparse`] needs.
    pub(super) fn max_rows(&self) -> usize {
        self.max_rows
    }

    /// The columns of supernode `s`: the range, the rows below, and the packed values.
    #[inline(always)]
    fn supernode(&self, s: usize) -> (usize, usize, &[u32], &[Stored]) {
        let rows = &self.rows[self.rows_ptr[s]..self.rows_ptr[s + 1]];
        let vals = &self.values[self.val_ptr[s]..self.val_ptr[s + 1]];
        (self.begin[s], self.begin[s + 1], rows, vals)
    }

    /// Forward elimination with supernode `s`: `x_s = L_ss^{-1} x_s`, then
    /// `x_rows -= L_rs x_s`. `v` is scratch for `[x_s; x_rows]`.
    #[inline(always)]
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
    #[inline(always)]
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

crate::wide_kernel! {
    /// Forward elimination with the supernodes `list`, in order ([`Factor::forward`]).
    fn forward_all(f: &Factor, list: &[u32], x: &mut [f64], v: &mut [f64]) {
        for &s in list {
            f.forward(s as usize, x, v);
        }
    }
}

crate::wide_kernel! {
    /// Backward substitution with the supernodes `list`, last first
    /// ([`Factor::backward`]).
    fn backward_all(f: &Factor, list: &[u32], x: &mut [f64], v: &mut [f64]) {
        for &s in list.iter().rev() {
            f.backward(s as usize, x, v);
        }
    }
}

/// Columns processed together by the solves: the rows below a block of columns are
/// swept once for all of them (8 is the fastest on the paper model; 16 is no faster).
const BLOCK: usize = 8;

/// `v -= sum_k c_k x_k` over a block of columns (vectorised along `v`).
#[inline(always)]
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
#[inline(always)]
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
#[inline(always)]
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
