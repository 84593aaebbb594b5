//! Faults injected into a run, each over a window of time: in the sensor (what the
//! controller and the supervisor measure), in the actuators (what reaches the plant), in
//! the patient (a spasm's moment on the platform), in the control loop's timing, and in
//! the reference. The plant itself is never altered: it stays the truth the run's figures
//! are taken from.

use rsp_runtime::Vec3;
use rsp_runtime::control::{Measurement, Reference};

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// The sensor repeats the reading it gave at the window's start.
    Freeze,
    /// At the window's first tick the pose on `axis` reads `size` [rad] off.
    Spike {
        /// The axis, 0-based.
        axis: usize,
        /// The error [rad].
        size: f64,
    },
    /// The pose on `axis` reads NaN.
    Nan {
        /// The axis, 0-based.
        axis: usize,
    },
    /// The pose on `axis` drifts from the truth at `rate` [rad/s] from the window's start.
    Drift {
        /// The axis, 0-based.
        axis: usize,
        /// The drift rate [rad/s].
        rate: f64,
    },
    /// Actuator `actuator` gives no torque.
    Lost {
        /// The actuator, 0-based.
        actuator: usize,
    },
    /// Actuator `actuator` keeps the torque it gave at the window's start.
    Stuck {
        /// The actuator, 0-based.
        actuator: usize,
    },
    /// Actuator `actuator` gives the torque it is sent, reversed.
    Reversed {
        /// The actuator, 0-based.
        actuator: usize,
    },
    /// Every actuator saturates at `limit` [N·m].
    Saturation {
        /// The torque it gives at most [N·m].
        limit: f64,
    },
    /// The ankle's resistance pulses: a sagittal resistance `peak · sin²(π f (t − start))`
    /// [N·m] beside the ankle's own.
    Spasm {
        /// The pulses' peak [N·m].
        peak: f64,
        /// Pulses per second [Hz].
        frequency: f64,
    },
    /// The control loop misses its ticks: none runs inside the window, the torques of the
    /// tick before held.
    Late,
    /// The reference moves `offset` [rad] on `axis` beyond its own, smoothly over 1 s from
    /// the window's start, and stays there until the window ends.
    Reference {
        /// The axis, 0-based.
        axis: usize,
        /// The offset [rad].
        offset: f64,
    },
}

/// A fault and its window `[start, end)` [s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// What goes wrong.
    pub kind: FaultKind,
    /// When it starts [s].
    pub start: f64,
    /// When it ends [s] (infinite: never).
    pub end: f64,
}

impl Fault {
    /// Whether it acts at `t` [s].
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && t < self.end
    }
}

/// The faults of a run and what they remember (a frozen reading, a stuck torque).
#[derive(Debug, Clone, Default)]
pub struct Faults {
    faults: Vec<Fault>,
    /// Per fault: the frozen measurement or the stuck torques, once taken.
    held: Vec<Held>,
}

#[derive(Debug, Clone, Copy, Default)]
enum Held {
    #[default]
    Nothing,
    /// A spike has been given.
    Spiked,
    Measurement(Measurement),
    Torques(Vec3),
}

impl Faults {
    /// `faults`, each acting over its window.
    pub fn new(faults: Vec<Fault>) -> Self {
        let held = vec![Held::Nothing; faults.len()];
        Self { faults, held }
    }

    /// Whether the control loop misses the tick at `t`.
    pub fn late(&self, t: f64) -> bool {
        self.faults
            .iter()
            .any(|f| f.kind == FaultKind::Late && f.active(t))
    }

    /// What the sensor reports of `truth` (measured at `truth.t`).
    pub fn sense(&mut self, truth: Measurement) -> Measurement {
        let t = truth.t;
        let mut seen = truth;
        for (f, held) in self.faults.iter().zip(self.held.iter_mut()) {
            if !f.active(t) {
                continue;
            }
            match f.kind {
                FaultKind::Freeze => {
                    if let Held::Measurement(m) = held {
                        seen.x = m.x;
                        seen.xdot = m.xdot;
                    } else {
                        *held = Held::Measurement(seen);
                    }
                }
                FaultKind::Spike { axis, size } => {
                    if matches!(held, Held::Nothing) {
                        *held = Held::Spiked;
                        add(&mut seen.x, axis, size);
                    }
                }
                FaultKind::Nan { axis } => add(&mut seen.x, axis, f64::NAN),
                FaultKind::Drift { axis, rate } => add(&mut seen.x, axis, rate * (t - f.start)),
                _ => {}
            }
        }
        seen
    }

