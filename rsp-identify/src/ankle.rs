//! The patient's ankle from its resistance along a passive exercise: the linear predictive
//! model's offset and its stiffness in each direction (docs/model.md §7), fitted by least
//! squares, and the torque–angle loop's area (docs/identification.md, "The patient's
//! ankle").
//!
//! Angles enter in radians and the stiffnesses leave in N·m/deg, the clinician's unit.

use nalgebra::{Matrix3, Vector3};

/// The LPM `F_r = F_r0 + K_df·θ` (θ > 0, dorsiflexion) or `F_r0 + K_pf·θ` (θ < 0), fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpmFit {
    /// The resistance at θ = 0 [N·m].
    pub f_r0: f64,
    /// The dorsiflexion stiffness [N·m/deg].
    pub k_df: f64,
    /// The plantarflexion stiffness [N·m/deg].
    pub k_pf: f64,
    /// The residual's RMS [N·m]: what the two lines leave (the loop's width, above all).
    pub rms_residual: f64,
    /// The samples fitted.
    pub samples: usize,
}

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnkleError {
    /// A sample that is not a finite number.
    #[error(
        "sample {index}: the angle {theta} rad or the torque {torque} N·m is not a finite number"
    )]
    NotFinite {
        /// The sample's index.
        index: usize,
        /// Its angle [rad].
        theta: f64,
        /// Its torque [N·m].
        torque: f64,
    },
    /// The samples do not determine the three parameters (too few distinct angles on a
    /// side).
    #[error(
        "{samples} samples do not determine the offset and the two stiffnesses: the exercise \
         must move through distinct angles each way"
    )]
    Singular {
        /// The samples.
        samples: usize,
    },
    /// The exercise does not reach into both directions.
    #[error(
        "the exercise must move the ankle both ways: {dorsiflexed} of {samples} samples in \
         dorsiflexion and {plantarflexed} in plantarflexion, at least {MIN_EACH_WAY} each"
    )]
    OneSided {
        /// The samples.
        samples: usize,
        /// Those with θ > 0.
        dorsiflexed: usize,
        /// Those with θ < 0.
        plantarflexed: usize,
    },
}

/// The fewest samples a fit needs on each side of θ = 0.
pub const MIN_EACH_WAY: usize = 10;

/// The LPM of the samples `(θ [rad], F_r [N·m])` by least squares.
///
/// # Errors
/// A non-finite sample, or fewer than [`MIN_EACH_WAY`] samples on either side of 0.
pub fn fit_lpm(samples: &[(f64, f64)]) -> Result<LpmFit, AnkleError> {
    if let Some((index, &(theta, torque))) = samples
        .iter()
        .enumerate()
        .find(|(_, (t, f))| !(t.is_finite() && f.is_finite()))
    {
        return Err(AnkleError::NotFinite {
            index,
            theta,
            torque,
        });
    }
    let dorsiflexed = samples.iter().filter(|(t, _)| *t > 0.0).count();
    let plantarflexed = samples.iter().filter(|(t, _)| *t < 0.0).count();
    if dorsiflexed < MIN_EACH_WAY || plantarflexed < MIN_EACH_WAY {
        return Err(AnkleError::OneSided {
            samples: samples.len(),
            dorsiflexed,
            plantarflexed,
        });
    }
    // Columns 1, θ⁺, θ⁻ with θ in degrees; the normal equations are well conditioned (three
    // columns, both sides reached).
    let row = |theta: f64| {
        let d = theta.to_degrees();
        Vector3::new(1.0, d.max(0.0), d.min(0.0))
    };
    let (mut ata, mut atb) = (Matrix3::zeros(), Vector3::zeros());
    for &(theta, torque) in samples {
        let a = row(theta);
        ata += a * a.transpose();
        atb += a * torque;
    }
    // Determined when the normal matrix is well away from singular.
    let eigenvalues = ata.symmetric_eigenvalues();
    let singular = AnkleError::Singular {
        samples: samples.len(),
    };
    if eigenvalues.min().partial_cmp(&(1e-12 * eigenvalues.max()))
        != Some(std::cmp::Ordering::Greater)
    {
        return Err(singular);
    }
    let p = ata.cholesky().map(|c| c.solve(&atb)).ok_or(singular)?;
    let sum: f64 = samples
        .iter()
        .map(|&(theta, torque)| (torque - row(theta).dot(&p)).powi(2))
        .sum();
    Ok(LpmFit {
        f_r0: p.x,
        k_df: p.y,
        k_pf: p.z,
        rms_residual: (sum / samples.len() as f64).sqrt(),
        samples: samples.len(),
    })
}

/// The area the samples `(θ [rad], F_r [N·m])` enclose, in order, as a closed loop [J]:
/// the work the ankle dissipates over one cycle of the exercise (positive for a loop the
/// motion runs clockwise in the torque–angle plane, as a resistance's hysteresis does).
pub fn loop_area(samples: &[(f64, f64)]) -> f64 {
    // The trapezoid rule of ∮ F dθ, closed back to the first sample.
    let closed = samples.iter().zip(samples.iter().cycle().skip(1));
    closed
        .map(|(&(t0, f0), &(t1, f1))| 0.5 * (f0 + f1) * (t1 - t0))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_lines_are_found_exactly() {
        let lpm = rsp_runtime::resistance::Lpm {
            f_r0: 1.8,
            k_df: 0.04f64.to_degrees(),
            k_pf: 0.36f64.to_degrees(),
        };
        let samples: Vec<(f64, f64)> = (-250..=250)
            .map(|k| {
                let theta = (0.1 * f64::from(k)).to_radians();
                (theta, lpm.torque(theta))
            })
            .collect();
        let fit = fit_lpm(&samples).unwrap();
        assert!((fit.f_r0 - 1.8).abs() < 1e-12, "{fit:?}");
        assert!((fit.k_df - 0.04).abs() < 1e-12 && (fit.k_pf - 0.36).abs() < 1e-12);
        assert!(fit.rms_residual < 1e-12);
    }

    #[test]
    fn a_circle_run_clockwise_encloses_its_area() {
        // θ = r cos(s), F = −r sin(s): clockwise in the (θ, F) plane, area π r².
        let r = 0.5;
        let samples: Vec<(f64, f64)> = (0..10_000)
            .map(|k| {
                let s = std::f64::consts::TAU * f64::from(k) / 10_000.0;
                (r * s.cos(), -r * s.sin())
            })
            .collect();
        let area = loop_area(&samples);
        assert!((area - std::f64::consts::PI * r * r).abs() < 1e-6, "{area}");
    }

    #[test]
    fn an_exercise_one_way_or_a_nan_is_refused() {
        let one_way: Vec<(f64, f64)> = (1..100).map(|k| (f64::from(k) * 1e-3, 1.0)).collect();
        assert!(matches!(
            fit_lpm(&one_way),
            Err(AnkleError::OneSided {
                plantarflexed: 0,
                ..
            })
        ));
        let nan = [(0.1, f64::NAN)];
        assert!(matches!(
            fit_lpm(&nan),
            Err(AnkleError::NotFinite { index: 0, .. })
        ));
    }
}
