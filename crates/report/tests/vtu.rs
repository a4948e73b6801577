//! `.vtu` and `.pvd` writing: read back with vtkio's reader and, where Python's meshio is
//! installed, with meshio (what CI checks).

use std::path::Path;
use std::process::Command;

use blockfrac_report::{write_pvd, write_vtu, Cells, Field, FieldValues, ReportError};
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, UnstructuredGridPiece, Vtk};

/// Two tetrahedra sharing a face, 5 points.
fn tet_mesh() -> (Vec<[f64; 3]>, Vec<[u32; 4]>) {
    let points = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0 / 3.0, 1.0 / 3.0, -0.1 - 0.2],
    ];
    (points, vec![[0, 1, 2, 3], [0, 2, 1, 4]])
}

fn read_piece(path: &Path) -> UnstructuredGridPiece {
    let vtk = Vtk::import(path).unwrap_or_else(|e| panic!("vtkio cannot read {path:?}: {e}"));
    match vtk.data {
        DataSet::UnstructuredGrid { mut pieces, .. } => match pieces.remove(0) {
            Piece::Inline(p) => *p,
            other => panic!("unexpected piece {other:?}"),
        },
        other => panic!("not an unstructured grid: {other:?}"),
    }
}

fn array<'a>(attrs: &'a [Attribute], name: &str) -> &'a IOBuffer {
    attrs
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(&d.data),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"))
}

fn f64s(b: &IOBuffer) -> Vec<f64> {
    match b {
        IOBuffer::F64(v) => v.clone(),
        other => panic!("not f64: {other:?}"),
    }
}

