//! Growth by toughness: the stress intensity at a fracture's front, estimated from the
//! opening behind it, so that the criterion does not depend on the block size.
//!
//! **Why not strength.** Ahead of a crack tip the normal stress is `K / sqrt(2 pi r)`
//! (net of the load on the faces). A joint of size `h` ahead of the tip carries about the
//! mean of it over `h`, `K sqrt(2 / (pi h))`, so a strength criterion `T` on that joint
//! lets the crack grow only at `K = (T + p - sigma_n0) sqrt(pi h / 2)`: an apparent
//! toughness that grows with `sqrt(h)` and with the fluid pressure `p` itself. On 0.2 m
//! blocks that is 9-11 MPa m^0.5, several times a rock's.
//!
//! **The front.** An intact joint `J` with [`crate::joint::JointParams::toughness`] is on
//! the front when it shares a front edge (below) with a cracked (broken) joint `C`. Each
//! such pair is one estimate; `J` breaks when the largest of its estimates reaches `K_Ic`.
//! An intact joint that touches no fracture breaks by its strength (nucleation, e.g. at
//! the borehole wall, where the blocks are small and the strength check resolves the
//! Kirsch peak).
//!
//! **Displacement correlation** (as GEOS's SurfaceGenerator falls back to; Chan, Tuba and
//! Wilson 1970). Near a straight front, in the crack's frame (`x` ahead of the front,
//! perpendicular to it, `y` along the crack's normal), the faces at distance `r` behind
//! the front open and slide by
//!
//! ```text
//! w(r) = (8 K_I / E') sqrt(r / (2 pi)),   s(r) = (8 K_II / E') sqrt(r / (2 pi)).
//! ```
//!
//! **The fit.** A front edge is an edge of a cracked joint that no other cracked joint
//! shares and that does not lie on the model's boundary (both knots on boundary faces:
//! the fracture's mouth at the borehole wall, or its trace on a plane of symmetry). At each knot of the cracked joints, the jump `u(blocks[1]) - u(blocks[0])` is
//! the mean over the cracked joints that meet there (from the in-situ state: the jump
//! that the net load, fluid pressure less in-situ traction, opened; `sigma_h` cancels by
//! superposition). For a front edge of length `l`, the knots within [`FIT_REACH`] `l` of
//! its midpoint, at a distance `r_i` from the nearest front edge of at least
//! [`FIT_NEAREST`] `l`, give by least squares on `w_i = (8 K / E') sqrt(r_i / (2 pi))`
//!
//! ```text
//! K_fit = (E' / 8) sqrt(2 pi) sum(w_i sqrt(r_i)) / sum(r_i),
//! ```
//!
//! (`w_i` the jump along the crack's normal; with the sliding along `x`, `K_II`). A
//! fracture a joint or two across (at the wall, just nucleated) has no knot that far
//! from its front: the cracked joint's own knot off the edge, at its distance from the
//! edge's line, is then the one reading. One
//! knot alone (the classical correlation) scatters by 30-50 % along a front on
//! irregular tetrahedra; the fit over about three blocks behind the front, by 1-3 %.
//!
//! **Calibration.** Blocks of constant strain cannot follow the square root at the front:
//! on pre-cut pennies of radius `R` under uniform pressure (`blockfrac verify`, "pre-cut
//! penny") the fit reads `K_fit = c K sqrt(1 - kappa l / R)`, `K = 2 p sqrt(R / pi)`,
//! the stress intensity of a continuous crack whose front lies `kappa l` behind the
//! blocks' front, times `c`. Fitted on pennies of 3, 4 and 7.5 blocks in radius:
//! `c` = [`FIT_RESPONSE`], `kappa` = [`FRONT_SETBACK`] (a test measures both again). The
//! estimate is `K = K_fit / (c sqrt(1 - kappa l / R_f))`, with `R_f = sqrt(A / pi)` of the
//! fracture's area `A` (its cracked joints connected through shared edges, mirrored in
//! each plane of symmetry, a side on rollers, that it reaches) and
//! `1 - kappa l / R_f` at least 0.1 (a fracture of a block or two, at the wall, is
//! read about 3.8 times its fit: it grows, as a breakdown does). It assumes a fracture
//! about as wide as it is long: an elongated one (a KGD slab) is read too low where its
//! front is long and straight.
//!
//! **Mixed mode: the face's own stress intensity.** `J` need not be `C`'s coplanar
//! continuation: it leaves the edge at the angle `theta` from `C`'s plane (positive
//! towards `C`'s normal; the blocks' faces around an edge of an unstructured mesh come at
//! any angle). The maximum-tangential-stress law (Erdogan and Sih 1963) gives the stress
//! intensity normal to a face at `theta`:
//!
//! ```text
//! K_face = cos(theta / 2) [K_I cos^2(theta / 2) - 1.5 K_II sin(theta)],
//! ```
//!
//! the form GEOS takes for its faces. `J` breaks in tension when `K_face >= K_Ic`, i.e.
//! when its energy release rate `K_face^2 / E'` reaches `G_c = K_Ic^2 / E'`. A face
//! behind the crack (`|theta|` near 180 deg) gets nothing, a face at 90 deg needs
//! `K_I` near 2.8 `K_Ic`: the front grows in its own plane first. A closed crack
//! (`w <= 0`) has `K_I = 0`. Sliding along the front (mode III) is not counted.
//!
//! **One face per edge.** Of the intact joints ahead of a front edge, only the one with
//! the largest `K_face` (the law's direction of growth; the lowest-numbered on a tie) is
//! checked against `K_Ic` on that edge: the law gives the crack one direction at each
//! point of its front. Were every face checked, every face within about 40 deg of the
//! crack's plane would pass once the coplanar one does (`cos^3(theta / 2)` is 0.82 at
//! 40 deg) and break in the same pass (the coupled runs break every violator of a pass),
//! and the front would grow as a zone of kinked branches several joints thick. Once the
//! chosen face breaks, the edge is inside the fracture and the others lose that
//! estimate.
//!
//! **Strength as well, in a nucleus.** While a fracture is smaller than [`NUCLEUS`] edge
//! lengths in equivalent radius (a few of the wall's blocks, just nucleated), the fit's
//! calibration does not hold (the fit read about a third of a hand estimate of such a
//! crack's `K` at the wall), and the joints that touch it break by their strength as
//! well, whichever comes first, as the breakdown does (toughness alone held a fracture
//! of a few wall joints until the well pressure was 82 % past Hubbert-Willis). Beyond,
//! the joints that touch the fracture are not checked for strength: on the front the
//! strength would be the size-dependent criterion again (a sub-contact at a front
//! edge's vertex carries the square root's peak: with it checked, a radial fracture on
//! 0.1 m blocks grew at 0.6 `K_Ic`), and a joint touching the fracture at a knot only
//! lies in the same near field; it breaks by toughness once the front reaches it.

