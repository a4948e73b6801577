//! The mechanical state a step may change, copied and put back
//! ([`Mechanics::snapshot`], [`Mechanics::restore`]: a step that is cut goes back to its
//! start), and written to and read from a checkpoint ([`Mechanics::checkpoint`],
//! [`Mechanics::resume`]: a resumed run repeats the uninterrupted one bit for bit).
//!
//! The state: displacements, joint states with their histories, joint, sub-contact and
//! well pressures, the applied forces, the held joints' shear stiffnesses and traction
//! offsets, the cohesive joints and their tractions, the open sub-contacts, and the active
//! set the coarse level was factored with. The active set itself is derived: a joint
//! carries its springs unless its state is open or it is cohesive. Nor is the
//! preconditioner written: its coarse matrix is a function of the active set it was
//! factored with (the springs of active joints inside a coarse node do not enter it, those
//! of open joints are their residual springs and the casing's are fixed), so a resume
//! rebuilds the same one.

use std::sync::Arc;

use crate::checkpoint::{check_len, CheckpointError, Reader, Writer};
use crate::joint::JointState;
use crate::model::BlockModel;

use super::super::coarse::{ties, Coarse};
use super::super::{MechError, Mechanics};

/// A copy of the mechanical state that a step may change: displacements, joint states,
/// active set, joint pressures and the applied forces ([`Mechanics::snapshot`]).
#[derive(Clone, Debug)]
pub struct MechSnapshot {
    u: Vec<f64>,
    state: Vec<JointState>,
    active: Vec<bool>,
    pressure: Vec<f64>,
    well: Option<f64>,
    f_ext: Vec<f64>,
    coarse: Arc<Coarse>,
    coarse_active: Vec<bool>,
    coarse_held: Vec<bool>,
    held_ks: Vec<f64>,
    held_traction: Vec<[f64; 3]>,
    cohesive: Vec<bool>,
    cohesive_traction: Vec<[f64; 3]>,
    contact_pressure: Vec<[f64; 3]>,
    contact_open: Vec<u8>,
}

/// Vectors of 3-vectors flattened, as the checkpoint holds them.
fn flat(v: &[[f64; 3]]) -> Vec<f64> {
    v.iter().flatten().copied().collect()
}

/// [`flat`] undone.
fn triples(v: &[f64]) -> Vec<[f64; 3]> {
    v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
}

impl Mechanics {
    /// A copy of the state a step may change.
    pub fn snapshot(&self) -> MechSnapshot {
        MechSnapshot {
            u: self.u.clone(),
            state: self.joint_state.clone(),
            active: self.joint_active.clone(),
            pressure: self.joint_pressure.clone(),
            well: self.well,
            f_ext: self.f_ext.clone(),
            coarse: self.pre.shared_coarse(),
            coarse_active: self.coarse_active.clone(),
            coarse_held: self.coarse_held.clone(),
            held_ks: self.held_ks.clone(),
            held_traction: self.held_traction.clone(),
            cohesive: self.cohesive.active.clone(),
            cohesive_traction: self.cohesive.traction.clone(),
            contact_pressure: self.contact_pressure.clone(),
            contact_open: self.contact_open.clone(),
        }
    }

    /// Go back to a snapshot: the springs of the joints whose springs differ and the
    /// block-Jacobi factors are rebuilt, and the snapshot's coarse level is put back as it
    /// was (not refactored).
    pub fn restore(&mut self, model: &BlockModel, s: &MechSnapshot) -> Result<(), MechError> {
        let changed: Vec<usize> = (0..s.active.len())
            .filter(|&j| {
                let then_off = !s.active[j] || matches!(s.state[j], JointState::Open(_));
                let mask = if s.active[j] { s.contact_open[j] } else { 0 };
                then_off != self.springs_off(j)
                    || s.held_ks[j] != self.held_ks[j]
                    || mask != self.op.contact_open[j]
            })
            .collect();
        self.contact_open.clone_from(&s.contact_open);
        self.contact_pressure.clone_from(&s.contact_pressure);
        self.cohesive.active.clone_from(&s.cohesive);
        self.cohesive.traction.clone_from(&s.cohesive_traction);
        self.u.clone_from(&s.u);
        self.joint_state.clone_from(&s.state);
        self.held_ks.clone_from(&s.held_ks);
        self.held_traction.clone_from(&s.held_traction);
        self.joint_pressure.clone_from(&s.pressure);
        self.well = s.well;
        self.f_ext.clone_from(&s.f_ext);
        if !changed.is_empty() {
            self.set_springs(model, &changed);
            self.pre.refresh(&self.op, None)?;
        }
        self.pre.set_coarse(Arc::clone(&s.coarse));
        self.coarse_active.clone_from(&s.coarse_active);
        self.coarse_held.clone_from(&s.coarse_held);
        Ok(())
    }

