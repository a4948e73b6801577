//! Quasi-static mechanics of the block assembly: deformable constant-strain blocks tied
//! by joint springs, in-situ stress, excavation, and an implicit solver (conjugate
//! gradients with a two-level preconditioner).
//!
//! Signs: block stresses are tension-positive (Pa); joint pressures compression-positive.
//! Forces in N, displacements in m, in the global frame.
//!
//! Convergence is measured as in 3DEC, by the unbalanced force: a solve stops when
//! `||f_ext - f_int(u)|| <= tol * ||f_ext||`, with `f_ext` every applied boundary force
//! (outer tractions and the well pressure on the open hole) of the current stage; the
//! default `tol` is 1e-6.

pub mod coarse;
pub mod element;
pub mod explicit;
pub mod fracture;
pub mod operator;
pub mod pcg;

use std::time::Instant;

use blockfrac_mesh::BoundaryTag;

use crate::ids::KnotId;
use crate::model::{BlockModel, FaceTag};
use coarse::{Coarse, CoarseError};
use element::{internal_force, shape_gradients, stiffness, strain, Elastic};
use operator::{joint_spring, Operator};
use pcg::{pcg, CgError, CgStats, Preconditioner};

/// How an outer side of the box is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// The in-situ traction `sigma_0 n` is applied; the side is free to move.
    Traction,
    /// The normal displacement is zero (the reaction carries the normal in-situ stress);
    /// the tangential in-situ traction is applied. The side's normal must be along a
    /// global axis.
    Roller,
}

/// Stiffness of the fictitious joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointStiffness {
    /// The same kn and ks (Pa/m) on every joint.
    Uniform {
        /// Normal stiffness, Pa/m.
        kn: f64,
        /// Shear stiffness, Pa/m.
        ks: f64,
    },
    /// Scaled with the local block size, as 3DEC's rule of thumb
    /// `kn = 10 (K + 4G/3) / dz_min` is: `kn = kn_ratio * modulus / h` and
    /// `ks = ks_ratio * modulus / h`, with `h` the mean of the two blocks' heights over
    /// the joint (`3 V / A` for each) and `modulus` (Pa) the reference modulus the ratios
    /// multiply (E, or K + 4G/3). With the joint compliance per unit length the same
    /// everywhere, the assembly softens uniformly, so a graded mesh behaves as a
    /// homogeneous medium (stresses around the hole are not redistributed toward the
    /// stiffer far field).
    Scaled {
        /// kn h / modulus.
        kn_ratio: f64,
        /// ks h / modulus.
        ks_ratio: f64,
        /// The modulus the ratios multiply, Pa.
        modulus: f64,
    },
}

impl JointStiffness {
    /// (kn, ks) of joint `j` of `model`, Pa/m.
    pub fn of(&self, model: &BlockModel, j: usize) -> (f64, f64) {
        match *self {
            JointStiffness::Uniform { kn, ks } => (kn, ks),
            JointStiffness::Scaled {
                kn_ratio,
                ks_ratio,
                modulus,
            } => {
                let jt = &model.joints[j];
                let h = jt
                    .blocks
                    .iter()
                    .map(|b| 3.0 * model.blocks[b.idx()].volume / jt.area)
                    .sum::<f64>()
                    / 2.0;
                (kn_ratio * modulus / h, ks_ratio * modulus / h)
            }
        }
    }
}

/// Everything the mechanics needs from a case, in SI.
#[derive(Clone, Debug)]
pub struct MechInput {
    /// Block material.
    pub elastic: Elastic,
    /// Stiffness of the (intact, fictitious) joints.
    pub joints: JointStiffness,
    /// Support of the six outer sides, in `BoundaryTag` order (xmin, xmax, ymin, ymax,
    /// zmin, zmax). If none is a roller, six rigid-body modes are removed by a minimal
    /// 3-2-1 support at three vertices (no reaction for balanced loads).
    pub supports: [Support; 6],
    /// Initial (in-situ) total stress tensor, tension-positive, Pa, global frame.
    pub stress0: [[f64; 3]; 3],
    /// Initial fluid pressure in the joints (P0), Pa, compression-positive.
    pub pore_pressure: f64,
    /// Relative unbalanced-force tolerance.
    pub tolerance: f64,
    /// Iteration limit of one linear solve.
    pub max_iterations: usize,
}