use std::cmp::Ordering;
use std::collections::{BTreeMap, HashMap};

use blockfrac_mesh::grid::Grid;
use rayon::prelude::*;

use crate::ids::KnotId;
use crate::joint::JointState;
use crate::model::BlockModel;

use super::super::Mechanics;

/// One estimate of the stress intensity at a front edge: an intact joint with growth by
/// toughness sharing a front edge with a cracked joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontEstimate {
    /// The intact joint ahead of the front.
    pub joint: usize,
    /// The cracked joint behind it.
    pub cracked: usize,
    /// The shared edge's knots (the front).
    pub edge: [KnotId; 2],
    /// Mean length of the front edges within the fit's reach, m.
    pub edge_length: f64,
    /// Equivalent radius `sqrt(A / pi)` of the fracture the cracked joint belongs to, m.
    pub fracture_radius: f64,
    /// Mode-I stress intensity, Pa m^0.5 (0 for a closed crack).
    pub k_i: f64,
    /// Mode-II stress intensity (sliding perpendicular to the front), Pa m^0.5.
    pub k_ii: f64,
    /// Angle of the intact joint from the cracked joint's plane, rad, in (-pi, pi]
    /// (positive towards the cracked joint's normal).
    pub theta: f64,
    /// Stress intensity normal to the intact joint, `cos(theta/2) [K_I cos^2(theta/2) -
    /// 1.5 K_II sin(theta)]`, Pa m^0.5 (module docs).
    pub k_face: f64,
}

