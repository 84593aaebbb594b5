//! Every controller's gains as plain structs: Table III's defaults from
//! `rspm_gains_default`, edited by the caller, checked by `rspm_controller_new` against the
//! same ranges a scenario file's `[gains]` must lie in.

use rsp_experiment::scenario::Gains;
use rsp_experiment::scenario::bounds::{NON_NEGATIVE_GAIN, POSITIVE_GAIN};
use rsp_model::problems::{Problems, Range};
use rsp_runtime::Vec3;
use rsp_runtime::control::{
    AdaptiveSwitching, PdGains, SmcGains, SmcTdeGains, StbcGains, StbcIntegralGains,
};

use crate::error::Failure;
use crate::types::{RspmMat3, matrix, rows};

/// A PD outer loop's gains, per axis.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmPdGains {
    /// `Kp` [1/s²].
    pub kp: [f64; 3],
    /// `Kd` [1/s].
    pub kd: [f64; 3],
}

/// The paper's STBC (also inside `stbc-elementwise`, `stbc+lpm`, `stbc+rlpm`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmStbcGains {
    /// The outer loop.
    pub pd: RspmPdGains,
    /// `Ga`, the adaptation gain.
    pub ga: [f64; 3],
    /// `B` [1/s].
    pub b: [f64; 3],
    /// `Upsilon` [1/s²].
    pub upsilon: [f64; 3],
    /// The boundary layer `epsilon` [rad/s²].
    pub epsilon: f64,
}

/// The integral-action STBC.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmStbcIntegralGains {
    /// The outer loop.
    pub pd: RspmPdGains,
    /// `Ga`, the adaptation gain.
    pub ga: [f64; 3],
    /// `B` [1/s].
    pub b: [f64; 3],
    /// `Upsilon` [1/s²].
    pub upsilon: [f64; 3],
    /// The adaptation's leakage [1/s].
    pub leakage: f64,
}

/// Sliding-mode control.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmSmcGains {
    /// The outer loop.
    pub pd: RspmPdGains,
    /// `a`, the sliding surface's slope [1/s].
    pub a: [f64; 3],
    /// `gamma`, the switching gain [rad/s²].
    pub gamma: [f64; 3],
    /// The boundary layer `Phi` [rad/s].
    pub boundary_layer: [f64; 3],
}

/// Sliding-mode control with time-delay estimation.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmSmcTdeGains {
    /// The outer loop.
    pub pd: RspmPdGains,
    /// `a`, the sliding surface's slope [1/s].
    pub a: [f64; 3],
    /// `Mbar` [N·m·s²/rad], row-major.
    pub mbar: RspmMat3,
    /// The adaptive switching gain's `K_hat(0)` [rad/s²].
    pub switching_initial: [f64; 3],
    /// Its growth rate `Kbar` [1/s²].
    pub switching_rate: [f64; 3],
    /// The vicinity of the sliding manifold [rad/s].
    pub switching_vicinity: [f64; 3],
    /// Its floor [rad/s²].
    pub switching_floor: [f64; 3],
    /// The boundary layer `Phi` [rad/s].
    pub boundary_layer: [f64; 3],
}

/// Every controller's gains at one control period.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmGains {
    /// The control period [s].
    pub period: f64,
    /// `stbc`, `stbc-elementwise`, `stbc+lpm`, `stbc+rlpm`.
    pub stbc: RspmStbcGains,
    /// `stbc-integral`.
    pub stbc_integral: RspmStbcIntegralGains,
    /// `ctc`, `ctc+rlpm`.
    pub ctc: RspmPdGains,
    /// `smc`.
    pub smc: RspmSmcGains,
    /// `smc-tde`.
    pub smc_tde: RspmSmcTdeGains,
}

fn pd_c(g: &PdGains) -> RspmPdGains {
    RspmPdGains {
        kp: g.kp.into(),
        kd: g.kd.into(),
    }
}

impl From<&Gains> for RspmGains {
    fn from(g: &Gains) -> Self {
        let (s, i, m, t) = (&g.stbc, &g.stbc_integral, &g.smc, &g.smc_tde);
        Self {
            period: s.period,
            stbc: RspmStbcGains {
                pd: pd_c(&s.pd),
                ga: s.ga.into(),
                b: s.b.into(),
                upsilon: s.upsilon.into(),
                epsilon: s.epsilon,
            },
            stbc_integral: RspmStbcIntegralGains {
                pd: pd_c(&i.pd),
                ga: i.ga.into(),
                b: i.b.into(),
                upsilon: i.upsilon.into(),
                leakage: i.leakage,
            },
            ctc: pd_c(&g.ctc),
            smc: RspmSmcGains {
                pd: pd_c(&m.pd),
                a: m.a.into(),
                gamma: m.gamma.into(),
                boundary_layer: m.boundary_layer.into(),
            },
            smc_tde: RspmSmcTdeGains {
                pd: pd_c(&t.pd),
                a: t.a.into(),
                mbar: rows(&t.mbar),
                switching_initial: t.switching.initial.into(),
                switching_rate: t.switching.rate.into(),
                switching_vicinity: t.switching.vicinity.into(),
                switching_floor: t.switching.floor.into(),
                boundary_layer: t.boundary_layer.into(),
            },
        }
    }
}

