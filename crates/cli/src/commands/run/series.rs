//! The ParaView series of a run: a VTU pair (blocks, joints) per output time and their
//! PVD files.

use std::path::Path;

use blockfrac_report::{write_pvd, write_vtu, Cells, Field, FieldValues};
use blockfrac_sim::coupling::Coupled;
use blockfrac_sim::output::stage_fields;
use blockfrac_sim::BlockModel;

use crate::commands::CliError;

/// Writes the ParaView series as the run goes.
pub(super) struct Series<'a> {
    pub dir: &'a Path,
    pub model: &'a BlockModel,
}

impl Series<'_> {
    /// The VTU pair of the coupled model's state at `time` (s), and the PVD files of
    /// `times` (the times written so far, to which `time` is added).
    pub fn write(&self, time: f64, cp: &Coupled, times: &mut Vec<f64>) -> Result<(), CliError> {
        let failed = |e: blockfrac_report::ReportError| CliError::Failed(e.to_string());
        let model = self.model;
        let k = times.len();
        let mech = &cp.mech;
        let params = |j: usize| cp.params()[j].clone();
        let f = stage_fields(model, mech, &params, mech.joint_states());
        let cells: Vec<[u32; 4]> = model.blocks.iter().map(|b| b.nodes.map(|n| n.0)).collect();
        write_vtu(
            &self.dir.join(format!("blocks_{k:04}.vtu")),
            &model.node_positions,
            Cells::Tets(&cells),
            &[Field::new(
                "displacement",
                FieldValues::Vector(&f.displacement),
            )],
            &[
                Field::new("stress", FieldValues::Tensor(&f.stress)),
                Field::new("principal_stress", FieldValues::Vector(&f.principal)),
            ],
        )
        .map_err(failed)?;
        let tris: Vec<[u32; 3]> = model
            .joints
            .iter()
            .map(|j| j.contacts.map(|c| c.knot.0))
            .collect();
        write_vtu(
            &self.dir.join(format!("joints_{k:04}.vtu")),
            &model.knots,
            Cells::Triangles(&tris),
            &[],
            &[
                Field::new("normal_stress", FieldValues::Scalar(&f.joint_normal_stress)),
                Field::new("shear_stress", FieldValues::Scalar(&f.joint_shear_stress)),
                Field::new("opening", FieldValues::Scalar(&f.joint_opening)),
                Field::new("aperture", FieldValues::Scalar(&f.joint_aperture)),
                Field::new("fluid_pressure", FieldValues::Scalar(&mech.joint_pressure)),
                Field::new("state", FieldValues::Int(&f.joint_state)),
                Field::new("failure_mode", FieldValues::Int(&f.joint_failure_mode)),
            ],
        )
        .map_err(failed)?;
        times.push(time);
        for name in ["blocks", "joints"] {
            let files: Vec<(f64, String)> = times
                .iter()
                .enumerate()
                .map(|(i, t)| (*t, format!("{name}_{i:04}.vtu")))
                .collect();
            let refs: Vec<(f64, &str)> = files.iter().map(|(t, f)| (*t, f.as_str())).collect();
            write_pvd(&self.dir.join(format!("{name}.pvd")), &refs).map_err(failed)?;
        }
        Ok(())
    }
}