/// Reach of the fit behind a front edge, in edge lengths (module docs, "The fit").
pub const FIT_REACH: f64 = 3.5;

/// Knots nearer the front than this many edge lengths are left out of the fit: their
/// opening is the blocks' and the springs', not the crack's square root.
pub const FIT_NEAREST: f64 = 0.2;

/// The fit's response to a crack on blocks, `c` in `K_fit = c K sqrt(1 - kappa l / R)`
/// (module docs, "Calibration").
pub const FIT_RESPONSE: f64 = 0.84;

/// The blunting length of the front, in front-edge lengths: `kappa` in
/// `K_fit = c K sqrt(1 - kappa l / R)` (module docs, "Calibration").
pub const FRONT_SETBACK: f64 = 1.5;

/// How an intact joint that touches a fracture is checked: its toughness excess as an
/// equivalent traction, Pa (minus infinity off the front), and whether its strength is
/// checked as well (its fracture is a nucleus, smaller than [`NUCLEUS`] edges).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FrontCheck {
    pub excess: f64,
    pub strength: bool,
}

/// A fracture whose equivalent radius is below this many front-edge lengths is a
/// nucleus: the fit's calibration does not hold, and its front joints break by their
/// strength as well (module docs, "Strength as well").
pub const NUCLEUS: f64 = 2.0;

/// Print a pass's front estimates in brief (`BLOCKFRAC_TRACE_PASSES`): their number, the
/// intact joints that touch a fracture, the largest `K_face` and `K_I`, the median `K_I`
/// (Pa m^0.5) and the largest equivalent radius (m).
fn trace_front(estimates: &[FrontEstimate], touching: usize) {
    let mut k_i: Vec<f64> = estimates.iter().map(|e| e.k_i).collect();
    k_i.sort_by(f64::total_cmp);
    let largest = |of: fn(&FrontEstimate) -> f64| estimates.iter().map(of).fold(f64::NAN, f64::max);
    eprintln!(
        "front: {} estimates, {touching} intact joints touching a fracture, K_face max {:.3e}, K_I max {:.3e} median {:.3e} Pa m^0.5, R_f max {:.3} m",
        estimates.len(),
        largest(|e| e.k_face),
        k_i.last().copied().unwrap_or(f64::NAN),
        k_i.get(k_i.len() / 2).copied().unwrap_or(f64::NAN),
        largest(|e| e.fracture_radius),
    );
}

/// One front edge: the cracked joint behind it and the edge's geometry.
#[derive(Clone, Copy, Debug)]
struct FrontEdge {
    cracked: usize,
    edge: [KnotId; 2],
    /// The cracked joint's knot off the edge.
    opposite: KnotId,
    ends: [[f64; 3]; 2],
    midpoint: [f64; 3],
    length: f64,
    /// The cracked joint's normal.
    normal: [f64; 3],
    /// In the crack's plane, perpendicular to the edge, away from the crack.
    ahead: [f64; 3],
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(d, d)
}

/// The part of `v` perpendicular to the unit vector `t`.
fn perpendicular(v: [f64; 3], t: [f64; 3]) -> [f64; 3] {
    sub(v, scale(t, dot(v, t)))
}

