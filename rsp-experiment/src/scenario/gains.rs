//! Every controller's gains: Table III's values, the project's choices where it is silent
//! (`docs/controllers.md` shows the measurements that chose them), and a scenario's
//! overrides.

use rsp_runtime::control::{
    AdaptiveSwitching, PdGains, SmcGains, SmcTdeGains, StbcGains, StbcIntegralGains, mbar_at_home,
};
use rsp_runtime::{Mat3, ModelError, Vec3};

use super::bounds;
use super::schema::GainsSpec;
use rsp_model::NumericModel;
use rsp_model::params::ModelParams;
use rsp_model::problems::Problems;

/// The project's choice of `B` for the paper's STBC [1/s].
pub const STBC_B: f64 = 20.0;
/// The project's choice of `Upsilon` for the paper's STBC [1/s²] (`P = Upsilon (2B)⁻¹ = 1/s`).
pub const STBC_UPSILON: f64 = 40.0;
/// The project's choice of the STBC's boundary layer `epsilon` [rad/s², the unit of `h`]:
/// the thinnest that does not chatter (`docs/controllers.md`).
pub const STBC_EPSILON: f64 = 0.2;
/// The project's choice of SMC's boundary layer `Phi` [rad/s]: the thinnest that does not
/// chatter.
pub const SMC_PHI: f64 = 0.1;
/// The project's choice of SMC + TDE's boundary layer `Phi` [rad/s]: it has no measurable
/// effect with x and xdot measured; with only x measured it is the layer that stayed calm
/// over every `Mbar` measured (`docs/controllers.md`).
pub const TDE_PHI: f64 = 1.0;
/// The project's choice of `Mbar = c·Ĥ(home)` for SMC + TDE: the `c` with the widest
/// margin of TDE's stability condition over the workspace for the nominal model and both
/// uncertainty bounds (`rsp-experiment/tests/it/tde_stability.rs`).
pub const TDE_MBAR_SCALE: f64 = 0.08;
/// SMC + TDE's adaptive switching gain: growth rate `Kbar` [1/s²].
pub const TDE_SWITCHING_RATE: f64 = 100.0;
/// SMC + TDE's adaptive switching gain: the vicinity of the sliding manifold [rad/s].
pub const TDE_SWITCHING_VICINITY: f64 = 0.01;
/// SMC + TDE's adaptive switching gain: its floor and initial value [rad/s²].
pub const TDE_SWITCHING_FLOOR: f64 = 0.1;

/// Every controller's gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// The paper's STBC (also inside `stbc-elementwise`, `stbc+lpm`, `stbc+rlpm`).
    pub stbc: StbcGains,
    /// The integral-action STBC.
    pub stbc_integral: StbcIntegralGains,
    /// CTC (also inside `ctc+rlpm`).
    pub ctc: PdGains,
    /// SMC.
    pub smc: SmcGains,
    /// SMC + TDE; its `mbar` is `mbar_scale · Ĥ(home)` of the scenario's controller model.
    pub smc_tde: SmcTdeGains,
    /// `c` in `Mbar = c·Ĥ(home)`.
    pub mbar_scale: f64,
}

impl Gains {
    /// Table III's gains with the project's choices, for control period `period` [s];
    /// `mbar` is zero until [`Gains::with_model`] sets it from a controller model.
    pub fn defaults(period: f64) -> Self {
        let v = Vec3::repeat;
        Self {
            stbc: StbcGains {
                pd: PdGains::uniform(220.0, 220.0),
                ga: v(300.0),
                b: v(STBC_B),
                upsilon: v(STBC_UPSILON),
                epsilon: STBC_EPSILON,
                period,
            },
            stbc_integral: StbcIntegralGains {
                pd: PdGains::uniform(220.0, 220.0),
                ga: v(300.0),
                b: v(20.0),
                upsilon: v(40.0),
                leakage: 1e-4,
                period,
            },
            ctc: PdGains::uniform(225.0, 225.0),
            smc: SmcGains {
                pd: PdGains::uniform(220.0, 220.0),
                a: v(1.0),
                gamma: v(60.0),
                boundary_layer: v(SMC_PHI),
            },
            smc_tde: SmcTdeGains {
                pd: PdGains::uniform(175.0, 175.0),
                a: v(1.0),
                mbar: Mat3::zeros(),
                switching: AdaptiveSwitching::uniform(
                    TDE_SWITCHING_FLOOR,
                    TDE_SWITCHING_RATE,
                    TDE_SWITCHING_VICINITY,
                    TDE_SWITCHING_FLOOR,
                ),
                boundary_layer: v(TDE_PHI),
                period,
            },
            mbar_scale: TDE_MBAR_SCALE,
        }
    }

