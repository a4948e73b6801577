//! The distinct-element block model built from a tetrahedral mesh.
//!
//! Every tetrahedron of the mesh becomes a [`Block`] with its **own four nodes**: nodes are
//! never shared between blocks. Every internal face of the mesh becomes a [`Joint`] between
//! its two blocks, with a local frame, an area and three [`SubContact`]s pairing the
//! coincident nodes of the two blocks. Faces with one block are [`BoundaryFace`]s, tagged by
//! the boundary they lie on ([`FaceTag`]); the borehole wall is split into the open hole
//! (pressurised) and the cased part by the case's open-hole interval. Flow knots sit at the
//! mesh vertices: all block nodes at one place share one [`KnotId`].
//!
//! Lengths in m, areas in m2, volumes in m3. Normals are unit vectors.

use blockfrac_mesh::quality::{cross, dot, norm, sub, tet_volume};
use blockfrac_mesh::{BoundaryTag, TetMesh, TET_FACES};

use crate::ids::{BlockId, FaceId, JointId, KnotId, NodeId};

/// The borehole as the block model needs it: its axis and the open-hole interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Well {
    /// Unit direction of the axis (global frame).
    pub axis: [f64; 3],
    /// The open-hole (pressurised) interval `[s0, s1]`, m, as the axial coordinate
    /// `s = x . axis` (for the built-in mesh, the box's bottom face is `s = 0`; for a
    /// vertical well `s = z`). A wall face belongs to the open hole when its centroid's
    /// `s` lies in the interval; elsewhere the wall is cased (after the excavation it keeps
    /// the excavation's well pressure, held by the casing; see `Mechanics::excavate`).
    pub open_hole: [f64; 2],
}

impl Well {
    /// No open hole (vertical axis, empty interval): for meshes without a borehole, the
    /// laboratory samples and the crack cases.
    pub const NONE: Well = Well {
        axis: [0.0, 0.0, 1.0],
        open_hole: [0.0, 0.0],
    };
}

/// What a boundary face of the block model is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FaceTag {
    /// An outer side of the box.
    Outer(BoundaryTag),
    /// Borehole wall inside the open-hole interval: loaded by the well pressure,
    /// connected to the well's fluid.
    OpenHole,
    /// Borehole wall outside the open-hole interval: no load, no flow.
    Cased,
}

impl FaceTag {
    /// All tags in report order.
    pub const ALL: [FaceTag; 8] = [
        FaceTag::Outer(BoundaryTag::XMin),
        FaceTag::Outer(BoundaryTag::XMax),
        FaceTag::Outer(BoundaryTag::YMin),
        FaceTag::Outer(BoundaryTag::YMax),
        FaceTag::Outer(BoundaryTag::ZMin),
        FaceTag::Outer(BoundaryTag::ZMax),
        FaceTag::OpenHole,
        FaceTag::Cased,
    ];

    /// Name used in reports and output files.
    pub fn name(self) -> &'static str {
        match self {
            FaceTag::Outer(t) => t.name(),
            FaceTag::OpenHole => "open_hole",
            FaceTag::Cased => "cased_wall",
        }
    }

    /// Small integer code used in output files: 0..5 the outer sides in the order
    /// xmin, xmax, ymin, ymax, zmin, zmax; 6 open hole; 7 cased wall.
    pub fn code(self) -> i32 {
        Self::ALL
            .iter()
            .position(|&t| t == self)
            .unwrap_or(usize::MAX) as i32
    }
}

/// A local orthonormal frame: normal `n` and two tangents `s`, `t`, with `n = s x t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Unit normal.
    pub n: [f64; 3],
    /// First unit tangent.
    pub s: [f64; 3],
    /// Second unit tangent, `t = n x s`.
    pub t: [f64; 3],
}

impl Frame {
    /// A frame with normal `n` (unit) and tangents chosen from `n` alone, so that the same
    /// normal always gives the same frame: `s` is the unit projection on the plane of the
    /// global axis least aligned with `n`.
    pub fn from_normal(n: [f64; 3]) -> Frame {
        let a = n.map(f64::abs);
        let e = if a[0] <= a[1] && a[0] <= a[2] {
            [1.0, 0.0, 0.0]
        } else if a[1] <= a[2] {
            [0.0, 1.0, 0.0]
        } else {
            [0.0, 0.0, 1.0]
        };
        let d = dot(e, n);
        let s = sub(e, n.map(|x| x * d));
        let ls = norm(s);
        let s = s.map(|x| x / ls);
        let t = cross(n, s);
        Frame { n, s, t }
    }
}

