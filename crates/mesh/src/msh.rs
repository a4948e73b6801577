//! Gmsh MSH 4.1 import and export.
//!
//! # Physical-group convention
//!
//! A file brings a mesh of the rock (the borehole carved out) as:
//!
//! - **4-node tetrahedra** (`Tet4`, Gmsh element type 4) in volume entities. Every element of
//!   every volume entity is taken, whatever its physical group (the group `rock` is written
//!   on export and is conventional, not required). Any other element type in a volume entity
//!   (`Tet10`, `Hex8`, `Prism6`, ...) is an error.
//! - **3-node triangles** (`Tri3`) in surface entities that belong to a physical surface named
//!   `xmin`, `xmax`, `ymin`, `ymax`, `zmin`, `zmax` or `wall` ([`BoundaryTag::name`]). Every
//!   boundary face of the tetrahedra (a face of exactly one tetrahedron) must be covered by
//!   exactly one such triangle.
//! - Optionally, triangles in a physical surface named `plane`: internal faces (each shared
//!   by two tetrahedra) of the embedded planar surface, read into [`TetMesh::plane_faces`].
//! - Physical groups of any other name, on surfaces or elsewhere, are ignored without error
//!   ([`MshImport::ignored_groups`] lists them), as are points, curves and their elements.
//!
//! Names are matched exactly (lower case). The vertex order of the triangles in the file does
//! not matter: boundary faces are turned to be counter-clockwise seen from outside the rock,
//! tetrahedra to be positively oriented (by swapping two vertices where needed).
//!
//! Vertices are the nodes used by at least one tetrahedron, renumbered compactly in the
//! order of the file's `$Nodes` section; nodes no tetrahedron uses are dropped.
//!
//! # Export
//!
//! [`write_msh`] / [`to_msh_string`] write ASCII MSH 4.1 that this module, Gmsh and meshio
//! read: one surface entity per boundary tag present (physical group of the same name), one
//! for `plane` if the mesh has plane faces, one volume entity (physical group `rock`), all
//! nodes in the volume's node block with tags `1..=n` in vertex order. Coordinates are written
//! in Rust's shortest round-trip form, so export then import reproduces the points bit for
//! bit, the vertex order, the tetrahedra (vertex lists unchanged) and the boundary faces
//! (vertex lists and tags unchanged; their order becomes grouped by tag in
//! [`BoundaryTag::ALL`] order, stable within a tag).
//!
//! # Caveats of the parser (`mshio` 0.4)
//!
//! `mshio` does not read `$PhysicalNames`; this module reads that (always ASCII) section
//! itself. When the node tags of a file are contiguous (`max - min + 1 == count`), `mshio`
//! does not keep the per-node tags; they are then taken as consecutive in the order of the
//! node blocks, which is how Gmsh writes them. A panic inside `mshio` on malformed input is
//! caught and reported as an error.

use std::collections::{BTreeSet, HashMap};
use std::fmt::Write as _;
use std::path::Path;

use mshio::{ElementType, MshFile};

use crate::quality::tet_volume;
use crate::{BoundaryFace, BoundaryTag, MeshError, TetMesh, VertexId, TET_FACES};

/// Physical-group name of the embedded planar surface ([`TetMesh::plane_faces`]).
pub const PLANE_GROUP: &str = "plane";
/// Physical-group name written for the volume on export.
pub const ROCK_GROUP: &str = "rock";

/// The result of an import with what was ignored.
#[derive(Clone, Debug, PartialEq)]
pub struct MshImport {
    /// The mesh.
    pub mesh: TetMesh,
    /// Physical groups that were ignored, as `"name" (dim D, tag T)`, in file order.
    pub ignored_groups: Vec<String>,
}

/// Read a Gmsh MSH 4.1 file (ASCII or binary). See the [module docs](self) for the convention.
pub fn read_msh(path: &Path) -> Result<TetMesh, MeshError> {
    read_msh_detailed(path).map(|i| i.mesh)
}

/// Like [`read_msh`], also returning the ignored physical groups.
pub fn read_msh_detailed(path: &Path) -> Result<MshImport, MeshError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: origin.clone(),
        source,
    })?;
    parse_msh_detailed(&bytes, &origin)
}