/// Errors of the mechanical solver.
#[derive(Debug, thiserror::Error)]
pub enum MechError {
    /// A linear solve failed.
    #[error(transparent)]
    Cg(#[from] CgError),
    /// The coarse factorisation failed.
    #[error(transparent)]
    Coarse(#[from] CoarseError),
    /// Bad input.
    #[error("mechanics: {0}")]
    Input(String),
    /// A checkpoint that cannot be resumed.
    #[error(transparent)]
    Checkpoint(#[from] crate::checkpoint::CheckpointError),
}

/// Timings of the set-up, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SetupStats {
    /// Block stiffness and operator set-up.
    pub operator_seconds: f64,
    /// Coarse assembly and sparse Cholesky factorisation.
    pub factor_seconds: f64,
    /// Block-Jacobi factorisation.
    pub jacobi_seconds: f64,
    /// Free coarse unknowns.
    pub coarse_unknowns: usize,
}

/// The mechanical state of the block model and its solver.
pub struct Mechanics {
    /// Node displacements from the in-situ state, m (3 per node).
    pub u: Vec<f64>,
    /// Per knot, the outer sides with a roller it lies on (bit `i` for side `i` of
    /// `BoundaryTag::ALL`): planes of symmetry, in which a fracture that reaches them is
    /// mirrored; and bit [`ON_BOUNDARY`] if it lies on any boundary face (a fracture's
    /// edge there is its mouth, not its front; `fracture/toughness.rs`).
    knot_sides: Vec<u8>,
    op: Operator,
    pre: Preconditioner,
    grads: Vec<[[f64; 3]; 4]>,
    volumes: Vec<f64>,
    elastic: Elastic,
    stress0: [f64; 6],
    /// Initial traction on `blocks[0]`'s face of each joint, `sigma_0 n`, Pa,
    /// tension-positive, global frame.
    joint_t0: Vec<[f64; 3]>,
    /// Whether each joint carries its springs (false: open, traction = -p n, and only
    /// the residual [`operator::OPEN_STIFFNESS`] of its springs).
    pub joint_active: Vec<bool>,
    /// The joints that tied their nodes when the coarse level was last factored (the
    /// active ones but those held, `fracture`'s `Mechanics::tying`; it differs from the
    /// tying set now only in joints whose change leaves the coarse matrix as it is).
    coarse_active: Vec<bool>,
    /// The joints held frictionless when the coarse level was last factored.
    coarse_held: Vec<bool>,
    /// Shear stiffness of each closed broken joint held frictionless, Pa/m:
    /// [`fracture::HELD_SHEAR_STIFFNESS`] times its `ks` (`fracture`'s module docs, "Held
    /// joints"); 0 for every other joint.
    held_ks: Vec<f64>,
    /// Traction added to the in-situ one on `blocks[0]`'s face of each held joint, Pa,
    /// tension-positive, global frame: its in-situ shear traction cancelled; zero for
    /// every other joint.
    held_traction: Vec<[f64; 3]>,
    /// The intact joints with a softening law carried as cohesive loads, and the damage
    /// the passes evaluate them from (`fracture/cohesive.rs`).
    cohesive: fracture::cohesive::Cohesive,
    /// Fluid pressure in each joint, Pa, compression-positive: the mean of its
    /// sub-contacts' (`contact_pressure`), which the joint law is evaluated with.
    pub joint_pressure: Vec<f64>,
    /// Fluid pressure at each joint's three sub-contacts (its knots), Pa,
    /// compression-positive: what the faces are loaded with. The same at all three but on
    /// broken joints in a flow network, whose knots' pressures the coupling gives
    /// ([`Mechanics::set_contact_pressures`]).
    contact_pressure: Vec<[f64; 3]>,
    /// For each broken joint that carries its springs, which of its sub-contacts are open
    /// on their own (bit `c` for sub-contact `c`; `fracture/partly_open.rs`); 0
    /// otherwise, and 7 for a joint open as a whole.
    contact_open: Vec<u8>,
    /// State of each joint (intact until the break-and-resolve loop breaks it).
    joint_state: Vec<crate::joint::JointState>,
    /// Law parameters of each joint (unbreakable until `set_joint_params`).
    joint_params: Vec<crate::joint::JointParams>,
    pore_pressure: f64,
    /// Stress whose traction the outer sides carry (Voigt, tension-positive, Pa): the
    /// in-situ stress unless a loading stage changed it.
    outer_stress: [f64; 6],
    /// Well pressure on the open hole, Pa, compression-positive; `None` before the
    /// excavation (the wall then carries the in-situ traction).
    well: Option<f64>,
    /// Pressure on the cased wall after the excavation, Pa, compression-positive: the
    /// well pressure at the excavation, held there by the casing and cement for the rest
    /// of the run (0 until the excavation).
    cased: f64,
    /// The casing's support of the cased wall, one entry per node of a cased-wall face
    /// (`casing_supports`); acting from [`Mechanics::cement_casing`] on.
    casing: Vec<CasingSupport>,
    /// Whether the casing has been cemented.
    cemented: bool,
    /// Applied boundary forces of the current stage, N.
    f_ext: Vec<f64>,
    tolerance: f64,
    max_iterations: usize,
    /// Set-up timings.
    pub setup: SetupStats,
}

/// A relative displacement `d` (m, global frame) in a joint's frame: `du_n` along `n`
/// (opening-positive), `du_s` along `s`, `t`.
fn in_frame(f: &crate::model::Frame, d: [f64; 3]) -> crate::joint::Kinematics {
    let dotp = |v: [f64; 3]| v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
    crate::joint::Kinematics {
        du_n: dotp(f.n),
        du_s: [dotp(f.s), dotp(f.t)],
    }
}

fn voigt(s: &[[f64; 3]; 3]) -> [f64; 6] {
    [s[0][0], s[1][1], s[2][2], s[1][2], s[0][2], s[0][1]]
}

fn traction(s: &[f64; 6], n: [f64; 3]) -> [f64; 3] {
    [
        s[0] * n[0] + s[5] * n[1] + s[4] * n[2],
        s[5] * n[0] + s[1] * n[1] + s[3] * n[2],
        s[4] * n[0] + s[3] * n[1] + s[2] * n[2],
    ]
}

impl Mechanics {
    /// Set up the mechanics of `model` in its in-situ state: every block carries
    /// `stress0`, every joint the traction `stress0 n`, every boundary face the in-situ
    /// traction (the borehole wall too, as if the hole were still full of rock), so that
    /// the model starts in equilibrium with zero displacement. `open[j]` marks joints
    /// that are broken and open from the start.
    pub fn new(
        model: &BlockModel,
        input: &MechInput,
        open: &[bool],
    ) -> Result<Mechanics, MechError> {
        let t0 = Instant::now();
        let nb = model.blocks.len();
        if open.len() != model.joints.len() {
            return Err(MechError::Input("one open flag per joint is needed".into()));
        }
        let geo: Vec<([[f64; 3]; 4], f64)> = (0..nb)
            .map(|b| {
                let p = model.blocks[b].nodes.map(|n| model.node_positions[n.idx()]);
                shape_gradients(&p)
            })
            .collect();
        let block_k: Vec<[f64; 144]> = (0..nb)
            .map(|b| {
                let p = model.blocks[b].nodes.map(|n| model.node_positions[n.idx()]);
                stiffness(&p, &input.elastic)
            })
            .collect();
        let joint_active: Vec<bool> = open.iter().map(|o| !o).collect();
        let joint_k: Vec<[f64; 9]> = model
            .joints
            .iter()
            .enumerate()
            .map(|(j, jt)| {
                let (kn, ks) = input.joints.of(model, j);
                joint_spring(jt.frame.n, jt.area, kn, ks, joint_active[j])
            })
            .collect();
        let free = supports_mask(model, &input.supports)?;
        let casing = casing_supports(model);
        let op = Operator::new(model, input.elastic, block_k, joint_k, free);
        let operator_seconds = t0.elapsed().as_secs_f64();
        let coarse = Coarse::new(model, &op, &joint_active)?;
        let factor_seconds = coarse.factor_seconds;
        let coarse_unknowns = coarse.unknowns();
        let t1 = Instant::now();
        let pre = Preconditioner::new(&op, coarse)?;
        let jacobi_seconds = t1.elapsed().as_secs_f64();
        let stress0 = voigt(&input.stress0);
        let joint_t0 = model
            .joints
            .iter()
            .map(|j| traction(&stress0, j.frame.n))
            .collect();
        let mut m = Mechanics {
            u: vec![0.0; 3 * model.node_positions.len()],
            op,
            pre,
            grads: geo.iter().map(|g| g.0).collect(),
            volumes: geo.iter().map(|g| g.1).collect(),
            elastic: input.elastic,
            stress0,
            outer_stress: stress0,
            well: None,
            cased: 0.0,
            joint_t0,
            coarse_active: joint_active.clone(),
            coarse_held: vec![false; model.joints.len()],
            joint_active,
            held_ks: vec![0.0; model.joints.len()],
            held_traction: vec![[0.0; 3]; model.joints.len()],
            cohesive: fracture::cohesive::Cohesive::new(model.joints.len()),
            joint_pressure: vec![input.pore_pressure; model.joints.len()],
            contact_pressure: vec![[input.pore_pressure; 3]; model.joints.len()],
            contact_open: open.iter().map(|&o| if o { 7 } else { 0 }).collect(),
            joint_state: open
                .iter()
                .map(|&o| {
                    if o {
                        crate::joint::JointState::Open(crate::joint::BrokenHistory::fresh(
                            crate::joint::FailureMode::Tension,
                        ))
                    } else {
                        crate::joint::JointState::default()
                    }
                })
                .collect(),
            joint_params: (0..model.joints.len())
                .map(|j| {
                    let (kn, ks) = input.joints.of(model, j);
                    crate::joint::JointParams::new(kn, ks, f64::INFINITY, f64::INFINITY, 0.0)
                })
                .collect(),
            pore_pressure: input.pore_pressure,
            knot_sides: knot_sides(model, &input.supports),
            casing,
            cemented: false,
            f_ext: Vec::new(),
            tolerance: input.tolerance,
            max_iterations: input.max_iterations,
            setup: SetupStats {
                operator_seconds,
                factor_seconds,
                jacobi_seconds,
                coarse_unknowns,
            },
        };
        m.f_ext = m.boundary_forces(model);
        Ok(m)
    }

    /// The applied boundary forces: `outer_stress n` on the outer sides; on the wall
    /// either the in-situ traction (`well = None`: the hole still full) or the well
    /// pressure `p_w` (Pa, compression-positive) on the open hole and the excavation's
    /// well pressure on the cased wall (the casing holds it: a bare cased wall with pore
    /// pressure in its joints would be pulled apart by the effective tension).
    fn boundary_forces(&self, model: &BlockModel) -> Vec<f64> {
        let mut f = vec![0.0; self.u.len()];
        for face in &model.boundary {
            let t = match (face.tag, self.well) {
                (FaceTag::Outer(_), _) => traction(&self.outer_stress, face.normal),
                (_, None) => traction(&self.stress0, face.normal),
                (FaceTag::OpenHole, Some(p)) => face.normal.map(|x| -p * x),
                (FaceTag::Cased, Some(_)) => face.normal.map(|x| -self.cased * x),
            };
            for n in face.nodes {
                for a in 0..3 {
                    f[3 * n.idx() + a] += face.area / 3.0 * t[a];
                }
            }
        }
        f
    }

    /// The part of the residual that does not depend on `u`: applied forces plus the
    /// initial joint tractions and joint pressures, minus the blocks' initial-stress
    /// forces. The full residual is `b - A u`.
    pub fn load(&self, model: &BlockModel) -> Vec<f64> {
        self.load_from(model, self.applied(model))
    }

    /// [`Mechanics::load`] and the norm of the applied forces of the current stage
    /// (boundary forces and joint fluid pressures), N, the reference of the convergence
    /// ratio: the applied forces computed once, what a solve needs.
    pub fn load_and_reference(&self, model: &BlockModel) -> (Vec<f64>, f64) {
        let f = self.applied(model);
        let reference = operator::dot(&f, &f).sqrt();
        (self.load_from(model, f), reference)
    }

    /// [`Mechanics::load`] from the applied forces `b` ([`Mechanics::applied`]).
    fn load_from(&self, model: &BlockModel, mut b: Vec<f64>) -> Vec<f64> {
        for (blk, (g, v)) in self.grads.iter().zip(&self.volumes).enumerate() {
            let f = internal_force(g, *v, &self.stress0);
            for i in 0..12 {
                b[12 * blk + i] -= f[i];
            }
        }
        for (j, jt) in model.joints.iter().enumerate() {
            if self.joint_active[j] {
                // The in-situ traction on the sub-contacts that carry their springs.
                let t = self.closed_traction(j);
                for c in (0..3).filter(|&c| self.contact_active(j, c)) {
                    add_contact_traction(&mut b, jt, c, t);
                }
            } else if let Some(t) = self.cohesive.load(j) {
                add_joint_traction(&mut b, jt, t);
            }
        }
        // The casing's springs act on the displacement since the cementing: `G u_c`.
        for c in self.casing.iter().filter(|_| self.cemented) {
            let push = c.k * (0..3).map(|a| c.normal[a] * c.u_ref[a]).sum::<f64>();
            for a in 0..3 {
                b[3 * c.node as usize + a] += push * c.normal[a];
            }
        }
        for (d, v) in b.iter_mut().enumerate() {
            if !self.op.free[d] {
                *v = 0.0;
            }
        }
        b
    }

    /// The applied forces, N: the boundary forces of the stage plus the fluid pressure on
    /// the joint faces (for an intact joint its change from P0, which the initial
    /// traction already holds; for an open joint the whole pressure).
    fn applied(&self, model: &BlockModel) -> Vec<f64> {
        let mut f = self.f_ext.clone();
        for (j, jt) in model.joints.iter().enumerate() {
            // Each sub-contact under its own pressure: its change from P0 where it
            // carries its springs, the whole pressure where it is open.
            for (c, &p) in self.contact_pressure[j].iter().enumerate() {
                let dp = if self.contact_active(j, c) {
                    p - self.pore_pressure
                } else {
                    p
                };
                if dp != 0.0 {
                    add_contact_traction(&mut f, jt, c, jt.frame.n.map(|x| -dp * x));
                }
            }
        }
        self.add_fracture_on_casing(model, &mut f);
        f
    }

    /// Where a fracture meets the cased wall, its fluid is between the rock and the
    /// cement: a node of a cased-wall face at a knot of a broken joint carries the
    /// largest of that joint's sub-contact pressures there, where it exceeds the cased
    /// wall's pressure (the excess added to [`Mechanics::boundary_forces`]'s). Without
    /// it the blocks at a fracture's mouth behind the casing carry the fracture's pressure
    /// on their joint faces and the excavation's on their wall face, are pushed into the
    /// casing's springs by the difference, and shear the intact joints around them by
    /// hundreds of MPa.
    fn add_fracture_on_casing(&self, model: &BlockModel, f: &mut [f64]) {
        if self.well.is_none() {
            return;
        }
        // The largest pressure of the broken joints' sub-contacts at knot `k`.
        let fracture_pressure = |k: KnotId| {
            let mut p = f64::NEG_INFINITY;
            for &j in model.knot_joints(k) {
                let j = j.idx();
                if !self.joint_state[j].is_broken() {
                    continue;
                }
                for (c, sc) in model.joints[j].contacts.iter().enumerate() {
                    if sc.knot == k {
                        p = p.max(self.contact_pressure[j][c]);
                    }
                }
            }
            p
        };
        for face in model.boundary.iter().filter(|f| f.tag == FaceTag::Cased) {
            for n in face.nodes {
                let knot = model.blocks[n.idx() / 4].knots[n.idx() % 4];
                let excess = fracture_pressure(knot) - self.cased;
                if excess > 0.0 {
                    for a in 0..3 {
                        f[3 * n.idx() + a] -= face.area / 3.0 * excess * face.normal[a];
                    }
                }
            }
        }
    }

    /// The unbalanced force `b - A u` of the current state, N (zero on fixed dofs).
    pub fn unbalanced(&self, model: &BlockModel) -> Vec<f64> {
        let mut r = self.load(model);
        let mut au = vec![0.0; r.len()];
        self.op.apply(&self.u, &mut au);
        for (ri, ai) in r.iter_mut().zip(&au) {
            *ri -= ai;
        }
        r
    }

    /// Solve for equilibrium under the current loads, from the current displacement.
    pub fn solve(&mut self, model: &BlockModel) -> Result<CgStats, MechError> {
        let (b, reference) = self.load_and_reference(model);
        let stats = crate::profile::time(crate::profile::Part::Cg, || {
            pcg(
                &self.op,
                &self.pre,
                &b,
                &mut self.u,
                reference,
                self.tolerance,
                self.max_iterations,
            )
        })?;
        Ok(stats)
    }

    /// The excavation stage: the wall now carries the well pressure `p_w` (Pa,
    /// compression-positive), on the open hole and, held by the casing from now on, on the
    /// cased wall; solve.
    pub fn excavate(&mut self, model: &BlockModel, p_w: f64) -> Result<CgStats, MechError> {
        self.well = Some(p_w);
        self.cased = p_w;
        self.f_ext = self.boundary_forces(model);
        self.solve(model)
    }

    /// Cement the casing: from now on every node of the cased wall is held by the casing
    /// and its cement, an elastic spring along the wall normal per node on the
    /// displacement since now (see [`CasingSupport`], [`CASING_STIFFNESS`]). Without it,
    /// a block of the cased wall that a fracture from the open hole reaches has the
    /// fracture's pressure on its joints and only the excavation's well pressure on its
    /// wall face, and is pushed into the hole. Call it after the excavation. Rebuilds
    /// the preconditioner (the coarse factor too).
    pub fn cement_casing(&mut self, model: &BlockModel) -> Result<(), MechError> {
        for c in &mut self.casing {
            let n = c.node as usize;
            c.u_ref = [self.u[3 * n], self.u[3 * n + 1], self.u[3 * n + 2]];
        }
        self.cemented = true;
        self.op.set_ground(self.ground_springs());
        self.refactor(model)
    }

    /// The operator's springs to the ground: the casing's, once cemented.
    fn ground_springs(&self) -> Vec<(u32, [f64; 9])> {
        self.casing
            .iter()
            .filter(|_| self.cemented)
            .map(|c| {
                let g = std::array::from_fn(|i| c.k * c.normal[i / 3] * c.normal[i % 3]);
                (c.node, g)
            })
            .collect()
    }

    /// The casing supports, for reports and tests (empty before the cementing).
    pub fn casing_state(&self) -> Vec<CasingContact> {
        if !self.cemented {
            return Vec::new();
        }
        self.casing
            .iter()
            .map(|c| {
                let n = c.node as usize;
                let gap: f64 = (0..3)
                    .map(|a| c.normal[a] * (self.u[3 * n + a] - c.u_ref[a]))
                    .sum();
                CasingContact {
                    node: c.node,
                    normal: c.normal,
                    gap,
                    force: c.k * gap,
                }
            })
            .collect()
    }

    /// Set the well pressure on the open hole, Pa, compression-positive (the excavated
    /// state; takes effect at the next solve).
    pub fn set_well_pressure(&mut self, model: &BlockModel, p_w: f64) {
        self.well = Some(p_w);
        self.f_ext = self.boundary_forces(model);
    }

    /// A loading stage on the outer sides: their applied traction becomes `stress n`
    /// (`stress` tension-positive, Pa, global frame) instead of the in-situ traction; the
    /// wall keeps its current load. Then solve.
    pub fn load_outer_sides(
        &mut self,
        model: &BlockModel,
        stress: &[[f64; 3]; 3],
    ) -> Result<CgStats, MechError> {
        self.outer_stress = voigt(stress);
        self.f_ext = self.boundary_forces(model);
        self.solve(model)
    }

    /// Set the fluid pressure of joint `j`, Pa, compression-positive (it acts on both
    /// faces; takes effect at the next solve).
    pub fn set_joint_pressure(&mut self, j: usize, p: f64) {
        self.joint_pressure[j] = p;
        self.contact_pressure[j] = [p; 3];
    }

    /// Set the fluid pressures at joint `j`'s three sub-contacts, Pa,
    /// compression-positive, in the order of its `contacts`, and `mean`, their mean, as
    /// its joint pressure (the caller's, so that it is the flow's to the last bit).
    /// Each sub-contact's third of the faces carries its own pressure (takes effect at
    /// the next solve).
    pub fn set_contact_pressures(&mut self, j: usize, mean: f64, p: [f64; 3]) {
        self.joint_pressure[j] = mean;
        self.contact_pressure[j] = p;
    }

    /// Which sub-contacts of joint `j` are open (bit `c` for sub-contact `c`): 7 for a
    /// joint open as a whole, 0 for a closed or intact one, others for a broken joint
    /// partly open (`fracture/partly_open.rs`).
    pub fn open_contacts(&self, j: usize) -> u8 {
        self.contact_open[j]
    }

    /// Whether sub-contact `c` of joint `j` carries its springs: the joint does and the
    /// sub-contact is not open on its own.
    fn contact_active(&self, j: usize, c: usize) -> bool {
        self.joint_active[j] && !operator::contact_is_open(self.op.contact_open[j], c)
    }

    /// Whether joint `j` is loaded the same at its three sub-contacts: every
    /// sub-contact carries its springs, or none does, under one pressure.
    fn uniform(&self, j: usize) -> bool {
        let p = self.contact_pressure[j];
        self.op.contact_open[j] == 0 && p[0] == p[1] && p[1] == p[2]
    }

    /// Stress of block `b` (Voigt `[xx, yy, zz, yz, xz, xy]`, tension-positive, Pa).
    pub fn block_stress(&self, b: usize) -> [f64; 6] {
        let e = strain(&self.grads[b], &self.u[12 * b..12 * b + 12]);
        let ds = self.elastic.stress(&e);
        [0, 1, 2, 3, 4, 5].map(|k| self.stress0[k] + ds[k])
    }

    /// Mean relative displacement of joint `j` over its sub-contacts, in its frame
    /// (`du_n` opening-positive, `du_s` along `s`, `t`), m, from the in-situ state.
    pub fn joint_kinematics(&self, model: &BlockModel, j: usize) -> crate::joint::Kinematics {
        in_frame(&model.joints[j].frame, self.mean_jump(model, j))
    }

    /// Mean relative displacement `u(blocks[1]) - u(blocks[0])` of joint `j` over its
    /// sub-contacts, m, global frame, from the in-situ state.
    fn mean_jump(&self, model: &BlockModel, j: usize) -> [f64; 3] {
        let mut d = [0.0; 3];
        for c in &model.joints[j].contacts {
            let [a, b] = c.nodes.map(|x| x.idx());
            for (k, dk) in d.iter_mut().enumerate() {
                *dk += (self.u[3 * b + k] - self.u[3 * a + k]) / 3.0;
            }
        }
        d
    }

    /// Relative displacement of sub-contact `c` (0..3) of joint `j`, in the joint's frame
    /// (`du_n` opening-positive, `du_s` along `s`, `t`), m, from the in-situ state.
    pub fn contact_kinematics(
        &self,
        model: &BlockModel,
        j: usize,
        c: usize,
    ) -> crate::joint::Kinematics {
        let jt = &model.joints[j];
        let [a, b] = jt.contacts[c].nodes.map(|x| x.idx());
        let d = [0, 1, 2].map(|k| self.u[3 * b + k] - self.u[3 * a + k]);
        in_frame(&jt.frame, d)
    }

    /// The traction the solved mechanics carries on joint `j`: the mean over its
    /// sub-contacts of the total traction on `blocks[0]`'s face (Pa, tension-positive,
    /// global frame, the fluid pressure included), from its springs, its in-situ
    /// traction, a held joint's cancelled shear traction and a cohesive joint's traction
    /// (not from the joint law: a check of the two against each other is a check of the
    /// solver).
    pub fn joint_traction(&self, model: &BlockModel, j: usize) -> [f64; 3] {
        let jt = &model.joints[j];
        let w = jt.area / 3.0;
        let k = &self.op.joint_k[j];
        let n = jt.frame.n;
        if !self.uniform(j) {
            // Each sub-contact with its own pressure and springs, then the mean.
            let mut t = [0.0; 3];
            for (c, sc) in jt.contacts.iter().enumerate() {
                let [a, b] = sc.nodes.map(|x| x.idx());
                let d = [0, 1, 2].map(|i| self.u[3 * b + i] - self.u[3 * a + i]);
                let p = self.contact_pressure[j][c];
                let (base, dp, f) = if self.contact_active(j, c) {
                    (self.closed_traction(j), p - self.pore_pressure, 1.0)
                } else if let Some(t) = self.cohesive.load(j) {
                    (t, p, 1.0)
                } else {
                    let f = operator::contact_weight(self.op.contact_open[j], c);
                    ([0.0; 3], p, f)
                };
                for a in 0..3 {
                    let spring = k[3 * a] * d[0] + k[3 * a + 1] * d[1] + k[3 * a + 2] * d[2];
                    t[a] += (base[a] + f * spring / w - dp * n[a]) / 3.0;
                }
            }
            return t;
        }
        let d = self.mean_jump(model, j);
        let p = self.joint_pressure[j];
        let (base, dp) = if self.joint_active[j] {
            (self.closed_traction(j), p - self.pore_pressure)
        } else if let Some(t) = self.cohesive.load(j) {
            (t, p)
        } else {
            ([0.0; 3], p)
        };
        [0, 1, 2].map(|a| {
            base[a] + (k[3 * a] * d[0] + k[3 * a + 1] * d[1] + k[3 * a + 2] * d[2]) / w - dp * n[a]
        })
    }

    /// The traction on `blocks[0]`'s face of active joint `j` besides its springs' and
    /// the pressure change's: the in-situ traction plus its held traction (zero unless
    /// it is held frictionless), Pa, tension-positive, global frame.
    fn closed_traction(&self, j: usize) -> [f64; 3] {
        let (t, e) = (self.joint_t0[j], self.held_traction[j]);
        [t[0] + e[0], t[1] + e[1], t[2] + e[2]]
    }

    /// The in-situ state of joint `j` (its initial tractions from the in-situ stress and
    /// the pore pressure).
    pub fn joint_insitu(&self, model: &BlockModel, j: usize) -> crate::joint::InSitu {
        let f = model.joints[j].frame;
        let t = self.joint_t0[j];
        let dotp = |v: [f64; 3]| v[0] * t[0] + v[1] * t[1] + v[2] * t[2];
        crate::joint::InSitu {
            sigma_n0: -dotp(f.n),
            tau0: [dotp(f.s), dotp(f.t)],
            p0: self.pore_pressure,
        }
    }

    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.u.len()
    }

    /// The linear operator (for benchmarks and the explicit reference solver).
    pub fn operator(&self) -> &Operator {
        &self.op
    }
}

/// Add the forces of the traction `t` (on `blocks[0]`'s face, Pa, tension-positive,
/// global frame) of joint `jt` to `f`: `+A/3 t` on each sub-contact's node of `blocks[0]`,
/// `-A/3 t` on that of `blocks[1]`.
fn add_joint_traction(f: &mut [f64], jt: &crate::model::Joint, t: [f64; 3]) {
    for c in 0..3 {
        add_contact_traction(f, jt, c, t);
    }
}

/// [`add_joint_traction`] on sub-contact `c` of `jt` alone (its third of the area).
fn add_contact_traction(f: &mut [f64], jt: &crate::model::Joint, c: usize, t: [f64; 3]) {
    let nodes = jt.contacts[c].nodes;
    for a in 0..3 {
        let v = jt.area / 3.0 * t[a];
        f[3 * nodes[0].idx() + a] += v;
        f[3 * nodes[1].idx() + a] -= v;
    }
}

/// Radial stiffness of the casing and its cement per unit area of the cased wall, Pa/m:
/// a steel casing of 10 mm wall at the reference hole's radius 0.15 m is a ring of radial
/// stiffness `E t / r^2` = 200 GPa x 0.01 m / (0.15 m)^2 = 8.9e10 Pa/m, in series with a
/// cement sheath stiffer than that (10 GPa over 2.5 cm, 4e11 Pa/m): about 8e10 Pa/m, of
/// the order of the hole's own stiffness in the rock, `E / ((1 + nu) r)` = 1.1e11 Pa/m.
///
/// The casing is bonded to the wall and elastic both ways (it does not let go): a
/// compression-only contact changes its contact set in every pass after breakdown and
/// holds the joints' failure back (`docs/notes/2026-12-24-joint-failure.md`).
pub const CASING_STIFFNESS: f64 = 8e10;

/// One casing support as [`Mechanics::casing_state`] reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CasingContact {
    /// The block node it holds.
    pub node: u32,
    /// Unit outward normal of the wall there (out of the rock, into the hole).
    pub normal: [f64; 3],
    /// Displacement of the node toward the hole since the cementing, `n . (u - u_ref)`,
    /// m (positive into the hole).
    pub gap: f64,
    /// Force of the casing on the node, N, compression-positive (it acts along `-n`;
    /// negative where the wall has moved away from the hole and the casing holds it
    /// back).
    pub force: f64,
}