/// A block: one tetrahedron with its own four nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block {
    /// Its four nodes (`4b .. 4b+4`), in the mesh tetrahedron's (positive) vertex order.
    pub nodes: [NodeId; 4],
    /// The knots (mesh vertices) at its nodes.
    pub knots: [KnotId; 4],
    /// Volume, m3 (positive).
    pub volume: f64,
}

/// A sub-contact of a joint: the pair of coincident nodes, one of each block, at one
/// vertex of the joint triangle, with a third of the joint's area.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubContact {
    /// Node of `blocks[0]` and node of `blocks[1]` at the same place.
    pub nodes: [NodeId; 2],
    /// The knot at that place.
    pub knot: KnotId,
}

/// A joint: an internal face shared by two blocks (a fictitious joint until it breaks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    /// The two blocks. The frame's normal points from `blocks[0]` into `blocks[1]`.
    pub blocks: [BlockId; 2],
    /// Local frame; `n` is the outward normal of `blocks[0]`'s face. Relative displacement
    /// `[u] = u(blocks[1]) - u(blocks[0])`, so `[u] . n > 0` opens the joint.
    pub frame: Frame,
    /// Area, m2. Each sub-contact carries a third of it.
    pub area: f64,
    /// Centroid, m.
    pub centroid: [f64; 3],
    /// The three sub-contacts, in the order of `blocks[0]`'s face vertices.
    pub contacts: [SubContact; 3],
    /// Whether the joint lies on the mesh's embedded planar surface.
    pub on_plane: bool,
}

/// A face of a block on the model's boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryFace {
    /// The block it belongs to.
    pub block: BlockId,
    /// Its three nodes (of that block), ordered so that the normal points out of the rock.
    pub nodes: [NodeId; 3],
    /// What boundary it is.
    pub tag: FaceTag,
    /// Area, m2.
    pub area: f64,
    /// Unit outward normal (out of the rock).
    pub normal: [f64; 3],
    /// Centroid, m.
    pub centroid: [f64; 3],
}

/// The order in which the mesh's tetrahedra become blocks: by the Morton (Z-order) code
/// of their centroids in the mesh's bounding box (21 bits an axis; ties by index), so
/// that blocks near in space are near in memory. A generated mesh lists its tetrahedra
/// in no spatial order, and the operator's product gathers every joint's other block:
/// with the order, fewer of those reads miss the cache.
fn spatial_order(mesh: &TetMesh) -> Vec<usize> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &mesh.points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    // The 21 low bits of v spread to every third bit.
    let spread = |v: u64| {
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    let mut keyed: Vec<(u64, usize)> = (0..mesh.tets.len())
        .map(|t| {
            let p = mesh.tet_points(t);
            let key = (0..3).fold(0u64, |k, a| {
                let c = (p[0][a] + p[1][a] + p[2][a] + p[3][a]) / 4.0;
                let span = (hi[a] - lo[a]).max(f64::MIN_POSITIVE);
                let q = ((c - lo[a]) / span * 2_097_151.0).clamp(0.0, 2_097_151.0) as u64;
                k | spread(q) << a
            });
            (key, t)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, t)| t).collect()
}

/// The block model: structs at the API; the solver takes the arrays it needs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockModel {
    /// Initial position of every node, m (`4 * blocks.len()` entries).
    pub node_positions: Vec<[f64; 3]>,
    /// Knot of every node.
    pub node_knot: Vec<KnotId>,
    /// The blocks.
    pub blocks: Vec<Block>,
    /// The joints (internal faces), in a deterministic order (sorted by vertex triple).
    pub joints: Vec<Joint>,
    /// The boundary faces.
    pub boundary: Vec<BoundaryFace>,
    /// Position of every knot (mesh vertex), m.
    pub knots: Vec<[f64; 3]>,
    /// CSR offsets into `knot_joint_list`: the joints incident to knot `k` are
    /// `knot_joint_list[knot_joint_offsets[k] .. knot_joint_offsets[k+1]]`.
    pub knot_joint_offsets: Vec<u32>,
    /// Joints incident to each knot (see `knot_joint_offsets`), ascending per knot.
    pub knot_joint_list: Vec<JointId>,
}

/// Errors in building the block model from a mesh.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The mesh is not a valid conforming tetrahedral mesh.
    #[error("mesh: {0}")]
    Mesh(String),
}