/// Parse the bytes of a Gmsh MSH 4.1 file; `origin` names it in errors.
pub fn parse_msh(bytes: &[u8], origin: &str) -> Result<TetMesh, MeshError> {
    parse_msh_detailed(bytes, origin).map(|i| i.mesh)
}

/// Like [`parse_msh`], also returning the ignored physical groups.
pub fn parse_msh_detailed(bytes: &[u8], origin: &str) -> Result<MshImport, MeshError> {
    let err = |reason: String| MeshError::Msh {
        path: origin.to_string(),
        reason,
    };
    let format = check_header(bytes).map_err(err)?;
    check_section_counts(bytes, format).map_err(err)?;
    let names = parse_physical_names(bytes).map_err(err)?;
    let file = parse_with_mshio(bytes).map_err(err)?;
    build_mesh(&file, &names).map_err(err)
}

/// What the `$MeshFormat` line says about the encoding of the numbers that follow.
#[derive(Clone, Copy, Debug)]
struct Format {
    /// File type 1 (binary) rather than 0 (ASCII).
    binary: bool,
    /// Bytes of a `size_t` in a binary file (the data size, 4 or 8).
    size_t: usize,
    /// Byte order of a binary file (from its endianness marker, the integer 1).
    little_endian: bool,
}

/// Check the `$MeshFormat` section before handing the bytes to `mshio` (which panics on some
/// header values).
fn check_header(bytes: &[u8]) -> Result<Format, String> {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let rest = &bytes[start..];
    let Some(rest) = rest.strip_prefix(b"$MeshFormat") else {
        return Err("not a Gmsh MSH file: it does not begin with $MeshFormat".into());
    };
    let line_end = |s: &[u8]| s.iter().position(|&b| b == b'\n');
    let after = match line_end(rest) {
        Some(i) if rest[..i].iter().all(|b| b.is_ascii_whitespace()) => &rest[i + 1..],
        _ => return Err("$MeshFormat: the section header line is malformed".into()),
    };
    let Some(i) = line_end(after) else {
        return Err("$MeshFormat: the file ends inside the format line".into());
    };
    let line = String::from_utf8_lossy(&after[..i]);
    let f: Vec<&str> = line.split_whitespace().collect();
    if f.len() != 3 {
        return Err(format!(
            "$MeshFormat: expected `version file-type data-size`, found `{}`",
            line.trim()
        ));
    }
    if f[0] != "4.1" {
        return Err(format!(
            "$MeshFormat: version {} is not supported (only MSH 4.1; in Gmsh use -format msh41)",
            f[0]
        ));
    }
    if f[1] != "0" && f[1] != "1" {
        return Err(format!(
            "$MeshFormat: file type {} is neither 0 (ASCII) nor 1 (binary)",
            f[1]
        ));
    }
    if f[2] != "4" && f[2] != "8" {
        return Err(format!(
            "$MeshFormat: data size {} is not supported (4 or 8)",
            f[2]
        ));
    }
    let binary = f[1] == "1";
    let mut little_endian = true;
    if binary {
        let Some(marker) = after.get(i + 1..i + 5) else {
            return Err("$MeshFormat: the file ends before the binary endianness marker".into());
        };
        let marker = [marker[0], marker[1], marker[2], marker[3]];
        little_endian = i32::from_le_bytes(marker) == 1;
    }
    Ok(Format {
        binary,
        size_t: if f[2] == "4" { 4 } else { 8 },
        little_endian,
    })
}

/// Check the entry counts in the headers of the `$Nodes` and `$Elements` sections before
/// handing the bytes to `mshio`, which computes `count - 1` (an arithmetic overflow, a
/// panic in a build with overflow checks) when a section declares no entries. Only the
/// first line that is exactly the section's start tag is looked at; a count that cannot
/// be read is left to `mshio` to report.
fn check_section_counts(bytes: &[u8], format: Format) -> Result<(), String> {
    for (section, what) in [("$Nodes", "nodes"), ("$Elements", "elements")] {
        let Some(body) = section_body(bytes, section.as_bytes()) else {
            continue;
        };
        // The header is `numEntityBlocks numEntries minTag maxTag`.
        let count = if format.binary {
            let w = format.size_t;
            body.get(w..2 * w).map(|b| {
                let mut v = [0u8; 8];
                if format.little_endian {
                    v[..w].copy_from_slice(b);
                    u64::from_le_bytes(v)
                } else {
                    v[8 - w..].copy_from_slice(b);
                    u64::from_be_bytes(v)
                }
            })
        } else {
            let head = &body[..body.len().min(256)];
            String::from_utf8_lossy(head)
                .split_ascii_whitespace()
                .nth(1)
                .and_then(|t| t.parse::<u64>().ok())
        };
        if count == Some(0) {
            return Err(format!(
                "{section}: the section declares 0 {what}; omit the section or list its {what}"
            ));
        }
    }
    Ok(())
}