/// `Some(stdout)` of the meshio check, or `None` (with a note) when meshio is not installed.
fn meshio_summary(path: &Path) -> Option<String> {
    let has_meshio = Command::new("python3")
        .args(["-c", "import meshio"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !has_meshio {
        println!("meshio not available: fell back to vtkio's reader only");
        return None;
    }
    let script = r#"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
print("points", len(m.points), repr(float(np.sum(m.points))))
for c in m.cells:
    print("cells", c.type, len(c.data), int(np.sum(c.data)))
for name in sorted(m.point_data):
    a = m.point_data[name]
    print("point", name, a.shape[0], a.dtype.kind, repr(float(np.sum(a))))
for name in sorted(m.cell_data):
    a = m.cell_data[name][0]
    print("cell", name, a.shape[0], a.dtype.kind, repr(float(np.sum(a))))
"#;
    let out = Command::new("python3")
        .args(["-c", script])
        .arg(path)
        .output()
        .expect("run python3");
    assert!(
        out.status.success(),
        "meshio failed on {path:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8(out.stdout).unwrap();
    println!("meshio read {path:?}:\n{s}");
    Some(s)
}

/// The value after `prefix` on the line starting with it, parsed as f64.
fn meshio_value(summary: &str, prefix: &str) -> f64 {
    let line = summary
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no `{prefix}` in meshio output:\n{summary}"));
    line.rsplit(' ').next().unwrap().parse().unwrap()
}

#[test]
fn tet_mesh_with_fields_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("blocks_0001.vtu");
    let (points, tets) = tet_mesh();
    let pressure: Vec<f64> = (0..5).map(|i| 1e6 * (i as f64 + 0.5)).collect();
    let disp: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, -(i as f64), 1e-3]).collect();
    let state = [3, -7];
    let volume = [1.0 / 6.0, 0.05];
    let stress = [
        [1.0, 2.0, 3.0, 2.0, 5.0, 6.0, 3.0, 6.0, 9.0],
        [-1e7, 0.0, 0.0, 0.0, -2e7, 0.0, 0.0, 0.0, -3e7],
    ];
    write_vtu(
        &path,
        &points,
        Cells::Tets(&tets),
        &[
            Field::new("pressure", FieldValues::Scalar(&pressure)),
            Field::new("displacement", FieldValues::Vector(&disp)),
        ],
        &[
            Field::new("state", FieldValues::Int(&state)),
            Field::new("volume", FieldValues::Scalar(&volume)),
            Field::new("stress", FieldValues::Tensor(&stress)),
        ],
    )
    .unwrap();
    // Only the file itself in the folder (the temporary file was renamed).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);

    let text = std::fs::read_to_string(&path).unwrap();
    println!("{}", &text[..text.len().min(400)]);
    assert!(
        text.contains("<VTKFile type=\"UnstructuredGrid\""),
        "{text}"
    );
    assert!(text.contains("byte_order=\"LittleEndian\""), "{text}");
    assert!(text.contains("Name=\"state\" format=\"binary\""), "{text}");

    let p = read_piece(&path);
    assert_eq!(p.num_points(), 5);
    assert_eq!(p.cells.types.len(), 2);
    assert!(p
        .cells
        .types
        .iter()
        .all(|t| *t == vtkio::model::CellType::Tetra));
    assert_eq!(
        f64s(&p.points),
        points.iter().flatten().copied().collect::<Vec<_>>()
    );
    match &p.cells.cell_verts {
        vtkio::model::VertexNumbers::XML {
            connectivity,
            offsets,
        } => {
            assert_eq!(connectivity, &[0, 1, 2, 3, 0, 2, 1, 4]);
            assert_eq!(offsets, &[4, 8]);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(f64s(array(&p.data.point, "pressure")), pressure);
    assert_eq!(
        f64s(array(&p.data.point, "displacement")),
        disp.iter().flatten().copied().collect::<Vec<_>>()
    );
    assert_eq!(array(&p.data.cell, "state"), &IOBuffer::I32(state.to_vec()));
    assert_eq!(f64s(array(&p.data.cell, "volume")), volume);
    assert_eq!(
        f64s(array(&p.data.cell, "stress")),
        stress.iter().flatten().copied().collect::<Vec<_>>()
    );

    if let Some(s) = meshio_summary(&path) {
        assert!(s.contains("points 5 "), "{s}");
        assert!(s.contains("cells tetra 2 13"), "{s}");
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(
            close(meshio_value(&s, "point pressure 5 f"), sum(&pressure)),
            "{s}"
        );
        let dsum: f64 = disp.iter().flatten().sum();
        assert!(
            close(meshio_value(&s, "point displacement 5 f"), dsum),
            "{s}"
        );
        assert!(close(meshio_value(&s, "cell state 2 i"), -4.0), "{s}");
        assert!(
            close(meshio_value(&s, "cell volume 2 f"), sum(&volume)),
            "{s}"
        );
        let ssum: f64 = stress.iter().flatten().sum();
        assert!(close(meshio_value(&s, "cell stress 2 f"), ssum), "{s}");
    }
}

#[test]
fn triangle_mesh_with_fields_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("joints_0001.vtu");
    // A unit square split into 2 triangles, plus a separate triangle above.
    let points = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
    ];
    let tris = [[0, 1, 2], [0, 2, 3], [4, 5, 6]];
    let aperture = [1e-4, 2.5e-5, 0.0];
    let state = [0, 1, 2];
    let normal = [[0.0, 0.0, 1.0]; 3];
    let height: Vec<f64> = points.iter().map(|p| p[2]).collect();
    write_vtu(
        &path,
        &points,
        Cells::Triangles(&tris),
        &[Field::new("height", FieldValues::Scalar(&height))],
        &[
            Field::new("aperture", FieldValues::Scalar(&aperture)),
            Field::new("state", FieldValues::Int(&state)),
            Field::new("normal", FieldValues::Vector(&normal)),
        ],
    )
    .unwrap();
    let p = read_piece(&path);
    assert_eq!(p.num_points(), 7);
    assert_eq!(p.cells.types, vec![vtkio::model::CellType::Triangle; 3]);
    assert_eq!(f64s(array(&p.data.cell, "aperture")), aperture);
    assert_eq!(array(&p.data.cell, "state"), &IOBuffer::I32(state.to_vec()));
    assert_eq!(f64s(array(&p.data.point, "height")), height);
    if let Some(s) = meshio_summary(&path) {
        assert!(s.contains("points 7 "), "{s}");
        assert!(s.contains("cells triangle 3 "), "{s}");
        assert_eq!(meshio_value(&s, "cell aperture 3 f"), 1.25e-4);
        assert_eq!(meshio_value(&s, "cell state 3 i"), 3.0);
        assert_eq!(meshio_value(&s, "cell normal 3 f"), 3.0);
        assert_eq!(meshio_value(&s, "point height 7 f"), 3.0);
    }
}

fn invalid(r: Result<(), ReportError>) -> String {
    match r {
        Err(e @ ReportError::Invalid { .. }) => e.to_string(),
        other => panic!("expected Invalid, got {other:?}"),
    }
}

