//! The coarse level of the two-level preconditioner: continuum finite elements on the
//! mesh vertices.
//!
//! The stiff joint springs act only between coincident nodes, so the displacement fields
//! that the joints do not resist are exactly the continuous ones: one displacement per
//! *coarse node*, shared by all block nodes at a vertex that are tied together by active
//! (spring-carrying) sub-contacts. Where joints have broken open, a vertex splits into
//! several coarse nodes (one per group of blocks still tied together). The prolongation
//! `P` copies a coarse node's displacement to each of its block nodes, and the coarse
//! matrix `A_c = P^T A P` is the assembled block stiffness (the springs of active
//! sub-contacts cancel in it exactly) plus the residual springs of open joints between
//! the groups they separate. It is factored once with faer's sparse Cholesky
//! and refactored only when the coarse topology changes.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::Side;

use super::operator::Operator;
use crate::model::BlockModel;

/// The number of parallel tasks faer's factorisation and solves are split into, fixed
/// for determinism (the work is then the same for 1 or N threads).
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
    /// Number of coarse nodes.
    pub count: usize,
    /// For each coarse dof (3 per coarse node), its index among the free coarse dofs, or
    /// `u32::MAX` if fixed.
    free_index: Vec<u32>,
    nfree: usize,
    llt: Llt<usize, f64>,
    /// Time spent in the factorisation, s.
    pub factor_seconds: f64,
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[i as usize];
        parent[i as usize] = parent[p as usize];
        i = p;
    }
    i
}

impl Coarse {
    /// Build and factor the coarse problem. `active[j]` says whether joint `j` carries
    /// its springs (ties its coincident nodes).
    pub fn new(model: &BlockModel, op: &Operator, active: &[bool]) -> Result<Coarse, CoarseError> {
        let node_coarse = Self::grouping(model, active);
        let nn = node_coarse.len();
        let count = node_coarse
            .iter()
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0);
        // A coarse dof is fixed when any of its block-node dofs is.
        let mut fixed = vec![false; 3 * count];
        for n in 0..nn {
            for a in 0..3 {
                if !op.free[3 * n + a] {
                    fixed[3 * node_coarse[n] as usize + a] = true;
                }
            }
        }
        let mut free_index = vec![u32::MAX; 3 * count];
        let mut nfree = 0usize;
        for d in 0..3 * count {
            if !fixed[d] {
                free_index[d] = nfree as u32;
                nfree += 1;
            }
        }
        let t0 = std::time::Instant::now();
        // faer splits its work by the number of tasks it is told, and by default that is
        // the pool's thread count: fix it, so that the factor (and every result) is the
        // same whatever `--threads` says.
        faer::set_global_parallelism(faer::Par::rayon(FAER_TASKS));
        let mut triplets = Vec::with_capacity(78 * model.blocks.len());
        for (b, k) in op.block_k.iter().enumerate() {
            let dofs: [u32; 12] = std::array::from_fn(|i| {
                let node = 4 * b + i / 3;
                free_index[3 * node_coarse[node] as usize + i % 3]
            });
            for i in 0..12 {
                if dofs[i] == u32::MAX {
                    continue;
                }
                for j in 0..12 {
                    if dofs[j] == u32::MAX || dofs[j] > dofs[i] {
                        continue;
                    }
                    triplets.push(Triplet::new(
                        dofs[i] as usize,
                        dofs[j] as usize,
                        k[12 * i + j],
                    ));
                }
            }
        }
        // Springs between different coarse nodes (only open joints' residual springs can
        // join two groups): `P^T S P` couples the two groups.
        for (j, jt) in model.joints.iter().enumerate() {
            if active[j] {
                continue;
            }
            let s = &op.joint_k[j];
            for c in &jt.contacts {
                let g = c.nodes.map(|n| node_coarse[n.idx()] as usize);
                if g[0] == g[1] {
                    continue;
                }
                for (gi, gj, sign) in [(0, 0, 1.0), (1, 1, 1.0), (1, 0, -1.0), (0, 1, -1.0)] {
                    for a in 0..3 {
                        for b in 0..3 {
                            let (r, q) = (free_index[3 * g[gi] + a], free_index[3 * g[gj] + b]);
                            if r != u32::MAX && q != u32::MAX && q <= r {
                                triplets.push(Triplet::new(
                                    r as usize,
                                    q as usize,
                                    sign * s[3 * a + b],
                                ));
                            }
                        }
                    }
                }
            }
        }
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(nfree, nfree, &triplets)
            .map_err(|e| CoarseError::NotPositiveDefinite(format!("{e:?}")))?;
        drop(triplets);
        let llt = a
            .sp_cholesky(Side::Lower)
            .map_err(|e| CoarseError::NotPositiveDefinite(format!("{e:?}")))?;
        Ok(Coarse {
            node_coarse,
            count,
            free_index,
            nfree,
            llt,
            factor_seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// The coarse node of every block node: the groups of coincident nodes tied by
    /// active sub-contacts (union-find; union by the smaller index and numbering in node
    /// order make it independent of the visit order).
    pub fn grouping(model: &BlockModel, active: &[bool]) -> Vec<u32> {
        let nn = model.node_positions.len();
        let mut parent: Vec<u32> = (0..nn as u32).collect();
        for (j, jt) in model.joints.iter().enumerate() {
            if !active[j] {
                continue;
            }
            for c in &jt.contacts {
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

    /// Number of free coarse unknowns.
    pub fn unknowns(&self) -> usize {
        self.nfree
    }

    /// `z += P A_c^{-1} P^T r` (restrict, solve, prolong); `work` is scratch of length
    /// [`Coarse::unknowns`].
    pub fn add_correction(&self, r: &[f64], z: &mut [f64], work: &mut Vec<f64>) {
        work.clear();
        work.resize(self.nfree, 0.0);
        for (n, &c) in self.node_coarse.iter().enumerate() {
            for a in 0..3 {
                let f = self.free_index[3 * c as usize + a];
                if f != u32::MAX {
                    work[f as usize] += r[3 * n + a];
                }
            }
        }
        self.llt
            .solve_in_place(faer::MatMut::from_column_major_slice_mut(
                work, self.nfree, 1,
            ));
        for (n, &c) in self.node_coarse.iter().enumerate() {
            for a in 0..3 {
                let f = self.free_index[3 * c as usize + a];
                if f != u32::MAX {
                    z[3 * n + a] += work[f as usize];
                }
            }
        }
    }
}