impl BlockModel {
    /// Build the block model from a conforming mesh and the well's open-hole interval.
    ///
    /// Checks, with errors naming the entity: every tetrahedron positively oriented and
    /// referring to existing vertices; every face shared by at most two tetrahedra; every
    /// face with one tetrahedron listed exactly once in the mesh's tagged boundary and no
    /// tagged face elsewhere.
    pub fn build(mesh: &TetMesh, well: &Well) -> Result<BlockModel, ModelError> {
        check_vertices(mesh)?;
        // Blocks in spatial order (`spatial_order`); messages name the mesh's own
        // tetrahedron numbers (`order[b]`).
        let order = spatial_order(mesh);
        let sorted = TetMesh {
            tets: order.iter().map(|&t| mesh.tets[t]).collect(),
            ..mesh.clone()
        };
        let mesh = &sorted;
        let nodes = blocks_and_nodes(mesh, &order)?;
        let faces = sorted_faces(mesh);
        let tagged = tagged_faces(mesh)?;
        let plane = plane_faces(mesh);
        let (joints, boundary) = pair_faces(mesh, &order, &faces, &tagged, &plane, well)?;
        let (knot_joint_offsets, knot_joint_list) = knot_joint_csr(&joints, mesh.points.len());
        Ok(BlockModel {
            joints,
            boundary,
            knots: mesh.points.clone(),
            knot_joint_offsets,
            knot_joint_list,
            ..nodes
        })
    }

    /// The joints incident to knot `k`.
    pub fn knot_joints(&self, k: KnotId) -> &[JointId] {
        let a = self.knot_joint_offsets[k.idx()] as usize;
        let b = self.knot_joint_offsets[k.idx() + 1] as usize;
        &self.knot_joint_list[a..b]
    }

    /// Number of boundary faces and their total area, m2, for each tag (in
    /// [`FaceTag::ALL`] order).
    pub fn boundary_summary(&self) -> Vec<(FaceTag, usize, f64)> {
        FaceTag::ALL
            .iter()
            .map(|&t| {
                let faces = self.boundary.iter().filter(|f| f.tag == t);
                let (n, a) = faces.fold((0, 0.0), |(n, a), f| (n + 1, a + f.area));
                (t, n, a)
            })
            .collect()
    }

    /// Iterate over the boundary faces with their ids.
    pub fn boundary_faces(&self) -> impl Iterator<Item = (FaceId, &BoundaryFace)> {
        self.boundary
            .iter()
            .enumerate()
            .map(|(i, f)| (FaceId(i as u32), f))
    }

    /// Total block volume, m3.
    pub fn volume(&self) -> f64 {
        self.blocks.iter().map(|b| b.volume).sum()
    }
}

/// A face of a tetrahedron: its sorted vertex triple, the tetrahedron (block) and the
/// face's index in [`TET_FACES`].
type MeshFace = ([u32; 3], u32, u8);

/// The mesh's size fits the node ids (`4 nt < 2^32`) and every tetrahedron refers to
/// existing vertices.
fn check_vertices(mesh: &TetMesh) -> Result<(), ModelError> {
    let nv = mesh.points.len();
    let nt = mesh.tets.len();
    if nt >= (u32::MAX / 4) as usize {
        return Err(ModelError::Mesh(format!("{nt} tetrahedra is too many")));
    }
    if let Some((t, &v)) = mesh
        .tets
        .iter()
        .enumerate()
        .find_map(|(t, tet)| tet.iter().find(|&&v| v as usize >= nv).map(|v| (t, v)))
    {
        return Err(ModelError::Mesh(format!(
            "tetrahedron {t} refers to vertex {v}, but the mesh has {nv} vertices"
        )));
    }
    Ok(())
}