/// The bytes after the first line that holds only `tag` (leading spaces allowed, then `\n`
/// or `\r\n`), where `mshio` would start that section.
fn section_body<'a>(bytes: &'a [u8], tag: &[u8]) -> Option<&'a [u8]> {
    let mut from = 0;
    while let Some(k) = bytes[from..].windows(tag.len()).position(|w| w == tag) {
        let at = from + k;
        from = at + 1;
        let line_start = bytes[..at]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        if !bytes[line_start..at]
            .iter()
            .all(|&b| b == b' ' || b == b'\t')
        {
            continue;
        }
        let rest = &bytes[at + tag.len()..];
        if let Some(r) = rest.strip_prefix(b"\n") {
            return Some(r);
        }
        if let Some(r) = rest.strip_prefix(b"\r\n") {
            return Some(r);
        }
    }
    None
}

/// Physical names keyed by (dimension, physical tag). `mshio` 0.4 does not read this section.
fn parse_physical_names(bytes: &[u8]) -> Result<HashMap<(i32, i32), String>, String> {
    let mut names = HashMap::new();
    let key = b"$PhysicalNames";
    let Some(pos) = bytes
        .windows(key.len())
        .enumerate()
        .find(|&(i, w)| w == key && (i == 0 || bytes[i - 1] == b'\n'))
        .map(|(i, _)| i)
    else {
        return Ok(names);
    };
    let mut lines = bytes[pos..].split(|&b| b == b'\n').skip(1);
    let mut next = |what: &str| -> Result<String, String> {
        lines
            .next()
            .map(|l| String::from_utf8_lossy(l).trim().to_string())
            .ok_or_else(|| format!("$PhysicalNames: the file ends before {what}"))
    };
    let count_line = next("the number of names")?;
    let count: usize = count_line
        .parse()
        .map_err(|_| format!("$PhysicalNames: `{count_line}` is not a number of physical names"))?;
    for k in 0..count {
        let line = next("all physical names are listed")?;
        let bad = || {
            format!(
                "$PhysicalNames: entry {} `{line}` is not `dim tag \"name\"`",
                k + 1
            )
        };
        let (dim, rest) = split_token(&line).ok_or_else(bad)?;
        let (tag, name) = split_token(rest).ok_or_else(bad)?;
        let dim: i32 = dim.parse().map_err(|_| bad())?;
        let tag: i32 = tag.parse().map_err(|_| bad())?;
        let name = name.trim();
        let name = name
            .strip_prefix('"')
            .and_then(|n| n.strip_suffix('"'))
            .ok_or_else(bad)?;
        if names.insert((dim, tag), name.to_string()).is_some() {
            return Err(format!(
                "$PhysicalNames: physical tag {tag} of dimension {dim} is named twice"
            ));
        }
    }
    match next("$EndPhysicalNames")? {
        l if l == "$EndPhysicalNames" => Ok(names),
        l => Err(format!(
            "$PhysicalNames: expected $EndPhysicalNames after {count} names, found `{l}`"
        )),
    }
}

/// The first whitespace-separated token of `s` and the rest.
fn split_token(s: &str) -> Option<(&str, &str)> {
    let s = s.trim_start();
    let end = s.find(char::is_whitespace)?;
    Some((&s[..end], &s[end..]))
}

/// Run `mshio`, turning its errors (and any panic) into a message.
fn parse_with_mshio(bytes: &[u8]) -> Result<MshFile<u64, i32, f64>, String> {
    let result = std::panic::catch_unwind(|| match mshio::parse_msh_bytes(bytes) {
        Ok(f) => Ok(f),
        Err(e) => Err(describe_mshio_error(bytes, &e)),
    });
    match result {
        Ok(r) => r,
        Err(_) => Err("the MSH parser (mshio) failed on malformed content".into()),
    }
}

