//! Propagation: a hydraulic fracture grown along a weak plane, against the vertex
//! solutions of the radial (penny) fracture in the viscosity- and toughness-dominated
//! regimes and of the plane-strain (KGD) fracture (`blockfrac_analytical::hf`).
//!
//! **Model.** A box of irregular tetrahedra with the mesher's embedded plane (normal +y)
//! through the injection point, refined on a disc around it. The plane's joints are weak
//! in tension (`T_plane`) and strong in shear; every other joint is unbreakable and stiff
//! (kn = 1000 E/h, as in Sneddon's case, so the assembly is the elastic rock). An
//! isotropic in-situ compression `sigma_0` closes the plane, under the pore pressure
//! `P0`. Only cracked joints conduct (`crack_flow`: broken, or with the softening law past
//! its peak), so the fluid enters the plane only where it has cracked; a joint that
//! cracks during a step conducts from the next one. The plane's joints are brittle
//! (compared with the viscosity vertex) or soften with a fracture energy (the toughness
//! vertex).
//!
//! **Symmetry.** Both fractures are grown in a part of the whole problem:
//! - radial: a quarter. The injection point is on the box's edge `x = xmin, z = zmin`;
//!   the sides `xmin` and `zmin` are planes of symmetry (rollers, no flow), the fracture
//!   is a quarter disc and takes a quarter of the rate. R = sqrt(4 A / pi) from the
//!   broken area A of the plane.
//! - KGD: a half-wing in a slab. The box is one slab of height `H` between rollers on
//!   `zmin` and `zmax` (plane strain); the injection line is the plane's edge on
//!   `xmin` (every plane knot there is tied to the well), `xmin` is the plane of
//!   symmetry, the wing takes half the rate. Half-length `l = A / H`.
//!
//! In both, `ymin` and `ymax` (at least 5 final lengths from the plane) are rollers and
//! the remaining sides carry the in-situ traction. The fluid starts in a pre-broken notch
//! of radius (or length) `notch` around the injection point, closed under `sigma_0`.
//!
//! **Measured.** The length (R or l) from the broken area, and the opening at the
//! injection point (the mean opening, at that knot, of the plane's joints that meet it).

use blockfrac_analytical::cracks::{penny_opening, penny_volume};
use blockfrac_analytical::hf::{
    kgd_toughness, kgd_toughness_number, kgd_viscosity, radial_toughness, radial_viscosity,
    radial_viscosity_net_pressure, t_mk, HfVertex,
};
use blockfrac_analytical::{k_prime, mu_prime, plane_strain_modulus};
use blockfrac_mesh::generate::{BoreholeBox, SizeField};
use blockfrac_mesh::quality::{norm, sub};

use super::{model_without_well, Row, VerifyError, ROCK};
use crate::coupling::{Coupled, Settings};
use crate::flow::{FlowNetwork, FlowParams, OuterBoundary, WellControl};
use crate::ids::KnotId;
use crate::joint::{hydraulic_aperture, is_cracked, JointParams, Kinematics};
use crate::mech::fracture::{ContactModel, FailureSettings};
use crate::mech::{JointStiffness, MechInput, Mechanics, Support};
use crate::model::BlockModel;

/// Which fracture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    /// Radial (penny) fracture from a point source, in a quarter model.
    Radial,
    /// Plane-strain (KGD) fracture from a line source, half a wing in a slab.
    Kgd,
}

/// One propagation case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// Radial or KGD.
    pub geometry: Geometry,
    /// Fracture length (R or l) the analytical solution reaches at `duration`, m.
    pub final_length: f64,
    /// Target edge on the plane where the fracture grows, m.
    pub edge: f64,
    /// Fluid viscosity, Pa.s.
    pub viscosity: f64,
    /// Isotropic in-situ compression, Pa (a magnitude).
    pub confining: f64,
    /// Tensile strength of the plane's joints, Pa.
    pub plane_tensile_strength: f64,
    /// Time steps over the injection.
    pub steps: usize,
    /// Radius (radial) or length (KGD) of the pre-broken notch, m.
    pub notch: f64,
    /// Slab height (KGD), m.
    pub height: f64,
    /// Volume of the well (the pump's line to the notch), m3: its storage
    /// `V / K_f` softens the coupling of the notch's opening with its pressure.
    pub well_volume: f64,
    /// The rock's pore pressure `P0`, Pa (absolute, below `confining`): the fluid
    /// pressure in the notch and the well at the start, and in the rock's pores, which
    /// fill each joint's closed aperture as it breaks ([`crate::flow::FlowSolver::fill_from_rock`]).
    /// The fluid may fall below it to the cavitation pressure, 0.
    pub pore_pressure: f64,
    /// Hydraulic aperture of the plane's joints at zero effective normal stress, m
    /// (`a0`; their residual aperture is a tenth of it).
    pub initial_aperture: f64,
    /// Fracture energy of the plane's joints, J/m2: `Some` gives them the softening law
    /// ([`JointParams::fracture_energy`], toughness `K_Ic = sqrt(G_f E')`) and compares
    /// the fracture with the toughness vertex; `None`, brittle joints and the viscosity
    /// vertex.
    pub fracture_energy: Option<f64>,
    /// Whether the plane's broken joints open sub-contact by sub-contact, each loaded by
    /// its knot's pressure ([`ContactModel::PartlyOpen`]), rather than as a whole
    /// under the mean of their knots' pressures.
    pub partly_open: bool,
    /// Opening, m, by which a cracked joint must have opened (its hydraulic aperture
    /// above `a0` by more than this) to count as part of the fracture in
    /// [`Sample::length`]. 0 is the paper's criterion (any opening); a partly open
    /// joint on the front opens by nanometres, which that criterion counts with the
    /// joint's whole area. With partly open joints it is checked per sub-contact
    /// ([`Case::fracture_area`]).
    pub front_opening: f64,
}

/// The state after one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time since the start of injection, s.
    pub time: f64,
    /// Fracture radius or half-length from the area of the plane's joints that are
    /// cracked (broken, or with the softening law past their peak) and opened by more
    /// than [`Case::front_opening`] (of partly open joints, the sub-contacts so opened;
    /// [`Case::fracture_area`]), m.
    pub length: f64,
    /// The same from the broken joints alone, m: with the softening law, the
    /// traction-free part behind the cohesive zone (equal to `length` for brittle joints).
    pub broken_length: f64,
    /// Opening at the injection point, m.
    pub opening: f64,
    /// Well (injection point) pressure, Pa, compression-positive.
    pub pressure: f64,
    /// The vertex solution at `time`.
    pub reference: HfVertex,
    /// The flow's volume balance error over the injected volume.
    pub balance: f64,
    /// The vertex solution's net pressure at the notch's rim (`rho = notch / L_ref`),
    /// Pa, where the uniform pressure of the notch meets the fracture (radial only; the
    /// radial vertex's pressure is singular at the inlet itself).
    pub reference_net_pressure: Option<f64>,
}