/// One block per tetrahedron of the (spatially ordered) mesh with its own four nodes: a
/// model with only its blocks, the nodes' positions (m) and their knots. Refuses inverted
/// or degenerate tetrahedra, named by their number in the original mesh (`order[b]`).
fn blocks_and_nodes(mesh: &TetMesh, order: &[usize]) -> Result<BlockModel, ModelError> {
    let nt = mesh.tets.len();
    let mut blocks = Vec::with_capacity(nt);
    let mut node_positions = Vec::with_capacity(4 * nt);
    let mut node_knot = Vec::with_capacity(4 * nt);
    for (b, tet) in mesh.tets.iter().enumerate() {
        let p = mesh.tet_points(b);
        let volume = tet_volume(&p);
        if volume.is_nan() || volume <= 0.0 {
            return Err(ModelError::Mesh(format!(
                "tetrahedron {} (vertices {tet:?}) has volume {volume:e} m3: inverted or degenerate",
                order[b]
            )));
        }
        let base = 4 * b as u32;
        blocks.push(Block {
            nodes: [0, 1, 2, 3].map(|i| NodeId(base + i)),
            knots: tet.map(KnotId),
            volume,
        });
        node_positions.extend_from_slice(&p);
        node_knot.extend(tet.map(KnotId));
    }
    Ok(BlockModel {
        node_positions,
        node_knot,
        blocks,
        ..BlockModel::default()
    })
}

/// Every face of every tetrahedron, keyed by its sorted vertex triple; sorting makes
/// pairing (and the joint order) deterministic.
fn sorted_faces(mesh: &TetMesh) -> Vec<MeshFace> {
    let mut faces: Vec<MeshFace> = Vec::with_capacity(4 * mesh.tets.len());
    for (b, tet) in mesh.tets.iter().enumerate() {
        for (f, lv) in TET_FACES.iter().enumerate() {
            let mut key = lv.map(|i| tet[i]);
            key.sort_unstable();
            faces.push((key, b as u32, f as u8));
        }
    }
    faces.sort_unstable();
    faces
}

/// The mesh's tagged boundary faces as (sorted vertex triple, index in
/// `mesh.boundary`), sorted; a face tagged twice is refused.
fn tagged_faces(mesh: &TetMesh) -> Result<Vec<([u32; 3], usize)>, ModelError> {
    let mut tagged: Vec<([u32; 3], usize)> = mesh
        .boundary
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut key = f.vertices.map(|v| v.0);
            key.sort_unstable();
            (key, i)
        })
        .collect();
    tagged.sort_unstable();
    if let Some(w) = tagged.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(ModelError::Mesh(format!(
            "boundary face with vertices {:?} is tagged twice ({} and {})",
            w[0].0, mesh.boundary[w[0].1].tag, mesh.boundary[w[1].1].tag
        )));
    }
    Ok(tagged)
}

/// The faces of the mesh's embedded plane as sorted vertex triples, sorted.
fn plane_faces(mesh: &TetMesh) -> Vec<[u32; 3]> {
    let mut plane: Vec<[u32; 3]> = mesh
        .plane_faces
        .iter()
        .map(|f| {
            let mut key = f.map(|v| v.0);
            key.sort_unstable();
            key
        })
        .collect();
    plane.sort_unstable();
    plane
}

/// Pair the sorted faces: a face of two tetrahedra is a joint, a face of one is a
/// boundary face with its tag. Checks that every boundary face is tagged exactly once,
/// that no tagged face is shared, that no face has more than two tetrahedra and that
/// every embedded-plane face is an internal face.
fn pair_faces(
    mesh: &TetMesh,
    order: &[usize],
    faces: &[MeshFace],
    tagged: &[([u32; 3], usize)],
    plane: &[[u32; 3]],
    well: &Well,
) -> Result<(Vec<Joint>, Vec<BoundaryFace>), ModelError> {
    let mut joints = Vec::new();
    let mut boundary = Vec::new();
    let mut used_tags = vec![false; tagged.len()];
    let mut on_plane_count = 0usize;
    let mut i = 0;
    while i < faces.len() {
        let key = faces[i].0;
        let mut j = i + 1;
        while j < faces.len() && faces[j].0 == key {
            j += 1;
        }
        match j - i {
            1 => {
                let (_, b, f) = faces[i];
                let Ok(pos) = tagged.binary_search_by(|(k, _)| k.cmp(&key)) else {
                    let c = centroid3(&mesh.points, key);
                    return Err(ModelError::Mesh(format!(
                        "boundary face with vertices {key:?} (centroid {c:.4?} m) of tetrahedron {} has no boundary tag",
                        order[b as usize]
                    )));
                };
                used_tags[pos] = true;
                let tag = mesh.boundary[tagged[pos].1].tag;
                boundary.push(boundary_face(mesh, b, f, tag, well));
            }
            2 => {
                if tagged.binary_search_by(|(k, _)| k.cmp(&key)).is_ok() {
                    return Err(ModelError::Mesh(format!(
                        "face with vertices {key:?} is tagged as boundary but is shared by tetrahedra {} and {}",
                        order[faces[i].1 as usize],
                        order[faces[i + 1].1 as usize]
                    )));
                }
                let on_plane = plane.binary_search(&key).is_ok();
                on_plane_count += on_plane as usize;
                joints.push(joint(mesh, faces[i], faces[i + 1], on_plane));
            }
            n => {
                return Err(ModelError::Mesh(format!(
                    "face with vertices {key:?} is shared by {n} tetrahedra (at most 2 allowed)"
                )))
            }
        }
        i = j;
    }
    if let Some(pos) = used_tags.iter().position(|u| !u) {
        return Err(ModelError::Mesh(format!(
            "tagged boundary face {} (vertices {:?}, tag {}) is not a face of exactly one tetrahedron",
            tagged[pos].1,
            tagged[pos].0,
            mesh.boundary[tagged[pos].1].tag
        )));
    }
    if on_plane_count != plane.len() {
        return Err(ModelError::Mesh(format!(
            "{} of the {} embedded-plane faces are not internal faces of the mesh",
            plane.len() - on_plane_count,
            plane.len()
        )));
    }
    Ok((joints, boundary))
}

