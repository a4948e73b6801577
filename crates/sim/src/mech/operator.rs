//! The linear stiffness operator of the block assembly, applied matrix-free.
//!
//! Unknowns are the node displacements, 3 per node, node `n` at `3n..3n+3` (so block `b`
//! owns the contiguous range `12b..12b+12`). The operator is
//! `A = sum_blocks K_b + sum_subcontacts S_c`, with `K_b = V B^T D B` the block's constant
//! strain stiffness and `S_c` the sub-contact spring `(A_joint/3) (kn n n^T + ks (I - n n^T))`
//! acting on the relative displacement of its two nodes, plus `G`, 3 x 3 springs from single
//! nodes to the ground (the casing's support of the cased wall;
//! none until the casing is cemented). Fixed
//! degrees of freedom are projected out: `apply` reads them as zero and writes zero there.

use rayon::prelude::*;

use crate::model::BlockModel;

use super::element::{internal_force, shape_gradients, strain, Elastic};

/// Sentinel for "no joint" in the block-to-joint table.
const NONE: u32 = u32::MAX;

/// The stiffness operator and the data its hot loop walks (arrays, not structs).
pub struct Operator {
    /// Block stiffness matrices, row-major 12 x 12, N/m (for the diagonal blocks, the
    /// coarse assembly and the explicit solver's bounds; `apply` uses `elements`).
    pub block_k: Vec<[f64; 144]>,
    /// Every block's shape-function gradients (1/m, 4 x 3) and volume (m3): `apply`
    /// computes `K_b u_b = V B^T D B u_b` from them (104 bytes a block read instead of the
    /// 1,152 of `block_k`: the product is bound by memory traffic).
    elements: Vec<[f64; 13]>,
    /// The blocks' material.
    elastic: Elastic,
    /// Per joint, the 3 x 3 spring matrix of each of its sub-contacts (row-major, N/m, the
    /// joint area's third included); zero for an inactive (open) joint.
    pub joint_k: Vec<[f64; 9]>,
    /// For every block, its joints and its side in each (0 or 1); `NONE` pads.
    pub(crate) block_joints: Vec<[(u32, u8); 4]>,
    /// For every joint, the node pairs of its three sub-contacts.
    pub(crate) contacts: Vec<[[u32; 2]; 3]>,
    /// For every joint, which of its sub-contacts are open on their own (bit `c` for
    /// sub-contact `c`) while the joint carries its springs: an open sub-contact's spring
    /// is [`OPEN_STIFFNESS`] times `joint_k` (a broken joint partly open,
    /// `Mechanics`'s `contact_open`). 0 for an intact joint and for a joint open as a
    /// whole (whose `joint_k` is already the residual spring).
    pub(crate) contact_open: Vec<u8>,
    /// `true` for a free degree of freedom, `false` for a fixed one.
    pub(crate) free: Vec<bool>,
    /// The fixed degrees of freedom, ascending (where `free` is false).
    fixed: Vec<u32>,
    /// Springs to the ground, `(node, 3 x 3 row-major, N/m)`, sorted by node, at most one
    /// per node: the casing's support of the cased wall (`Mechanics::cement_casing`).
    pub(crate) ground: Vec<(u32, [f64; 9])>,
    /// For every block, the range of its nodes' entries in `ground` (CSR offsets,
    /// `blocks + 1` long).
    block_ground: Vec<u32>,
}

