//! The propagation cases' presets (radial viscosity and toughness vertices, KGD), the
//! full-size meshes `blockfrac verify --full` runs them on, and the table rows.

use super::*;

impl PropagationCase {
    /// The plane-strain (KGD) fracture in the viscosity regime, with edge `edge` (m) on
    /// the plane: as [`PropagationCase::radial_viscosity`] (half-length 0.4 m after 10 s; partly
    /// open joints with `a0` = 0.25 um, counted by sub-contact), in a slab 0.4 m high
    /// between rollers (plane strain whatever the height; the mesher keeps the slab's
    /// edges within half its height, so a lower slab has many more blocks: at 0.1 m and
    /// 50 mm the run had not finished after 11 minutes), and a notch 0.02 m long (the
    /// vertex's line source; with 0.05 m w(0) was 16 to 18 % thin on every mesh). The
    /// joints' apparent toughness gives `K_m` of 0.24 to 0.15 (50 to 20 mm,
    /// [`PropagationCase::kgd_toughness_number`]), in the viscosity regime (below 1).
    /// With whole joints its half-length does not converge
    /// (`verification/propagation/README.md`, "KGD").
    pub fn kgd_viscosity(edge: f64) -> PropagationCase {
        PropagationCase {
            geometry: Geometry::Kgd,
            height: 0.4,
            notch: 0.02,
            ..PropagationCase::radial_viscosity(edge)
        }
    }