/// Knot -> joints in CSR form over `nv` knots: the offsets and the list (see
/// [`BlockModel::knot_joint_offsets`]).
fn knot_joint_csr(joints: &[Joint], nv: usize) -> (Vec<u32>, Vec<JointId>) {
    let mut counts = vec![0u32; nv + 1];
    for jt in joints {
        for c in &jt.contacts {
            counts[c.knot.idx() + 1] += 1;
        }
    }
    for k in 0..nv {
        counts[k + 1] += counts[k];
    }
    let mut fill = counts.clone();
    let mut list = vec![JointId(0); counts[nv] as usize];
    for (id, jt) in joints.iter().enumerate() {
        for c in &jt.contacts {
            let slot = &mut fill[c.knot.idx()];
            list[*slot as usize] = JointId(id as u32);
            *slot += 1;
        }
    }
    (counts, list)
}

fn centroid3(points: &[[f64; 3]], v: [u32; 3]) -> [f64; 3] {
    let p = v.map(|i| points[i as usize]);
    [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0)
}

/// Face `f` of tetrahedron `b`: its local vertex indices, points, unit normal (outward of
/// `b`), area and centroid.
fn face_geometry(mesh: &TetMesh, b: u32, f: u8) -> ([usize; 3], [f64; 3], f64, [f64; 3]) {
    let lv = TET_FACES[f as usize];
    let tet = mesh.tets[b as usize];
    let p = lv.map(|i| mesh.points[tet[i] as usize]);
    let nrm = cross(sub(p[1], p[0]), sub(p[2], p[0]));
    let l = norm(nrm);
    let c = centroid3(&mesh.points, lv.map(|i| tet[i]));
    (lv, nrm.map(|x| x / l), 0.5 * l, c)
}

fn joint(mesh: &TetMesh, a: MeshFace, b: MeshFace, on_plane: bool) -> Joint {
    let (lv, n, area, centroid) = face_geometry(mesh, a.1, a.2);
    let tet_a = mesh.tets[a.1 as usize];
    let tet_b = mesh.tets[b.1 as usize];
    let contacts = lv.map(|i| {
        let v = tet_a[i];
        // The other block has this vertex at some local index (the face is shared).
        let k = tet_b.iter().position(|&w| w == v).unwrap_or(0);
        SubContact {
            nodes: [NodeId(4 * a.1 + i as u32), NodeId(4 * b.1 + k as u32)],
            knot: KnotId(v),
        }
    });
    Joint {
        blocks: [BlockId(a.1), BlockId(b.1)],
        frame: Frame::from_normal(n),
        area,
        centroid,
        contacts,
        on_plane,
    }
}

fn boundary_face(mesh: &TetMesh, b: u32, f: u8, tag: BoundaryTag, well: &Well) -> BoundaryFace {
    let (lv, normal, area, centroid) = face_geometry(mesh, b, f);
    let tag = match tag {
        BoundaryTag::Wall => {
            let s = dot(centroid, well.axis);
            if s >= well.open_hole[0] && s <= well.open_hole[1] {
                FaceTag::OpenHole
            } else {
                FaceTag::Cased
            }
        }
        t => FaceTag::Outer(t),
    };
    BoundaryFace {
        block: BlockId(b),
        nodes: lv.map(|i| NodeId(4 * b + i as u32)),
        tag,
        area,
        normal,
        centroid,
    }
}
