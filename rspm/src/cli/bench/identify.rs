//! The cost of `rspm identify`'s work on 10 s of 1 kHz data: filtering, the base
//! regressor at every sample, weighted least squares and the consistent set, on a log of
//! the default robot with its inertias ×1.2 and joint friction, made by the numeric
//! reference's inverse dynamics (untimed).

use std::io::Write;
use std::time::Instant;

use rsp_identify::log::RobotLog;
use rsp_identify::{Options, TorqueTiming, identify};
use rsp_model::NumericModel;
use rsp_model::model_file::{self, Perturbation};
use rsp_model::params::JointFriction;
use rsp_runtime::{Model, Vec3};
use serde_json::json;

/// Samples of the timed log: 10 s at 1 kHz.
const SAMPLES: usize = 10_000;

/// The timings [ms] of identifying the log, one per repeat.
pub struct IdentifyTimes {
    ms: Vec<f64>,
}

/// A motion of three sines per axis: (x, xdot, xddot) at `t`.
fn motion(t: f64) -> (Vec3, Vec3, Vec3) {
    const TERMS: [(usize, f64, f64, f64); 9] = [
        (0, 0.08, 0.31, 0.2),
        (0, 0.05, 0.87, 1.1),
        (0, 0.04, 1.43, 2.9),
        (1, 0.09, 0.23, 0.7),
        (1, 0.06, 0.71, 2.2),
        (1, 0.04, 1.19, 4.1),
        (2, 0.06, 0.41, 1.6),
        (2, 0.05, 0.97, 3.3),
        (2, 0.03, 1.53, 5.0),
    ];
    let (mut x, mut v, mut a) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
    for (axis, amp, f, phase) in TERMS {
        let w = 2.0 * std::f64::consts::PI * f;
        let (s, c) = (w * t + phase).sin_cos();
        x[axis] += amp * s;
        v[axis] += amp * w * c;
        a[axis] -= amp * w * w * s;
    }
    (x, v, a)
}

pub fn times(repeats: usize) -> anyhow::Result<IdentifyTimes> {
    let nominal = model_file::load_default()?;
    let mut truth = model_file::parse(model_file::DEFAULT_TEXT, model_file::DEFAULT_ORIGIN)?
        .perturbed(&Perturbation::scaled(1.2, 1.0))
        .map_err(|p| anyhow::anyhow!("{}: {}", p.field, p.reason))?
        .resolve()
        .map_err(|p| anyhow::anyhow!("{p:?}"))?;
    truth.friction = JointFriction {
        viscous: Vec3::new(0.03, 0.025, 0.035),
        coulomb: Vec3::new(0.05, 0.06, 0.04),
        ..JointFriction::NONE
    };
    let model = NumericModel::new(truth.clone());
    let mut log = RobotLog {
        t: Vec::with_capacity(SAMPLES),
        x: Vec::with_capacity(SAMPLES),
        xdot: Some(Vec::with_capacity(SAMPLES)),
        coordinates: rsp_identify::log::Coordinates::Task,
        tau: Vec::with_capacity(SAMPLES),
        file: "the bench's log".into(),
        sha256: String::new(),
    };
    for k in 0..SAMPLES {
        let t = k as f64 * 1e-3;
        let (x, v, a) = motion(t);
        let terms = model.terms(&x, &v)?;
        log.t.push(t);
        log.x.push(x);
        log.xdot.get_or_insert_with(Vec::new).push(v);
        log.tau.push(
            terms.h * a + terms.c_xdot + terms.g + truth.friction.torque(&(terms.j_sigma * v)),
        );
    }
    let options = Options {
        torques: TorqueTiming::Sampled,
        ..Options::default()
    };
    let mut ms = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let started = Instant::now();
        identify(&log, &nominal, &options)?;
        ms.push(started.elapsed().as_secs_f64() * 1e3);
    }
    Ok(IdentifyTimes { ms })
}

impl IdentifyTimes {
    fn min(&self) -> f64 {
        self.ms.iter().copied().fold(f64::INFINITY, f64::min)
    }

    pub fn json(&self) -> serde_json::Value {
        json!({ "samples": SAMPLES, "min_ms": self.min(), "runs": self.ms.len() })
    }

    pub fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "\nIdentifying 10 s of 1 kHz data (filtering, the base regressor at every sample, \
             weighted least squares, the consistent set): {:.0} ms (min of {})",
            self.min(),
            self.ms.len()
        )
    }
}
