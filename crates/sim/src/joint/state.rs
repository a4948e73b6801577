//! Joint state, kinematics, initial state and the law's response.

use crate::checkpoint::{CheckpointError, Reader, Writer};

/// How a joint first failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FailureMode {
    /// Tensile failure: `-sigma_n' >= T` (brittle), or the softening law reached zero
    /// traction.
    Tension,
    /// Shear failure: `|tau| >= c + sigma_n' tan(phi)`.
    Shear,
}

/// History of an intact (bonded) joint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntactHistory {
    /// Largest opening `delta` reached so far, m, measured from zero effective normal
    /// stress (`delta = du_n - sigma_n0'/kn`); 0 until the joint goes into tension. Used only
    /// by the softening law: beyond `T/kn` the joint is damaged and unloads to the origin.
    pub max_opening: f64,
}

/// History of a broken joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrokenHistory {
    /// How the joint first failed.
    pub mode: FailureMode,
    /// Plastic (irreversible) slip `(s, t)`, m: the shear spring's reference,
    /// `tau = tau0 + ks (du_s - plastic_slip)`. While the joint is open it follows `du_s`
    /// so that the shear traction restarts from zero when the joint recloses.
    pub plastic_slip: [f64; 2],
    /// Cumulative plastic slip length while closed and slipping, m (drives dilation up
    /// to [`crate::joint::JointParams::dilation_limit`]).
    pub slip_path: f64,
    /// Normal opening accumulated by dilation, m, >= 0: the normal spring's reference,
    /// `sigma_n'_tr = sigma_n0' - kn (du_n - dilation)`.
    pub dilation: f64,
    /// `true` once the broken joint has opened: its residual tensile strength and residual
    /// cohesion are then 0.
    pub has_opened: bool,
}

impl BrokenHistory {
    /// The history of a joint that has just failed in `mode`.
    pub fn fresh(mode: FailureMode) -> BrokenHistory {
        BrokenHistory {
            mode,
            plastic_slip: [0.0; 2],
            slip_path: 0.0,
            dilation: 0.0,
            has_opened: false,
        }
    }
}

/// State of one sub-contact (GEOS's `FractureState` names). The three broken variants share
/// one history type; which of them the law returns depends on the kinematics only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointState {
    /// Bonded, never failed.
    Intact(IntactHistory),
    /// Broken, closed, elastic in shear.
    Stick(BrokenHistory),
    /// Broken, closed, sliding on the Coulomb surface.
    Slip(BrokenHistory),
    /// Broken, faces apart: no contact traction (the fluid pressure still acts).
    Open(BrokenHistory),
}

impl Default for JointState {
    /// Intact, undamaged: the state of every joint after initialisation.
    fn default() -> Self {
        JointState::Intact(IntactHistory::default())
    }
}

impl JointState {
    /// `true` for `Stick`, `Slip` and `Open`: the joint has failed (irreversibly).
    pub fn is_broken(&self) -> bool {
        !matches!(self, JointState::Intact(_))
    }

    /// The broken history, if the joint has failed.
    pub fn broken(&self) -> Option<&BrokenHistory> {
        match self {
            JointState::Intact(_) => None,
            JointState::Stick(b) | JointState::Slip(b) | JointState::Open(b) => Some(b),
        }
    }

    /// Short name for output files and reports: `intact`, `stick`, `slip`, `open`.
    pub fn name(&self) -> &'static str {
        match self {
            JointState::Intact(_) => "intact",
            JointState::Stick(_) => "stick",
            JointState::Slip(_) => "slip",
            JointState::Open(_) => "open",
        }
    }

    /// Small integer code for output files: 0 intact, 1 stick, 2 slip, 3 open.
    pub fn code(&self) -> i32 {
        match self {
            JointState::Intact(_) => 0,
            JointState::Stick(_) => 1,
            JointState::Slip(_) => 2,
            JointState::Open(_) => 3,
        }
    }

    /// Append the state, history included, to a checkpoint: the [`Self::code`] byte,
    /// then the history's fields.
    pub fn encode(&self, w: &mut Writer) {
        w.raw(&[self.code() as u8]);
        match self {
            JointState::Intact(h) => w.f64(h.max_opening),
            JointState::Stick(b) | JointState::Slip(b) | JointState::Open(b) => {
                w.bool(b.mode == FailureMode::Shear);
                w.f64(b.plastic_slip[0]);
                w.f64(b.plastic_slip[1]);
                w.f64(b.slip_path);
                w.f64(b.dilation);
                w.bool(b.has_opened);
            }
        }
    }

    /// Read a state written by [`Self::encode`].
    pub fn decode(r: &mut Reader) -> Result<JointState, CheckpointError> {
        const WHAT: &str = "joint state";
        let code = r.raw(1, WHAT)?[0];
        if code == 0 {
            return Ok(JointState::Intact(IntactHistory {
                max_opening: r.f64(WHAT)?,
            }));
        }
        let b = BrokenHistory {
            mode: if r.bool(WHAT)? {
                FailureMode::Shear
            } else {
                FailureMode::Tension
            },
            plastic_slip: [r.f64(WHAT)?, r.f64(WHAT)?],
            slip_path: r.f64(WHAT)?,
            dilation: r.f64(WHAT)?,
            has_opened: r.bool(WHAT)?,
        };
        match code {
            1 => Ok(JointState::Stick(b)),
            2 => Ok(JointState::Slip(b)),
            3 => Ok(JointState::Open(b)),
            c => Err(CheckpointError::Invalid {
                what: WHAT,
                reason: format!("state code {c}"),
            }),
        }
    }
}

