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

use blockfrac_sim::testing::{model_without_well, ROCK};

use super::{Row, VerifyError};
use blockfrac_sim::coupling::{Coupled, Settings};
use blockfrac_sim::driver::{Driver, Observer, StepDone};
use blockfrac_sim::flow::{FlowNetwork, FlowParams, OuterBoundary, WellControl};
use blockfrac_sim::ids::KnotId;
use blockfrac_sim::joint::{hydraulic_aperture, is_cracked, JointParams, Kinematics, Toughness};
use blockfrac_sim::mech::fracture::{ContactModel, FailureSettings};
use blockfrac_sim::mech::{JointStiffness, MechInput, Mechanics, Support};
use blockfrac_sim::model::BlockModel;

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
pub struct PropagationCase {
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
    /// Growth by toughness: `Some(K_Ic)` (Pa m^0.5) gives the plane's joints growth by
    /// toughness on the fracture's front ([`blockfrac_sim::joint::JointParams::toughness`])
    /// and compares the fracture with the toughness vertex; not with a fracture energy.
    pub toughness: Option<f64>,
    /// The blocks and joints: stiff joints on blocks of the rock (the elastic rock), or
    /// the reference case's fictitious joints on its calibrated blocks.
    pub assembly: Assembly,
    /// How the plane's broken joints open: sub-contact by sub-contact, each loaded by
    /// its knot's pressure ([`ContactModel::PartlyOpen`]), or as a whole under the mean
    /// of their knots' pressures ([`ContactModel::WholeJoint`]).
    pub contact: ContactModel,
    /// Opening, m, by which a cracked joint must have opened (its hydraulic aperture
    /// above `a0` by more than this) to count as part of the fracture in
    /// [`Sample::length`]. 0 is the paper's criterion (any opening); a partly open
    /// joint on the front opens by nanometres, which that criterion counts with the
    /// joint's whole area. With partly open joints it is checked per sub-contact
    /// ([`PropagationCase::fracture_area`]).
    pub front_opening: f64,
}

/// The blocks and joints of a propagation case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Assembly {
    /// Blocks of the rock, joints `kn = 1000 E / h`, `ks = 400 E / h`: the elastic rock.
    Stiff,
    /// The reference case's: `kn = ks = 12 E / h` on its calibrated blocks
    /// ([`crate::front::REFERENCE_BLOCKS`]), so that the assembly is the rock.
    Reference,
}

/// The state after one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time since the start of injection, s.
    pub time: f64,
    /// Fracture radius or half-length from the area of the plane's joints that are
    /// cracked (broken, or with the softening law past their peak) and opened by more
    /// than [`PropagationCase::front_opening`] (of partly open joints, the sub-contacts so opened;
    /// [`PropagationCase::fracture_area`]), m.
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

