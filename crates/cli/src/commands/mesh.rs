//! `blockfrac mesh CASE --out DIR`: build the block model and write it for ParaView.

use std::path::Path;

use blockfrac_mesh::quality::{edge_band, edges_with_axis_distance, tet_qualities, Distribution};
use blockfrac_report::{write_vtu, Cells, Field, FieldValues};
use blockfrac_sim::{BlockModel, FaceTag};

use super::{build_model, load_case, CliError, Console};

/// Build the case's block model, write `blocks.vtu`, `joints.vtu`, `boundary.vtu` (and
/// `mesh.msh` if asked) into `dir`, and print the model's statistics.
pub fn run(case: Option<&Path>, dir: &Path, msh: bool, out: &Console) -> Result<(), CliError> {
    let c = load_case(case)?;
    let m = build_model(&c)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;

    let quality = tet_qualities(&m.mesh);
    write_blocks(&m.blocks, &quality, &dir.join("blocks.vtu"))?;
    write_joints(&m.blocks, &dir.join("joints.vtu"))?;
    write_boundary(&m.blocks, &dir.join("boundary.vtu"))?;
    if msh {
        blockfrac_mesh::msh::write_msh(&m.mesh, &dir.join("mesh.msh"))
            .map_err(|e| CliError::Failed(e.to_string()))?;
    }

    let b = &m.blocks;
    let mut q = quality;
    let qd = Distribution::of(&mut q)
        .ok_or_else(|| CliError::Input("the mesh has no tetrahedra".into()))?;
    let edges = edges_with_axis_distance(&m.mesh, [0.0; 3], c.borehole().axis);
    let ed = edge_band(&edges, 0.0, f64::INFINITY)
        .ok_or_else(|| CliError::Input("the mesh has no edges".into()))?;

    println!("mesh: {} ({:.2} s)", m.source, m.mesh_seconds);
    println!("block model built in {:.2} s", m.model_seconds);
    println!(
        "blocks {}  joints {}  nodes {}  knots {}  boundary faces {}",
        b.blocks.len(),
        b.joints.len(),
        b.node_positions.len(),
        b.knots.len(),
        b.boundary.len()
    );
    println!("boundary faces per tag:");
    for (tag, n, area) in b.boundary_summary() {
        println!("  {:<11} {n:>7} faces  {area:>12.6} m2", tag.name());
    }
    println!("total block volume {:.9} m3", b.volume());
    println!("radius ratio: min {:.4}  median {:.4}", qd.min, qd.median);
    println!(
        "edge length: min {:.4} m  median {:.4} m  p99 {:.4} m  max {:.4} m",
        ed.min, ed.median, ed.p99, ed.max
    );
    for (label, lo, hi) in [
        ("within 0.5 m of the axis", 0.0, 0.5),
        ("beyond 1.5 m of the axis", 1.5, f64::INFINITY),
    ] {
        if let Some(d) = edge_band(&edges, lo, hi) {
            println!(
                "  {label}: {} edges, min {:.4}  median {:.4}  p99 {:.4}  max {:.4} m",
                d.count, d.min, d.median, d.p99, d.max
            );
        }
    }
    out.say(format!(
        "wrote {}/blocks.vtu, joints.vtu, boundary.vtu{}",
        dir.display(),
        if msh { ", mesh.msh" } else { "" }
    ));
    Ok(())
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(e.to_string())
}

/// Blocks with their own nodes (so later displacement fields may jump across joints).
fn write_blocks(b: &BlockModel, quality: &[f64], path: &Path) -> Result<(), CliError> {
    let cells: Vec<[u32; 4]> = b.blocks.iter().map(|k| k.nodes.map(|n| n.0)).collect();
    let volume: Vec<f64> = b.blocks.iter().map(|k| k.volume).collect();
    let id: Vec<i32> = (0..b.blocks.len() as i32).collect();
    write_vtu(
        path,
        &b.node_positions,
        Cells::Tets(&cells),
        &[],
        &[
            Field::new("block_id", FieldValues::Int(&id)),
            Field::new("volume", FieldValues::Scalar(&volume)),
            Field::new("radius_ratio", FieldValues::Scalar(quality)),
        ],
    )
    .map_err(failed)
}

/// Joint triangles on the knots, with area, tag (0 fictitious, 1 on the embedded plane) and
/// the normal.
fn write_joints(b: &BlockModel, path: &Path) -> Result<(), CliError> {
    let cells: Vec<[u32; 3]> = b
        .joints
        .iter()
        .map(|j| j.contacts.map(|c| c.knot.0))
        .collect();
    let area: Vec<f64> = b.joints.iter().map(|j| j.area).collect();
    let tag: Vec<i32> = b.joints.iter().map(|j| j.on_plane as i32).collect();
    let normal: Vec<[f64; 3]> = b.joints.iter().map(|j| j.frame.n).collect();
    write_vtu(
        path,
        &b.knots,
        Cells::Triangles(&cells),
        &[],
        &[
            Field::new("area", FieldValues::Scalar(&area)),
            Field::new("tag", FieldValues::Int(&tag)),
            Field::new("normal", FieldValues::Vector(&normal)),
        ],
    )
    .map_err(failed)
}

/// Boundary faces (on the knots) with their tag code (see `FaceTag::code`) and area.
fn write_boundary(b: &BlockModel, path: &Path) -> Result<(), CliError> {
    let cells: Vec<[u32; 3]> = b
        .boundary
        .iter()
        .map(|f| f.nodes.map(|n| b.node_knot[n.idx()].0))
        .collect();
    let area: Vec<f64> = b.boundary.iter().map(|f| f.area).collect();
    let tag: Vec<i32> = b.boundary.iter().map(|f| FaceTag::code(f.tag)).collect();
    write_vtu(
        path,
        &b.knots,
        Cells::Triangles(&cells),
        &[],
        &[
            Field::new("tag", FieldValues::Int(&tag)),
            Field::new("area", FieldValues::Scalar(&area)),
        ],
    )
    .map_err(failed)
}
