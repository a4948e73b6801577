//! `blockfrac run [CASE]`: the XLOT. The simulator is not built yet (issue 6): this command
//! validates the case and builds its block model, then says so, and writes nothing.

use std::path::Path;

use super::{build_model, load_case, CliError, Output};

/// Validate the case, build the block model, and report that the simulator is not built.
pub fn run(case: Option<&Path>, out_dir: Option<&Path>, out: &Output) -> Result<(), CliError> {
    let c = load_case(case)?;
    let name = case.map_or("the embedded reference case".to_string(), |p| {
        p.display().to_string()
    });
    out.say(format!("case: {name} ({})", c.title));
    let m = build_model(&c)?;
    out.say(format!(
        "block model: {} blocks, {} joints, {} knots ({:.2} s mesh, {:.2} s model)",
        m.blocks.blocks.len(),
        m.blocks.joints.len(),
        m.blocks.knots.len(),
        m.mesh_seconds,
        m.model_seconds
    ));
    let _ = out_dir;
    Err(CliError::Failed(
        "the XLOT simulator is not built yet (mechanics, flow and coupling are issues 3, 5 \
         and 6): nothing was simulated and no run folder was written"
            .into(),
    ))
}