fn describe_mshio_error(bytes: &[u8], e: &mshio::MshParserError<&[u8]>) -> String {
    use mshio::error::MshParserErrorKind as K;
    let mut contexts = Vec::new();
    let mut kind = None;
    let mut at = None;
    for (input, k) in &e.backtrace {
        if at.is_none() {
            let off = (input.as_ptr() as usize).saturating_sub(bytes.as_ptr() as usize);
            at = Some(off.min(bytes.len()));
        }
        match k {
            K::Context(c) => contexts.push(c.to_string()),
            K::NomError(_) => {}
            other => {
                if kind.is_none() {
                    kind = Some(other.to_string());
                }
            }
        }
    }
    let mut s = String::from("cannot parse");
    if let Some(off) = at {
        let line = bytes[..off].iter().filter(|&&b| b == b'\n').count() + 1;
        let _ = write!(s, " at byte {off} (line {line})");
    }
    let _ = write!(
        s,
        ": {}",
        kind.unwrap_or_else(|| "unexpected or missing content".into())
    );
    if !contexts.is_empty() {
        contexts.reverse();
        let _ = write!(s, " (in {})", contexts.join(" > "));
    }
    s
}

/// What a surface entity contributes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum SurfaceRole {
    Boundary(BoundaryTag),
    Plane,
}