    /// What the actuators give at `t` when sent `tau` [N·m].
    pub fn actuate(&mut self, t: f64, tau: Vec3) -> Vec3 {
        let mut out = tau;
        for (f, held) in self.faults.iter().zip(self.held.iter_mut()) {
            if !f.active(t) {
                continue;
            }
            match f.kind {
                FaultKind::Lost { actuator } => set(&mut out, actuator, 0.0),
                FaultKind::Stuck { actuator } => {
                    let stuck = match held {
                        Held::Torques(v) => *v,
                        _ => {
                            *held = Held::Torques(out);
                            out
                        }
                    };
                    set(
                        &mut out,
                        actuator,
                        stuck.get(actuator).copied().unwrap_or(0.0),
                    );
                }
                FaultKind::Reversed { actuator } => {
                    let v = out.get(actuator).copied().unwrap_or(0.0);
                    set(&mut out, actuator, -v);
                }
                FaultKind::Saturation { limit } => out = out.map(|v| v.clamp(-limit, limit)),
                _ => {}
            }
        }
        out
    }

    /// Whether any spasm is injected ([`Faults::resistance`] is zero at every time without).
    pub fn spasms(&self) -> bool {
        self.faults
            .iter()
            .any(|f| matches!(f.kind, FaultKind::Spasm { .. }))
    }

    /// The spasms' sagittal resistance at `t` [N·m], beside the ankle's.
    pub fn resistance(&self, t: f64) -> f64 {
        self.faults
            .iter()
            .filter(|f| f.active(t))
            .map(|f| match f.kind {
                FaultKind::Spasm { peak, frequency } => {
                    let s = (core::f64::consts::PI * frequency * (t - f.start)).sin();
                    peak * s * s
                }
                _ => 0.0,
            })
            .sum()
    }

    /// `reference` at `t` moved by the reference faults, with its rate and acceleration.
    pub fn refer(&self, t: f64, reference: Reference) -> Reference {
        let mut r = reference;
        for f in self.faults.iter().filter(|f| f.active(t)) {
            if let FaultKind::Reference { axis, offset } = f.kind {
                // s = 3τ² − 2τ³ over τ ∈ [0, 1] (1 s), then 1.
                let tau = (t - f.start).clamp(0.0, 1.0);
                let (s, sd, sdd) = if tau < 1.0 {
                    (
                        tau * tau * (3.0 - 2.0 * tau),
                        6.0 * tau * (1.0 - tau),
                        6.0 - 12.0 * tau,
                    )
                } else {
                    (1.0, 0.0, 0.0)
                };
                add(&mut r.x, axis, offset * s);
                add(&mut r.xdot, axis, offset * sd);
                add(&mut r.xddot, axis, offset * sdd);
            }
        }
        r
    }
}

fn add(v: &mut Vec3, i: usize, d: f64) {
    if let Some(c) = v.get_mut(i) {
        *c += d;
    }
}