/// The casing under one node of the cased wall: an elastic spring along the wall
/// normal.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CasingSupport {
    /// The block node.
    node: u32,
    /// Unit outward normal of the wall at the node (out of the rock, into the hole).
    normal: [f64; 3],
    /// Spring stiffness, N/m: [`CASING_STIFFNESS`] `A / 3` of the node's cased face.
    k: f64,
    /// Node displacement at the cementing, m: the spring acts on `n . (u - u_ref)`.
    u_ref: [f64; 3],
}

/// The casing supports: one per node of every cased-wall face.
fn casing_supports(model: &BlockModel) -> Vec<CasingSupport> {
    let mut out = Vec::new();
    for face in model.boundary.iter().filter(|f| f.tag == FaceTag::Cased) {
        for n in face.nodes {
            out.push(CasingSupport {
                node: n.0,
                normal: face.normal,
                k: CASING_STIFFNESS * face.area / 3.0,
                u_ref: [0.0; 3],
            });
        }
    }
    // A node on two cased faces of its block: one support, the stiffnesses summed, the
    // normals averaged by them.
    out.sort_by_key(|c| c.node);
    let mut merged: Vec<CasingSupport> = Vec::with_capacity(out.len());
    for c in out {
        match merged.last_mut() {
            Some(m) if m.node == c.node => {
                let k = m.k + c.k;
                let v: [f64; 3] = std::array::from_fn(|a| m.k * m.normal[a] + c.k * c.normal[a]);
                let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                m.normal = v.map(|x| x / len);
                m.k = k;
            }
            _ => merged.push(c),
        }
    }
    merged
}

