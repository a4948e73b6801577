//! Joint parameters (separate from the state).

/// Parameters of the joint law of one joint family. Stiffnesses in Pa/m, strengths in Pa,
/// angles in radians, lengths in m, fracture energy in J/m2.
#[derive(Clone, Debug, PartialEq)]
pub struct JointParams {
    /// Normal stiffness `kn`, Pa/m, > 0. From calibration (`crate::calibration`); 3DEC's rule of
    /// thumb is `10 (K + 4G/3) / dz_min`.
    pub kn: f64,
    /// Shear stiffness `ks`, Pa/m, > 0.
    pub ks: f64,
    /// Tensile strength `T` of the intact joint, Pa, >= 0 (on the effective normal stress).
    pub tensile_strength: f64,
    /// Cohesion `c` of the intact joint, Pa, >= 0.
    pub cohesion: f64,
    /// Friction angle `phi` of the intact joint, rad, in `[0, pi/2)`.
    pub friction_angle: f64,
    /// Residual tensile strength `T_r` of a broken joint, Pa, in `[0, T]`. Default 0
    /// (3DEC's default: a broken joint carries no tension). Lost once the joint opens.
    pub residual_tensile_strength: f64,
    /// Residual cohesion `c_r` of a broken joint, Pa, in `[0, c]`, with
    /// `c_r >= T_r tan(phi_r)` (non-negative shear strength on the closed range). Default
    /// 0. Lost once the joint opens.
    pub residual_cohesion: f64,
    /// Residual friction angle `phi_r`, rad, in `[0, pi/2)`. Default: `phi`.
    pub residual_friction_angle: f64,
    /// Dilation angle `psi` of a broken joint in slip, rad, in `[0, pi/2)`: each metre of
    /// plastic slip opens the joint by `tan(psi)` m. Default 0 (no dilation).
    pub dilation_angle: f64,
    /// Cumulative plastic slip beyond which dilation stops, m, > 0 (3DEC's "zero dilation
    /// displacement"). Default `f64::INFINITY`.
    pub dilation_limit: f64,
    /// Fracture energy `G_f`, J/m2: `Some` selects the bilinear softening law in tension
    /// (peak `T` at an opening `T/kn` from zero effective stress, linear softening to zero
    /// at `2 G_f / T`), so that `K_Ic = sqrt(G_f E')` is mesh-objective. Requires `T > 0`
    /// and `G_f > T^2 / (2 kn)`. Default `None` (brittle: the joint breaks at `T`).
    pub fracture_energy: Option<f64>,
    /// Growth by toughness: `Some` makes the joint, once it shares an edge with a cracked
    /// joint (it is on a fracture's front), break when the stress intensity estimated
    /// from the opening behind it reaches `K_Ic` (`crate::mech::fracture`, "Growth by
    /// toughness"), in place of its strength; away from a front it still breaks by its
    /// strength (nucleation). `None` (the default): strength only, the paper's and
    /// 3DEC's criterion. Not with a fracture energy (the softening law is the other way
    /// to honour a toughness).
    pub toughness: Option<Toughness>,
    /// Hydraulic aperture at zero effective normal stress `a0`, m, in `[a_res, a_max]`.
    /// Default 10 um (the reference case's).
    pub a0: f64,
    /// Residual (minimum) hydraulic aperture `a_res`, m, > 0. Default 1 um.
    pub a_res: f64,
    /// Maximum hydraulic aperture `a_max`, m. Default 5 mm.
    pub a_max: f64,
}

impl JointParams {
    /// Parameters with the given stiffnesses (Pa/m) and intact strengths (`t`, `c` in Pa,
    /// `phi` in rad), and the defaults documented on each field: residual `T_r = c_r = 0`,
    /// `phi_r = phi`, no dilation, brittle (no fracture energy), apertures 10 um / 1 um /
    /// 5 mm.
    pub fn new(kn: f64, ks: f64, t: f64, c: f64, phi: f64) -> JointParams {
        JointParams {
            kn,
            ks,
            tensile_strength: t,
            cohesion: c,
            friction_angle: phi,
            residual_tensile_strength: 0.0,
            residual_cohesion: 0.0,
            residual_friction_angle: phi,
            dilation_angle: 0.0,
            dilation_limit: f64::INFINITY,
            fracture_energy: None,
            toughness: None,
            a0: 10e-6,
            a_res: 1e-6,
            a_max: 5e-3,
        }
    }

