//! Building a [`TetMesh`] from what `mshio` parsed (see the [module docs](crate::msh) for
//! the convention), in stages: the roles of the surface entities from their physical
//! names, the nodes, the elements, a compact renumbering of the nodes the tetrahedra use,
//! the tetrahedra turned positive, the table of their faces, the tagged triangles matched
//! to those faces, and a last check that every boundary face is tagged. Each stage returns
//! the first error it finds, as a message naming the element, node or face.

use std::collections::{BTreeSet, HashMap};

use mshio::{Element, ElementBlock, ElementType, Entities, MshFile, Nodes};

use super::groups::{PLANE_GROUP, ROCK_GROUP};
use crate::quality::tet_volume;
use crate::{BoundaryFace, BoundaryTag, TetMesh, VertexId, TET_FACES};

/// The result of an import with what was ignored.
#[derive(Clone, Debug, PartialEq)]
pub struct MshImport {
    /// The mesh.
    pub mesh: TetMesh,
    /// Physical groups that were ignored, as `"name" (dim D, tag T)`, in file order.
    pub ignored_groups: Vec<String>,
}

/// Physical names keyed by (dimension, physical tag).
type PhysicalNames = HashMap<(i32, i32), String>;

/// What a surface entity contributes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum SurfaceRole {
    Boundary(BoundaryTag),
    Plane,
}

/// The mesh of a parsed file, with the physical groups it ignored.
pub(super) fn build_mesh(
    file: &MshFile<u64, i32, f64>,
    names: &PhysicalNames,
) -> Result<MshImport, String> {
    let data = &file.data;
    let mut ignored = IgnoredGroups::new(names);
    let mut roles = HashMap::new();
    if let Some(entities) = &data.entities {
        roles = surface_roles(entities, &mut ignored)?;
        note_other_ignored_groups(entities, &mut ignored);
    }
    let Some(nodes) = &data.nodes else {
        return Err("the file has no $Nodes section".into());
    };
    let nodes = read_nodes(nodes)?;
    let Some(elements) = &data.elements else {
        return Err("the file has no $Elements section".into());
    };
    let (file_tets, file_tris) = read_elements(&elements.element_blocks, &nodes, &roles)?;
    let vertices = renumber_used_nodes(&nodes, &file_tets)?;
    let tets = orient_tetrahedra(&file_tets, &vertices, &nodes)?;
    let faces = face_table(&tets, &vertices)?;
    let tagged = match_tagged_triangles(&file_tris, &vertices, &nodes, &faces)?;
    check_boundary_tagged(&tets, &faces, &tagged.taken, &vertices)?;
    Ok(MshImport {
        mesh: TetMesh {
            points: vertices.points,
            tets,
            boundary: tagged.boundary,
            plane_faces: tagged.plane_faces,
        },
        ignored_groups: ignored.list,
    })
}

/// The physical groups ignored so far, each listed once, in the order first met.
struct IgnoredGroups<'a> {
    names: &'a PhysicalNames,
    seen: BTreeSet<(i32, i32)>,
    list: Vec<String>,
}

impl<'a> IgnoredGroups<'a> {
    fn new(names: &'a PhysicalNames) -> Self {
        IgnoredGroups {
            names,
            seen: BTreeSet::new(),
            list: Vec::new(),
        }
    }

    /// Note the group of dimension `dim` and physical tag `tag` (listed the first time).
    fn note(&mut self, dim: i32, tag: i32) {
        if self.seen.insert((dim, tag)) {
            let name = self
                .names
                .get(&(dim, tag))
                .map(|n| format!("\"{n}\""))
                .unwrap_or_else(|| "(unnamed)".into());
            self.list.push(format!("{name} (dim {dim}, tag {tag})"));
        }
    }
}