fn build_mesh(
    file: &MshFile<u64, i32, f64>,
    names: &HashMap<(i32, i32), String>,
) -> Result<MshImport, String> {
    let data = &file.data;
    let mut ignored_groups = Vec::new();

    // Surface entity -> its role (from the names of its physical groups).
    let mut roles: HashMap<i32, SurfaceRole> = HashMap::new();
    let mut ignored_seen = BTreeSet::new();
    let mut note_ignored = |dim: i32, tag: i32, ignored: &mut Vec<String>| {
        if ignored_seen.insert((dim, tag)) {
            let name = names
                .get(&(dim, tag))
                .map(|n| format!("\"{n}\""))
                .unwrap_or_else(|| "(unnamed)".into());
            ignored.push(format!("{name} (dim {dim}, tag {tag})"));
        }
    };
    if let Some(ent) = &data.entities {
        for s in &ent.surfaces {
            let mut role: Option<(SurfaceRole, &str)> = None;
            for &pt in &s.physical_tags {
                let pt = pt.abs();
                let Some(name) = names.get(&(2, pt)) else {
                    note_ignored(2, pt, &mut ignored_groups);
                    continue;
                };
                let r = if name == PLANE_GROUP {
                    SurfaceRole::Plane
                } else if let Some(t) = BoundaryTag::from_name(name) {
                    SurfaceRole::Boundary(t)
                } else {
                    note_ignored(2, pt, &mut ignored_groups);
                    continue;
                };
                match role {
                    Some((r0, n0)) if r0 != r => {
                        return Err(format!(
                            "surface entity {} is in two physical groups, \"{n0}\" and \
                             \"{name}\": a boundary face can carry only one tag",
                            s.tag
                        ))
                    }
                    _ => role = Some((r, name)),
                }
            }
            if let Some((r, _)) = role {
                roles.insert(s.tag, r);
            }
        }
        for v in &ent.volumes {
            for &pt in &v.physical_tags {
                if names.get(&(3, pt.abs())).map(String::as_str) != Some(ROCK_GROUP) {
                    note_ignored(3, pt.abs(), &mut ignored_groups);
                }
            }
        }
        for (dim, tags) in [
            (
                0,
                ent.points
                    .iter()
                    .map(|p| &p.physical_tags)
                    .collect::<Vec<_>>(),
            ),
            (1, ent.curves.iter().map(|c| &c.physical_tags).collect()),
        ] {
            for pts in tags {
                for &pt in pts {
                    note_ignored(dim, pt.abs(), &mut ignored_groups);
                }
            }
        }
    }

    // Nodes in file order, with their tags.
    let Some(nodes) = &data.nodes else {
        return Err("the file has no $Nodes section".into());
    };
    let mut node_tags: Vec<u64> = Vec::new();
    let mut coords: Vec<[f64; 3]> = Vec::new();
    let mut next_tag = nodes.min_node_tag;
    for block in &nodes.node_blocks {
        let n = block.nodes.len();
        let tags: Vec<u64> = match &block.node_tags {
            Some(map) => {
                let mut tags = vec![None; n];
                for (&tag, &i) in map {
                    if let Some(slot) = tags.get_mut(i) {
                        *slot = Some(tag);
                    }
                }
                if map.len() != n || tags.iter().any(Option::is_none) {
                    return Err(format!(
                        "node block of entity (dim {}, tag {}): a node tag appears twice",
                        block.entity_dim, block.entity_tag
                    ));
                }
                tags.into_iter().flatten().collect()
            }
            None => {
                let first = next_tag;
                next_tag = next_tag.saturating_add(n as u64);
                (0..n as u64).map(|k| first.saturating_add(k)).collect()
            }
        };
        node_tags.extend(tags);
        coords.extend(block.nodes.iter().map(|p| [p.x, p.y, p.z]));
    }
    let mut node_index: HashMap<u64, usize> = HashMap::with_capacity(node_tags.len());
    for (i, &t) in node_tags.iter().enumerate() {
        if node_index.insert(t, i).is_some() {
            return Err(format!("node {t}: the tag appears twice in $Nodes"));
        }
    }
    for (i, p) in coords.iter().enumerate() {
        if p.iter().any(|c| !c.is_finite()) {
            return Err(format!(
                "node {}: coordinates {p:?} are not finite",
                node_tags[i]
            ));
        }
    }

    // Elements.
    let Some(elements) = &data.elements else {
        return Err("the file has no $Elements section".into());
    };
    let lookup = |elem: u64, tag: u64| -> Result<usize, String> {
        node_index
            .get(&tag)
            .copied()
            .ok_or_else(|| format!("element {elem}: node {tag} is not defined in $Nodes"))
    };
    let mut tets_file: Vec<([usize; 4], u64)> = Vec::new();
    // (file node indices, role, element tag)
    let mut tris_file: Vec<([usize; 3], SurfaceRole, u64)> = Vec::new();
    for block in &elements.element_blocks {
        match block.entity_dim {
            3 => {
                if block.element_type != ElementType::Tet4 {
                    let tag = block.elements.first().map(|e| e.element_tag);
                    return Err(format!(
                        "volume entity {}: elements of type {:?} (e.g. element {}) are not \
                         4-node tetrahedra (Tet4); only linear tetrahedra are supported",
                        block.entity_tag,
                        block.element_type,
                        tag.map_or("?".to_string(), |t| t.to_string())
                    ));
                }
                for e in &block.elements {
                    let [a, b, c, d] = e.nodes[..] else {
                        return Err(format!(
                            "element {}: a tetrahedron needs 4 nodes, found {}",
                            e.element_tag,
                            e.nodes.len()
                        ));
                    };
                    let v = [
                        lookup(e.element_tag, a)?,
                        lookup(e.element_tag, b)?,
                        lookup(e.element_tag, c)?,
                        lookup(e.element_tag, d)?,
                    ];
                    tets_file.push((v, e.element_tag));
                }
            }
            2 => {
                let Some(&role) = roles.get(&block.entity_tag) else {
                    continue;
                };
                if block.element_type != ElementType::Tri3 {
                    return Err(format!(
                        "surface entity {} (physical group \"{}\"): elements of type {:?} are \
                         not 3-node triangles (Tri3)",
                        block.entity_tag,
                        role_name(role),
                        block.element_type
                    ));
                }
                for e in &block.elements {
                    let [a, b, c] = e.nodes[..] else {
                        return Err(format!(
                            "element {}: a triangle needs 3 nodes, found {}",
                            e.element_tag,
                            e.nodes.len()
                        ));
                    };
                    let v = [
                        lookup(e.element_tag, a)?,
                        lookup(e.element_tag, b)?,
                        lookup(e.element_tag, c)?,
                    ];
                    tris_file.push((v, role, e.element_tag));
                }
            }
            _ => {}
        }
    }
    if tets_file.is_empty() {
        return Err("the file has no tetrahedra (no Tet4 elements in a volume entity)".into());
    }

    // Compact renumbering in file order of the nodes used by tetrahedra.
    let mut used = vec![false; coords.len()];
    for (v, _) in &tets_file {
        for &i in v {
            used[i] = true;
        }
    }
    let mut new_of = vec![u32::MAX; coords.len()];
    let mut points = Vec::new();
    let mut file_tag_of = Vec::new();
    for i in 0..coords.len() {
        if used[i] {
            new_of[i] = points.len() as u32;
            points.push(coords[i]);
            file_tag_of.push(node_tags[i]);
        }
    }
    if points.len() > u32::MAX as usize - 1 {
        return Err("too many nodes for 32-bit vertex indices".into());
    }

    // Tetrahedra, positively oriented.
    let mut tets = Vec::with_capacity(tets_file.len());
    for (v, elem) in &tets_file {
        if v[0] == v[1]
            || v[0] == v[2]
            || v[0] == v[3]
            || v[1] == v[2]
            || v[1] == v[3]
            || v[2] == v[3]
        {
            return Err(format!("element {elem}: a tetrahedron uses a node twice"));
        }
        let mut t = v.map(|i| new_of[i]);
        let p = t.map(|i| points[i as usize]);
        let nodes = || {
            format!(
                "{} {} {} {}",
                node_tags[v[0]], node_tags[v[1]], node_tags[v[2]], node_tags[v[3]]
            )
        };
        let vol = tet_volume(&p);
        if !vol.is_finite() {
            return Err(format!(
                "element {elem}: the volume of the tetrahedron on nodes {} is not a finite \
                 number (coordinates too large)",
                nodes()
            ));
        }
        if vol == 0.0 {
            return Err(format!(
                "element {elem}: the tetrahedron on nodes {} has zero volume",
                nodes()
            ));
        }
        if vol < 0.0 {
            t.swap(2, 3);
            // Rounding can make both vertex orders come out negative for a tetrahedron
            // that is flat to within the precision of its coordinates; the mesh promises
            // `tet_volume > 0`, so such a tetrahedron is refused as degenerate.
            let turned = tet_volume(&t.map(|i| points[i as usize]));
            if turned <= 0.0 || !turned.is_finite() {
                return Err(format!(
                    "element {elem}: the tetrahedron on nodes {} is degenerate: its volume \
                     ({vol:e} m3 in one vertex order, {turned:e} m3 in the other) is within \
                     rounding of zero",
                    nodes()
                ));
            }
        }
        tets.push(t);
    }

    // Faces of the tetrahedra: sorted key -> (number of tets, first outward-ordered face).
    let mut faces: HashMap<[u32; 3], (u32, [u32; 3])> = HashMap::with_capacity(tets.len() * 3);
    let mut non_manifold = None;
    for t in &tets {
        for lf in TET_FACES {
            let f = [t[lf[0]], t[lf[1]], t[lf[2]]];
            let e = faces.entry(sorted3(f)).or_insert((0, f));
            e.0 += 1;
            if e.0 > 2 && non_manifold.is_none() {
                non_manifold = Some(f);
            }
        }
    }
    let describe_face = |f: [u32; 3]| {
        let c = centroid(&points, f);
        format!(
            "face on nodes {} {} {} (centroid ({}, {}, {}))",
            file_tag_of[f[0] as usize],
            file_tag_of[f[1] as usize],
            file_tag_of[f[2] as usize],
            c[0],
            c[1],
            c[2]
        )
    };
    if let Some(f) = non_manifold {
        return Err(format!(
            "{} is shared by more than two tetrahedra: the mesh is not a manifold (duplicate or \
             overlapping tetrahedra?)",
            describe_face(f)
        ));
    }

    // Tagged triangles.
    let mut boundary = Vec::new();
    let mut plane_faces = Vec::new();
    let mut taken: HashMap<[u32; 3], (SurfaceRole, u64)> = HashMap::new();
    for (v, role, elem) in &tris_file {
        let tri_nodes = || {
            format!(
                "{} {} {}",
                node_tags[v[0]], node_tags[v[1]], node_tags[v[2]]
            )
        };
        if v.iter().any(|&i| !used[i]) {
            return Err(format!(
                "element {elem} (triangle on nodes {}, physical group \"{}\") is not a face of \
                 any tetrahedron",
                tri_nodes(),
                role_name(*role)
            ));
        }
        let f = v.map(|i| new_of[i]);
        let key = sorted3(f);
        let Some(&(n, outward)) = faces.get(&key) else {
            return Err(format!(
                "element {elem} (triangle on nodes {}, physical group \"{}\") is not a face of \
                 any tetrahedron",
                tri_nodes(),
                role_name(*role)
            ));
        };
        if let Some((r0, e0)) = taken.insert(key, (*role, *elem)) {
            return Err(format!(
                "element {elem} (triangle on nodes {}, physical group \"{}\"): the face is \
                 already tagged by element {e0} (physical group \"{}\"); a face carries \
                 exactly one tag",
                tri_nodes(),
                role_name(*role),
                role_name(r0)
            ));
        }
        match role {
            SurfaceRole::Boundary(tag) => {
                if n != 1 {
                    return Err(format!(
                        "element {elem} (triangle on nodes {}, physical group \"{}\") is an \
                         internal face of the tetrahedra (shared by two), not a boundary face",
                        tri_nodes(),
                        tag.name()
                    ));
                }
                let f = if same_orientation(f, outward) {
                    f
                } else {
                    [f[0], f[2], f[1]]
                };
                boundary.push(BoundaryFace {
                    vertices: f.map(VertexId),
                    tag: *tag,
                });
            }
            SurfaceRole::Plane => {
                if n != 2 {
                    return Err(format!(
                        "element {elem} (triangle on nodes {}, physical group \"{PLANE_GROUP}\") \
                         is a boundary face of the tetrahedra; plane faces must be internal \
                         (shared by two tetrahedra)",
                        tri_nodes()
                    ));
                }
                plane_faces.push(f.map(VertexId));
            }
        }
    }

    // Every boundary face carries a tag (check in tetrahedron order, deterministically).
    let mut untagged = 0usize;
    let mut first_untagged = None;
    for t in &tets {
        for lf in TET_FACES {
            let f = [t[lf[0]], t[lf[1]], t[lf[2]]];
            let key = sorted3(f);
            if faces[&key].0 == 1 && !taken.contains_key(&key) {
                untagged += 1;
                first_untagged.get_or_insert(f);
            }
        }
    }
    if let Some(f) = first_untagged {
        return Err(format!(
            "{} is a boundary face of the tetrahedra but is untagged (no triangle on it in a \
             physical surface named xmin, xmax, ymin, ymax, zmin, zmax or wall); {untagged} \
             boundary face(s) are untagged in all",
            describe_face(f)
        ));
    }

    Ok(MshImport {
        mesh: TetMesh {
            points,
            tets,
            boundary,
            plane_faces,
        },
        ignored_groups,
    })
}

