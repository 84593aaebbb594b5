//! The zero-phase filter and the derivatives (docs/identification.md, "Filtering").
//!
//! A second-order Butterworth low-pass (the `biquad` crate's coefficients) run forward and
//! then backward over the signal: the magnitude response is the Butterworth's squared
//! (−6 dB at the cut-off, −80 dB a decade above it, flat below) and the phase is zero, so
//! the filtered pose, rates, accelerations and torques stay aligned in time. Each end is
//! extended by the signal's odd reflection about its end value (over [`Filter::padding`]
//! samples) and the filter starts at rest on the extension's first value, so that the
//! ends carry no start-up transient. Derivatives are central differences (one-sided at
//! the two ends), taken of the filtered signal.

use biquad::{Biquad, Coefficients, DirectForm2Transposed, Q_BUTTERWORTH_F64, ToHertz, Type};

/// A zero-phase low-pass filter at one sampling rate.
#[derive(Debug, Clone, Copy)]
pub struct Filter {
    coefficients: Coefficients<f64>,
    /// Samples of odd reflection added at each end.
    pub padding: usize,
}

impl Filter {
    /// The filter with cut-off `cutoff_hz` for samples every `step_s` seconds.
    ///
    /// # Errors
    /// A cut-off that is not positive and below the Nyquist frequency `1 / (2 step_s)`.
    pub fn new(cutoff_hz: f64, step_s: f64) -> Result<Self, String> {
        let rate = 1.0 / step_s;
        if !(cutoff_hz > 0.0 && cutoff_hz < 0.5 * rate) {
            return Err(format!(
                "the cut-off {cutoff_hz} Hz must lie in (0, {} Hz), below half the sampling rate",
                0.5 * rate
            ));
        }
        let coefficients = Coefficients::<f64>::from_params(
            Type::LowPass,
            rate.hz(),
            cutoff_hz.hz(),
            Q_BUTTERWORTH_F64,
        )
        .map_err(|e| format!("no Butterworth filter at {cutoff_hz} Hz: {e:?}"))?;
        // Three periods of the cut-off, as samples.
        let padding = (3.0 * rate / cutoff_hz).ceil() as usize;
        Ok(Self {
            coefficients,
            padding,
        })
    }

    /// `signal` filtered forward and backward.
    pub fn smooth(&self, signal: &[f64]) -> Vec<f64> {
        let (Some(&first), Some(&last)) = (signal.first(), signal.last()) else {
            return Vec::new();
        };
        let pad = self.padding.min(signal.len().saturating_sub(1));
        // Odd reflections: 2 x_0 − x_k before, 2 x_n − x_{n−k} after.
        let mut extended: Vec<f64> = Vec::with_capacity(signal.len() + 2 * pad);
        extended.extend(
            signal
                .iter()
                .skip(1)
                .take(pad)
                .rev()
                .map(|v| 2.0 * first - v),
        );
        extended.extend_from_slice(signal);
        extended.extend(
            signal
                .iter()
                .rev()
                .skip(1)
                .take(pad)
                .map(|v| 2.0 * last - v),
        );
        let forward = self.pass(extended.iter().copied());
        let mut backward = self.pass(forward.iter().rev().copied());
        backward.reverse();
        backward.into_iter().skip(pad).take(signal.len()).collect()
    }

    /// One pass of the biquad, its state settled on the first value (a step response
    /// that has already ended).
    fn pass(&self, values: impl Iterator<Item = f64>) -> Vec<f64> {
        let mut values = values.peekable();
        let mut filter = DirectForm2Transposed::<f64>::new(self.coefficients);
        if let Some(&start) = values.peek() {
            for _ in 0..self.padding.max(64) * 4 {
                filter.run(start);
            }
        }
        values.map(|v| filter.run(v)).collect()
    }
}

/// The derivative of `signal` sampled every `step` seconds: central differences inside,
/// one-sided at the ends.
pub fn derivative(signal: &[f64], step: f64) -> Vec<f64> {
    let n = signal.len();
    (0..n)
        .map(|k| {
            let (a, b, span) = match (k.checked_sub(1), (k + 1 < n).then_some(k + 1)) {
                (Some(i), Some(j)) => (i, j, 2.0),
                (None, Some(j)) => (k, j, 1.0),
                (Some(i), None) => (i, k, 1.0),
                (None, None) => (k, k, 1.0),
            };
            match (signal.get(a), signal.get(b)) {
                (Some(x0), Some(x1)) => (x1 - x0) / (span * step),
                _ => 0.0,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(f: f64, step: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| (2.0 * std::f64::consts::PI * f * k as f64 * step + 0.3).sin())
            .collect()
    }

    #[test]
    fn a_slow_sine_passes_unchanged_and_in_phase() {
        // 1 Hz through a 20 Hz cut-off at 1 kHz: the Butterworth squared passes
        // 1 / (1 + (1/20)^4) of the amplitude, with no delay.
        let step = 1e-3;
        let x = sine(1.0, step, 3000);
        let y = Filter::new(20.0, step).unwrap().smooth(&x);
        let error = |skip: usize| {
            x.iter()
                .zip(&y)
                .skip(skip)
                .take(x.len() - 2 * skip)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        // Inside, the Butterworth's attenuation alone; at the ends, the reflection's.
        assert!(error(100) < 2e-5, "{:e}", error(100));
        assert!(error(0) < 1e-3, "{:e}", error(0));
    }

    #[test]
    fn a_fast_sine_is_removed() {
        let step = 1e-3;
        let n = 3000;
        let slow = sine(1.0, step, n);
        let fast = sine(200.0, step, n);
        let noisy: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + 0.1 * b).collect();
        let y = Filter::new(20.0, step).unwrap().smooth(&noisy);
        let worst = slow
            .iter()
            .zip(&y)
            .skip(100)
            .take(n - 200)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // 200 Hz is a decade above: -80 dB, 1e-4 of 0.1.
        assert!(worst < 1e-4, "{worst:e}");
    }

    #[test]
    fn derivatives_of_a_sine_are_its_cosine() {
        let step = 1e-3;
        let x = sine(1.0, step, 1000);
        let d = derivative(&x, step);
        let w = 2.0 * std::f64::consts::PI;
        for (k, got) in d.iter().enumerate().take(999).skip(1) {
            let want = w * (w * k as f64 * step + 0.3).cos();
            assert!((got - want).abs() < 1e-4 * w, "{k}: {got} against {want}");
        }
    }

    #[test]
    fn a_cutoff_beyond_nyquist_is_refused() {
        assert!(
            Filter::new(600.0, 1e-3)
                .unwrap_err()
                .contains("below half the sampling rate")
        );
        assert!(Filter::new(0.0, 1e-3).is_err());
    }
}