    /// Append the state a run carries from step to step to a checkpoint (module docs).
    pub fn checkpoint(&self, w: &mut Writer) {
        w.f64s(&self.u);
        w.usize(self.joint_state.len());
        for s in &self.joint_state {
            s.encode(w);
        }
        w.f64s(&self.joint_pressure);
        w.bool(self.well.is_some());
        w.f64(self.well.unwrap_or(0.0));
        w.f64s(&self.f_ext);
        w.bools(&self.coarse_active);
        w.bools(&self.coarse_held);
        w.f64s(&self.held_ks);
        w.f64s(&flat(&self.held_traction));
        w.bools(&self.cohesive.active);
        w.f64s(&flat(&self.cohesive.traction));
        w.f64s(&flat(&self.contact_pressure));
        w.usize(self.contact_open.len());
        w.raw(&self.contact_open);
    }

    /// Continue from a checkpoint written by [`Mechanics::checkpoint`]. `self` must be
    /// set up as the checkpointed mechanics was (the same model, joint parameters and
    /// casing: the same case through the same stages); a checkpoint of another model is
    /// refused by its vector lengths.
    pub fn resume(&mut self, model: &BlockModel, r: &mut Reader) -> Result<(), MechError> {
        let u = r.f64s("displacements")?;
        check_len(&u, self.u.len(), "displacements")?;
        let n = r.usize("joint states")?;
        if n != self.joint_state.len() {
            return Err(CheckpointError::Length {
                what: "joint states",
                found: n,
                expected: self.joint_state.len(),
            }
            .into());
        }
        let state = (0..n)
            .map(|_| JointState::decode(r))
            .collect::<Result<Vec<_>, _>>()?;
        let pressure = r.f64s("joint pressures")?;
        check_len(&pressure, n, "joint pressures")?;
        let has_well = r.bool("well pressure")?;
        let well = r.f64("well pressure")?;
        let f_ext = r.f64s("applied forces")?;
        check_len(&f_ext, self.u.len(), "applied forces")?;
        let coarse_active = r.bools("coarse active set")?;
        check_len(&coarse_active, n, "coarse active set")?;
        let coarse_held = r.bools("coarse held joints")?;
        check_len(&coarse_held, n, "coarse held joints")?;
        let held_ks = r.f64s("held joints' shear stiffnesses")?;
        check_len(&held_ks, n, "held joints' shear stiffnesses")?;
        let held_traction = r.f64s("held joints' tractions")?;
        check_len(&held_traction, 3 * n, "held joints' tractions")?;
        let cohesive = r.bools("cohesive joints")?;
        check_len(&cohesive, n, "cohesive joints")?;
        let cohesive_traction = r.f64s("cohesive tractions")?;
        check_len(&cohesive_traction, 3 * n, "cohesive tractions")?;
        let cp = r.f64s("sub-contact pressures")?;
        check_len(&cp, 3 * n, "sub-contact pressures")?;
        let m = r.usize("open sub-contacts")?;
        if m != n {
            return Err(CheckpointError::Length {
                what: "open sub-contacts",
                found: m,
                expected: n,
            }
            .into());
        }
        let open = r.raw(n, "open sub-contacts")?.to_vec();
        if let Some(j) = open.iter().position(|&b| b > 7) {
            return Err(CheckpointError::Invalid {
                what: "open sub-contacts",
                reason: format!("joint {j}: mask {}", open[j]),
            }
            .into());
        }
        self.contact_pressure = triples(&cp);
        self.contact_open = open;
        self.held_ks = held_ks;
        self.held_traction = triples(&held_traction);
        self.cohesive.active = cohesive;
        self.cohesive.traction = triples(&cohesive_traction);
        self.joint_state = state;
        let all: Vec<usize> = (0..n).collect();
        self.set_springs(model, &all);
        // The springs the coarse level was factored with: a joint held then had its
        // held spring (untied, `Mechanics::tying`), the others as their active flag.
        let springs: Vec<[f64; 9]> = (0..n)
            .map(|j| {
                let held = if coarse_held[j] {
                    self.held_stiffness(j)
                } else {
                    0.0
                };
                self.spring_with(model, j, coarse_active[j] || coarse_held[j], held)
            })
            .collect();
        let coarse = Coarse::with_springs(
            model,
            &self.op,
            &springs,
            &ties(&coarse_active, &self.op.contact_open),
        )?;
        self.pre.refresh(&self.op, Some(coarse))?;
        self.coarse_active = coarse_active;
        self.coarse_held = coarse_held;
        self.u = u;
        self.joint_pressure = pressure;
        self.well = has_well.then_some(well);
        self.f_ext = f_ext;
        Ok(())
    }
}