    /// The case with whole joints (each opened as a whole under the mean of its knots'
    /// pressures), `a0` = 1 um and the fracture counted by the paper's criterion (any
    /// opening). With whole joints an `a0` below 0.75 um stalls the viscosity fracture
    /// at the notch.
    pub fn whole_joints(self) -> PropagationCase {
        PropagationCase {
            initial_aperture: 1e-6,
            contact: ContactModel::WholeJoint,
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
    /// apparent toughness ([`PropagationCase::apparent_toughness`], 0.15 MPa of closure and strength)
    /// gives `t / t_mk` of 6e-9 to 4e-6 at 10 s (12 to 50 mm), far in the viscosity vertex.
    /// The plane's joints open sub-contact by sub-contact ([`PropagationCase::contact`]), with
    /// `a0` = 0.25 um, about 1 % of the vertex's w(0) at 10 s, and the fracture is the
    /// sub-contacts opened by more than `a0` ([`PropagationCase::front_opening`],
    /// [`PropagationCase::fracture_area`]). With whole joints R grew about linearly with `a0`
    /// (+21 % at 10 s with 1 um), and a smaller `a0` stalled the fracture at the notch
    /// (`verification/propagation/README.md`).
    pub fn radial_viscosity(edge: f64) -> PropagationCase {
        PropagationCase {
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
            toughness: None,
            assembly: Assembly::Stiff,
            contact: ContactModel::PartlyOpen,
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
    /// [`PropagationCase::radial_viscosity`], with whole joints, `a0` = 1 um and the paper's count
    /// ([`PropagationCase::whole_joints`]). The cohesive joints conduct
    /// ([`crate::joint::is_cracked`]): with the cohesive zone dry the fracture was about
    /// twice as tough as `K_Ic` (ARCHITECTURE.md, "Mechanics").
    pub fn radial_toughness(edge: f64) -> PropagationCase {
        let e_p = ROCK.plane_strain_modulus();
        let k = 0.5e6;
        PropagationCase {
            viscosity: 1e-5,
            plane_tensile_strength: 2.04e6,
            pore_pressure: 9.98e6,
            notch: 0.05,
            fracture_energy: Some(k * k / e_p),
            ..PropagationCase::radial_viscosity(edge).whole_joints()
        }
    }
}

impl PropagationCase {
    /// The radial fracture grown by toughness ([`PropagationCase::toughness`]) in the
    /// toughness regime, with edge `edge` (m) on the plane, on the reference case's
    /// blocks and fictitious joints ([`Assembly::Reference`]): the reference case's rock
    /// (`K_Ic` = 1.5 MPa m^0.5, `T` = 5 MPa for nucleation), `R` = 1 m after 10 s (5 blocks
    /// of 0.2 m at 2 s, the start of the compared 80 %), a fluid of 1e-5 Pa.s (`t / t_mk`
    /// far in the toughness vertex), the in-situ compression 10 MPa over a pore pressure of
    /// 9.98 MPa, a notch of two edges (at least 0.15 m: the fracture starts from a few
    /// blocks); whole joints, `a0` = 1 um, the paper's count
    /// ([`PropagationCase::whole_joints`]).
    pub fn radial_toughness_growth(edge: f64) -> PropagationCase {
        PropagationCase {
            final_length: 1.0,
            viscosity: 1e-5,
            plane_tensile_strength: 5e6,
            pore_pressure: 9.98e6,
            notch: (2.0 * edge).max(0.15),
            toughness: Some(1.5e6),
            assembly: Assembly::Reference,
            ..PropagationCase::radial_viscosity(edge).whole_joints()
        }
    }

    /// [`PropagationCase::radial_toughness_growth`] with the paper's strength-only growth
    /// (the plane's joints break at `T` = 5 MPa wherever they are): the same models,
    /// for the mesh-objectivity table.
    pub fn radial_strength_growth(edge: f64) -> PropagationCase {
        PropagationCase {
            toughness: None,
            ..PropagationCase::radial_toughness_growth(edge)
        }
    }
}

/// The edges (m) of the mesh-objectivity runs (growth by toughness and by strength on
/// the same models, [`PropagationCase::radial_toughness_growth`]): 5, 10 and 20 edges
/// across the final radius. The toughness vertex's rows take the last two.
pub const GROWTH_FULL_EDGES: [f64; 3] = [0.2, 0.1, 0.05];

/// The mesh-objectivity runs: at each of `edges` (m; [`GROWTH_FULL_EDGES`] at full size)
/// the fracture grown by toughness, then, with `strength`, by strength.
pub fn growth_runs(
    edges: &[f64],
    strength: bool,
) -> Result<Vec<(PropagationCase, Run)>, VerifyError> {
    edges
        .iter()
        .flat_map(|&e| {
            let by_strength = strength.then(|| PropagationCase::radial_strength_growth(e));
            std::iter::once(PropagationCase::radial_toughness_growth(e)).chain(by_strength)
        })
        .map(|case| case.run().map(|run| (case, run)))
        .collect()
}

/// The mesh-objectivity rows: for each growth run, the apparent toughness
/// `2 p_net sqrt(R / pi)` against the rock's `K_Ic` = 1.5 MPa m^0.5 over the last 80 % of
/// the injection: at the steps where the fracture grew (from the equilibrium before; the
/// toughness it grew at), within 15 % with growth by toughness; and its mean over time,
/// which the coarse rings' stick-slip lowers (after a ring breaks the pressure falls
/// until the next), shown with no tolerance. The strength-only runs are shown beside
/// them with no tolerance: they are the comparison, not a check.
pub fn growth_rows(runs: &[(PropagationCase, Run)]) -> Vec<Row> {
    let k_ic = PropagationCase::radial_toughness_growth(0.1)
        .toughness
        .unwrap_or(f64::NAN);
    let mut rows = Vec::new();
    for (case, run) in runs {
        let by = if case.toughness.is_some() {
            "toughness"
        } else {
            "strength (the paper's)"
        };
        let name = format!(
            "radial fracture grown by {by}, edge {:.0} mm, {} blocks",
            1e3 * case.edge,
            run.blocks
        );
        let at_growth = run.growth_toughness(0.2);
        let mean = run.apparent_toughness(0.2);
        for (what, k, tolerance) in [
            (
                "apparent toughness 2 p_net sqrt(R/pi) where R grew, MPa m^0.5 (last 80 %)",
                at_growth,
                if case.toughness.is_some() {
                    0.15
                } else {
                    f64::INFINITY
                },
            ),
            (
                "apparent toughness, mean over the last 80 %, MPa m^0.5",
                mean,
                f64::INFINITY,
            ),
        ] {
            rows.push(Row {
                case: name.clone(),
                quantity: what.into(),
                reference: k_ic / 1e6,
                computed: k / 1e6,
                error: (k / k_ic - 1.0).abs(),
                tolerance,
            });
        }
    }
    rows
}

/// The edges (m) of the full-size KGD runs, coarse to fine: 8, 13 and 16 edges across
/// the final half-length. The half-length's error falls slowly with the edge (28.5, 19.8
/// and 18.6 %); 20 mm gives 16.8 %, but its run took 1,051 s, over the 15 minutes a
/// full run may take (`verification/propagation/README.md`, "KGD").
pub const KGD_FULL_EDGES: [f64; 3] = [0.05, 0.03, 0.025];

/// The edges (m) of the full-size radial viscosity-vertex runs, coarse to fine: 8, 13,
/// 20, 27 and 33 edges across the final radius. R's error falls slowly with the edge
/// (16.8, 11.5, 9.8, 9.2 and 9.0 %, `blockfrac verify --full`): it is
/// within the 10 % of the acceptance from 20 mm on.
pub const VISCOSITY_FULL_EDGES: [f64; 5] = [0.05, 0.03, 0.02, 0.015, 0.012];

/// The edges (m) of the full-size toughness-vertex runs, coarse to fine: 2, 3 and 4 edges
/// across the cohesive zone's characteristic length (0.06 m), 13, 20 and 27 across R.
pub const TOUGHNESS_FULL_EDGES: [f64; 3] = [0.03, 0.02, 0.015];

/// The runs of the full size: the radial viscosity vertex on [`VISCOSITY_FULL_EDGES`],
/// the radial toughness vertex on [`TOUGHNESS_FULL_EDGES`], then the KGD viscosity
/// vertex on [`KGD_FULL_EDGES`].
pub fn full_runs() -> Result<Vec<(PropagationCase, Run)>, VerifyError> {
    let viscosity = VISCOSITY_FULL_EDGES
        .iter()
        .map(|&e| PropagationCase::radial_viscosity(e));
    let toughness = TOUGHNESS_FULL_EDGES
        .iter()
        .map(|&e| PropagationCase::radial_toughness(e));
    let kgd = KGD_FULL_EDGES
        .iter()
        .map(|&e| PropagationCase::kgd_viscosity(e));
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
pub fn rows(runs: &[(PropagationCase, Run)]) -> Result<Vec<Row>, VerifyError> {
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
            if case.toughness_vertex() { "K" } else { "M" },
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
            if case.toughness_vertex() {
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