/// A run: its samples and the model's size.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// One sample per step.
    pub samples: Vec<Sample>,
    /// Blocks in the model.
    pub blocks: usize,
    /// Joints on the plane.
    pub plane_joints: usize,
    /// Injection rate into the whole fracture: m3/s (radial) or m2/s per unit height (KGD).
    pub rate: f64,
    /// Injection duration, s.
    pub duration: f64,
    /// The case's in-situ compression, Pa.
    pub confining: f64,
}

impl Case {
    /// E' of the rock, Pa.
    fn e_p(&self) -> Result<f64, VerifyError> {
        Ok(plane_strain_modulus(
            ROCK.youngs_modulus,
            ROCK.poisson_ratio,
        )?)
    }

    /// The vertex solution at `t` for the whole-fracture rate `q`: the toughness vertex
    /// with a fracture energy, the viscosity vertex without.
    fn reference(&self, q: f64, t: f64) -> Result<HfVertex, VerifyError> {
        let (e_p, mu_p) = (self.e_p()?, mu_prime(self.viscosity)?);
        Ok(match (self.geometry, self.fracture_energy) {
            (Geometry::Radial, None) => radial_viscosity(e_p, mu_p, q, t)?,
            (Geometry::Kgd, None) => kgd_viscosity(e_p, mu_p, q, t)?,
            (Geometry::Radial, Some(_)) => radial_toughness(e_p, self.k_prime()?, q, t)?,
            (Geometry::Kgd, Some(_)) => kgd_toughness(e_p, self.k_prime()?, q, t)?,
        })
    }

    /// The plane's toughness `K_Ic`, Pa.m^(1/2): `sqrt(G_f E')` with a fracture energy,
    /// the brittle joints' apparent toughness ([`Case::apparent_toughness`]) without.
    pub fn toughness(&self) -> Result<f64, VerifyError> {
        Ok(match self.fracture_energy {
            Some(gf) => (gf * self.e_p()?).sqrt(),
            None => self.apparent_toughness(),
        })
    }

    /// `K' = 4 sqrt(2 / pi) K_Ic` of [`Case::toughness`], Pa.m^(1/2).
    fn k_prime(&self) -> Result<f64, VerifyError> {
        Ok(k_prime(self.toughness()?)?)
    }

    /// The apparent toughness of the plane's joints, Pa.m^(1/2): a joint at distance `r`
    /// ahead of the tip breaks when the crack's stress `K / sqrt(2 pi r)` overcomes its
    /// effective in-situ closure and strength, `sigma_0 - P0 + T`; with `r` a third of an
    /// edge (a sub-contact's distance from the joint's edge) that is
    /// `K_app = (sigma_0 - P0 + T) sqrt(2 pi edge / 3)`. It is what keeps a case from
    /// the viscosity vertex: with P0 = 9 MPa (sigma_0 - P0 = 1 MPa) and a 50 mm edge,
    /// `t / t_mk` at 10 s was about 150, a toughness-influenced fracture.
    pub fn apparent_toughness(&self) -> f64 {
        (self.confining - self.pore_pressure + self.plane_tensile_strength)
            * (2.0 * std::f64::consts::PI * self.edge / 3.0).sqrt()
    }

    /// `t / t_mk` at the end of the injection with the plane's toughness
    /// ([`Case::toughness`]; `K' = sqrt(32 / pi) K`): below 0.045 the radial fracture is
    /// in the viscosity vertex, above 2.6e6 in the toughness vertex (Savitski &
    /// Detournay 2002).
    pub fn regime_time(&self) -> Result<f64, VerifyError> {
        let (q, duration) = self.schedule()?;
        let t_mk = t_mk(self.e_p()?, mu_prime(self.viscosity)?, self.k_prime()?, q)?;
        Ok(duration / t_mk)
    }

    /// The dimensionless toughness `K_m = K' / (E'^3 mu' Q)^(1/4)` of a KGD case with the
    /// plane's toughness ([`Case::toughness`]; `Q` into both wings per unit height):
    /// below about 1 the fracture is in the viscosity regime, above about 4 in the
    /// toughness regime (Detournay 2004). It does not change with time.
    pub fn kgd_toughness_number(&self) -> Result<f64, VerifyError> {
        let (q, _) = self.schedule()?;
        Ok(kgd_toughness_number(
            self.e_p()?,
            mu_prime(self.viscosity)?,
            self.k_prime()?,
            q,
        )?)
    }

    /// The radial vertex's net pressure at the notch's rim at `t`, Pa (`None` for KGD, or
    /// while the notch is larger than the vertex solution's fracture); the toughness
    /// vertex's pressure is uniform, so its value anywhere.
    fn notch_net_pressure(&self, q: f64, t: f64) -> Result<Option<f64>, VerifyError> {
        if self.geometry != Geometry::Radial {
            return Ok(None);
        }
        if self.fracture_energy.is_some() {
            return Ok(self.reference(q, t)?.net_pressure);
        }
        let rho = self.notch / self.reference(q, t)?.length;
        if rho >= 1.0 {
            return Ok(None);
        }
        let (e_p, mu_p) = (self.e_p()?, mu_prime(self.viscosity)?);
        Ok(Some(radial_viscosity_net_pressure(e_p, mu_p, t, rho)?))
    }

    /// The injection rate (whole fracture) and duration that bring the vertex solution to
    /// `final_length` in a duration of 10 s.
    fn schedule(&self) -> Result<(f64, f64), VerifyError> {
        let duration = 10.0;
        let l1 = self.reference(1.0, duration)?.length;
        Ok(((self.final_length / l1).powf(self.growth().0), duration))
    }

    /// The vertex solution's length `l ~ q^a t^b` as the inverse exponents `(1/a, 1/b)`.
    /// Viscosity vertex: radial `l ~ q^(1/3) t^(4/9)`, KGD `q^(1/2) t^(2/3)`; toughness
    /// vertex: radial `q^(2/5) t^(2/5)`, KGD `q^(2/3) t^(2/3)`.
    fn growth(&self) -> (f64, f64) {
        match (self.geometry, self.fracture_energy) {
            (Geometry::Radial, None) => (3.0, 9.0 / 4.0),
            (Geometry::Kgd, None) => (2.0, 1.5),
            (Geometry::Radial, Some(_)) => (2.5, 2.5),
            (Geometry::Kgd, Some(_)) => (1.5, 1.5),
        }
    }