/// Surface entity tag -> its role, from the names of its physical groups (a boundary tag
/// or `plane`; other groups are noted as ignored). A surface in two groups of different
/// roles is an error.
fn surface_roles(
    entities: &Entities<i32, f64>,
    ignored: &mut IgnoredGroups,
) -> Result<HashMap<i32, SurfaceRole>, String> {
    let names = ignored.names;
    let mut roles = HashMap::new();
    for s in &entities.surfaces {
        let mut role: Option<(SurfaceRole, &str)> = None;
        for &pt in &s.physical_tags {
            let pt = pt.abs();
            let Some(name) = names.get(&(2, pt)) else {
                ignored.note(2, pt);
                continue;
            };
            let r = if name == PLANE_GROUP {
                SurfaceRole::Plane
            } else if let Some(t) = BoundaryTag::from_name(name) {
                SurfaceRole::Boundary(t)
            } else {
                ignored.note(2, pt);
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
    Ok(roles)
}

/// Note as ignored every volume group not named `rock`, and every group of points and
/// curves.
fn note_other_ignored_groups(entities: &Entities<i32, f64>, ignored: &mut IgnoredGroups) {
    let names = ignored.names;
    for v in &entities.volumes {
        for &pt in &v.physical_tags {
            if names.get(&(3, pt.abs())).map(String::as_str) != Some(ROCK_GROUP) {
                ignored.note(3, pt.abs());
            }
        }
    }
    let points = entities.points.iter().map(|p| &p.physical_tags);
    let curves = entities.curves.iter().map(|c| &c.physical_tags);
    for (dim, tags) in points.map(|t| (0, t)).chain(curves.map(|t| (1, t))) {
        for &pt in tags {
            ignored.note(dim, pt.abs());
        }
    }
}

/// The nodes of the file, in the order of its `$Nodes` section.
struct FileNodes {
    /// Node tag of each node.
    tags: Vec<u64>,
    /// Coordinates of each node, m.
    coords: Vec<[f64; 3]>,
    /// Node tag -> index into `tags` and `coords`.
    index: HashMap<u64, usize>,
}

/// Read the node blocks: tags (consecutive from the section's smallest tag when `mshio`
/// did not keep them), coordinates, and the tag lookup. A tag given twice or a coordinate
/// that is not finite is an error.
fn read_nodes(nodes: &Nodes<u64, i32, f64>) -> Result<FileNodes, String> {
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
    let mut index: HashMap<u64, usize> = HashMap::with_capacity(node_tags.len());
    for (i, &t) in node_tags.iter().enumerate() {
        if index.insert(t, i).is_some() {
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
    Ok(FileNodes {
        tags: node_tags,
        coords,
        index,
    })
}

impl FileNodes {
    /// The index of the node tagged `tag`, used by element `elem`.
    fn lookup(&self, elem: u64, tag: u64) -> Result<usize, String> {
        self.index
            .get(&tag)
            .copied()
            .ok_or_else(|| format!("element {elem}: node {tag} is not defined in $Nodes"))
    }
}

/// A tetrahedron of the file: its node indices (into [`FileNodes`]) and element tag.
struct FileTet {
    nodes: [usize; 4],
    elem: u64,
}

/// A triangle of a surface with a role: node indices, role and element tag.
struct FileTri {
    nodes: [usize; 3],
    role: SurfaceRole,
    elem: u64,
}

/// The tetrahedra of the volume entities and the triangles of the surface entities that
/// have a role, in file order; other elements are skipped. A file without tetrahedra is
/// an error.
fn read_elements(
    blocks: &[ElementBlock<u64, i32>],
    nodes: &FileNodes,
    roles: &HashMap<i32, SurfaceRole>,
) -> Result<(Vec<FileTet>, Vec<FileTri>), String> {
    let mut tets = Vec::new();
    let mut tris = Vec::new();
    for block in blocks {
        match block.entity_dim {
            3 => read_tet_block(block, nodes, &mut tets)?,
            2 => {
                if let Some(&role) = roles.get(&block.entity_tag) {
                    read_triangle_block(block, role, nodes, &mut tris)?;
                }
            }
            _ => {}
        }
    }
    if tets.is_empty() {
        return Err("the file has no tetrahedra (no Tet4 elements in a volume entity)".into());
    }
    Ok((tets, tris))
}

/// Append the tetrahedra of a volume entity's block; any other element type is an error.
fn read_tet_block(
    block: &ElementBlock<u64, i32>,
    nodes: &FileNodes,
    tets: &mut Vec<FileTet>,
) -> Result<(), String> {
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
        tets.push(FileTet {
            nodes: element_nodes(e, "a tetrahedron", nodes)?,
            elem: e.element_tag,
        });
    }
    Ok(())
}

/// Append the triangles of a block of a surface entity of role `role`; any other element
/// type is an error.
fn read_triangle_block(
    block: &ElementBlock<u64, i32>,
    role: SurfaceRole,
    nodes: &FileNodes,
    tris: &mut Vec<FileTri>,
) -> Result<(), String> {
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
        tris.push(FileTri {
            nodes: element_nodes(e, "a triangle", nodes)?,
            role,
            elem: e.element_tag,
        });
    }
    Ok(())
}

/// The node indices (into [`FileNodes`]) of element `e`, which must have `N` nodes
/// (`shape`, as "a triangle", names it in the error); looked up in the element's order.
fn element_nodes<const N: usize>(
    e: &Element<u64>,
    shape: &str,
    nodes: &FileNodes,
) -> Result<[usize; N], String> {
    if e.nodes.len() != N {
        return Err(format!(
            "element {}: {shape} needs {N} nodes, found {}",
            e.element_tag,
            e.nodes.len()
        ));
    }
    let mut v = [0usize; N];
    for (slot, &tag) in v.iter_mut().zip(&e.nodes) {
        *slot = nodes.lookup(e.element_tag, tag)?;
    }
    Ok(v)
}

/// The mesh vertices: the nodes used by a tetrahedron, numbered compactly in file order.
struct Vertices {
    /// Whether each file node is used by a tetrahedron.
    used: Vec<bool>,
    /// File node index -> vertex index (`u32::MAX` if unused).
    new_of: Vec<u32>,
    /// Coordinates of each vertex, m.
    points: Vec<[f64; 3]>,
    /// File node tag of each vertex.
    file_tag_of: Vec<u64>,
}

impl Vertices {
    /// The face `f` (vertex indices) by its file node tags and centroid, for messages.
    fn describe_face(&self, f: [u32; 3]) -> String {
        let c = centroid(&self.points, f);
        format!(
            "face on nodes {} {} {} (centroid ({}, {}, {}))",
            self.file_tag_of[f[0] as usize],
            self.file_tag_of[f[1] as usize],
            self.file_tag_of[f[2] as usize],
            c[0],
            c[1],
            c[2]
        )
    }
}

/// Number the nodes the tetrahedra use, in file order; more than 32-bit indices can hold
/// is an error.
fn renumber_used_nodes(nodes: &FileNodes, tets: &[FileTet]) -> Result<Vertices, String> {
    let n = nodes.coords.len();
    let mut used = vec![false; n];
    for t in tets {
        for &i in &t.nodes {
            used[i] = true;
        }
    }
    let mut new_of = vec![u32::MAX; n];
    let mut points = Vec::new();
    let mut file_tag_of = Vec::new();
    for i in 0..n {
        if used[i] {
            new_of[i] = points.len() as u32;
            points.push(nodes.coords[i]);
            file_tag_of.push(nodes.tags[i]);
        }
    }
    if points.len() > u32::MAX as usize - 1 {
        return Err("too many nodes for 32-bit vertex indices".into());
    }
    Ok(Vertices {
        used,
        new_of,
        points,
        file_tag_of,
    })
}

/// The tetrahedra in vertex indices, positively oriented (two vertices swapped where the
/// file's order is negative). A repeated node, a volume that is not finite, zero, or
/// within rounding of zero in both orders is an error.
fn orient_tetrahedra(
    file_tets: &[FileTet],
    vertices: &Vertices,
    nodes: &FileNodes,
) -> Result<Vec<[u32; 4]>, String> {
    let points = &vertices.points;
    let mut tets = Vec::with_capacity(file_tets.len());
    for FileTet { nodes: v, elem } in file_tets {
        if v[0] == v[1]
            || v[0] == v[2]
            || v[0] == v[3]
            || v[1] == v[2]
            || v[1] == v[3]
            || v[2] == v[3]
        {
            return Err(format!("element {elem}: a tetrahedron uses a node twice"));
        }
        let mut t = v.map(|i| vertices.new_of[i]);
        let p = t.map(|i| points[i as usize]);
        let node_list = || {
            format!(
                "{} {} {} {}",
                nodes.tags[v[0]], nodes.tags[v[1]], nodes.tags[v[2]], nodes.tags[v[3]]
            )
        };
        let vol = tet_volume(&p);
        if !vol.is_finite() {
            return Err(format!(
                "element {elem}: the volume of the tetrahedron on nodes {} is not a finite \
                 number (coordinates too large)",
                node_list()
            ));
        }
        if vol == 0.0 {
            return Err(format!(
                "element {elem}: the tetrahedron on nodes {} has zero volume",
                node_list()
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
                    node_list()
                ));
            }
        }
        tets.push(t);
    }
    Ok(tets)
}

/// Faces of the tetrahedra: sorted vertex triple -> (number of tetrahedra that have it,
/// the face as first met, ordered outward of that tetrahedron).
type FaceTable = HashMap<[u32; 3], (u32, [u32; 3])>;

/// The faces of the tetrahedra; a face of more than two tetrahedra is an error.
fn face_table(tets: &[[u32; 4]], vertices: &Vertices) -> Result<FaceTable, String> {
    let mut faces: FaceTable = HashMap::with_capacity(tets.len() * 3);
    let mut non_manifold = None;
    for t in tets {
        for lf in TET_FACES {
            let f = [t[lf[0]], t[lf[1]], t[lf[2]]];
            let e = faces.entry(sorted3(f)).or_insert((0, f));
            e.0 += 1;
            if e.0 > 2 && non_manifold.is_none() {
                non_manifold = Some(f);
            }
        }
    }
    if let Some(f) = non_manifold {
        return Err(format!(
            "{} is shared by more than two tetrahedra: the mesh is not a manifold (duplicate or \
             overlapping tetrahedra?)",
            vertices.describe_face(f)
        ));
    }
    Ok(faces)
}

/// The tagged triangles as faces of the mesh.
struct TaggedFaces {
    /// Boundary faces, turned outward, in file order.
    boundary: Vec<BoundaryFace>,
    /// Plane faces, in file order.
    plane_faces: Vec<[VertexId; 3]>,
    /// Sorted vertex triple -> role and element tag of the triangle on it.
    taken: HashMap<[u32; 3], (SurfaceRole, u64)>,
}

/// Match each triangle to a face of the tetrahedra: a boundary triangle to a face of one
/// tetrahedron (turned to that face's outward order), a plane triangle to a face of two.
/// A triangle that is no face, a face tagged twice, or a face of the wrong kind is an
/// error.
fn match_tagged_triangles(
    tris: &[FileTri],
    vertices: &Vertices,
    nodes: &FileNodes,
    faces: &FaceTable,
) -> Result<TaggedFaces, String> {
    let mut boundary = Vec::new();
    let mut plane_faces = Vec::new();
    let mut taken: HashMap<[u32; 3], (SurfaceRole, u64)> = HashMap::new();
    for FileTri {
        nodes: v,
        role,
        elem,
    } in tris
    {
        let tri_nodes = || {
            format!(
                "{} {} {}",
                nodes.tags[v[0]], nodes.tags[v[1]], nodes.tags[v[2]]
            )
        };
        let not_a_face = || {
            format!(
                "element {elem} (triangle on nodes {}, physical group \"{}\") is not a face of \
                 any tetrahedron",
                tri_nodes(),
                role_name(*role)
            )
        };
        if v.iter().any(|&i| !vertices.used[i]) {
            return Err(not_a_face());
        }
        let f = v.map(|i| vertices.new_of[i]);
        let key = sorted3(f);
        let Some(&(n, outward)) = faces.get(&key) else {
            return Err(not_a_face());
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
    Ok(TaggedFaces {
        boundary,
        plane_faces,
        taken,
    })
}

/// Every boundary face of the tetrahedra carries a tag; checked in tetrahedron order, so
/// the face named in the error is the same on every run.
fn check_boundary_tagged(
    tets: &[[u32; 4]],
    faces: &FaceTable,
    taken: &HashMap<[u32; 3], (SurfaceRole, u64)>,
    vertices: &Vertices,
) -> Result<(), String> {
    let mut untagged = 0usize;
    let mut first_untagged = None;
    for t in tets {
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
            vertices.describe_face(f)
        ));
    }
    Ok(())
}

/// The physical-group name of a role.
fn role_name(r: SurfaceRole) -> &'static str {
    match r {
        SurfaceRole::Boundary(t) => t.name(),
        SurfaceRole::Plane => PLANE_GROUP,
    }
}

/// The three vertices in increasing order (the key of a face).
fn sorted3(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}

/// Whether `a` and `b` (the same three vertices) have the same cyclic order.
fn same_orientation(a: [u32; 3], b: [u32; 3]) -> bool {
    (0..3).any(|r| a == [b[r], b[(r + 1) % 3], b[(r + 2) % 3]])
}

/// The centroid of face `f`, m.
fn centroid(points: &[[f64; 3]], f: [u32; 3]) -> [f64; 3] {
    let [a, b, c] = f.map(|i| points[i as usize]);
    [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
}