fn role_name(r: SurfaceRole) -> &'static str {
    match r {
        SurfaceRole::Boundary(t) => t.name(),
        SurfaceRole::Plane => PLANE_GROUP,
    }
}

fn sorted3(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}

/// Whether `a` and `b` (the same three vertices) have the same cyclic order.
fn same_orientation(a: [u32; 3], b: [u32; 3]) -> bool {
    (0..3).any(|r| a == [b[r], b[(r + 1) % 3], b[(r + 2) % 3]])
}

fn centroid(points: &[[f64; 3]], f: [u32; 3]) -> [f64; 3] {
    let [a, b, c] = f.map(|i| points[i as usize]);
    [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
}

/// Write `mesh` as ASCII Gmsh MSH 4.1 (see the [module docs](self)). The file is written to
/// a temporary file in the same folder and then renamed, so a failed write leaves no
/// half-written file under `path`.
pub fn write_msh(mesh: &TetMesh, path: &Path) -> Result<(), MeshError> {
    let text = to_msh_string(mesh)?;
    let io = |source| MeshError::Io {
        path: path.display().to_string(),
        source,
    };
    crate::atomic::write_atomically(path, |w| w.write_all(text.as_bytes()).map_err(io), io)
}

/// The ASCII Gmsh MSH 4.1 text of `mesh` (see the [module docs](self)).
///
/// Fails if a tetrahedron or face refers to a vertex that does not exist.
pub fn to_msh_string(mesh: &TetMesh) -> Result<String, MeshError> {
    let err = |reason: String| MeshError::Msh {
        path: "(export)".into(),
        reason,
    };
    let n = mesh.points.len();
    let check = |what: &str, k: usize, v: &[u32]| -> Result<(), MeshError> {
        match v.iter().find(|&&i| i as usize >= n) {
            Some(i) => Err(err(format!(
                "{what} {k} refers to vertex {i}, but the mesh has {n} vertices"
            ))),
            None => Ok(()),
        }
    };
    for (k, t) in mesh.tets.iter().enumerate() {
        check("tetrahedron", k, t)?;
    }
    for (k, f) in mesh.boundary.iter().enumerate() {
        check("boundary face", k, &f.vertices.map(|v| v.0))?;
    }
    for (k, f) in mesh.plane_faces.iter().enumerate() {
        check("plane face", k, &f.map(|v| v.0))?;
    }

    // Surface groups: (physical tag = entity tag, name, faces).
    let mut groups: Vec<(i32, &str, Vec<[u32; 3]>)> = Vec::new();
    for (k, tag) in BoundaryTag::ALL.into_iter().enumerate() {
        let faces: Vec<[u32; 3]> = mesh
            .boundary
            .iter()
            .filter(|f| f.tag == tag)
            .map(|f| f.vertices.map(|v| v.0))
            .collect();
        if !faces.is_empty() {
            groups.push((k as i32 + 1, tag.name(), faces));
        }
    }
    let n_boundary_groups = groups.len();
    if !mesh.plane_faces.is_empty() {
        groups.push((
            8,
            PLANE_GROUP,
            mesh.plane_faces.iter().map(|f| f.map(|v| v.0)).collect(),
        ));
    }
    const ROCK_TAG: i32 = 9;
    const VOLUME_ENTITY: i32 = 1;

    let mut s = String::with_capacity(64 * (n + mesh.tets.len()) + 1024);
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    let _ = writeln!(s, "$PhysicalNames\n{}", groups.len() + 1);
    for (tag, name, _) in &groups {
        let _ = writeln!(s, "2 {tag} \"{name}\"");
    }
    let _ = writeln!(s, "3 {ROCK_TAG} \"{ROCK_GROUP}\"\n$EndPhysicalNames");

    let bbox = |verts: &mut dyn Iterator<Item = u32>| {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in verts {
            let p = mesh.points[v as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if lo[0] > hi[0] {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        format!(
            "{} {} {} {} {} {}",
            fmt_f(lo[0]),
            fmt_f(lo[1]),
            fmt_f(lo[2]),
            fmt_f(hi[0]),
            fmt_f(hi[1]),
            fmt_f(hi[2])
        )
    };
    let _ = writeln!(s, "$Entities\n0 0 {} 1", groups.len());
    for (tag, _, faces) in &groups {
        let b = bbox(&mut faces.iter().flatten().copied());
        let _ = writeln!(s, "{tag} {b} 1 {tag} 0");
    }
    let b = bbox(&mut (0..n as u32));
    let _ = write!(s, "{VOLUME_ENTITY} {b} 1 {ROCK_TAG} {n_boundary_groups}");
    for (tag, _, _) in &groups[..n_boundary_groups] {
        let _ = write!(s, " {tag}");
    }
    s.push_str("\n$EndEntities\n");

    // All nodes in one block of the volume entity, tags 1..=n in vertex order.
    let _ = writeln!(s, "$Nodes\n1 {n} {} {n}", n.min(1));
    let _ = writeln!(s, "3 {VOLUME_ENTITY} 0 {n}");
    for k in 1..=n {
        let _ = writeln!(s, "{k}");
    }
    for p in &mesh.points {
        let _ = writeln!(s, "{} {} {}", fmt_f(p[0]), fmt_f(p[1]), fmt_f(p[2]));
    }
    s.push_str("$EndNodes\n");

    let n_elems: usize = groups.iter().map(|g| g.2.len()).sum::<usize>() + mesh.tets.len();
    let _ = writeln!(
        s,
        "$Elements\n{} {n_elems} {} {n_elems}",
        groups.len() + 1,
        n_elems.min(1)
    );
    let mut e = 0usize;
    for (tag, _, faces) in &groups {
        let _ = writeln!(s, "2 {tag} 2 {}", faces.len());
        for f in faces {
            e += 1;
            let _ = writeln!(s, "{e} {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
        }
    }
    let _ = writeln!(s, "3 {VOLUME_ENTITY} 4 {}", mesh.tets.len());
    for t in &mesh.tets {
        e += 1;
        let _ = writeln!(s, "{e} {} {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1);
    }
    s.push_str("$EndElements\n");
    Ok(s)
}

/// Shortest text that parses back to the same `f64` (Rust's `Display` for floats), with
/// an exponent form for very large or small magnitudes to keep lines short.
fn fmt_f(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