    /// The box, the source point and the model.
    fn model(&self) -> Result<(BlockModel, [f64; 3]), VerifyError> {
        let l = self.final_length;
        let far = (2.0 * l).min(0.25 * 5.0 * l).max(self.edge);
        // The slab is one layer of the plane-strain section: its edges may not exceed half
        // its height.
        let far = match self.geometry {
            Geometry::Radial => far,
            Geometry::Kgd => far.min(0.5 * self.height).max(self.edge),
        };
        let (size, centre) = match self.geometry {
            Geometry::Radial => ([5.0 * l, 10.0 * l, 5.0 * l], [-2.5 * l, 0.0, 0.0]),
            Geometry::Kgd => (
                [5.0 * l, 10.0 * l, self.height],
                [-2.5 * l, 0.0, 0.5 * self.height],
            ),
        };
        let p = BoreholeBox {
            size,
            plane_normal: Some([0.0, 1.0, 0.0]),
            borehole: false,
            size_field: SizeField::Disc {
                centre,
                normal: [0.0, 1.0, 0.0],
                radius: 1.2 * l,
                fine: self.edge,
                tip: self.edge,
                far,
                grading: 2.0 * l,
            },
            ..BoreholeBox::paper()
        };
        let model = model_without_well(&p)?;
        let source = match self.geometry {
            Geometry::Radial => centre,
            Geometry::Kgd => [centre[0], 0.0, 0.0],
        };
        Ok((model, source))
    }

    /// In-plane distance from the source to `p`: to the point (radial) or to the
    /// source line (KGD).
    fn distance(&self, source: [f64; 3], p: [f64; 3]) -> f64 {
        match self.geometry {
            Geometry::Radial => norm(sub(p, source)),
            Geometry::Kgd => (p[0] - source[0]).abs(),
        }
    }

    /// The mechanics' input: the rock, stiff joints (kn = 1000 E/h), the supports of the
    /// symmetry, the in-situ compression `confining` and the pore pressure.
    fn mech_input(&self) -> MechInput {
        let s0 = -self.confining;
        use Support::{Roller, Traction};
        let supports = match self.geometry {
            // xmin xmax ymin ymax zmin zmax
            Geometry::Radial => [Roller, Traction, Roller, Roller, Roller, Traction],
            Geometry::Kgd => [Roller, Traction, Roller, Roller, Roller, Roller],
        };
        MechInput {
            elastic: ROCK,
            joints: JointStiffness::Scaled {
                kn_ratio: 1000.0,
                ks_ratio: 400.0,
                modulus: ROCK.youngs_modulus,
            },
            supports,
            stress0: [[s0, 0.0, 0.0], [0.0, s0, 0.0], [0.0, 0.0, s0]],
            pore_pressure: self.pore_pressure,
            tolerance: 1e-7,
            max_iterations: 5000,
        }
    }

