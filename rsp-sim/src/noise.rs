//! Seeded measurement noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use rsp_runtime::Vec3;

/// Uniform noise on `x` and `xdot`, each component within `±amplitude` [rad, rad/s],
/// from a seeded generator, so that a run is reproducible bit for bit.
#[derive(Debug, Clone)]
pub struct Noise {
    x: Vec3,
    xdot: Vec3,
    rng: ChaCha8Rng,
}

impl Noise {
    /// Noise of the given amplitudes from `seed`.
    pub fn new(x: Vec3, xdot: Vec3, seed: u64) -> Self {
        Self {
            x,
            xdot,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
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

    /// `(x + n_x, xdot + n_xdot)`.
    pub fn measure(&mut self, x: &Vec3, xdot: &Vec3) -> (Vec3, Vec3) {
        let (ax, av) = (self.x, self.xdot);
        (x + self.draw(&ax), xdot + self.draw(&av))
    }
}