impl Operator {
    /// The operator of `model` with blocks of material `elastic` (stiffness `block_k`,
    /// from `element::stiffness`), joint springs `joint_k` and the free-dof mask `free`
    /// (length `3 * nodes`).
    pub fn new(
        model: &BlockModel,
        elastic: Elastic,
        block_k: Vec<[f64; 144]>,
        joint_k: Vec<[f64; 9]>,
        free: Vec<bool>,
    ) -> Operator {
        let elements = model
            .blocks
            .iter()
            .map(|b| {
                let (g, v) = shape_gradients(&b.nodes.map(|n| model.node_positions[n.idx()]));
                std::array::from_fn(|i| if i < 12 { g[i / 3][i % 3] } else { v })
            })
            .collect();
        let mut block_joints = vec![[(NONE, 0u8); 4]; model.blocks.len()];
        let mut fill = vec![0usize; model.blocks.len()];
        for (j, jt) in model.joints.iter().enumerate() {
            for side in 0..2 {
                let b = jt.blocks[side].idx();
                block_joints[b][fill[b]] = (j as u32, side as u8);
                fill[b] += 1;
            }
        }
        let contacts = model
            .joints
            .iter()
            .map(|j| j.contacts.map(|c| [c.nodes[0].0, c.nodes[1].0]))
            .collect();
        let block_ground = vec![0; model.blocks.len() + 1];
        Operator {
            block_k,
            elements,
            elastic,
            joint_k,
            block_joints,
            contact_open: vec![0; model.joints.len()],
            contacts,
            fixed: fixed_dofs(&free),
            free,
            ground: Vec::new(),
            block_ground,
        }
    }

    /// Replace the springs to the ground: `(node, 3 x 3 row-major, N/m)`, at most one per
    /// node, any order.
    pub fn set_ground(&mut self, mut ground: Vec<(u32, [f64; 9])>) {
        ground.sort_by_key(|g| g.0);
        let nb = self.block_k.len();
        let mut ptr = vec![0u32; nb + 1];
        for &(n, _) in &ground {
            ptr[n as usize / 4 + 1] += 1;
        }
        for b in 0..nb {
            ptr[b + 1] += ptr[b];
        }
        self.ground = ground;
        self.block_ground = ptr;
    }

    /// The springs to the ground of block `b`'s nodes.
    #[inline(always)]
    fn ground_of(&self, b: usize) -> &[(u32, [f64; 9])] {
        &self.ground[self.block_ground[b] as usize..self.block_ground[b + 1] as usize]
    }

    /// Whether degree of freedom `d` is free (not held by a support).
    pub fn is_free(&self, d: usize) -> bool {
        self.free[d]
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.free.len()
    }

    /// Whether there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.free.is_empty()
    }

    /// `y = A x` on the free degrees of freedom (fixed ones read as 0 and written as 0).
    /// Each block computes its own 12 entries, so the result does not depend on the
    /// number of threads.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        if self.fixed.iter().all(|&d| x[d as usize] == 0.0) {
            self.apply_chunks(x, y);
        } else {
            let masked: Vec<f64> = x
                .par_iter()
                .zip(self.free.par_iter())
                .map(|(v, f)| if *f { *v } else { 0.0 })
                .collect();
            self.apply_chunks(&masked, y);
        }
    }

    /// [`Operator::apply`] for an `x` zero on the fixed dofs (the kernel reads `x` as
    /// it is).
    fn apply_chunks(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(12 * APPLY_CHUNK)
            .enumerate()
            .for_each(|(c, yc)| apply_chunk(self, x, APPLY_CHUNK * c, yc));
    }

    /// The 12 x 12 diagonal block of `A` belonging to block `b` (its stiffness, its
    /// ground springs and the diagonal part of its sub-contact springs), with fixed rows and columns replaced
    /// by the identity.
    pub fn diagonal_block(&self, b: usize) -> [f64; 144] {
        let mut d = self.block_k[b];
        let base = 12 * b;
        for (n, g) in self.ground_of(b) {
            let local = 3 * *n as usize - base;
            for a in 0..3 {
                for c in 0..3 {
                    d[12 * (local + a) + local + c] += g[3 * a + c];
                }
            }
        }
        for &(j, side) in &self.block_joints[b] {
            if j == NONE {
                break;
            }
            let s = &self.joint_k[j as usize];
            let open = self.contact_open[j as usize];
            for (sc, pair) in self.contacts[j as usize].iter().enumerate() {
                let local = pair[side as usize] as usize * 3 - base;
                let w = contact_weight(open, sc);
                for a in 0..3 {
                    for c in 0..3 {
                        d[12 * (local + a) + local + c] += w * s[3 * a + c];
                    }
                }
            }
        }
        for i in 0..12 {
            if !self.free[base + i] {
                for k in 0..12 {
                    d[12 * i + k] = 0.0;
                    d[12 * k + i] = 0.0;
                }
                d[12 * i + i] = 1.0;
            }
        }
        d
    }
}