    /// The mean opening at the plane knot nearest the source of the plane's joints
    /// meeting it, m (the opening at the injection point).
    fn source_opening(model: &BlockModel, mech: &Mechanics, centre_knot: KnotId) -> f64 {
        let (mut w, mut n) = (0.0, 0usize);
        for (j, jt) in model.joints.iter().enumerate().filter(|(_, j)| j.on_plane) {
            for (c, _) in jt
                .contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| c.knot == centre_knot)
            {
                w += mech.contact_kinematics(model, j, c).du_n;
                n += 1;
            }
        }
        w / n.max(1) as f64
    }

    /// The model's elastic error where the fracture grows (radial only): the plane's
    /// joints within `radius` (m) of the source pre-broken and open under a net pressure
    /// of 1 MPa (no in-situ stress), against Sneddon's penny of the same area
    /// (`R = sqrt(4 A / pi)` of the quarter): the ratios computed / Sneddon of the opening
    /// at the source and of the volume. They measure how much too stiff the
    /// constant-strain blocks are at this mesh, the main error of the propagation runs.
    pub fn penny_ratios(&self, radius: f64) -> Result<(f64, f64), VerifyError> {
        let p = 1e6;
        let (model, source, open, mut mech) = self.pressurised_penny(radius, p)?;
        mech.solve(&model)?;
        let (mut area, mut volume) = (0.0, 0.0);
        for (j, jt) in model.joints.iter().enumerate().filter(|(j, _)| open[*j]) {
            area += jt.area;
            volume += jt.area * mech.joint_kinematics(&model, j).du_n;
        }
        let knot = nearest_knot(&model, source)?;
        let w = Self::source_opening(&model, &mech, knot);
        let r_eff = (4.0 * area / std::f64::consts::PI).sqrt();
        let e_p = self.e_p()?;
        let w_ref = penny_opening(r_eff, p, e_p, norm(sub(model.knots[knot.idx()], source)))?;
        // A quarter of the penny.
        let v_ref = 0.25 * penny_volume(r_eff, p, e_p)?;
        Ok((w / w_ref, volume / v_ref))
    }

    /// The model with the plane's joints within `radius` (m) of the source pre-broken
    /// (the mask returned) and under the pressure `p` (Pa), and no in-situ stress or pore
    /// pressure: its source and its mechanics, not yet solved (the other joints
    /// unbreakable until their parameters are set).
    fn pressurised_penny(
        &self,
        radius: f64,
        p: f64,
    ) -> Result<(BlockModel, [f64; 3], Vec<bool>, Mechanics), VerifyError> {
        let (model, source) = self.model()?;
        let open: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.on_plane && self.distance(source, j.centroid) < radius)
            .collect();
        let input = MechInput {
            stress0: [[0.0; 3]; 3],
            pore_pressure: 0.0,
            ..self.mech_input()
        };
        let mut mech = Mechanics::new(&model, &input, &open)?;
        for (j, &o) in open.iter().enumerate() {
            if o {
                mech.set_joint_pressure(j, p);
            }
        }
        Ok((model, source, open, mech))
    }

    /// The joints' law parameters: the plane's joints weak in tension (`T_plane`, and
    /// the case's fracture energy), strong in shear; every other joint unbreakable
    /// (strengths of 1,000 times the in-situ compression); the plane's apertures.
    fn joint_params(&self, model: &BlockModel) -> Vec<JointParams> {
        let stiffness = self.mech_input().joints;
        let strong = 1e3 * self.confining;
        (0..model.joints.len())
            .map(|j| {
                let (kn, ks) = stiffness.of(model, j);
                let on = model.joints[j].on_plane;
                let t = if on {
                    self.plane_tensile_strength
                } else {
                    strong
                };
                JointParams {
                    a0: self.initial_aperture,
                    a_res: 0.1 * self.initial_aperture,
                    a_max: 1.0,
                    fracture_energy: self.fracture_energy.filter(|_| on),
                    ..JointParams::new(kn, ks, t, strong, 30f64.to_radians())
                }
            })
            .collect()
    }

    /// The area of the fracture on the plane's joints `plane`, m2, and of its broken part
    /// (with the softening law, the traction-free part behind the cohesive zone): the
    /// cracked joints ([`is_cracked`]: broken, or past the softening law's peak) opened by
    /// more than [`Case::front_opening`] (hydraulic aperture above `a0` by more). With
    /// partly open joints each sub-contact opened so counts for a third of its joint's
    /// area, the share of the joint at its knot: the count resolves the front to the
    /// knots, as the joint's contact does. Counted as a whole (whole joints, whose
    /// contact is one state per joint), a joint on the front whose mean opening passes
    /// the threshold adds its whole area, the part beyond the front too: on the 30 mm
    /// radial viscosity mesh R was 14.3 % long at worst by that count and 11.5 % by the
    /// sub-contacts', and on the 50 mm KGD 42.9 % and 28.5 %
    /// (`verification/propagation/README.md`, "Counted by sub-contact").
    fn fracture_area(
        &self,
        model: &BlockModel,
        mech: &Mechanics,
        params: &[JointParams],
        plane: &[usize],
    ) -> (f64, f64) {
        let states = mech.joint_states();
        let (mut area, mut broken) = (0.0, 0.0);
        for &j in plane {
            let prm = &params[j];
            if !is_cracked(prm, &states[j]) {
                continue;
            }
            let insitu = mech.joint_insitu(model, j);
            let opened = |kin: &Kinematics| {
                hydraulic_aperture(prm, &insitu, kin).value > prm.a0 + self.front_opening
            };
            let share = if self.partly_open {
                (0..3)
                    .filter(|&c| opened(&mech.contact_kinematics(model, j, c)))
                    .count() as f64
                    / 3.0
            } else if opened(&mech.joint_kinematics(model, j)) {
                1.0
            } else {
                0.0
            };
            let a = share * model.joints[j].area;
            area += a;
            if states[j].is_broken() {
                broken += a;
            }
        }
        (area, broken)
    }

    /// The injection rate into the model, m3/s, for the whole fracture's `q` (m3/s, or
    /// m2/s per unit height for KGD): a quarter for the radial quarter model, half of
    /// the slab's height's for the KGD's half-wing.
    fn model_rate(&self, q: f64) -> f64 {
        match self.geometry {
            Geometry::Radial => 0.25 * q,
            Geometry::Kgd => 0.5 * q * self.height,
        }
    }

    /// The coupled model of the case on `model` with its injection point `source` (both
    /// from [`Case::model`]) before the injection: the notch pre-broken and its knots
    /// tied to the well, the in-situ state solved, the flow filled at `P0`.
    fn coupled<'m>(
        &self,
        model: &'m BlockModel,
        source: [f64; 3],
    ) -> Result<Coupled<'m>, VerifyError> {
        let input = self.mech_input();
        let notch: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.on_plane && self.distance(source, j.centroid) < self.notch)
            .collect();
        let mut mech = Mechanics::new(model, &input, &notch)?;
        mech.set_joint_params(model, self.joint_params(model))?;
        mech.solve_with_failure(model, &FailureSettings::coupled())?;

        let mut net = FlowNetwork::from_model_joints(model, |j| model.joints[j.idx()].on_plane)?;
        // The notch is the inlet: its knots are tied to the well, so the fluid enters
        // the fracture at a uniform pressure over the notch (a point or line source of
        // finite size).
        let mut tie = vec![false; net.knot_count()];
        for (e, jid) in net.element_joint.iter().enumerate() {
            if notch[jid.idx()] {
                for &k in &net.elements[e] {
                    tie[k as usize] = true;
                }
            }
        }
        if !tie.iter().any(|&t| t) {
            return Err(VerifyError::Setup(format!(
                "no plane joint within the notch ({} m) of the injection point",
                self.notch
            )));
        }
        net.well_knot = tie;
        let fp = FlowParams {
            viscosity: self.viscosity,
            bulk_modulus: 2.2e9,
            pore_pressure: self.pore_pressure,
            well_volume: self.well_volume,
            boundary: [OuterBoundary::NoFlow; 6],
        };
        let settings = Settings {
            failure: FailureSettings {
                max_passes: 500,
                contact: if self.partly_open {
                    ContactModel::PartlyOpen
                } else {
                    ContactModel::WholeJoint
                },
                ..FailureSettings::coupled()
            },
            fracture_split: 1.0,
            pressure_tolerance: 0.01e6,
            max_iterations: 40,
            ..Settings::default()
        };
        let mut c = Coupled::new(model, mech, net, fp, true, settings)?;
        c.flow.fill_from_rock(Some(self.initial_aperture));
        c.flow.set_cavitation(Some(0.0));
        Ok(c)
    }

    /// Run the case.
    pub fn run(&self) -> Result<Run, VerifyError> {
        let (model, source) = self.model()?;
        let (q, duration) = self.schedule()?;
        let mut c = self.coupled(&model, source)?;
        let centre_knot = nearest_knot(&model, source)?;
        let model_rate = self.model_rate(q);
        let plane: Vec<usize> = (0..model.joints.len())
            .filter(|&j| model.joints[j].on_plane)
            .collect();
        let mut samples = Vec::with_capacity(self.steps);
        let mut t = 0.0;
        // Steps of equal growth of the vertex solution's length (`l ~ t^b`, [`Case::growth`]).
        let growth = self.growth().1;
        for k in 1..=self.steps {
            let target = duration * (k as f64 / self.steps as f64).powf(growth);
            while t < target * (1.0 - 1e-12) {
                let s = c.step(target - t, WellControl::Rate(model_rate))?;
                if std::env::var_os("BLOCKFRAC_TRACE").is_some() {
                    eprintln!(
                        "  step dt {:.3e} cuts {} passes {} cg {} broken {}",
                        s.dt,
                        s.cuts,
                        s.mech.passes,
                        s.mech.cg_iterations,
                        s.mech.broken_tension + s.mech.broken_shear
                    );
                }
                t += s.dt;
            }
            let (area, broken) = self.fracture_area(&model, &c.mech, c.params(), &plane);
            let length_of = |area: f64| match self.geometry {
                Geometry::Radial => (4.0 * area / std::f64::consts::PI).sqrt(),
                Geometry::Kgd => area / self.height,
            };
            let length = length_of(area);
            let sample = Sample {
                time: t,
                length,
                broken_length: length_of(broken),
                opening: Self::source_opening(&model, &c.mech, centre_knot),
                pressure: c.flow.well_pressure(),
                reference: self.reference(q, t)?,
                balance: c.flow.balance().relative_error(),
                reference_net_pressure: self.notch_net_pressure(q, t)?,
            };
            if std::env::var_os("BLOCKFRAC_TRACE").is_some() {
                eprintln!(
                    "propagation: t {:.4} s  L {:.4} (broken {:.4}, ref {:.4}) m  w0 {:.4e} (ref {:.4e}) m  p_w {:.4} MPa",
                    t,
                    length,
                    sample.broken_length,
                    sample.reference.length,
                    sample.opening,
                    sample.reference.opening_centre,
                    sample.pressure / 1e6
                );
            }
            samples.push(sample);
        }
        Ok(Run {
            samples,
            blocks: model.blocks.len(),
            plane_joints: plane.len(),
            rate: q,
            duration,
            confining: self.confining,
        })
    }
}

/// The plane knot nearest `source` (a knot of a plane joint's sub-contact).
fn nearest_knot(model: &BlockModel, source: [f64; 3]) -> Result<KnotId, VerifyError> {
    model
        .joints
        .iter()
        .filter(|j| j.on_plane)
        .flat_map(|j| j.contacts.iter().map(|c| c.knot))
        .min_by(|a, b| {
            let da = norm(sub(model.knots[a.idx()], source));
            let db = norm(sub(model.knots[b.idx()], source));
            da.total_cmp(&db)
        })
        .ok_or_else(|| VerifyError::Setup("no plane knot at the injection point".into()))
}

