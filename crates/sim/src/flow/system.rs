//! The linear system of a flow step: the unknown of every knot, the fixed sparsity
//! pattern of the lower triangle of `S + dt K` with the value slot of every element's
//! entries, the symbolic Cholesky factorisation built once from that pattern, and the
//! numeric factorisation and solve of each step (faer).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::network::FlowNetwork;
use super::FlowError;

/// No unknown (a drained knot) or no value slot (an entry of a drained knot).
pub(super) const NONE: u32 = u32::MAX;

/// The unknowns, the pattern and the factorisation of the flow system (see
/// [`super::FlowSolver`]'s docs for the unknowns and the equations).
pub(super) struct FlowSystem {
    /// Unknown of every knot (`NONE` for drained knots); unknown 0 is the well with
    /// the open-hole knots.
    pub(super) unknown: Vec<u32>,
    /// Number of unknowns.
    pub(super) n: usize,
    /// Column offsets of the lower triangle (compressed sparse columns).
    pub(super) col_ptr: Vec<usize>,
    /// Row of every stored entry, sorted within each column.
    pub(super) row_idx: Vec<usize>,
    /// Value slot of the diagonal of every unknown.
    pub(super) diag_slot: Vec<usize>,
    /// Value slots of each element's `[00, 11, 22, 01, 02, 12]` entries (`NONE` where a
    /// knot is drained); an off-diagonal pair inside one unknown points at its diagonal.
    pub(super) slots: Vec<[u32; 6]>,
    /// The matrix's stored values, in the pattern's order.
    pub(super) values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    mem: MemBuffer,
}

impl FlowSystem {
    /// Number the knots of `net` (the bits of `drained_mask` are the drained outer sides,
    /// in [`super::OUTER_SIDES`] order), build the pattern and factor it symbolically. A
    /// knot both on the open hole and on a drained side is an error.
    pub(super) fn new(net: &FlowNetwork, drained_mask: u8) -> Result<FlowSystem, FlowError> {
        let nk = net.knot_count();
        let mut unknown = vec![NONE; nk];
        let mut n = 1usize;
        for (k, uk) in unknown.iter_mut().enumerate() {
            let drained = net.outer_sides[k] & drained_mask != 0;
            if net.well_knot[k] {
                if drained {
                    return Err(FlowError::Network(format!(
                        "knot {} at {:?} m is on the open hole and on a drained side: the well would be tied to the boundary (make that side no-flow or shorten the open hole)",
                        net.knot_model[k].0, net.knot_positions[k]
                    )));
                }
                *uk = 0;
            } else if !drained {
                *uk = n as u32;
                n += 1;
            }
        }
        // Pattern: lower triangle (row >= col), per column sorted.
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(n + 6 * net.element_count());
        pairs.extend((0..n as u32).map(|u| (u, u)));
        for t in &net.elements {
            let u = t.map(|k| unknown[k as usize]);
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                if u[a] != NONE && u[b] != NONE && u[a] != u[b] {
                    pairs.push((u[a].min(u[b]), u[a].max(u[b])));
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        let row_idx: Vec<usize> = pairs.iter().map(|&(_, r)| r as usize).collect();
        for &(c, _) in &pairs {
            col_ptr[c as usize + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let slot = |r: u32, c: u32| -> u32 {
            let (r, c) = (r.max(c) as usize, r.min(c) as usize);
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            (col_ptr[c] + rows.binary_search(&r).expect("entry in the pattern")) as u32
        };
        let diag_slot: Vec<usize> = (0..n as u32).map(|u| slot(u, u) as usize).collect();
        let slots: Vec<[u32; 6]> = net
            .elements
            .iter()
            .map(|t| {
                let u = t.map(|k| unknown[k as usize]);
                let s = |a: usize, b: usize| {
                    if u[a] == NONE || u[b] == NONE {
                        NONE
                    } else {
                        slot(u[a], u[b])
                    }
                };
                [s(0, 0), s(1, 1), s(2, 2), s(0, 1), s(0, 2), s(1, 2)]
            })
            .collect();
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic =
            factorize_symbolic_cholesky(sym, Side::Lower, Default::default(), Default::default())
                .map_err(|e| FlowError::Factorization(format!("symbolic: {e:?}")))?;
        let req = StackReq::or(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        );
        let mem = MemBuffer::new(req);
        let l_values = vec![0.0; symbolic.len_val()];
        Ok(FlowSystem {
            values: vec![0.0; row_idx.len()],
            unknown,
            n,
            col_ptr,
            row_idx,
            diag_slot,
            slots,
            symbolic,
            l_values,
            mem,
        })
    }

    /// Factor the current values (numeric only, on the symbolic factorisation) and solve
    /// in place: `rhs` (one entry per unknown) becomes the solution.
    pub(super) fn factor_solve(&mut self, rhs: &mut [f64]) -> Result<(), FlowError> {
        // Factor (numeric only) and solve.
        let stack = MemStack::new(&mut self.mem);
        let a = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(
                self.n,
                self.n,
                &self.col_ptr,
                None,
                &self.row_idx,
            ),
            &self.values,
        );
        let llt: LltRef<'_, usize, f64> = self
            .symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Lower,
                Default::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .map_err(|e| FlowError::Factorization(format!("{e:?}")))?;
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, self.n, 1),
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
        Ok(())
    }
}