crate::wide_kernel! {
    /// `y = A x` on the consecutive blocks from `first` (`y` their entries), for an `x`
    /// that is zero on the fixed dofs: each block's own stiffness, its ground springs and
    /// its side of its sub-contacts' springs, then zero on the fixed dofs.
    fn apply_chunk(op: &Operator, x: &[f64], first: usize, y: &mut [f64]) {
        for (q, yb) in y.chunks_exact_mut(12).enumerate() {
            let b = first + q;
            let e = &op.elements[b];
            let base = 12 * b;
            let xb: [f64; 12] = x[base..base + 12].try_into().expect("12 entries");
            let g: [[f64; 3]; 4] = std::array::from_fn(|i| [e[3 * i], e[3 * i + 1], e[3 * i + 2]]);
            let mut f = internal_force(&g, e[12], &op.elastic.stress(&strain(&g, &xb)));
            for (n, g) in op.ground_of(b) {
                let local = 3 * *n as usize - base;
                for a in 0..3 {
                    f[local + a] += (0..3).map(|c| g[3 * a + c] * xb[local + c]).sum::<f64>();
                }
            }
            for &(j, side) in &op.block_joints[b] {
                if j == NONE {
                    break;
                }
                let s = &op.joint_k[j as usize];
                let open = op.contact_open[j as usize];
                for (c, pair) in op.contacts[j as usize].iter().enumerate() {
                    let local = 3 * pair[side as usize] as usize - base;
                    let other = 3 * pair[1 - side as usize] as usize;
                    let xo: &[f64; 3] = x[other..other + 3].try_into().expect("3 entries");
                    let d = [0, 1, 2].map(|a| xb[local + a] - xo[a]);
                    let w = contact_weight(open, c);
                    for a in 0..3 {
                        f[local + a] +=
                            w * (s[3 * a] * d[0] + s[3 * a + 1] * d[1] + s[3 * a + 2] * d[2]);
                    }
                }
            }
            let free = &op.free[base..base + 12];
            for i in 0..12 {
                yb[i] = if free[i] { f[i] } else { 0.0 };
            }
        }
    }
}

/// The fixed degrees of freedom of the mask `free`, ascending.
fn fixed_dofs(free: &[bool]) -> Vec<u32> {
    (0..free.len() as u32)
        .filter(|&d| !free[d as usize])
        .collect()
}

/// Blocks of one task of [`Operator::apply`].
const APPLY_CHUNK: usize = 64;

/// Fraction of its springs that an open joint keeps. An open joint carries no contact
/// traction; this residual stiffness (1e-8 of a 1e13 Pa/m joint: 100 Pa per mm of opening;
/// it changes the Sneddon crack volume by under 0.1 %) only keeps a block whose joints
/// have all opened from being a mechanism in the quasi-static solve.
pub const OPEN_STIFFNESS: f64 = 1e-8;

/// Whether sub-contact `c` (0..3) is open in the open mask `open` (bit `c`; the
/// operator's and `Mechanics`'s `contact_open`).
#[inline(always)]
pub fn contact_is_open(open: u8, c: usize) -> bool {
    open >> c & 1 == 1
}

/// Whether the open mask `open` (as [`contact_is_open`]'s) is partial: some but not all
/// three sub-contacts open (a partly open joint; `fracture`'s module docs).
pub fn is_partly_open(open: u8) -> bool {
    open != 0 && open != 7
}

/// A traction given in a joint's frame `f` (`normal` along `n`, `shear` along `s`, `t`;
/// Pa) in the global frame.
pub fn from_frame(f: &crate::model::Frame, normal: f64, shear: [f64; 2]) -> [f64; 3] {
    [0, 1, 2].map(|a| normal * f.n[a] + shear[0] * f.s[a] + shear[1] * f.t[a])
}

/// The factor on a joint's spring at its sub-contact `c` given its open mask
/// ([`Operator`]'s `contact_open`): [`OPEN_STIFFNESS`] where the bit is set, else 1
/// (exactly, so a joint with no open sub-contact gives the same bits as before).
#[inline(always)]
pub fn contact_weight(open: u8, c: usize) -> f64 {
    if contact_is_open(open, c) {
        OPEN_STIFFNESS
    } else {
        1.0
    }
}