/// Checks each component of the C gains as a scenario's `[gains]` are checked.
struct Check(Problems);

impl Check {
    fn axes(&mut self, field: &str, v: &[f64; 3], range: &Range) -> Vec3 {
        for (i, c) in v.iter().enumerate() {
            self.0.in_range(&format!("{field}[{i}]"), *c, range);
        }
        Vec3::from(*v)
    }

    fn positive(&mut self, field: &str, v: &[f64; 3]) -> Vec3 {
        self.axes(field, v, &POSITIVE_GAIN)
    }

    fn non_negative(&mut self, field: &str, v: &[f64; 3]) -> Vec3 {
        self.axes(field, v, &NON_NEGATIVE_GAIN)
    }

    fn scalar(&mut self, field: &str, v: f64, range: &Range) -> f64 {
        self.0.in_range(field, v, range);
        v
    }

    fn pd(&mut self, table: &str, g: &RspmPdGains) -> PdGains {
        PdGains {
            kp: self.positive(&format!("{table}.pd.kp"), &g.kp),
            kd: self.positive(&format!("{table}.pd.kd"), &g.kd),
        }
    }
}

impl RspmGains {
    /// The runtime's gains (`Mbar` as given; `mbar_scale` the default, which only
    /// `Gains::with_model` reads), or every value out of its range, named by its field in
    /// the struct.
    pub fn resolve(&self) -> Result<Gains, Failure> {
        let mut c = Check(Problems::default());
        let period = self.period;
        c.0.positive("period", period);
        let s = &self.stbc;
        let stbc = StbcGains {
            pd: c.pd("stbc", &s.pd),
            ga: c.positive("stbc.ga", &s.ga),
            b: c.positive("stbc.b", &s.b),
            upsilon: c.positive("stbc.upsilon", &s.upsilon),
            epsilon: c.scalar("stbc.epsilon", s.epsilon, &POSITIVE_GAIN),
            period,
        };
        let i = &self.stbc_integral;
        let stbc_integral = StbcIntegralGains {
            pd: c.pd("stbc_integral", &i.pd),
            ga: c.positive("stbc_integral.ga", &i.ga),
            b: c.positive("stbc_integral.b", &i.b),
            upsilon: c.positive("stbc_integral.upsilon", &i.upsilon),
            leakage: c.scalar("stbc_integral.leakage", i.leakage, &NON_NEGATIVE_GAIN),
            period,
        };
        let ctc = c.pd("ctc", &self.ctc);
        let m = &self.smc;
        let smc = SmcGains {
            pd: c.pd("smc", &m.pd),
            a: c.positive("smc.a", &m.a),
            gamma: c.non_negative("smc.gamma", &m.gamma),
            boundary_layer: c.positive("smc.boundary_layer", &m.boundary_layer),
        };
        let t = &self.smc_tde;
        for (r, row) in t.mbar.iter().enumerate() {
            c.0.finite_vec(&format!("smc_tde.mbar[{r}]"), row);
        }
        let smc_tde = SmcTdeGains {
            pd: c.pd("smc_tde", &t.pd),
            a: c.positive("smc_tde.a", &t.a),
            mbar: matrix(&t.mbar),
            switching: AdaptiveSwitching {
                initial: c.positive("smc_tde.switching_initial", &t.switching_initial),
                rate: c.non_negative("smc_tde.switching_rate", &t.switching_rate),
                vicinity: c.positive("smc_tde.switching_vicinity", &t.switching_vicinity),
                floor: c.positive("smc_tde.switching_floor", &t.switching_floor),
            },
            boundary_layer: c.positive("smc_tde.boundary_layer", &t.boundary_layer),
            period,
        };
        c.0.into_result().map_err(|problems| {
            Failure::Invalid(format!(
                "invalid gains: {}",
                problems
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; ")
            ))
        })?;
        Ok(Gains {
            stbc,
            stbc_integral,
            ctc,
            smc,
            smc_tde,
            mbar_scale: Gains::defaults(period).mbar_scale,
        })
    }
}
