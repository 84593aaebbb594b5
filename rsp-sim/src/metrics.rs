//! The figures of a run (docs/model.md §9), accumulated from its samples. They are the report's
//! edge: errors in degrees, as the paper's tables state them (fields named `_deg`).

use rsp_runtime::Vec3;

use crate::simulation::Sample;

/// The figures reported per run (docs/model.md §9), and the torque roughness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Ticks the figures cover.
    pub ticks: usize,
    /// Max over the run of `|e_x|` (the norm of the error vector) [deg].
    pub max_err_deg: f64,
    /// When `|e_x|` reached its max [s].
    pub max_err_at_s: f64,
    /// Mean over the run of `|e_x|` [deg].
    pub mean_err_deg: f64,
    /// Max over the run and the joints of `|tau_i|` [N·m].
    pub peak_tau_nm: f64,
    /// Torque roughness [N·m]: the RMS over the run of the tick-to-tick change of the
    /// torque vector, `sqrt(mean_k |tau(k) − tau(k−1)|²)` (zero for a one-tick run). A
    /// smooth command changes little per tick; chattering and noise carried into the
    /// torque raise it.
    pub roughness_nm: f64,
}

/// [`Metrics`] accumulated one sample at a time, in constant memory.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MetricsAccumulator {
    ticks: usize,
    max_err: f64,
    max_err_at: f64,
    sum_err: f64,
    peak_tau: f64,
    sum_change_sq: f64,
    previous_tau: Option<Vec3>,
}

impl MetricsAccumulator {
    /// Adds one tick's sample.
    pub fn add(&mut self, s: &Sample) {
        let e = s.e.norm().to_degrees();
        self.ticks += 1;
        if e > self.max_err || self.ticks == 1 {
            self.max_err = e;
            self.max_err_at = s.t;
        }
        self.sum_err += e;
        self.peak_tau = self.peak_tau.max(s.tau.amax());
        if let Some(previous) = self.previous_tau {
            self.sum_change_sq += (s.tau - previous).norm_squared();
        }
        self.previous_tau = Some(s.tau);
    }

    /// The metrics so far; `None` before the first sample (an empty run has no figures).
    pub fn metrics(&self) -> Option<Metrics> {
        (self.ticks > 0).then(|| Metrics {
            ticks: self.ticks,
            max_err_deg: self.max_err,
            max_err_at_s: self.max_err_at,
            mean_err_deg: self.sum_err / self.ticks as f64,
            peak_tau_nm: self.peak_tau,
            roughness_nm: if self.ticks > 1 {
                (self.sum_change_sq / (self.ticks - 1) as f64).sqrt()
            } else {
                0.0
            },
        })
    }
}

impl Metrics {
    /// The metrics of a record; `None` for an empty one.
    pub fn of(samples: &[Sample]) -> Option<Self> {
        let mut m = MetricsAccumulator::default();
        samples.iter().for_each(|s| m.add(s));
        m.metrics()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, e_deg: f64, tau: Vec3) -> Sample {
        Sample {
            t,
            e: Vec3::new(e_deg.to_radians(), 0.0, 0.0),
            tau,
            ..Sample::default()
        }
    }

    #[test]
    fn metrics_are_hand_computable() {
        // |e| = 1°, 3°, 2°; tau changes by (3, 4, 0) then (0, 0, 1) N·m: |Δτ|² = 25 and 1,
        // so the roughness is sqrt((25 + 1) / 2) = sqrt(13).
        let samples = [
            sample(0.0, 1.0, Vec3::new(0.0, 0.0, 0.0)),
            sample(1e-3, 3.0, Vec3::new(3.0, 4.0, 0.0)),
            sample(2e-3, 2.0, Vec3::new(3.0, 4.0, -1.0)),
        ];
        let m = Metrics::of(&samples).unwrap_or_else(|| panic!("no metrics"));
        assert_eq!(m.ticks, 3);
        assert!((m.max_err_deg - 3.0).abs() < 1e-12);
        assert_eq!(m.max_err_at_s, 1e-3);
        assert!((m.mean_err_deg - 2.0).abs() < 1e-12);
        assert_eq!(m.peak_tau_nm, 4.0);
        assert!((m.roughness_nm - 13f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn an_empty_record_has_no_metrics_and_one_tick_no_roughness() {
        assert_eq!(Metrics::of(&[]), None);
        let one = Metrics::of(&[sample(0.0, 1.0, Vec3::repeat(2.0))]);
        assert_eq!(one.map(|m| m.roughness_nm), Some(0.0));
    }

    #[test]
    fn a_constant_torque_has_no_roughness_and_an_alternating_one_twice_its_amplitude() {
        let constant: Vec<Sample> = (0..100)
            .map(|k| sample(k as f64 * 1e-3, 0.0, Vec3::repeat(0.7)))
            .collect();
        assert_eq!(Metrics::of(&constant).map(|m| m.roughness_nm), Some(0.0));
        // ±a on one joint: every change is 2a.
        let a = 0.25;
        let alternating: Vec<Sample> = (0..101)
            .map(|k| {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                sample(k as f64 * 1e-3, 0.0, Vec3::new(sign * a, 0.0, 0.0))
            })
            .collect();
        let r = Metrics::of(&alternating).map_or(f64::NAN, |m| m.roughness_nm);
        assert!((r - 2.0 * a).abs() < 1e-12, "{r}");
    }
}