impl PropagationCase {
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
        Ok(match (self.geometry, self.toughness_vertex()) {
            (Geometry::Radial, false) => radial_viscosity(e_p, mu_p, q, t)?,
            (Geometry::Kgd, false) => kgd_viscosity(e_p, mu_p, q, t)?,
            (Geometry::Radial, true) => radial_toughness(e_p, self.k_prime()?, q, t)?,
            (Geometry::Kgd, true) => kgd_toughness(e_p, self.k_prime()?, q, t)?,
        })
    }

    /// Whether the case is compared with the toughness vertex: its plane has a fracture
    /// energy or growth by toughness.
    pub fn toughness_vertex(&self) -> bool {
        self.fracture_energy.is_some() || self.toughness.is_some()
    }

    /// The plane's toughness `K_Ic`, Pa.m^(1/2): the growth's, or `sqrt(G_f E')` with a
    /// fracture energy, the brittle joints' apparent toughness
    /// ([`PropagationCase::apparent_toughness`]) without either.
    pub fn plane_toughness(&self) -> Result<f64, VerifyError> {
        Ok(match (self.toughness, self.fracture_energy) {
            (Some(k), _) => k,
            (None, Some(gf)) => (gf * self.e_p()?).sqrt(),
            (None, None) => self.apparent_toughness(),
        })
    }

    /// `K' = 4 sqrt(2 / pi) K_Ic` of [`PropagationCase::toughness`], Pa.m^(1/2).
    fn k_prime(&self) -> Result<f64, VerifyError> {
        Ok(k_prime(self.plane_toughness()?)?)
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
    /// ([`PropagationCase::toughness`]; `K' = sqrt(32 / pi) K`): below 0.045 the radial fracture is
    /// in the viscosity vertex, above 2.6e6 in the toughness vertex (Savitski &
    /// Detournay 2002).
    pub fn regime_time(&self) -> Result<f64, VerifyError> {
        let (q, duration) = self.schedule()?;
        let t_mk = t_mk(self.e_p()?, mu_prime(self.viscosity)?, self.k_prime()?, q)?;
        Ok(duration / t_mk)
    }

    /// The dimensionless toughness `K_m = K' / (E'^3 mu' Q)^(1/4)` of a KGD case with the
    /// plane's toughness ([`PropagationCase::toughness`]; `Q` into both wings per unit height):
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
        if self.toughness_vertex() {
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
        match (self.geometry, self.toughness_vertex()) {
            (Geometry::Radial, false) => (3.0, 9.0 / 4.0),
            (Geometry::Kgd, false) => (2.0, 1.5),
            (Geometry::Radial, true) => (2.5, 2.5),
            (Geometry::Kgd, true) => (1.5, 1.5),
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
        let (elastic, joints) = match self.assembly {
            Assembly::Stiff => (
                ROCK,
                JointStiffness::Scaled {
                    kn_ratio: 1000.0,
                    ks_ratio: 400.0,
                    modulus: ROCK.youngs_modulus,
                },
            ),
            Assembly::Reference => crate::front::reference_assembly(),
        };
        MechInput {
            elastic,
            joints,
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
        crate::crack::pressurise(&mut mech, &open, p);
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
                    toughness: self.toughness.filter(|_| on).map(|k_ic| Toughness {
                        k_ic,
                        plane_modulus: ROCK.plane_strain_modulus(),
                    }),
                    ..JointParams::new(kn, ks, t, strong, 30f64.to_radians())
                }
            })
            .collect()
    }

    /// The area of the fracture on the plane's joints `plane`, m2, and of its broken part
    /// (with the softening law, the traction-free part behind the cohesive zone): the
    /// cracked joints ([`is_cracked`]: broken, or past the softening law's peak) opened by
    /// more than [`PropagationCase::front_opening`] (hydraulic aperture above `a0` by more). With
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
            let share = if self.contact == ContactModel::PartlyOpen {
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
    /// from [`PropagationCase::model`]) before the injection: the notch pre-broken and its knots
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
            leak_off_coefficient: 0.0,
        };
        let settings = Settings {
            failure: FailureSettings {
                max_passes: 500,
                contact: self.contact,
                ..FailureSettings::coupled()
            },
            fracture_split: 1.0,
            pressure_tolerance: 0.01e6,
            max_iterations: 40,
            ..Settings::default()
        };
        let mut c = Coupled::new(model, mech, net, fp, true, settings)?;
        c.flow.fill_from_rock(Some(self.initial_aperture));
        c.flow
            .set_cavitation(Some(blockfrac_sim::flow::WATER_CAVITATION_PRESSURE));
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
        // Steps of equal growth of the vertex solution's length (`l ~ t^b`,
        // [`PropagationCase::growth`]).
        let growth = self.growth().1;
        for k in 1..=self.steps {
            let target = duration * (k as f64 / self.steps as f64).powf(growth);
            let control = WellControl::Rate(model_rate);
            let Ok(reached) = Driver::advance_to(&mut c, control, target, &mut StepTrace);
            reached.map_err(|f| f.error)?;
            let t = c.flow.time();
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

/// With `BLOCKFRAC_TRACE` set, one line per accepted step on stderr.
struct StepTrace;

impl Observer for StepTrace {
    type Error = std::convert::Infallible;

    fn step(&mut self, _: &Coupled, done: &StepDone) -> Result<(), Self::Error> {
        if std::env::var_os("BLOCKFRAC_TRACE").is_some() {
            let s = done.step;
            eprintln!(
                "  step dt {:.3e} cuts {} passes {} cg {} broken {}",
                s.dt,
                s.cuts,
                s.mech.passes,
                s.mech.cg_iterations,
                s.mech.broken_tension + s.mech.broken_shear
            );
        }
        Ok(())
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
    /// The apparent toughness `2 p_net sqrt(R / pi)` of a radial fracture (`p_net` the
    /// well's pressure over the case's `confining`), Pa m^0.5: its mean over the
    /// samples from `from` (a fraction of the duration) on.
    pub fn apparent_toughness(&self, from: f64) -> f64 {
        let late: Vec<f64> = self
            .samples
            .iter()
            .filter(|s| s.time >= from * self.duration * (1.0 - 1e-12))
            .map(|s| 2.0 * (s.pressure - self.confining) * (s.length / std::f64::consts::PI).sqrt())
            .collect();
        late.iter().sum::<f64>() / late.len().max(1) as f64
    }

    /// The apparent toughness at which the fracture grew: the mean over the steps from
    /// `from` (a fraction of the duration) on in which R grew, of `2 p_net sqrt(R / pi)`
    /// of the step before (the last equilibrium before the front advanced), Pa m^0.5;
    /// NaN if R never grew.
    pub fn growth_toughness(&self, from: f64) -> f64 {
        let k = |s: &Sample| {
            2.0 * (s.pressure - self.confining) * (s.length / std::f64::consts::PI).sqrt()
        };
        let at: Vec<f64> = self
            .samples
            .windows(2)
            .filter(|w| {
                w[1].time >= from * self.duration * (1.0 - 1e-12) && w[1].length > w[0].length
            })
            .map(|w| k(&w[0]))
            .collect();
        at.iter().sum::<f64>() / at.len() as f64
    }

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

pub mod cases;
#[cfg(test)]
mod tests;