    /// Checks every parameter against its documented range.
    pub fn validate(&self) -> Result<(), JointParamError> {
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(JointParamError {
                name,
                value,
                reason,
            })
        };
        let angle = |name, v: f64| {
            if (0.0..std::f64::consts::FRAC_PI_2).contains(&v) {
                Ok(())
            } else {
                bad(name, v, "must lie in [0, pi/2) rad")
            }
        };
        if !(self.kn.is_finite() && self.kn > 0.0) {
            return bad("kn", self.kn, "must be finite and > 0");
        }
        if !(self.ks.is_finite() && self.ks > 0.0) {
            return bad("ks", self.ks, "must be finite and > 0");
        }
        if !(self.tensile_strength.is_finite() && self.tensile_strength >= 0.0) {
            return bad(
                "tensile_strength",
                self.tensile_strength,
                "must be finite and >= 0",
            );
        }
        if !(self.cohesion.is_finite() && self.cohesion >= 0.0) {
            return bad("cohesion", self.cohesion, "must be finite and >= 0");
        }
        angle("friction_angle", self.friction_angle)?;
        angle("residual_friction_angle", self.residual_friction_angle)?;
        angle("dilation_angle", self.dilation_angle)?;
        if self.dilation_angle > self.residual_friction_angle {
            // Slipping at tau = sigma_n' tan(phi_r) while opening by tan(psi) per unit
            // slip against sigma_n' dissipates sigma_n' (tan phi_r - tan psi) per unit
            // slip: negative, energy created, for psi > phi_r.
            return bad(
                "dilation_angle",
                self.dilation_angle,
                "must not exceed residual_friction_angle (slip would create energy)",
            );
        }
        if !(0.0..=self.tensile_strength).contains(&self.residual_tensile_strength) {
            return bad(
                "residual_tensile_strength",
                self.residual_tensile_strength,
                "must lie in [0, tensile_strength]",
            );
        }
        if !(0.0..=self.cohesion).contains(&self.residual_cohesion) {
            return bad(
                "residual_cohesion",
                self.residual_cohesion,
                "must lie in [0, cohesion]",
            );
        }
        if self.residual_cohesion
            < self.residual_tensile_strength * self.residual_friction_angle.tan()
        {
            return bad(
                "residual_cohesion",
                self.residual_cohesion,
                "must be >= residual_tensile_strength * tan(residual_friction_angle)",
            );
        }
        if self.dilation_limit.is_nan() || self.dilation_limit <= 0.0 {
            return bad(
                "dilation_limit",
                self.dilation_limit,
                "must be > 0 (may be infinite)",
            );
        }
        if let Some(gf) = self.fracture_energy {
            if self.tensile_strength <= 0.0 {
                return bad(
                    "tensile_strength",
                    self.tensile_strength,
                    "must be > 0 with a fracture energy (softening law)",
                );
            }
            let t = self.tensile_strength;
            if !(gf.is_finite() && gf > 0.5 * t * t / self.kn) {
                return bad(
                    "fracture_energy",
                    gf,
                    "must exceed T^2/(2 kn), the elastic energy at peak (softening must end beyond the peak)",
                );
            }
        }
        if let Some(k) = &self.toughness {
            if !(k.k_ic.is_finite() && k.k_ic > 0.0) {
                return bad(
                    "toughness.k_ic",
                    k.k_ic,
                    "must be finite and > 0 (Pa m^0.5)",
                );
            }
            if !(k.plane_modulus.is_finite() && k.plane_modulus > 0.0) {
                return bad(
                    "toughness.plane_modulus",
                    k.plane_modulus,
                    "must be finite and > 0 (Pa)",
                );
            }
            if let Some(gf) = self.fracture_energy {
                return bad(
                    "fracture_energy",
                    gf,
                    "must not be given with growth by toughness (two growth laws for one joint)",
                );
            }
        }
        if !(self.a_res.is_finite() && self.a_res > 0.0) {
            return bad("a_res", self.a_res, "must be finite and > 0");
        }
        if !(self.a0.is_finite() && self.a0 >= self.a_res) {
            return bad("a0", self.a0, "must be finite and >= a_res");
        }
        if !(self.a_max.is_finite() && self.a_max >= self.a0) {
            return bad("a_max", self.a_max, "must be finite and >= a0");
        }
        Ok(())
    }

    /// Peak opening of the softening law `delta_0 = T / kn`, m (from zero effective stress).
    pub fn softening_peak_opening(&self) -> f64 {
        self.tensile_strength / self.kn
    }

    /// Final opening of the softening law `delta_c = 2 G_f / T`, m; `None` when brittle.
    pub fn softening_final_opening(&self) -> Option<f64> {
        self.fracture_energy
            .map(|gf| 2.0 * gf / self.tensile_strength)
    }
}

/// The toughness of a joint that grows a fracture by it ([`JointParams::toughness`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Toughness {
    /// Mode-I fracture toughness `K_Ic`, Pa m^0.5, > 0.
    pub k_ic: f64,
    /// The rock's plane-strain modulus `E' = E / (1 - nu^2)`, Pa, > 0 (of the intact rock
    /// the calibrated assembly stands for, not of the blocks alone): it turns the
    /// opening behind a front into a stress intensity.
    pub plane_modulus: f64,
}

/// An invalid joint parameter: its name, value and the expected range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid joint parameter `{name}` = {value}: {reason}")]
pub struct JointParamError {
    /// Field name in [`JointParams`].
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// What was expected.
    pub reason: &'static str,
}
