//! Seeded measurement noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rsp_runtime::Vec3;
use rsp_runtime::control::Measurement;

use crate::MeasurementModel;

/// Uniform noise on `x` and `xdot`, each component within `±amplitude` [rad, rad/s],
/// from a seeded generator, so that a run is reproducible bit for bit; optionally the
/// measured pose quantised, as an encoder's count quantises it.
#[derive(Debug, Clone)]
pub struct Noise {
    x: Vec3,
    xdot: Vec3,
    /// The pose's quantum [rad]; zero for none.
    quantum: f64,
    rng: ChaCha8Rng,
}

impl Noise {
    /// Noise of the given amplitudes from `seed`.
    pub fn new(x: Vec3, xdot: Vec3, seed: u64) -> Self {
        Self {
            x,
            xdot,
            quantum: 0.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The same noise with every measured pose component rounded to the nearest multiple
    /// of `quantum` [rad] (an encoder's resolution, in task space); zero or a non-finite
    /// or negative quantum leaves the pose unquantised.
    #[must_use]
    pub fn quantised(self, quantum: f64) -> Self {
        let quantum = if quantum > 0.0 && quantum.is_finite() {
            quantum
        } else {
            0.0
        };
        Self { quantum, ..self }
    }

    /// No noise.
    pub fn none() -> Self {
        Self::new(Vec3::zeros(), Vec3::zeros(), 0)
    }

    /// Uniform in `[−a, a]` per component. An amplitude whose range does not fit in a
    /// float draws nothing instead of panicking; scenario validation bounds the amplitudes
    /// far below that.
    fn draw(&mut self, amplitude: &Vec3) -> Vec3 {
        amplitude.map(|a| {
            if a > 0.0 && (2.0 * a).is_finite() {
                self.rng.random_range(-a..=a)
            } else {
                0.0
            }
        })
    }

    /// `(x + n_x, xdot + n_xdot)`, the pose then quantised.
    pub fn measure(&mut self, x: &Vec3, xdot: &Vec3) -> (Vec3, Vec3) {
        let (ax, av) = (self.x, self.xdot);
        let noisy = x + self.draw(&ax);
        let q = self.quantum;
        let pose = if q > 0.0 {
            noisy.map(|v| (v / q).round() * q)
        } else {
            noisy
        };
        (pose, xdot + self.draw(&av))
    }
}

/// What a run's controller measures of the true state, tick by tick: seeded noise on the
/// true state, and with [`MeasurementModel::PoseOnly`] the rate as the backward difference
/// of the measured poses over the control period (zero at the first tick). A loop run
/// outside [`crate::Run`] (a co-simulation, a loop written in Python) measures with it as
/// the run does, draw for draw.
#[derive(Debug, Clone)]
pub struct Sensor {
    noise: Noise,
    measurement: MeasurementModel,
    period: f64,
    previous: Option<Vec3>,
}

impl Sensor {
    /// The sensor of `noise` and `measurement` at the control period `period` [s].
    pub fn new(noise: Noise, measurement: MeasurementModel, period: f64) -> Self {
        Self {
            noise,
            measurement,
            period,
            previous: None,
        }
    }

    /// The measurement at time `t` [s] of the true pose `x` [rad] and rate `xdot`
    /// [rad/s]; call once per tick, in order (the noise is a seeded sequence).
    pub fn measure(&mut self, t: f64, x: &Vec3, xdot: &Vec3) -> Measurement {
        let (mx, mxdot) = self.noise.measure(x, xdot);
        let rate = match self.measurement {
            MeasurementModel::PoseAndRate => mxdot,
            MeasurementModel::PoseOnly => self
                .previous
                .map_or_else(Vec3::zeros, |p| (mx - p) / self.period),
        };
        self.previous = Some(mx);
        Measurement {
            t,
            x: mx,
            xdot: rate,
        }
    }
}