    /// The gains with TDE's `Mbar = mbar_scale · Ĥ(home)` of `controller_model`.
    pub fn with_model(mut self, controller_model: &ModelParams) -> Result<Self, ModelError> {
        let model = NumericModel::new(controller_model.clone());
        self.smc_tde.mbar = mbar_at_home(&model, self.mbar_scale)?;
        Ok(self)
    }
}

/// SMC's boundary layer in schema 1, whose files keep their meaning [rad/s].
pub const SCHEMA_1_SMC_PHI: f64 = 1.0;

/// Applies a scenario's overrides to the defaults of its schema version, recording every
/// bad value.
pub(super) fn resolve(p: &mut Problems, spec: &GainsSpec, period: f64, schema: u32) -> Gains {
    let mut g = Gains::defaults(period);
    if schema == 1 {
        g.smc.boundary_layer = Vec3::repeat(SCHEMA_1_SMC_PHI);
    }
    let mut o = Overrides(p);
    if let Some(s) = &spec.stbc {
        let t = &mut g.stbc;
        o.pd("gains.stbc", s.kp, s.kd, &mut t.pd);
        o.uniform("gains.stbc.ga", s.ga, &mut t.ga, false);
        o.uniform("gains.stbc.b", s.b, &mut t.b, false);
        o.uniform("gains.stbc.upsilon", s.upsilon, &mut t.upsilon, false);
        o.scalar("gains.stbc.epsilon", s.epsilon, &mut t.epsilon, false);
    }
    if let Some(s) = &spec.stbc_integral {
        let t = &mut g.stbc_integral;
        o.pd("gains.stbc-integral", s.kp, s.kd, &mut t.pd);
        o.uniform("gains.stbc-integral.ga", s.ga, &mut t.ga, false);
        o.uniform("gains.stbc-integral.b", s.b, &mut t.b, false);
        o.uniform(
            "gains.stbc-integral.upsilon",
            s.upsilon,
            &mut t.upsilon,
            false,
        );
        o.scalar(
            "gains.stbc-integral.leakage",
            s.leakage,
            &mut t.leakage,
            true,
        );
    }
    if let Some(s) = &spec.ctc {
        o.pd("gains.ctc", s.kp, s.kd, &mut g.ctc);
    }
    if let Some(s) = &spec.smc {
        let t = &mut g.smc;
        o.pd("gains.smc", s.kp, s.kd, &mut t.pd);
        o.uniform("gains.smc.a", s.a, &mut t.a, false);
        o.uniform("gains.smc.gamma", s.gamma, &mut t.gamma, true);
        o.uniform(
            "gains.smc.boundary_layer",
            s.boundary_layer,
            &mut t.boundary_layer,
            false,
        );
    }
    if let Some(s) = &spec.smc_tde {
        let t = &mut g.smc_tde;
        o.pd("gains.smc-tde", s.kp, s.kd, &mut t.pd);
        o.uniform("gains.smc-tde.a", s.a, &mut t.a, false);
        o.uniform(
            "gains.smc-tde.boundary_layer",
            s.boundary_layer,
            &mut t.boundary_layer,
            false,
        );
        let w = &mut t.switching;
        o.uniform(
            "gains.smc-tde.switching_rate",
            s.switching_rate,
            &mut w.rate,
            true,
        );
        o.uniform(
            "gains.smc-tde.switching_vicinity",
            s.switching_vicinity,
            &mut w.vicinity,
            false,
        );
        // A zero floor would hold the gain at zero forever (Plestan's law grows at the
        // floor's rate from the floor): it must be positive.
        o.uniform(
            "gains.smc-tde.switching_floor",
            s.switching_floor,
            &mut w.floor,
            false,
        );
        w.initial = w.floor;
        o.scalar(
            "gains.smc-tde.mbar_scale",
            s.mbar_scale,
            &mut g.mbar_scale,
            false,
        );
    }
    g
}

/// Writes overrides into gains, checking each value.
struct Overrides<'a>(&'a mut Problems);

impl Overrides<'_> {
    fn scalar(&mut self, field: &str, value: Option<f64>, slot: &mut f64, allow_zero: bool) {
        if let Some(v) = value {
            let range = if allow_zero {
                &bounds::NON_NEGATIVE_GAIN
            } else {
                &bounds::POSITIVE_GAIN
            };
            self.0.in_range(field, v, range);
            *slot = v;
        }
    }

    /// The same value on every axis.
    fn uniform(&mut self, field: &str, value: Option<f64>, slot: &mut Vec3, allow_zero: bool) {
        let mut x = slot.x;
        self.scalar(field, value, &mut x, allow_zero);
        *slot = Vec3::repeat(x);
    }

    fn pd(&mut self, table: &str, kp: Option<f64>, kd: Option<f64>, slot: &mut PdGains) {
        self.uniform(&format!("{table}.kp"), kp, &mut slot.kp, false);
        self.uniform(&format!("{table}.kd"), kd, &mut slot.kd, false);
    }
}
