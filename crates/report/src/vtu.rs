//! VTK XML UnstructuredGrid (`.vtu`) files.
//!
//! Data arrays are written inline in base64 binary (`format="binary"`, uncompressed, little
//! endian, `header_type="UInt64"`), which ParaView, VTK and meshio read. Points are `Float64`,
//! connectivity and offsets `UInt64`, scalar/vector/tensor fields `Float64`, integer fields
//! `Int32`.

use std::io::Write;
use std::path::Path;

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, DataArray, DataSet, ElementType, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

use crate::{write_atomically, ReportError};

/// The cells of a `.vtu`: all of one kind, as vertex indices into the points.
#[derive(Clone, Copy, Debug)]
pub enum Cells<'a> {
    /// Linear tetrahedra (VTK_TETRA, type 10).
    Tets(&'a [[u32; 4]]),
    /// Linear triangles (VTK_TRIANGLE, type 5).
    Triangles(&'a [[u32; 3]]),
}

impl Cells<'_> {
    /// Number of cells.
    pub fn len(&self) -> usize {
        match self {
            Cells::Tets(c) => c.len(),
            Cells::Triangles(c) => c.len(),
        }
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Values of a field: one per point or one per cell.
#[derive(Clone, Copy, Debug)]
pub enum FieldValues<'a> {
    /// One real number each (written as `Float64`, 1 component).
    Scalar(&'a [f64]),
    /// One integer each (written as `Int32`, 1 component), e.g. a state or an id.
    Int(&'a [i32]),
    /// A 3-vector each (`Float64`, 3 components), e.g. a displacement, m.
    Vector(&'a [[f64; 3]]),
    /// A 3 x 3 tensor each in row-major order (`Float64`, 9 components), e.g. a stress, Pa.
    Tensor(&'a [[f64; 9]]),
}

impl FieldValues<'_> {
    /// Number of values (points or cells).
    pub fn len(&self) -> usize {
        match self {
            FieldValues::Scalar(v) => v.len(),
            FieldValues::Int(v) => v.len(),
            FieldValues::Vector(v) => v.len(),
            FieldValues::Tensor(v) => v.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A named field of a `.vtu`.
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    /// Name shown in ParaView (unique among the point fields, and among the cell fields).
    pub name: &'a str,
    /// The values.
    pub values: FieldValues<'a>,
}

impl<'a> Field<'a> {
    /// A field named `name` with `values`.
    pub fn new(name: &'a str, values: FieldValues<'a>) -> Self {
        Field { name, values }
    }
}

/// Write a VTK XML UnstructuredGrid file (`.vtu`) of `points` (m) and `cells`, with fields
/// given per point (`point_data`, each of `points.len()` values) and per cell (`cell_data`,
/// each of `cells.len()` values).
///
/// Checks first, writing nothing on error: field lengths, field names (non-empty, unique per
/// kind), cell vertex indices (< number of points) and finite point coordinates. The file is
/// written atomically (temporary file in the same folder, then rename).
pub fn write_vtu(
    path: &Path,
    points: &[[f64; 3]],
    cells: Cells<'_>,
    point_data: &[Field<'_>],
    cell_data: &[Field<'_>],
) -> Result<(), ReportError> {
    let invalid = |reason: String| ReportError::Invalid {
        path: path.display().to_string(),
        reason,
    };
    check(points, cells, point_data, cell_data).map_err(invalid)?;

    let (connectivity, offsets, types) = match cells {
        Cells::Tets(c) => flatten(c, CellType::Tetra),
        Cells::Triangles(c) => flatten(c, CellType::Triangle),
    };
    let piece = UnstructuredGridPiece {
        points: IOBuffer::F64(points.iter().flatten().copied().collect()),
        cells: vtkio::model::Cells {
            cell_verts: VertexNumbers::XML {
                connectivity,
                offsets,
            },
            types,
        },
        data: Attributes {
            point: point_data.iter().map(attribute).collect(),
            cell: cell_data.iter().map(attribute).collect(),
        },
    };
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(piece),
        file_path: None,
    };
    write_atomically(path, |w: &mut dyn Write| {
        vtk.write_xml(w).map_err(|e| ReportError::Vtk {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    })
}

fn check(
    points: &[[f64; 3]],
    cells: Cells<'_>,
    point_data: &[Field<'_>],
    cell_data: &[Field<'_>],
) -> Result<(), String> {
    if let Some(i) = points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(format!(
            "point {i} has non-finite coordinates {:?}",
            points[i]
        ));
    }
    let n = points.len();
    let bad_vertex = |k: usize, v: &[u32]| -> Result<(), String> {
        match v.iter().find(|&&i| i as usize >= n) {
            Some(i) => Err(format!(
                "cell {k} refers to point {i}, but there are {n} points"
            )),
            None => Ok(()),
        }
    };
    match cells {
        Cells::Tets(c) => c
            .iter()
            .enumerate()
            .try_for_each(|(k, v)| bad_vertex(k, v))?,
        Cells::Triangles(c) => c
            .iter()
            .enumerate()
            .try_for_each(|(k, v)| bad_vertex(k, v))?,
    }
    for (kind, fields, expected, what) in [
        ("point", point_data, n, "points"),
        ("cell", cell_data, cells.len(), "cells"),
    ] {
        let mut names = std::collections::HashSet::new();
        for f in fields {
            if f.name.trim().is_empty() {
                return Err(format!("a {kind} field has an empty name"));
            }
            if !names.insert(f.name) {
                return Err(format!("{kind} field `{}` is given twice", f.name));
            }
            if f.values.len() != expected {
                return Err(format!(
                    "{kind} field `{}` has {} values, but there are {expected} {what}",
                    f.name,
                    f.values.len()
                ));
            }
        }
    }
    Ok(())
}

fn flatten<const N: usize>(c: &[[u32; N]], t: CellType) -> (Vec<u64>, Vec<u64>, Vec<CellType>) {
    let connectivity = c.iter().flatten().map(|&i| u64::from(i)).collect();
    let offsets = (1..=c.len() as u64).map(|k| k * N as u64).collect();
    (connectivity, offsets, vec![t; c.len()])
}

fn attribute(f: &Field<'_>) -> Attribute {
    let (elem, data) = match f.values {
        FieldValues::Scalar(v) => (
            ElementType::Scalars {
                num_comp: 1,
                lookup_table: None,
            },
            IOBuffer::F64(v.to_vec()),
        ),
        FieldValues::Int(v) => (
            ElementType::Scalars {
                num_comp: 1,
                lookup_table: None,
            },
            IOBuffer::I32(v.to_vec()),
        ),
        FieldValues::Vector(v) => (
            ElementType::Vectors,
            IOBuffer::F64(v.iter().flatten().copied().collect()),
        ),
        FieldValues::Tensor(v) => (
            ElementType::Tensors,
            IOBuffer::F64(v.iter().flatten().copied().collect()),
        ),
    };
    Attribute::DataArray(DataArray {
        name: f.name.to_string(),
        elem,
        data,
    })
}