#[test]
fn inconsistent_input_is_an_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.vtu");
    let (points, tets) = tet_mesh();
    let short = [1.0; 4];
    let e = invalid(write_vtu(
        &path,
        &points,
        Cells::Tets(&tets),
        &[Field::new("pressure", FieldValues::Scalar(&short))],
        &[],
    ));
    assert!(
        e.contains("bad.vtu") && e.contains("`pressure` has 4 values") && e.contains("5 points"),
        "{e}"
    );
    let e = invalid(write_vtu(
        &path,
        &points,
        Cells::Tets(&tets),
        &[],
        &[Field::new("state", FieldValues::Int(&[1, 2, 3]))],
    ));
    assert!(
        e.contains("cell field `state` has 3 values") && e.contains("2 cells"),
        "{e}"
    );
    let e = invalid(write_vtu(
        &path,
        &points,
        Cells::Tets(&[[0, 1, 2, 9]]),
        &[],
        &[],
    ));
    assert!(e.contains("cell 0 refers to point 9"), "{e}");
    let v = [1.0; 2];
    let e = invalid(write_vtu(
        &path,
        &points,
        Cells::Tets(&tets),
        &[],
        &[
            Field::new("a", FieldValues::Scalar(&v)),
            Field::new("a", FieldValues::Scalar(&v)),
        ],
    ));
    assert!(e.contains("given twice"), "{e}");
    let mut nan = points.clone();
    nan[2][1] = f64::NAN;
    let e = invalid(write_vtu(&path, &nan, Cells::Tets(&tets), &[], &[]));
    assert!(e.contains("point 2"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

    // A folder that does not exist: an I/O error naming the file.
    let missing = dir.path().join("no/such/dir/x.vtu");
    match write_vtu(&missing, &points, Cells::Tets(&tets), &[], &[]) {
        Err(e @ ReportError::Io { .. }) => assert!(e.to_string().contains("x.vtu"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn pvd_lists_the_series() {
    let dir = tempfile::tempdir().unwrap();
    let (points, tets) = tet_mesh();
    let mut entries = Vec::new();
    let names: Vec<String> = (0..3).map(|k| format!("blocks_{k:04}.vtu")).collect();
    for (k, name) in names.iter().enumerate() {
        let p: Vec<f64> = vec![k as f64; points.len()];
        write_vtu(
            &dir.path().join(name),
            &points,
            Cells::Tets(&tets),
            &[Field::new("pressure", FieldValues::Scalar(&p))],
            &[],
        )
        .unwrap();
        entries.push((0.1 * k as f64, name.as_str()));
    }
    let pvd = dir.path().join("blocks.pvd");
    write_pvd(&pvd, &entries).unwrap();
    let text = std::fs::read_to_string(&pvd).unwrap();
    assert!(text.contains("type=\"Collection\""), "{text}");
    assert!(
        text.contains("<DataSet timestep=\"0.2\" group=\"\" part=\"0\" file=\"blocks_0002.vtu\"/>"),
        "{text}"
    );
    assert_eq!(text.matches("<DataSet ").count(), 3);
    let e = invalid(write_pvd(&pvd, &[(f64::INFINITY, "a.vtu")]));
    assert!(e.contains("not finite"), "{e}");
    // The earlier file is still there and complete.
    assert_eq!(std::fs::read_to_string(&pvd).unwrap(), text);

    // meshio reads each step of the series (it has no .pvd reader; check the XML by hand).
    if meshio_summary(&dir.path().join(&names[2])).is_some() {
        let has_et = Command::new("python3")
            .args([
                "-c",
                "import sys, xml.etree.ElementTree as E; r = E.parse(sys.argv[1]).getroot(); \
                 print(len(r.find('Collection')))",
            ])
            .arg(&pvd)
            .output()
            .unwrap();
        assert_eq!(String::from_utf8_lossy(&has_et.stdout).trim(), "3");
    }
}

/// Non-finite field values (a NaN where a quantity is undefined) are written as they are;
/// both readers accept them.
#[test]
fn nan_field_values_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan.vtu");
    let (points, tets) = tet_mesh();
    let v = [f64::NAN, 1.0];
    write_vtu(
        &path,
        &points,
        Cells::Tets(&tets),
        &[],
        &[Field::new("ratio", FieldValues::Scalar(&v))],
    )
    .unwrap();
    let p = read_piece(&path);
    let back = f64s(array(&p.data.cell, "ratio"));
    assert!(back[0].is_nan() && back[1] == 1.0);
    if let Some(s) = meshio_summary(&path) {
        assert!(meshio_value(&s, "cell ratio 2 f").is_nan(), "{s}");
    }
}