fn set(v: &mut Vec3, i: usize, value: f64) {
    if let Some(c) = v.get_mut(i) {
        *c = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(t: f64, x: f64) -> Measurement {
        Measurement {
            t,
            x: Vec3::new(x, 2.0 * x, 0.0),
            xdot: Vec3::new(1.0, 2.0, 0.0),
        }
    }

    fn faults(kind: FaultKind, start: f64, end: f64) -> Faults {
        Faults::new(vec![Fault { kind, start, end }])
    }

    #[test]
    fn sensor_faults_act_only_inside_their_window() {
        let mut f = faults(FaultKind::Freeze, 1.0, 2.0);
        assert_eq!(f.sense(at(0.5, 0.5)), at(0.5, 0.5));
        let frozen = f.sense(at(1.0, 1.0));
        let later = f.sense(at(1.5, 1.5));
        assert_eq!((later.x, later.xdot, later.t), (frozen.x, frozen.xdot, 1.5));
        assert_eq!(f.sense(at(2.0, 2.0)), at(2.0, 2.0));
        // A spike: the window's first tick only.
        let mut f = faults(FaultKind::Spike { axis: 1, size: 0.1 }, 1.0, f64::INFINITY);
        assert_eq!(f.sense(at(1.0, 1.0)).x.y, 2.1);
        assert_eq!(f.sense(at(1.001, 1.0)).x.y, 2.0);
        let mut f = faults(FaultKind::Nan { axis: 2 }, 1.0, 1.1);
        assert!(f.sense(at(1.05, 1.0)).x.z.is_nan());
        let mut f = faults(FaultKind::Drift { axis: 0, rate: 0.5 }, 1.0, f64::INFINITY);
        assert!((f.sense(at(3.0, 1.0)).x.x - 2.0).abs() < 1e-15);
    }

    #[test]
    fn actuator_faults_change_only_their_actuator_and_a_stuck_one_keeps_its_torque() {
        let tau = Vec3::new(1.0, -2.0, 3.0);
        let mut f = faults(FaultKind::Lost { actuator: 1 }, 0.0, f64::INFINITY);
        assert_eq!(f.actuate(0.5, tau), Vec3::new(1.0, 0.0, 3.0));
        let mut f = faults(FaultKind::Reversed { actuator: 2 }, 0.0, f64::INFINITY);
        assert_eq!(f.actuate(0.5, tau), Vec3::new(1.0, -2.0, -3.0));
        let mut f = faults(FaultKind::Stuck { actuator: 0 }, 0.0, f64::INFINITY);
        assert_eq!(f.actuate(0.5, tau), tau);
        assert_eq!(f.actuate(0.6, tau * 2.0), Vec3::new(1.0, -4.0, 6.0));
        let mut f = faults(FaultKind::Saturation { limit: 1.5 }, 0.0, f64::INFINITY);
        assert_eq!(f.actuate(0.5, tau), Vec3::new(1.0, -1.5, 1.5));
        assert_eq!(f.actuate(-1.0, tau), tau);
    }

    #[test]
    fn a_spasm_pulses_and_a_late_window_misses_its_ticks() {
        let f = faults(
            FaultKind::Spasm {
                peak: 20.0,
                frequency: 2.0,
            },
            1.0,
            2.0,
        );
        assert_eq!(f.resistance(0.5), 0.0);
        assert!((f.resistance(1.25) - 20.0).abs() < 1e-12);
        assert!(f.resistance(1.5).abs() < 1e-12);
        assert_eq!(f.resistance(2.25), 0.0);
        let f = faults(FaultKind::Late, 1.0, 1.03);
        assert!(!f.late(0.999) && f.late(1.0) && f.late(1.029) && !f.late(1.03));
    }

    #[test]
    fn the_reference_offset_is_smooth_and_its_derivatives_are_its_own() {
        // Finite differences of the offset reproduce its rate and acceleration.
        let f = faults(
            FaultKind::Reference {
                axis: 1,
                offset: 0.5,
            },
            1.0,
            f64::INFINITY,
        );
        let r = |t: f64| f.refer(t, Reference::default());
        let h = 1e-5;
        for t in [1.1, 1.3, 1.5, 1.7, 1.9] {
            let (a, b, c) = (r(t - h), r(t), r(t + h));
            assert!(((c.x.y - a.x.y) / (2.0 * h) - b.xdot.y).abs() < 1e-8, "{t}");
            assert!(
                ((c.xdot.y - a.xdot.y) / (2.0 * h) - b.xddot.y).abs() < 1e-6,
                "{t}"
            );
        }
        assert_eq!(r(0.5).x.y, 0.0);
        assert_eq!((r(3.0).x.y, r(3.0).xdot.y), (0.5, 0.0));
    }
}