/// The sub-contact spring matrix of a joint: [`spring_matrix`] when it is active (intact
/// or closed), [`OPEN_STIFFNESS`] times it when open.
pub fn joint_spring(n: [f64; 3], area: f64, kn: f64, ks: f64, active: bool) -> [f64; 9] {
    let s = spring_matrix(n, area, kn, ks);
    if active {
        s
    } else {
        s.map(|x| x * OPEN_STIFFNESS)
    }
}

/// Sub-contact spring matrix `(area/3) (kn n n^T + ks (I - n n^T))`, row-major, N/m.
pub fn spring_matrix(n: [f64; 3], area: f64, kn: f64, ks: f64) -> [f64; 9] {
    let w = area / 3.0;
    let mut s = [0.0; 9];
    for a in 0..3 {
        for c in 0..3 {
            let nn = n[a] * n[c];
            let id = if a == c { 1.0 } else { 0.0 };
            s[3 * a + c] = w * (kn * nn + ks * (id - nn));
        }
    }
    s
}

/// Cholesky factor of a symmetric positive definite 12 x 12 matrix (row-major, lower
/// triangle used), in place; `None` if it is not positive definite.
pub fn cholesky12(a: &mut [f64; 144]) -> Option<()> {
    for j in 0..12 {
        let mut d = a[12 * j + j];
        for k in 0..j {
            d -= a[12 * j + k] * a[12 * j + k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[12 * j + j] = d;
        for i in j + 1..12 {
            let mut s = a[12 * i + j];
            for k in 0..j {
                s -= a[12 * i + k] * a[12 * j + k];
            }
            a[12 * i + j] = s / d;
        }
    }
    Some(())
}

/// A 12 x 12 Cholesky factor stored compactly: the lower triangle by rows
/// (`L[i][k]` at `i (i + 1) / 2 + k`), in single precision, with the reciprocal
/// `1 / L[i][i]` in place of each diagonal entry (the solve multiplies: a division's
/// latency on the substitutions' dependency chain made them three times slower). The
/// block-Jacobi smoother reads one per block per application; 312 bytes against the
/// 1,152 of the full double matrix (the smoothing is bound by memory traffic). Solving
/// with the rounded factor in double precision applies the inverse of `L~ L~^T` (`L~`
/// the rounded entries, with `1 / r_i` on the diagonal), symmetric positive definite,
/// so the preconditioner stays a fixed SPD operator.
pub type Packed12 = [f32; 78];

/// Number of blocks whose packed solves [`cholesky12_solve_lanes`] interleaves: their
/// substitutions are independent dependency chains, which the processor overlaps.
pub const LANES: usize = 4;

/// The lower triangle of a factor from [`cholesky12`], packed ([`Packed12`]).
pub fn pack12(l: &[f64; 144]) -> Packed12 {
    let mut p = [0.0f32; 78];
    for i in 0..12 {
        for k in 0..i {
            p[i * (i + 1) / 2 + k] = l[12 * i + k] as f32;
        }
        p[i * (i + 1) / 2 + i] = (1.0 / l[12 * i + i]) as f32;
    }
    p
}

/// Solve `L L^T x = b` in place, in double precision, for [`LANES`] blocks at once with
/// their packed factors ([`pack12`]): `x[i][q]` is entry `i` of block `q`'s right-hand
/// side, solved with factor `l[q]`. Each lane gets the same operations in the same order
/// as the others, so a block's result does not depend on its neighbours in the call.
#[inline(always)]
pub fn cholesky12_solve_lanes(l: &[&Packed12; LANES], x: &mut [[f64; LANES]; 12]) {
    for i in 0..12 {
        let row = i * (i + 1) / 2;
        let mut s = x[i];
        for k in 0..i {
            let xk = x[k];
            for (q, sq) in s.iter_mut().enumerate() {
                *sq -= f64::from(l[q][row + k]) * xk[q];
            }
        }
        for (q, sq) in s.iter_mut().enumerate() {
            *sq *= f64::from(l[q][row + i]);
        }
        x[i] = s;
    }
    for i in (0..12).rev() {
        let mut s = x[i];
        for (k, &xk) in x.iter().enumerate().skip(i + 1) {
            let at = k * (k + 1) / 2 + i;
            for (q, sq) in s.iter_mut().enumerate() {
                *sq -= f64::from(l[q][at]) * xk[q];
            }
        }
        let at = i * (i + 1) / 2 + i;
        for (q, sq) in s.iter_mut().enumerate() {
            *sq *= f64::from(l[q][at]);
        }
        x[i] = s;
    }
}

/// Dot product summed in fixed chunks, so that the result is the same for any number
/// of threads.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    const CHUNK: usize = 8192;
    let parts: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum())
        .collect();
    parts.iter().sum()
}

