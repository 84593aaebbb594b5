//! Joint-space disturbance torques added to the actuators (docs/model.md §9).

use std::f64::consts::TAU;

use rsp_runtime::Vec3;

/// A rectangular pulse on one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    /// Joint, 0-based.
    pub joint: usize,
    /// Start [s].
    pub start: f64,
    /// End [s].
    pub end: f64,
    /// Torque [N·m].
    pub torque: f64,
}

/// `amplitude · sin(2π f t + phase_i)` on every joint `i` for `t` in `[start, end]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude [N·m].
    pub amplitude: f64,
    /// Frequency [Hz].
    pub frequency: f64,
    /// Phase per joint [rad].
    pub phases: Vec3,
    /// Start [s].
    pub start: f64,
    /// End [s].
    pub end: f64,
}

/// A sum of pulses and sines; empty means no disturbance.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbance {
    /// Rectangular pulses.
    pub pulses: Vec<Pulse>,
    /// Sines.
    pub sines: Vec<Sine>,
}

impl Disturbance {
    /// Whether it has neither pulses nor sines (zero at every time).
    pub fn is_empty(&self) -> bool {
        self.pulses.is_empty() && self.sines.is_empty()
    }

    /// The joint torques at `t` [s].
    pub fn at(&self, t: f64) -> Vec3 {
        let mut d = Vec3::zeros();
        for p in &self.pulses {
            if t >= p.start
                && t < p.end
                && let Some(slot) = d.get_mut(p.joint)
            {
                *slot += p.torque;
            }
        }
        for s in &self.sines {
            if t >= s.start && t <= s.end {
                d += s
                    .phases
                    .map(|phase| s.amplitude * (TAU * s.frequency * t + phase).sin());
            }
        }
        d
    }
}
