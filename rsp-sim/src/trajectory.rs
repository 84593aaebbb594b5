//! Desired trajectories: sums of sinusoids per axis behind a smooth start (docs/model.md §9).

use std::f64::consts::TAU;

use rsp_runtime::Vec3;
use rsp_runtime::control::Reference;

/// One term `amplitude · sin(2π · frequency · t + phase)` of an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    /// Amplitude [rad].
    pub amplitude: f64,
    /// Frequency [Hz].
    pub frequency: f64,
    /// Phase [rad].
    pub phase: f64,
}

/// `x_d,i(t) = s(t) · Σ_k sinusoid_k(t)`, with the smooth start
/// `s = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = min(t / ramp, 1)`: C², at rest at home at `t = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Duration of the smooth start [s].
    pub ramp: f64,
    /// The terms of `phi`, `theta`, `psi`.
    pub axes: [Vec<Sinusoid>; 3],
}

impl Trajectory {
    /// `(s, ds/dt, d²s/dt²)` at `t` [s].
    fn start(&self, t: f64) -> (f64, f64, f64) {
        if self.ramp <= 0.0 || t >= self.ramp {
            return (1.0, 0.0, 0.0);
        }
        let tau = t.max(0.0) / self.ramp;
        let (t2, t3) = (tau * tau, tau * tau * tau);
        (
            t3 * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * (1.0 - 2.0 * tau + t2) / self.ramp,
            60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (self.ramp * self.ramp),
        )
    }

    /// The reference at `t` [s], exact derivatives.
    pub fn at(&self, t: f64) -> Reference {
        let (s, sd, sdd) = self.start(t);
        let mut r = Reference::default();
        for ((terms, x), (xd, xdd)) in self
            .axes
            .iter()
            .zip(r.x.iter_mut())
            .zip(r.xdot.iter_mut().zip(r.xddot.iter_mut()))
        {
            let (mut f, mut fd, mut fdd) = (0.0, 0.0, 0.0);
            for k in terms {
                let w = TAU * k.frequency;
                let (sin, cos) = (w * t + k.phase).sin_cos();
                f += k.amplitude * sin;
                fd += k.amplitude * w * cos;
                fdd -= k.amplitude * w * w * sin;
            }
            *x = s * f;
            *xd = sd * f + s * fd;
            *xdd = sdd * f + 2.0 * sd * fd + s * fdd;
        }
        r
    }

    /// Peak of `|x_d,i|` and `|xdot_d,i|` per axis over `[0, duration]`, sampled at `dt`.
    pub fn peaks(&self, duration: f64, dt: f64) -> (Vec3, Vec3) {
        let steps = (duration / dt).ceil() as usize;
        (0..=steps).fold((Vec3::zeros(), Vec3::zeros()), |(px, pv), k| {
            let r = self.at(k as f64 * dt);
            (
                px.zip_map(&r.x, |p, v| p.max(v.abs())),
                pv.zip_map(&r.xdot, |p, v| p.max(v.abs())),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dfpf() -> Trajectory {
        let term = Sinusoid {
            amplitude: 25f64.to_radians(),
            frequency: 0.2,
            phase: 0.0,
        };
        Trajectory {
            ramp: 2.0,
            axes: [vec![], vec![term], vec![]],
        }
    }

    #[test]
    fn starts_at_rest_at_home() {
        let r = dfpf().at(0.0);
        assert_eq!(r.x, Vec3::zeros());
        assert_eq!(r.xdot, Vec3::zeros());
    }

    #[test]
    fn derivatives_match_central_differences() {
        let traj = dfpf();
        let h = 1e-5;
        for k in 0..100 {
            let t = 0.1 * k as f64 + 0.013;
            let (a, b, r) = (traj.at(t - h), traj.at(t + h), traj.at(t));
            assert!(((b.x - a.x) / (2.0 * h) - r.xdot).amax() < 1e-8);
            assert!(((b.xdot - a.xdot) / (2.0 * h) - r.xddot).amax() < 1e-7);
        }
    }

    #[test]
    fn the_ramp_is_c2() {
        let traj = dfpf();
        let (before, after) = (traj.at(2.0 - 1e-9), traj.at(2.0 + 1e-9));
        assert!((before.xddot - after.xddot).amax() < 1e-6);
    }
}