/// Distance from `x` to the segment `a`-`b`, m.
fn segment_distance(x: [f64; 3], [a, b]: [[f64; 3]; 2]) -> f64 {
    let ab = sub(b, a);
    let t = (dot(sub(x, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    dist2(x, [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]]).sqrt()
}

/// +1 if the normal's largest component is positive, else -1: the sign that makes the
/// normals of one plane's joints (whose frames may point either way) agree.
fn canonical(n: [f64; 3]) -> f64 {
    let i = (0..3)
        .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    if n[i] < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// The joints sharing both knots `a` and `b` (an edge), ascending: the intersection of
/// the two knots' sorted joint lists.
fn edge_joints(model: &BlockModel, a: KnotId, b: KnotId) -> Vec<usize> {
    let (la, lb) = (model.knot_joints(a), model.knot_joints(b));
    let (mut i, mut k) = (0, 0);
    let mut out = Vec::new();
    while i < la.len() && k < lb.len() {
        match la[i].cmp(&lb[k]) {
            Ordering::Less => i += 1,
            Ordering::Greater => k += 1,
            Ordering::Equal => {
                out.push(la[i].idx());
                i += 1;
                k += 1;
            }
        }
    }
    out
}

/// The stress intensity normal to a face at `theta` (rad) from the crack's plane, from
/// the crack's `K_I` and `K_II` (module docs, "Mixed mode").
pub fn face_stress_intensity(k_i: f64, k_ii: f64, theta: f64) -> f64 {
    let c = (0.5 * theta).cos();
    c * (k_i * c * c - 1.5 * k_ii * theta.sin())
}

/// The cracked joints' jump `u(blocks[1]) - u(blocks[0])` at each of their knots, m: the
/// mean over the cracked joints meeting there, each with its normal made canonical
/// ([`canonical`]); and the equivalent radius of each cracked joint's fracture.
struct Crack {
    knots: Vec<(KnotId, [f64; 3])>,
    radius: HashMap<usize, f64>,
}

impl Mechanics {
    /// Every front estimate (module docs) at the current displacement, ordered by intact
    /// joint, then cracked joint, then edge.
    pub fn front_estimates(&self, model: &BlockModel) -> Vec<FrontEstimate> {
        self.estimates_with(model, &self.crack(model))
    }

    /// How each intact joint with growth by toughness that touches a fracture (shares a
    /// knot with a cracked joint) is checked (module docs, "Strength as well").
    pub(super) fn front_checks(&self, model: &BlockModel) -> BTreeMap<usize, FrontCheck> {
        // A strength-only model has no front to read (and no fracture to label).
        if self.joint_params.iter().all(|p| p.toughness.is_none()) {
            return BTreeMap::new();
        }
        let crack = self.crack(model);
        let mut checks: BTreeMap<usize, FrontCheck> = BTreeMap::new();
        for (c, state) in self.joint_state.iter().enumerate() {
            if !state.is_broken() {
                continue;
            }
            // The joint's size: the side of an equilateral triangle of its area.
            let side = (4.0 * model.joints[c].area / 3f64.sqrt()).sqrt();
            let small = crack.radius[&c] < NUCLEUS * side;
            for sc in &model.joints[c].contacts {
                for j in model.knot_joints(sc.knot).iter().map(|j| j.idx()) {
                    if matches!(self.joint_state[j], JointState::Intact(_))
                        && self.joint_params[j].toughness.is_some()
                    {
                        let e = checks.entry(j).or_insert(FrontCheck {
                            excess: f64::NEG_INFINITY,
                            strength: false,
                        });
                        e.strength |= small;
                    }
                }
            }
        }
        let estimates = self.estimates_with(model, &crack);
        if crate::profile::pass_trace() {
            trace_front(&estimates, checks.len());
        }
        // One face per front edge (module docs, "One face per edge"): the largest K_face
        // ahead of each edge, the lowest joint on a tie.
        let mut best: BTreeMap<(usize, [KnotId; 2]), (f64, usize)> = BTreeMap::new();
        for e in &estimates {
            let b = best
                .entry((e.cracked, e.edge))
                .or_insert((e.k_face, e.joint));
            if e.k_face > b.0 || (e.k_face == b.0 && e.joint < b.1) {
                *b = (e.k_face, e.joint);
            }
        }
        for e in estimates {
            let check = checks
                .get_mut(&e.joint)
                .expect("a front joint touches its fracture");
            check.strength |= e.fracture_radius < NUCLEUS * e.edge_length;
            if best[&(e.cracked, e.edge)].1 != e.joint {
                continue;
            }
            let k_ic = self.joint_params[e.joint]
                .toughness
                .expect("front joints have a toughness")
                .k_ic;
            let excess = (e.k_face - k_ic) / (0.5 * std::f64::consts::PI * e.edge_length).sqrt();
            check.excess = check.excess.max(excess);
        }
        checks
    }

    /// [`Mechanics::front_estimates`] on the fractures `crack`.
    fn estimates_with(&self, model: &BlockModel, crack: &Crack) -> Vec<FrontEstimate> {
        let mut edges = Vec::new();
        let mut pairs = Vec::new();
        for (c, state) in self.joint_state.iter().enumerate() {
            if !state.is_broken() {
                continue;
            }
            let knots = model.joints[c].contacts.map(|s| s.knot);
            for off in 0..3 {
                let (a, b) = (knots[(off + 1) % 3], knots[(off + 2) % 3]);
                // An edge on the boundary is the fracture's mouth (or its trace on a
                // plane of symmetry).
                let on_boundary =
                    |k: KnotId| self.knot_sides[k.idx()] & super::super::ON_BOUNDARY != 0;
                if on_boundary(a) && on_boundary(b) {
                    continue;
                }
                let around = edge_joints(model, a, b);
                // An edge another cracked joint shares is inside the fracture.
                if around
                    .iter()
                    .any(|&j| j != c && self.joint_state[j].is_broken())
                {
                    continue;
                }
                let ahead: Vec<usize> = around
                    .into_iter()
                    .filter(|&j| {
                        matches!(self.joint_state[j], JointState::Intact(_))
                            && self.joint_params[j].toughness.is_some()
                    })
                    .collect();
                if ahead.is_empty() {
                    continue;
                }
                let e = edges.len();
                edges.push(front_edge(model, c, off));
                pairs.extend(ahead.into_iter().map(|j| (j, e)));
            }
        }
        if edges.is_empty() {
            return Vec::new();
        }
        // The fit is the edge's: one per edge for the joints ahead of it, with the
        // modulus of its first joint ahead (every joint of one rock has the same; a
        // joint of another gets its own fit). The fits are independent: in parallel.
        let plane_modulus = |j: usize| {
            self.joint_params[j]
                .toughness
                .expect("front joints have a toughness")
                .plane_modulus
        };
        let mut first = vec![f64::NAN; edges.len()];
        for &(j, e) in pairs.iter().rev() {
            first[e] = plane_modulus(j);
        }
        let index = FitIndex::new(model, &edges, &crack.knots);
        let fits: Vec<Fit> = (0..edges.len())
            .into_par_iter()
            .map(|e| fit(model, &index, &edges[e], first[e]))
            .collect();
        let mut out: Vec<FrontEstimate> = pairs
            .into_iter()
            .map(|(j, e)| {
                let fe = &edges[e];
                let e_p = plane_modulus(j);
                let (k_i, k_ii, edge_length) = if e_p == first[e] {
                    fits[e]
                } else {
                    fit(model, &index, fe, e_p)
                };
                let radius = crack.radius[&fe.cracked];
                let blunt =
                    FIT_RESPONSE * (1.0 - FRONT_SETBACK * edge_length / radius).max(0.1).sqrt();
                let (k_i, k_ii) = (k_i / blunt, k_ii / blunt);
                let theta = face_angle(model, j, fe);
                FrontEstimate {
                    joint: j,
                    cracked: fe.cracked,
                    edge: fe.edge,
                    edge_length,
                    fracture_radius: radius,
                    k_i,
                    k_ii,
                    theta,
                    k_face: face_stress_intensity(k_i, k_ii, theta),
                }
            })
            .collect();
        out.sort_by(|x, y| {
            (x.joint, x.cracked, x.edge[0], x.edge[1])
                .cmp(&(y.joint, y.cracked, y.edge[0], y.edge[1]))
        });
        out
    }

    /// The cracked joints' knot jumps and fractures ([`Crack`]).
    fn crack(&self, model: &BlockModel) -> Crack {
        let mut sums: BTreeMap<KnotId, ([f64; 3], f64)> = BTreeMap::new();
        let broken: Vec<usize> = (0..self.joint_state.len())
            .filter(|&j| self.joint_state[j].is_broken())
            .collect();
        for &c in &broken {
            let jt = &model.joints[c];
            let sg = canonical(jt.frame.n);
            for sc in &jt.contacts {
                let [p, q] = sc.nodes.map(|x| x.idx());
                let e = sums.entry(sc.knot).or_insert(([0.0; 3], 0.0));
                for k in 0..3 {
                    e.0[k] += sg * (self.u[3 * q + k] - self.u[3 * p + k]);
                }
                e.1 += 1.0;
            }
        }
        let knots = sums
            .into_iter()
            .map(|(k, (s, n))| (k, scale(s, 1.0 / n)))
            .collect();
        // Fractures: the cracked joints connected through shared edges.
        let mut label: HashMap<usize, usize> = HashMap::new();
        let mut areas = Vec::new();
        for &start in &broken {
            if label.contains_key(&start) {
                continue;
            }
            let id = areas.len();
            let mut area = 0.0;
            let mut mirrors = 0u8;
            let mut stack = vec![start];
            label.insert(start, id);
            while let Some(c) = stack.pop() {
                area += model.joints[c].area;
                for sc in &model.joints[c].contacts {
                    mirrors |= self.knot_sides[sc.knot.idx()] & !super::super::ON_BOUNDARY;
                }
                let knots = model.joints[c].contacts.map(|s| s.knot);
                for off in 0..3 {
                    let (a, b) = (knots[(off + 1) % 3], knots[(off + 2) % 3]);
                    for j in edge_joints(model, a, b) {
                        if self.joint_state[j].is_broken() && !label.contains_key(&j) {
                            label.insert(j, id);
                            stack.push(j);
                        }
                    }
                }
            }
            // Mirrored in each plane of symmetry it reaches.
            areas.push(area * f64::from(1u32 << mirrors.count_ones()));
        }
        let radius = label
            .into_iter()
            .map(|(j, id)| (j, (areas[id] / std::f64::consts::PI).sqrt()))
            .collect();
        Crack { knots, radius }
    }
}

/// The front edge of cracked joint `c` opposite its sub-contact `off`.
fn front_edge(model: &BlockModel, c: usize, off: usize) -> FrontEdge {
    let cj = &model.joints[c];
    let [ka, kb, kd] = [(off + 1) % 3, (off + 2) % 3, off].map(|i| cj.contacts[i].knot);
    let [xa, xb, xd] = [ka, kb, kd].map(|k| model.knots[k.idx()]);
    let ab = sub(xb, xa);
    let length = dot(ab, ab).sqrt();
    let back = perpendicular(sub(xd, xa), scale(ab, 1.0 / length));
    FrontEdge {
        cracked: c,
        edge: [ka, kb],
        opposite: kd,
        ends: [xa, xb],
        midpoint: scale([xa[0] + xb[0], xa[1] + xb[1], xa[2] + xb[2]], 0.5),
        length,
        normal: cj.frame.n,
        ahead: scale(back, -1.0 / dot(back, back).sqrt()),
    }
}

/// The angle of intact joint `j` from the crack's plane at front edge `fe`, rad,
/// positive towards the crack's normal.
fn face_angle(model: &BlockModel, j: usize, fe: &FrontEdge) -> f64 {
    let [ka, kb] = fe.edge;
    let te = scale(sub(fe.ends[1], fe.ends[0]), 1.0 / fe.length);
    let kc = model.joints[j]
        .contacts
        .iter()
        .map(|s| s.knot)
        .find(|&k| k != ka && k != kb)
        .expect("a joint sharing an edge has a third knot");
    let mj = perpendicular(sub(model.knots[kc.idx()], fe.ends[0]), te);
    dot(mj, fe.normal).atan2(dot(mj, fe.ahead))
}

/// A fit's `(K_I, K_II)`, Pa m^0.5, and the front edges' mean length, m ([`fit`]).
type Fit = (f64, f64, f64);

/// The front edges and the cracked joints' knots, bucketed for the fit's neighbour
/// queries, and each knot's distance to the nearest front edge.
struct FitIndex<'a> {
    edges: &'a [FrontEdge],
    /// The front edges by midpoint.
    edge_grid: Grid,
    /// The cracked joints' knots and their jumps ([`Crack`]'s, ascending).
    knots: &'a [(KnotId, [f64; 3])],
    /// The knots by position.
    knot_grid: Grid,
    /// Distance from each knot to the nearest front edge, m; infinite where no fit
    /// reaches the knot.
    front_distance: Vec<f64>,
}

impl<'a> FitIndex<'a> {
    fn new(model: &BlockModel, edges: &'a [FrontEdge], knots: &'a [(KnotId, [f64; 3])]) -> Self {
        let at = |k: KnotId| model.knots[k.idx()];
        let points = edges
            .iter()
            .map(|e| e.midpoint)
            .chain(knots.iter().map(|k| at(k.0)));
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in points {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let mut lengths: Vec<f64> = edges.iter().map(|e| e.length).collect();
        lengths.sort_by(f64::total_cmp);
        let longest = lengths.last().copied().unwrap_or(0.0);
        // Buckets of a typical fit's reach.
        let cell = FIT_REACH * lengths[lengths.len() / 2];
        let mut edge_grid = Grid::new(lo, hi, cell);
        for (i, e) in edges.iter().enumerate() {
            edge_grid.insert(i as u32, e.midpoint);
        }
        let mut knot_grid = Grid::new(lo, hi, cell);
        for (i, k) in knots.iter().enumerate() {
            knot_grid.insert(i as u32, at(k.0));
        }
        // A knot within a fit's reach of its edge's midpoint is at most this far from
        // that edge.
        let cap = (FIT_REACH + 0.5) * longest;
        let front_distance = knots
            .par_iter()
            .map(|k| nearest_front(edges, &edge_grid, at(k.0), cell, 0.5 * longest, cap))
            .collect();
        FitIndex {
            edges,
            edge_grid,
            knots,
            knot_grid,
            front_distance,
        }
    }
}

/// Distance from `x` to the nearest front edge, m, searched over growing balls from
/// `start` (m) to at least `cap` (infinite if none is within the last ball): an edge
/// within `rho` of `x` has its midpoint within `rho + half` of it, `half` the longest
/// edge's half length.
fn nearest_front(
    edges: &[FrontEdge],
    grid: &Grid,
    x: [f64; 3],
    start: f64,
    half: f64,
    cap: f64,
) -> f64 {
    let mut rho = start;
    loop {
        let mut best = f64::INFINITY;
        grid.any_within(x, rho + half, |e| {
            best = best.min(segment_distance(x, edges[e as usize].ends));
            true
        });
        if best <= rho {
            return best;
        }
        if rho >= cap {
            return f64::INFINITY;
        }
        rho *= 2.0;
    }
}

/// The fit at front edge `fe` (module docs, "The fit"): `(K_I, K_II)` before the
/// calibration, Pa m^0.5, and the mean length of the front edges within reach, m.
fn fit(model: &BlockModel, index: &FitIndex, fe: &FrontEdge, e_p: f64) -> Fit {
    let reach = FIT_REACH * fe.length;
    let reach2 = reach * reach;
    let within: Vec<f64> = index
        .edge_grid
        .near(fe.midpoint, reach)
        .into_iter()
        .map(|e| &index.edges[e as usize])
        .filter(|e| dist2(e.midpoint, fe.midpoint) <= reach2)
        .map(|e| e.length)
        .collect();
    let edge_length = within.iter().sum::<f64>() / within.len() as f64;
    let sg = canonical(fe.normal);
    let (mut w_r, mut s_r, mut rr) = (0.0, 0.0, 0.0);
    for i in index.knot_grid.near(fe.midpoint, reach) {
        let (k, jump) = index.knots[i as usize];
        let x = model.knots[k.idx()];
        if dist2(x, fe.midpoint) > reach2 {
            continue;
        }
        let r = index.front_distance[i as usize];
        if r < FIT_NEAREST * fe.length {
            continue;
        }
        w_r += sg * dot(jump, fe.normal) * r.sqrt();
        s_r += sg * dot(jump, fe.ahead) * r.sqrt();
        rr += r;
    }
    if rr == 0.0 {
        // A fracture a joint or two across has every knot on its front (or where the
        // front meets the wall): the cracked joint's own knot off the edge, at its
        // distance from the edge's line, is the reading.
        let x = model.knots[fe.opposite.idx()];
        let te = scale(sub(fe.ends[1], fe.ends[0]), 1.0 / fe.length);
        let back = perpendicular(sub(x, fe.ends[0]), te);
        let r = dot(back, back).sqrt();
        let jump = index
            .knots
            .binary_search_by_key(&fe.opposite, |k| k.0)
            .map(|i| index.knots[i].1)
            .unwrap_or([0.0; 3]);
        w_r = sg * dot(jump, fe.normal) * r.sqrt();
        s_r = sg * dot(jump, fe.ahead) * r.sqrt();
        rr = r;
    }
    // w = (8 K / E') sqrt(r / (2 pi)) at each knot: least squares.
    let f = e_p / 8.0 * (2.0 * std::f64::consts::PI).sqrt() / rr;
    ((f * w_r).max(0.0), f * s_r, edge_length)
}