/// The largest relative errors of a run over its samples after `from` of the duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors {
    /// `max |L / L_ref - 1|` of the length.
    pub length: f64,
    /// `max |w0 / w0_ref - 1|` of the opening at the injection point.
    pub opening: f64,
    /// The largest volume balance error (relative to the injected volume) of all samples.
    pub balance: f64,
    /// `max |p_net / p_net_ref - 1|` of the well's net pressure (`p_w - sigma_0`) against
    /// the vertex's at the notch's rim (radial; 0 when there is no reference).
    pub net_pressure: f64,
}

impl Run {
    /// The errors against the vertex solution over the samples at or after `from` times
    /// the duration (the acceptance takes the last 80 %: `from` = 0.2).
    pub fn errors(&self, from: f64) -> Errors {
        let late = self
            .samples
            .iter()
            .filter(|s| s.time >= from * self.duration * (1.0 - 1e-12));
        let (mut length, mut opening, mut net_pressure) = (0.0f64, 0.0f64, 0.0f64);
        for s in late {
            length = length.max((s.length / s.reference.length - 1.0).abs());
            opening = opening.max((s.opening / s.reference.opening_centre - 1.0).abs());
            if let Some(p) = s.reference_net_pressure {
                net_pressure = net_pressure.max(((s.pressure - self.confining) / p - 1.0).abs());
            }
        }
        let balance = self.samples.iter().fold(0.0f64, |m, s| m.max(s.balance));
        Errors {
            length,
            opening,
            balance,
            net_pressure,
        }
    }
}

impl Case {
    /// The plane-strain (KGD) fracture in the viscosity regime, with edge `edge` (m) on
    /// the plane: as [`Case::radial_viscosity`] (half-length 0.4 m after 10 s; partly
    /// open joints with `a0` = 0.25 um, counted by sub-contact), in a slab 0.4 m high
    /// between rollers (plane strain whatever the height; the mesher keeps the slab's
    /// edges within half its height, so a lower slab has many more blocks: at 0.1 m and
    /// 50 mm the run had not finished after 11 minutes), and a notch 0.02 m long (the
    /// vertex's line source; with 0.05 m w(0) was 16 to 18 % thin on every mesh). The
    /// joints' apparent toughness gives `K_m` of 0.24 to 0.15 (50 to 20 mm,
    /// [`Case::kgd_toughness_number`]), in the viscosity regime (below 1). Until stop 26
    /// the case had whole joints, `a0` = 1 um, the paper's count and a notch of
    /// 0.05 m, and its half-length was 40 to 48 % long, not converging
    /// (`verification/propagation/README.md`, "KGD").
    pub fn kgd_viscosity(edge: f64) -> Case {
        Case {
            geometry: Geometry::Kgd,
            height: 0.4,
            notch: 0.02,
            ..Case::radial_viscosity(edge)
        }
    }

    /// The case with whole joints (each opened as a whole under the mean of its knots'
    /// pressures), `a0` = 1 um and the fracture counted by the paper's criterion (any
    /// opening). With whole joints an `a0` below 0.75 um stalls the viscosity fracture
    /// at the notch.
    pub fn whole_joints(self) -> Case {
        Case {
            initial_aperture: 1e-6,
            partly_open: false,
            front_opening: 0.0,
            ..self
        }
    }

    /// The radial fracture in the viscosity regime, with edge `edge` (m) on the plane:
    /// water-like viscosity (1 mPa.s), `R` = 0.4 m after 10 s of injection, in-situ
    /// compression 10 MPa and pore pressure 9.9 MPa (so the net pressure, about 0.6 MPa
    /// at the inlet, is far below the suction the fluid can sustain before it cavitates:
    /// the lag behind the tip stays small, as the vertex solution assumes), the plane's
    /// tensile strength 0.05 MPa, a notch of radius 0.03 m and a well of 0.15 L. The
    /// vertex has a point source: with a notch of 0.05 m, w(0) was 17 to 18 % thin at
    /// 2 s on every mesh (the start's memory), 14 % with 0.03 m on 30 and 20 mm. The
    /// apparent toughness ([`Case::apparent_toughness`], 0.15 MPa of closure and strength)
    /// gives `t / t_mk` of 6e-9 to 4e-6 at 10 s (12 to 50 mm), far in the viscosity vertex.
    /// The plane's joints open sub-contact by sub-contact ([`Case::partly_open`]), with
    /// `a0` = 0.25 um, about 1 % of the vertex's w(0) at 10 s, and the fracture is the
    /// sub-contacts opened by more than `a0` ([`Case::front_opening`],
    /// [`Case::fracture_area`]). With whole joints R grew about linearly with `a0`
    /// (+21 % at 10 s with 1 um), and a smaller `a0` stalled the fracture at the notch
    /// (`verification/propagation/README.md`).
    pub fn radial_viscosity(edge: f64) -> Case {
        Case {
            geometry: Geometry::Radial,
            final_length: 0.4,
            edge,
            viscosity: 1e-3,
            confining: 10e6,
            plane_tensile_strength: 0.05e6,
            steps: 24,
            notch: 0.03,
            height: 0.0,
            well_volume: 1.5e-4,
            pore_pressure: 9.9e6,
            initial_aperture: 0.25e-6,
            fracture_energy: None,
            partly_open: true,
            front_opening: 0.25e-6,
        }
    }

    /// The radial fracture in the toughness regime, with edge `edge` (m) on the plane:
    /// the plane's joints soften with `K_Ic` = 0.5 MPa.m^(1/2) (`G_f = K_Ic^2 / E'`,
    /// 11.7 J/m2) from `T` = 2.04 MPa, so that the characteristic length
    /// `l_ch = E' G_f / T^2` is 0.06 m: the cohesive zone (about 0.05 m measured) must
    /// span blocks (1.2, 2, 3 and 4 edges of 50, 30, 20 and 15 mm across `l_ch`) and be
    /// small against R (`l_ch / R` is 0.29 at 2 s, the start of the compared 80 %, and
    /// 0.15 at 10 s). `R` = 0.4 m after 10 s; a fluid of 1e-5 Pa.s, so that `t / t_mk`
    /// is about 3e8 (the toughness vertex: uniform pressure); pore pressure 9.98 MPa
    /// under the 10 MPa compression; a notch of 0.05 m (with a larger notch the net
    /// pressure's early error is smaller, README). Otherwise as
    /// [`Case::radial_viscosity`], with whole joints, `a0` = 1 um and the paper's count
    /// ([`Case::whole_joints`]). The cohesive joints conduct
    /// ([`crate::joint::is_cracked`]): with the cohesive zone dry the fracture was about
    /// twice as tough as `K_Ic` (ARCHITECTURE.md, "Mechanics").
    pub fn radial_toughness(edge: f64) -> Case {
        let e_p = ROCK.plane_strain_modulus();
        let k = 0.5e6;
        Case {
            viscosity: 1e-5,
            plane_tensile_strength: 2.04e6,
            pore_pressure: 9.98e6,
            notch: 0.05,
            fracture_energy: Some(k * k / e_p),
            ..Case::radial_viscosity(edge).whole_joints()
        }
    }
}