/// The initialised in-situ state of a sub-contact (constant through a run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InSitu {
    /// Initial total normal stress `sigma_n0 = -n . sigma_0 . n`, Pa, compression-positive.
    pub sigma_n0: f64,
    /// Initial shear traction `(s . sigma_0 . n, t . sigma_0 . n)`, Pa (tension-positive
    /// tensor `sigma_0`).
    pub tau0: [f64; 2],
    /// Initial fluid (pore) pressure `p0`, Pa, compression-positive: the in-situ effective
    /// normal stress is `sigma_n0 - p0`.
    pub p0: f64,
}

impl InSitu {
    /// Initial effective normal stress `sigma_n0' = sigma_n0 - p0`, Pa, compression-positive.
    pub fn sigma_n0_eff(&self) -> f64 {
        self.sigma_n0 - self.p0
    }
}

/// Increment of the relative displacement `[u] = u(blocks[1]) - u(blocks[0])` from the
/// initial state, in the joint frame, m.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Normal component, m, **opening-positive**.
    pub du_n: f64,
    /// Tangential components along `s` and `t`, m.
    pub du_s: [f64; 2],
}

impl Kinematics {
    /// From `[du_n, du_s, du_t]`, m.
    pub fn from_array(du: [f64; 3]) -> Kinematics {
        Kinematics {
            du_n: du[0],
            du_s: [du[1], du[2]],
        }
    }

    /// As `[du_n, du_s, du_t]`, m.
    pub fn to_array(&self) -> [f64; 3] {
        [self.du_n, self.du_s[0], self.du_s[1]]
    }
}

/// Result of one evaluation of the joint law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// The new state (commit it only when the caller's iteration has converged; evaluate
    /// every iteration from the last committed state).
    pub state: JointState,
    /// Total normal traction `sigma_n = sigma_n' + p`, Pa, compression-positive. For an open
    /// joint, `sigma_n = p` (the fluid pressure on the faces).
    pub sigma_n: f64,
    /// Effective (contact) normal stress `sigma_n' = sigma_n - p`, Pa, compression-positive
    /// (negative in tension for an intact joint; 0 when open).
    pub sigma_n_eff: f64,
    /// Shear traction `(tau_s, tau_t)`, Pa (see the module doc for its sign).
    pub tau: [f64; 2],
    /// Consistent tangent `d(sigma_n, tau_s, tau_t) / d(du_n, du_s, du_t)`, Pa/m, row-major
    /// (`tangent[i][j]` = d output i / d input j). Note `d sigma_n / d du_n = -kn` for an
    /// elastic joint (compression-positive `sigma_n`, opening-positive `du_n`).
    pub tangent: [[f64; 3]; 3],
    /// `d(sigma_n, tau_s, tau_t) / dp` at fixed `du`: `[1, 0, 0]` in every state (the
    /// springs carry effective stress; the pressure acts on the faces).
    pub d_dp: [f64; 3],
    /// `Some(mode)` if the joint was intact on entry and failed in this evaluation; the
    /// returned state and tractions are then those of the broken joint.
    pub failed_now: Option<FailureMode>,
}

impl Response {
    /// The Cauchy traction `sigma . n = (-sigma_n, tau_s, tau_t)` in the joint frame, Pa,
    /// tension-positive: the force per unit area that `blocks[1]` exerts on `blocks[0]`
    /// (total: includes the fluid pressure).
    pub fn traction_vector(&self) -> [f64; 3] {
        [-self.sigma_n, self.tau[0], self.tau[1]]
    }

    /// The stiffness `K = d(sigma . n) / d[u]` in the joint frame, Pa/m: [`Self::tangent`]
    /// with its first row negated (`diag(kn, ks, ks)` for an elastic joint).
    pub fn stiffness(&self) -> [[f64; 3]; 3] {
        let mut k = self.tangent;
        for v in k[0].iter_mut() {
            *v = -*v;
        }
        k
    }
}