#[cfg(test)]
mod tests {
    use crate::mech::coarse::Coarse;
    use crate::mech::pcg::Preconditioner;
    use crate::mech::Mechanics;
    use crate::testing::{mech_input, model_of, small_borehole};

    /// The matrix-free block product equals the stored 12 x 12 stiffness times the
    /// block's displacements, for every block (the joint springs taken out).
    #[test]
    fn block_product_matches_the_stored_stiffness() {
        let model = model_of(&small_borehole()).expect("model");
        let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
        let mut mech = Mechanics::new(
            &model,
            &mech_input(100.0, stress0, 20e6),
            &vec![false; model.joints.len()],
        )
        .expect("mechanics");
        let op = &mut mech.op;
        op.joint_k.iter_mut().for_each(|k| *k = [0.0; 9]);
        op.free.iter_mut().for_each(|f| *f = true);
        op.fixed.clear();
        let x: Vec<f64> = (0..op.len()).map(|i| (0.37 * i as f64).sin()).collect();
        let mut y = vec![0.0; op.len()];
        op.apply(&x, &mut y);
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (b, k) in op.block_k.iter().enumerate() {
            for i in 0..12 {
                let dense: f64 = (0..12).map(|j| k[12 * i + j] * x[12 * b + j]).sum();
                worst = worst.max((dense - y[12 * b + i]).abs());
                scale = scale.max(dense.abs());
            }
        }
        assert!(worst <= 1e-12 * scale, "{worst:e} against {scale:e}");
    }

    /// The kernels compiled for the wider vectors (`crate::simd`) give the same bits as
    /// the baseline ones: the operator, the preconditioner (block Jacobi and the coarse
    /// solve), on a field that is not zero on the fixed dofs.
    #[test]
    fn the_wide_kernels_give_the_baseline_bits() {
        let model = model_of(&small_borehole()).expect("model");
        let stress0 = [[-40e6, 1e6, 0.0], [1e6, -30e6, 0.0], [0.0, 0.0, -50e6]];
        let open: Vec<bool> = (0..model.joints.len()).map(|j| j % 7 == 0).collect();
        let mech =
            Mechanics::new(&model, &mech_input(100.0, stress0, 20e6), &open).expect("mechanics");
        let op = mech.operator();
        let active: Vec<bool> = open.iter().map(|o| !o).collect();
        let coarse = Coarse::new(&model, op, &active).expect("coarse level");
        let pre = Preconditioner::new(op, coarse).expect("block Jacobi");
        let x: Vec<f64> = (0..op.len()).map(|i| (0.37 * i as f64).sin()).collect();
        let run = |wide: bool| {
            crate::simd::set_wide(wide);
            let mut y = vec![0.0; op.len()];
            op.apply(&x, &mut y);
            let mut z = vec![0.0; op.len()];
            pre.apply(op, &x, &mut z, &mut Default::default());
            crate::simd::set_wide(true);
            (y, z)
        };
        let (y0, z0) = run(false);
        let (y1, z1) = run(true);
        assert!(y0.iter().any(|v| *v != 0.0) && z0.iter().any(|v| *v != 0.0));
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
        assert!(same(&y0, &y1), "the operator's bits differ");
        assert!(same(&z0, &z1), "the preconditioner's bits differ");
    }
}