/// The bit of [`Mechanics::knot_sides`] for a knot on a boundary face.
const ON_BOUNDARY: u8 = 1 << 6;

/// Per knot, the roller sides it lies on (bit `i` for side `i`), and [`ON_BOUNDARY`].
fn knot_sides(model: &BlockModel, supports: &[Support; 6]) -> Vec<u8> {
    let mut sides = vec![0u8; model.knots.len()];
    for f in &model.boundary {
        for node in f.nodes {
            sides[model.node_knot[node.idx()].idx()] |= ON_BOUNDARY;
        }
    }
    for (side, s) in supports.iter().enumerate() {
        if *s != Support::Roller {
            continue;
        }
        let tag = FaceTag::Outer(BoundaryTag::ALL[side]);
        for f in model.boundary.iter().filter(|f| f.tag == tag) {
            for node in f.nodes {
                sides[model.node_knot[node.idx()].idx()] |= 1 << side;
            }
        }
    }
    sides
}

/// The free-dof mask of the supports: rollers fix the normal component on their side's
/// nodes; with no roller at all, a 3-2-1 support at three vertices.
fn supports_mask(model: &BlockModel, supports: &[Support; 6]) -> Result<Vec<bool>, MechError> {
    let mut free = vec![true; 3 * model.node_positions.len()];
    let mut any_roller = false;
    for (side, s) in supports.iter().enumerate() {
        if *s != Support::Roller {
            continue;
        }
        any_roller = true;
        let tag = FaceTag::Outer(BoundaryTag::ALL[side]);
        for f in model.boundary.iter().filter(|f| f.tag == tag) {
            let n = f.normal;
            let Some(a) = (0..3).find(|&a| (n[a].abs() - 1.0).abs() < 1e-9) else {
                return Err(MechError::Input(format!(
                    "a roller on {} needs the side's normal along a global axis, found {n:?}",
                    BoundaryTag::ALL[side]
                )));
            };
            for node in f.nodes {
                free[3 * node.idx() + a] = false;
            }
        }
    }
    if !any_roller {
        // 3-2-1: vertex A fixed; vertex B (far along x) fixed in y, z; vertex C (far
        // along y) fixed in z. All block nodes at a vertex are fixed together.
        let k = &model.knots;
        let pick = |score: &dyn Fn([f64; 3]) -> f64| {
            (0..k.len())
                .max_by(|&i, &j| score(k[i]).total_cmp(&score(k[j])).then(j.cmp(&i)))
                .unwrap_or(0)
        };
        let a = pick(&|p| -(p[0] + p[1] + p[2]));
        let b = pick(&|p| p[0] - p[1] - p[2]);
        let c = pick(&|p| p[1] - p[0] - p[2]);
        for (n, knot) in model.node_knot.iter().enumerate() {
            let fix: &[usize] = if knot.idx() == a {
                &[0, 1, 2]
            } else if knot.idx() == b {
                &[1, 2]
            } else if knot.idx() == c {
                &[2]
            } else {
                &[]
            };
            for &d in fix {
                free[3 * n + d] = false;
            }
        }
    }
    Ok(free)
}