/// The edges (m) of the full-size KGD runs, coarse to fine: 8, 13 and 16 edges across
/// the final half-length. The half-length's error falls slowly with the edge (28.5, 19.8
/// and 18.6 %); 20 mm gives 16.8 %, but its run took 1,051 s, over the 15 minutes a
/// full run may take (`verification/propagation/README.md`, "KGD").
pub const KGD_FULL_EDGES: [f64; 3] = [0.05, 0.03, 0.025];

/// The edges (m) of the full-size radial viscosity-vertex runs, coarse to fine: 8, 13,
/// 20, 27 and 33 edges across the final radius. R's error falls slowly with the edge
/// (16.8, 11.5, 9.8, 9.2 and 9.0 %, `blockfrac verify --full` at stop 26): it is
/// within the 10 % of the acceptance from 20 mm on.
pub const VISCOSITY_FULL_EDGES: [f64; 5] = [0.05, 0.03, 0.02, 0.015, 0.012];

/// The edges (m) of the full-size toughness-vertex runs, coarse to fine: 2, 3 and 4 edges
/// across the cohesive zone's characteristic length (0.06 m), 13, 20 and 27 across R.
pub const TOUGHNESS_FULL_EDGES: [f64; 3] = [0.03, 0.02, 0.015];

/// The runs of the full size: the radial viscosity vertex on [`VISCOSITY_FULL_EDGES`],
/// the radial toughness vertex on [`TOUGHNESS_FULL_EDGES`], then the KGD viscosity
/// vertex on [`KGD_FULL_EDGES`].
pub fn full_runs() -> Result<Vec<(Case, Run)>, VerifyError> {
    let viscosity = VISCOSITY_FULL_EDGES
        .iter()
        .map(|&e| Case::radial_viscosity(e));
    let toughness = TOUGHNESS_FULL_EDGES
        .iter()
        .map(|&e| Case::radial_toughness(e));
    let kgd = KGD_FULL_EDGES.iter().map(|&e| Case::kgd_viscosity(e));
    viscosity
        .chain(toughness)
        .chain(kgd)
        .map(|case| case.run().map(|run| (case, run)))
        .collect()
}

