//! The plant's ankle: an asymmetric nonlinear spring, damping and a Bouc–Wen hysteresis.

/// The actual ankle's resistance about the sagittal axis,
///
/// `F_r = F_r0 + k_mean·θ + k_half·w·ln cosh(θ/w) + c·θdot + z`,
///
/// with `θ` the platform's theta in degrees (dorsiflexion positive), so that the spring's
/// slope is `k_df = k_mean + k_half` in dorsiflexion and `k_pf = k_mean − k_half` in
/// plantarflexion, blended smoothly over `w`. The Bouc–Wen state `z` [N·m] obeys
/// `dz/dt = A·θdot − β·|θdot|·z − γ·θdot·|z|` (exponent 1), bounded by `A/(β + γ)`: a
/// hysteresis loop in the torque–angle plane. Angles in degrees, torques in N·m, as
/// Table V states its stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ankle {
    /// Resistance at θ = 0 [N·m].
    pub f_r0: f64,
    /// Dorsiflexion stiffness [N·m/deg].
    pub k_df: f64,
    /// Plantarflexion stiffness [N·m/deg] (stiffer).
    pub k_pf: f64,
    /// Width of the blend between the two [deg].
    pub blend_deg: f64,
    /// Damping [N·m·s/deg].
    pub damping: f64,
    /// Bouc–Wen `A` [N·m/deg].
    pub hysteresis_a: f64,
    /// Bouc–Wen `β` [1/deg].
    pub hysteresis_beta: f64,
    /// Bouc–Wen `γ` [1/deg].
    pub hysteresis_gamma: f64,
}

impl Ankle {
    /// The resistance [N·m] at platform theta `theta` [rad], its rate `theta_dot` [rad/s]
    /// and hysteresis state `z` [N·m].
    pub fn torque(&self, theta: f64, theta_dot: f64, z: f64) -> f64 {
        let (t, td) = (theta.to_degrees(), theta_dot.to_degrees());
        let k_mean = 0.5 * (self.k_df + self.k_pf);
        let k_half = 0.5 * (self.k_df - self.k_pf);
        let w = self.blend_deg.max(f64::MIN_POSITIVE);
        // ln cosh(u) = |u| + ln(1 + e^{−2|u|}) − ln 2, without overflow.
        let u = (t / w).abs();
        let log_cosh = u + (-2.0 * u).exp().ln_1p() - std::f64::consts::LN_2;
        self.f_r0 + k_mean * t + k_half * w * log_cosh + self.damping * td + z
    }

    /// `dz/dt` [N·m/s] at rate `theta_dot` [rad/s] and state `z` [N·m].
    pub fn hysteresis_rate(&self, theta_dot: f64, z: f64) -> f64 {
        let td = theta_dot.to_degrees();
        self.hysteresis_a * td
            - self.hysteresis_beta * td.abs() * z
            - self.hysteresis_gamma * td * z.abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ankle() -> Ankle {
        Ankle {
            f_r0: 1.8,
            k_df: 0.04,
            k_pf: 0.36,
            blend_deg: 2.0,
            damping: 0.0,
            hysteresis_a: 0.1,
            hysteresis_beta: 0.125,
            hysteresis_gamma: 0.125,
        }
    }

    #[test]
    fn the_spring_is_stiffer_in_plantarflexion() {
        let a = ankle();
        let slope = |deg: f64| {
            (a.torque((deg + 0.1f64).to_radians(), 0.0, 0.0)
                - a.torque((deg - 0.1f64).to_radians(), 0.0, 0.0))
                / 0.2
        };
        assert!((slope(20.0) - 0.04).abs() < 1e-6);
        assert!((slope(-20.0) - 0.36).abs() < 1e-6);
        assert!((a.torque(0.0, 0.0, 0.0) - 1.8).abs() < 1e-12);
    }

    #[test]
    fn hysteresis_is_bounded_and_lags() {
        let a = ankle();
        // Integrate dz/dt over a steady positive rate: z tends to A/(β + γ) = 0.4.
        let (mut z, dt) = (0.0, 1e-3);
        for _ in 0..20_000 {
            z += a.hysteresis_rate(0.2, z) * dt;
        }
        assert!((z - 0.4).abs() < 1e-6, "{z}");
        assert!(a.hysteresis_rate(-0.2, z) < 0.0);
    }
}