/// The acceptance rows (issue 7), one set per run (so that the table shows the
/// convergence), over the last 80 % of the time: the length (R, or the KGD's
/// half-length) within 10 %; w(0) within 15 %; for the radial vertices the well's net
/// pressure within 20 % (against the viscosity vertex's at the notch's rim, or the
/// toughness vertex's uniform one). The KGD's w(0) row goes beyond the issue, which
/// asks for its half-length only.
pub fn rows(runs: &[(Case, Run)]) -> Result<Vec<Row>, VerifyError> {
    let mut rows = Vec::new();
    for (case, run) in runs {
        let e = run.errors(0.2);
        let last = run
            .samples
            .last()
            .ok_or_else(|| VerifyError::Setup("a propagation run without steps".into()))?;
        let (geometry, length) = match case.geometry {
            Geometry::Radial => ("radial", "R"),
            Geometry::Kgd => ("KGD", "l"),
        };
        let name = format!(
            "{geometry} {} vertex, edge {:.0} mm ({:.0} across {length}), {} blocks",
            if case.fracture_energy.is_some() {
                "K"
            } else {
                "M"
            },
            1e3 * case.edge,
            case.final_length / case.edge,
            run.blocks
        );
        let row = |quantity: &str, reference: f64, computed: f64, error: f64, tolerance: f64| Row {
            case: name.clone(),
            quantity: quantity.into(),
            reference,
            computed,
            error,
            tolerance,
        };
        rows.push(row(
            match case.geometry {
                Geometry::Radial => "R at 10 s, m (error: worst over the last 80 %)",
                Geometry::Kgd => "half-length at 10 s, m (error: worst over the last 80 %)",
            },
            last.reference.length,
            last.length,
            e.length,
            0.10,
        ));
        rows.push(row(
            "w(0) at 10 s, um (error: worst over the last 80 %)",
            1e6 * last.reference.opening_centre,
            1e6 * last.opening,
            e.opening,
            0.15,
        ));
        if case.geometry == Geometry::Kgd {
            continue;
        }
        rows.push(row(
            if case.fracture_energy.is_some() {
                "net pressure at 10 s, MPa (error: worst over the last 80 %)"
            } else {
                "net pressure at the notch's rim at 10 s, MPa (error: worst over the last 80 %)"
            },
            last.reference_net_pressure.unwrap_or(f64::NAN) / 1e6,
            (last.pressure - case.confining) / 1e6,
            e.net_pressure,
            0.20,
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Run `case` at each of `edges`, print its summary and its regime (`regime` says
    /// it and whether it is the vertex's), check its volume balance to 1e-6; the errors
    /// over the last 80 %.
    fn smoke<const N: usize>(
        case: fn(f64) -> Case,
        edges: [f64; N],
        regime: fn(&Case) -> (String, bool),
    ) -> [Errors; N] {
        edges.map(|edge| {
            let case = case(edge);
            let (said, in_vertex) = regime(&case);
            let run = case.run().unwrap();
            let e = run.errors(0.2);
            let last = run.samples.last().unwrap();
            println!(
                "{:?}, edge {edge} m, {said}: {} blocks, L {:.4} m (broken {:.4}, ref {:.4}), w0 {:.3e} m (ref {:.3e}), p_net {:.3} MPa (ref {:.3}); last 80 %: L within {:.1} %, w0 within {:.1} %, net pressure within {:.1} %, balance {:.1e}",
                case.geometry,
                run.blocks,
                last.length,
                last.broken_length,
                last.reference.length,
                last.opening,
                last.reference.opening_centre,
                (last.pressure - case.confining) / 1e6,
                last.reference_net_pressure.unwrap_or(f64::NAN) / 1e6,
                100.0 * e.length,
                100.0 * e.opening,
                100.0 * e.net_pressure,
                e.balance
            );
            assert!(in_vertex);
            assert!(e.balance <= 1e-6);
            e
        })
    }

    /// `t / t_mk` at 10 s of a radial case, and whether it is in the toughness vertex
    /// (`toughness`: above 2.6e6) or the viscosity vertex (below 0.045).
    fn t_mk_regime(case: &Case, toughness: bool) -> (String, bool) {
        let tau = case.regime_time().unwrap();
        let in_vertex = if toughness { tau > 2.6e6 } else { tau < 0.045 };
        (format!("t / t_mk = {tau:.2e} at 10 s"), in_vertex)
    }

    /// The radial viscosity-vertex fracture at two smoke sizes (edge 50 and 30 mm on the
    /// plane, 8 and 13 edges across the final radius), both in the viscosity vertex
    /// (`t / t_mk` < 0.045 with the apparent toughness): both complete with the volume
    /// balance to 1e-6, the error of R over the last 80 % of the time falls from the
    /// coarse to the fine mesh, and on the fine one w(0) within the acceptance (15 %)
    /// and R within 13 % (measured: R 16.8 and 11.5 %, w(0) 17.5 and 14.3 %). R's
    /// tolerance is this model's accuracy at this size, not the acceptance (10 %), which
    /// the finer meshes of `blockfrac verify --full` meet
    /// (`verification/propagation/README.md`).
    #[test]
    fn radial_viscosity_vertex_converges() {
        let [coarse, fine] = smoke(Case::radial_viscosity, [0.05, 0.03], |c| {
            t_mk_regime(c, false)
        });
        assert!(fine.length < coarse.length);
        assert!(fine.length <= 0.13 && fine.opening <= 0.15);
    }

    /// The radial toughness-vertex fracture at two smoke sizes (edge 30 and 20 mm on the
    /// plane, 2 and 3 edges across the cohesive zone's characteristic length): both in
    /// the toughness vertex (`t / t_mk` > 2.6e6), the volume balance to 1e-6, the error
    /// of R over the last 80 % of the time falls from the coarse to the fine mesh, and on
    /// the fine one R and w(0) are within the acceptance (10 and 15 %; measured 7.2 and
    /// 4.5 %, 13.1 and 13.3 %). The net pressure is not (acceptance 20 %): it is checked
    /// within 50 % (measured 50.3 and 43.1 %), this model's accuracy at the start of the
    /// compared time, where the fracture is small: about 10 edges across R (the blocks
    /// too stiff, `penny_ratios`) and `l_ch / R` = 0.29; the error falls to about 18 % at
    /// 10 s (`verification/propagation/README.md`).
    #[test]
    fn radial_toughness_vertex_converges() {
        let [coarse, fine] = smoke(Case::radial_toughness, [0.03, 0.02], |c| {
            t_mk_regime(c, true)
        });
        assert!(fine.length < coarse.length);
        assert!(fine.length <= 0.10 && fine.opening <= 0.15);
        assert!(fine.net_pressure <= 0.50);
    }

    /// The KGD fracture in the viscosity regime at the smoke size (edge 50 mm on the
    /// plane, 8 edges across the final half-length), with `K_m` below 1 (the joints'
    /// apparent toughness): it completes with the volume balance to 1e-6, and its
    /// half-length and w(0) are within 32 and 18 % over the last 80 % of the time
    /// (measured: 28.5 and 16.6 %): this model's accuracy at this size (the same long,
    /// thin fracture as the radial viscosity vertex), not the acceptance (10 % on the
    /// half-length).
    #[test]
    fn kgd_viscosity_vertex_smoke() {
        let [e] = smoke(Case::kgd_viscosity, [0.05], |c| {
            let km = c.kgd_toughness_number().unwrap();
            (format!("K_m = {km:.3}"), km < 1.0)
        });
        assert!(e.length <= 0.32 && e.opening <= 0.18);
    }
}

#[cfg(test)]
mod cohesive_tests {
    use super::*;
    use crate::joint::{is_cracked, normal_opening};

    /// The mechanics' softening ("Softening" in `mech::fracture`): a pre-broken quarter
    /// penny of 0.3 m under 1.2 MPa (no in-situ stress) on the toughness case's 50 mm
    /// mesh, its rim joints softening. After the break-and-resolve loop, the solved
    /// displacements are in equilibrium with the tractions the cohesive joints' law gives
    /// at them: the force residual `b - K u` with the law's tractions as loads, at every
    /// block node of a cohesive joint (intact, past its peak, opening), is within 2 % of
    /// `T` times the node's share of cohesive area (the loop stops when no traction moves
    /// by 1 % of T), and there is a cohesive zone to check.
    #[test]
    fn cohesive_joints_carry_their_law() {
        let case = Case::radial_toughness(0.05);
        let (model, _, _, mut mech) = case.pressurised_penny(0.3, 1.2e6).unwrap();
        mech.set_joint_params(&model, case.joint_params(&model))
            .unwrap();
        mech.solve_with_failure(&model, &FailureSettings::default())
            .unwrap();
        // The settled loop's loads carry each cohesive joint's law at the solved `u`.
        let b = mech.load(&model);
        let mut ku = vec![0.0; b.len()];
        mech.operator().apply(&mech.u, &mut ku);
        let t = case.plane_tensile_strength;
        let mut share = vec![0.0; b.len() / 3];
        let mut n = 0usize;
        for (j, jt) in model.joints.iter().enumerate() {
            let (prm, state) = (&mech.joint_params()[j], &mech.joint_states()[j]);
            let insitu = mech.joint_insitu(&model, j);
            let kin = mech.joint_kinematics(&model, j);
            if state.is_broken()
                || !is_cracked(prm, state)
                || normal_opening(prm, &insitu, &kin) <= 0.0
            {
                continue;
            }
            n += 1;
            for c in &jt.contacts {
                for node in c.nodes {
                    share[node.idx()] += jt.area / 3.0;
                }
            }
        }
        let mut worst = 0.0f64;
        for (node, &a) in share.iter().enumerate().filter(|(_, a)| **a > 0.0) {
            let r: f64 = (0..3)
                .map(|k| (b[3 * node + k] - ku[3 * node + k]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.max(r / (t * a));
        }
        println!(
            "{n} cohesive joints; worst residual {:.3} % of T on their nodes",
            100.0 * worst
        );
        assert!(n >= 10);
        assert!(worst <= 0.02);
    }
}

#[cfg(test)]
mod elastic_tests {
    use super::*;

    /// The elastic error of the propagation meshes: a pre-broken quarter penny of 0.4 m
    /// (the final radius) under 1 MPa, against Sneddon. The opening at the source and
    /// the volume are low (the blocks are too stiff) and come closer to Sneddon from the
    /// coarse to the fine mesh; the propagation's w(0) error has the same size. Measured:
    /// opening 79.3, 86.6, 88.2, 89.4, 90.0 % and volume 66.1, 77.9, 81.6, 84.0, 86.0 % of
    /// Sneddon's at edges of 50, 30, 20, 15 and 10 mm (a uniform edge converges slowly:
    /// the crack tip's square root is what the constant-strain blocks miss).
    #[test]
    fn propagation_mesh_penny_against_sneddon() {
        let mut last = (0.0, 0.0);
        for edge in [0.05, 0.03] {
            let (w, v) = Case::radial_viscosity(edge).penny_ratios(0.4).unwrap();
            println!(
                "quarter penny R = 0.4 m, edge {edge} m: opening at the source {:.1} %, volume {:.1} % of Sneddon's",
                100.0 * w,
                100.0 * v
            );
            assert!(w < 1.0 && v < 1.0 && w > last.0 && v > last.1);
            last = (w, v);
        }
    }
}

#[cfg(test)]
mod partly_open_tests {
    use super::*;
    use crate::joint::{normal_opening, JointState};
    use crate::mech::operator::{contact_is_open, is_partly_open};

    /// Contact at every sub-contact of the broken joints (`mech::fracture`, "Partly open
    /// joints"): on the viscosity case's 50 mm mesh, the plane's joints within 0.3 m of
    /// the source pre-broken, under its in-situ closure (10 MPa, pore pressure 9.9 MPa),
    /// each sub-contact loaded by its knot's pressure `sigma_0 + 1 MPa (1 - r / 0.25 m)`
    /// (above the closure inside 0.25 m, below it outside). Solved with the failure
    /// loop, the contact conditions are checked at each sub-contact of every broken
    /// joint, on the sub-contact's own displacement: an open one has its faces apart, a
    /// closed one is in compression, to 10 kPa of the spring's traction (`kn` times the
    /// normal opening from the zero-effective-stress state; 1 % of the 1 MPa net
    /// pressure). With sub-contacts that open and close on their own (`partly_open`)
    /// none is against its state and some joints are partly open (measured: 26, and
    /// none against its state); with joints that open and close as a whole (the
    /// default) some are (measured: 30 sub-contacts, the worst at 0.37 MPa of tension in
    /// a closed joint's spring), which is what the setting is for.
    #[test]
    fn sub_contacts_open_and_close_on_their_own() {
        let case = Case::radial_viscosity(0.05);
        let (model, source) = case.model().unwrap();
        let pre: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.on_plane && case.distance(source, j.centroid) < 0.3)
            .collect();
        let pressure = |k: crate::ids::KnotId| {
            let r = case.distance(source, model.knots[k.idx()]);
            case.confining + 1e6 * (1.0 - r / 0.25)
        };
        let violations = |partly_open: bool| {
            let mut mech = Mechanics::new(&model, &case.mech_input(), &pre).unwrap();
            mech.set_joint_params(&model, case.joint_params(&model))
                .unwrap();
            for (j, jt) in model.joints.iter().enumerate().filter(|(j, _)| pre[*j]) {
                let pc = jt.contacts.map(|c| pressure(c.knot));
                mech.set_contact_pressures(j, (pc[0] + pc[1] + pc[2]) / 3.0, pc);
            }
            let settings = FailureSettings {
                contact: if partly_open {
                    ContactModel::PartlyOpen
                } else {
                    ContactModel::WholeJoint
                },
                ..FailureSettings::coupled()
            };
            mech.solve_with_failure(&model, &settings).unwrap();
            let (mut bad, mut partly, mut worst) = (0usize, 0usize, 0.0f64);
            for (j, state) in mech.joint_states().iter().enumerate() {
                if !state.is_broken() {
                    continue;
                }
                let open = match state {
                    JointState::Open(_) => 7,
                    _ => mech.open_contacts(j),
                };
                if is_partly_open(open) {
                    partly += 1;
                }
                let (prm, insitu) = (&mech.joint_params()[j], mech.joint_insitu(&model, j));
                for c in 0..3 {
                    let u = normal_opening(prm, &insitu, &mech.contact_kinematics(&model, j, c));
                    // How far the sub-contact is on the wrong side of its contact state.
                    let wrong = prm.kn * if contact_is_open(open, c) { -u } else { u };
                    worst = worst.max(wrong);
                    if wrong > 1e4 {
                        bad += 1;
                    }
                }
            }
            println!(
                "partly_open {partly_open}: {partly} joints partly open, {bad} sub-contacts against their state (worst {:.3} MPa)",
                worst / 1e6
            );
            (bad, partly)
        };
        let (bad, partly) = violations(true);
        let (bad_whole, partly_whole) = violations(false);
        assert_eq!(bad, 0);
        assert!(partly >= 5);
        assert!(bad_whole > 0);
        assert_eq!(partly_whole, 0);
    }
}

#[cfg(test)]
mod resume_tests {
    use super::*;
    use crate::checkpoint::{Reader, Writer};
    use crate::mech::operator::is_partly_open;

    /// Bit patterns of what a step leaves: the well pressure, the displacements, the
    /// joint states, each joint's open sub-contacts and the whole checkpoint.
    type Fingerprint = (u64, Vec<u64>, Vec<i32>, Vec<u8>, Vec<u8>);

    fn fingerprint(c: &Coupled, joints: usize) -> Fingerprint {
        let mut w = Writer::new();
        c.checkpoint(&mut w);
        (
            c.flow.well_pressure().to_bits(),
            c.mech.u.iter().map(|x| x.to_bits()).collect(),
            c.mech.joint_states().iter().map(|s| s.code()).collect(),
            (0..joints).map(|j| c.mech.open_contacts(j)).collect(),
            w.into_bytes(),
        )
    }

    /// A propagation run with partly open joints (the radial viscosity case, 50 mm),
    /// checkpointed while joints on the front are partly open, continues bit for bit
    /// after a resume as the uninterrupted run does: the sub-contacts' states, the
    /// coarse level's partial ties (computed again from them on resume) and the flow's
    /// per-knot apertures are all carried.
    #[test]
    fn a_resumed_partly_open_run_repeats_the_uninterrupted_one() {
        let case = Case::radial_viscosity(0.05);
        let (model, source) = case.model().unwrap();
        let (q, _) = case.schedule().unwrap();
        let rate = WellControl::Rate(case.model_rate(q));
        let joints = model.joints.len();
        let partly = |c: &Coupled| {
            (0..joints)
                .filter(|&j| is_partly_open(c.mech.open_contacts(j)))
                .count()
        };
        let mut c = case.coupled(&model, source).unwrap();
        let mut checkpoint = None;
        for _ in 0..40 {
            c.step(0.1, rate).unwrap();
            if partly(&c) >= 2 {
                checkpoint = Some(fingerprint(&c, joints).4);
                break;
            }
        }
        let checkpoint = checkpoint.expect("no partly open joint in 4 s");
        let mut continued = Vec::new();
        let mut partly_seen = 0;
        for _ in 0..3 {
            c.step(0.1, rate).unwrap();
            partly_seen = partly_seen.max(partly(&c));
            continued.push(fingerprint(&c, joints));
        }
        eprintln!("{partly_seen} partly open joints at most after the checkpoint");
        assert!(
            partly_seen >= 2,
            "the test would not test partly open joints"
        );

        let mut resumed = case.coupled(&model, source).unwrap();
        let mut r = Reader::new(&checkpoint);
        resumed.resume(&mut r).unwrap();
        r.finish().unwrap();
        for (k, want) in continued.iter().enumerate() {
            resumed.step(0.1, rate).unwrap();
            let got = fingerprint(&resumed, joints);
            assert_eq!(got.0, want.0, "well pressure after step {k}");
            assert!(got.1 == want.1, "displacements after step {k}");
            assert!(got.2 == want.2, "joint states after step {k}");
            assert!(got.3 == want.3, "open sub-contacts after step {k}");
            assert!(got.4 == want.4, "checkpoint after step {k}");
        }
    }
}
