//! The supervisor's tick: the watchdog's checks, the state machine, and the torque laws of
//! each state (module doc of [`crate::safety`]).

use crate::bounds;
use crate::control::{Controller, Measurement, Reference};
use crate::error::ModelError;
use crate::model::{Model, Terms};
use crate::resistance::MomentumObserver;
use crate::types::{Mat3, Vec3, axes};

use super::profile::{Beyond, Profile};

/// The supervisor's own constants (the patient's limits are the [`Profile`]'s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The control period `T` [s].
    pub period: f64,
    /// A tick later than `period · (1 + late_tolerance)` after the one before is a fault.
    pub late_tolerance: f64,
    /// Consecutive ticks with a bit-identical measurement, while the platform should move
    /// (a measured speed of `rest_speed` or more, or the model's acceleration under the
    /// torques sent beyond `freeze_acceleration`), that make it frozen.
    pub frozen_ticks: u32,
    /// The model-predicted acceleration [rad/s²] above which the platform should move.
    pub freeze_acceleration: f64,
    /// The measured pose's change over the last [`WINDOW`] trusted ticks and this one may differ from
    /// the measured rate's integral by this much per second [rad/s] (the sensor's noise
    /// over the window); more is an inconsistent sensor (a drifting pose, a rate sensor's
    /// fault). Meaningful where the rate is measured on its own, not differenced from the
    /// pose.
    pub consistency_rate: f64,
    /// What a measured pose may move in one tick [rad] beyond `max_speed · (1 +
    /// speed_tolerance) · period` (the sensor's noise): more is a spike.
    pub jump_allowance: f64,
    /// How long [s] the controller's torque may stay beyond `max_torque` before it is a
    /// fault.
    pub saturation_time: f64,
    /// A measured speed beyond `max_speed · (1 + speed_tolerance)` is a fault.
    pub speed_tolerance: f64,
    /// The shaping's cap on the speed, as a fraction of `max_speed`.
    pub speed_fraction: f64,
    /// The shaping's deceleration toward a soft limit, as a fraction of
    /// `max_acceleration` (the rest is headroom for the speed loop).
    pub brake_fraction: f64,
    /// The shaping's speed-loop gain `k` [1/s]. The speed allowed near a soft end accounts
    /// for a lag `4/k`, which makes the approach to the end critically damped.
    pub speed_gain: f64,
    /// The controlled stop's damping [1/s]: `xddot = −stop_damping · xdot`, saturated at
    /// `max_acceleration`.
    pub stop_damping: f64,
    /// The hold's stiffness [1/s²] and damping [1/s].
    pub hold_gains: (f64, f64),
    /// The compliant hold's damping [1/s] (no stiffness).
    pub compliant_damping: f64,
    /// Below this speed [rad/s] on every axis the platform is at rest.
    pub rest_speed: f64,
    /// Consecutive ticks at rest that end a stop.
    pub rest_ticks: u32,
    /// The supervisor's momentum observer's gain [1/s].
    pub observer_gain: f64,
}

impl Settings {
    /// The defaults at control period `period` [s]: a tick 50 % late, 4 frozen ticks, a
    /// pose moving 1 mrad (0.057°) more in a tick than the speed limit allows, a pose
    /// and a rate disagreeing by 0.05 rad/s (2.9°/s) over the window, 5 ms
    /// of saturation, a speed 10 % beyond the limit are faults; the shaping caps the speed
    /// at 95 % of the limit and brakes toward a soft limit at half the acceleration limit
    /// with a 50/s speed loop; the stop damps at 50/s; the hold is critically damped at
    /// 10 rad/s; the observer's gain is 200/s (four times the paper's controllers': a
    /// faster estimate, for detection, at four times their noise).
    #[must_use]
    pub fn at_period(period: f64) -> Self {
        Self {
            period,
            late_tolerance: 0.5,
            frozen_ticks: 4,
            freeze_acceleration: 0.5,
            jump_allowance: 1e-3,
            consistency_rate: 0.05,
            saturation_time: 5e-3,
            speed_tolerance: 0.1,
            speed_fraction: 0.95,
            brake_fraction: 0.5,
            speed_gain: 50.0,
            stop_damping: 50.0,
            hold_gains: (100.0, 20.0),
            compliant_damping: 20.0,
            rest_speed: 0.01,
            rest_ticks: 20,
            observer_gain: 200.0,
        }
    }
}

/// Where the supervisor stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum State {
    /// The controller's torques pass unchanged.
    Running,
    /// The controller's torques are shaped this tick so that the motion stays inside the
    /// soft range and the speed, acceleration, torque and torque-rate limits.
    Limiting,
    /// A protective stop: the platform is brought to rest.
    Stopping,
    /// At rest after a stop, holding the pose (inside the hard range).
    Holding,
    /// After a spasm: gravity compensated and damped, without stiffness, so the ankle is
    /// not fought; then holding once calm and at rest.
    Compliant,
}

impl State {
    /// Every state, in the order of the machine.
    pub const EVERY: [Self; 5] = [
        Self::Running,
        Self::Limiting,
        Self::Stopping,
        Self::Holding,
        Self::Compliant,
    ];

    /// The state's name in files and messages: `running`, `limiting`, `stopping`,
    /// `holding`, `compliant`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Running => "running",
            Self::Limiting => "limiting",
            Self::Stopping => "stopping",
            Self::Holding => "holding",
            Self::Compliant => "compliant",
        }
    }

    /// Whether the controller's torques reach the motors (shaped or not).
    #[must_use]
    pub fn passes_controller(self) -> bool {
        matches!(self, Self::Running | Self::Limiting)
    }
}

/// What the watchdog and the limit checks detect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// The tick came `gap` [s] after the one before: late, or not after it at all.
    LateTick {
        /// The time since the previous tick [s].
        gap: f64,
    },
    /// A measured value is NaN or infinite.
    NonFiniteMeasurement {
        /// `x` or `xdot`.
        input: &'static str,
        /// The axis, 0-based.
        axis: usize,
    },
    /// A measured value lies beyond `rsp_runtime::bounds` (a unit slip or a spike).
    MeasurementOutOfRange {
        /// `x` or `xdot`.
        input: &'static str,
        /// The axis, 0-based.
        axis: usize,
        /// The value [rad or rad/s].
        value: f64,
    },
    /// The measured pose's change and the measured rate's integral over the window
    /// disagree.
    Inconsistent {
        /// The axis, 0-based.
        axis: usize,
        /// Their difference per second [rad/s].
        discrepancy: f64,
    },
    /// The measured pose lies farther from the expected one (the last trusted, moved on by
    /// the prediction over untrusted ticks) than the speed limit allows since then.
    Jump {
        /// The axis, 0-based.
        axis: usize,
        /// The move [rad].
        step: f64,
    },
    /// The measurement repeated bit for bit for `ticks` ticks while the platform should
    /// have moved.
    FrozenMeasurement {
        /// Ticks repeated.
        ticks: u32,
    },
    /// The model refused the measured pose.
    ModelRefused(ModelError),
    /// The controller failed, or returned a non-finite torque.
    ControllerFailed(ModelError),
    /// The controller's torque stayed beyond `max_torque` for `duration` [s].
    Saturated {
        /// The actuator, 0-based.
        actuator: usize,
        /// How long [s].
        duration: f64,
    },
    /// The measured pose lies beyond the hard range.
    HardLimit {
        /// The axis, 0-based.
        axis: usize,
        /// The pose there [rad].
        value: f64,
        /// The end it passed [rad].
        limit: f64,
    },
    /// The measured speed is beyond the profile's by more than the tolerance.
    Speed {
        /// The axis, 0-based.
        axis: usize,
        /// The rate there [rad/s].
        value: f64,
        /// `max_speed` there [rad/s].
        limit: f64,
    },
    /// The interaction estimate is beyond `max_interaction`.
    Interaction {
        /// The actuator, 0-based.
        actuator: usize,
        /// The estimate [N·m].
        value: f64,
        /// The limit [N·m].
        limit: f64,
    },
    /// The interaction estimate rose fast beyond the spasm magnitude.
    Spasm {
        /// The actuator, 0-based.
        actuator: usize,
        /// The estimate [N·m].
        value: f64,
        /// Its rate [N·m/s].
        rate: f64,
    },
}

impl Fault {
    /// The names of [`Fault::name`], in the order of the variants.
    pub const NAMES: [&'static str; 13] = [
        "late_tick",
        "non_finite_measurement",
        "measurement_out_of_range",
        "inconsistent",
        "jump",
        "frozen_measurement",
        "model_refused",
        "controller_failed",
        "saturated",
        "hard_limit",
        "speed",
        "interaction",
        "spasm",
    ];

    /// The fault's kind as a name in files: `late_tick`, `jump`, `spasm`, … (its details
    /// are in the variant's fields).
    #[must_use]
    pub fn name(&self) -> &'static str {
        let index = match self {
            Self::LateTick { .. } => 0,
            Self::NonFiniteMeasurement { .. } => 1,
            Self::MeasurementOutOfRange { .. } => 2,
            Self::Inconsistent { .. } => 3,
            Self::Jump { .. } => 4,
            Self::FrozenMeasurement { .. } => 5,
            Self::ModelRefused(_) => 6,
            Self::ControllerFailed(_) => 7,
            Self::Saturated { .. } => 8,
            Self::HardLimit { .. } => 9,
            Self::Speed { .. } => 10,
            Self::Interaction { .. } => 11,
            Self::Spasm { .. } => 12,
        };
        Self::NAMES.get(index).copied().unwrap_or("fault")
    }
}

/// What happened, in words, with its numbers in SI units.
impl core::fmt::Display for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let axis = |axis: &usize| AXIS_NAMES.get(*axis).copied().unwrap_or("?");
        match self {
            Self::LateTick { gap } => write!(f, "the tick came {gap} s after the one before"),
            Self::NonFiniteMeasurement { input, axis } => {
                write!(f, "the measured {input}[{axis}] is not finite")
            }
            Self::MeasurementOutOfRange { input, axis, value } => {
                write!(
                    f,
                    "the measured {input}[{axis}] = {value} lies beyond its bound"
                )
            }
            Self::Inconsistent {
                axis: a,
                discrepancy,
            } => write!(
                f,
                "the measured {} and its rate disagree by {discrepancy} rad/s",
                axis(a)
            ),
            Self::Jump { axis: a, step } => write!(f, "the measured {} jumped {step} rad", axis(a)),
            Self::FrozenMeasurement { ticks } => write!(
                f,
                "the measurement repeated for {ticks} ticks while the platform should move"
            ),
            Self::ModelRefused(e) => write!(f, "the model refused the measurement: {e}"),
            Self::ControllerFailed(e) => write!(f, "the controller failed: {e}"),
            Self::Saturated { actuator, duration } => write!(
                f,
                "the controller's torque {actuator} stayed beyond max_torque for {duration} s"
            ),
            Self::HardLimit {
                axis: a,
                value,
                limit,
            } => write!(
                f,
                "{} = {value} rad is beyond the hard limit {limit} rad",
                axis(a)
            ),
            Self::Speed {
                axis: a,
                value,
                limit,
            } => write!(
                f,
                "{} moves at {value} rad/s, beyond max_speed {limit} rad/s",
                axis(a)
            ),
            Self::Interaction {
                actuator,
                value,
                limit,
            } => write!(
                f,
                "the interaction torque {actuator} is {value} N·m, beyond max_interaction {limit} N·m"
            ),
            Self::Spasm {
                actuator,
                value,
                rate,
            } => write!(
                f,
                "a spasm: the interaction torque {actuator} is {value} N·m, changing at {rate} N·m/s"
            ),
        }
    }
}

/// The task-space axes' names, `x = [phi, theta, psi]`.
const AXIS_NAMES: [&str; 3] = ["phi", "theta", "psi"];

/// The supervisor's answer at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The torques to send to the motors [N·m].
    pub tau: Vec3,
    /// The state after this tick.
    pub state: State,
    /// The first fault detected at this tick, if any.
    pub fault: Option<Fault>,
}

/// What [`Supervisor::reset`] refuses.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ResetRefused {
    /// The measurement is not valid.
    #[error("cannot resume: {0}")]
    Measurement(Fault),
    /// The pose lies outside the hard range.
    #[error("cannot resume: axis {axis} at {value} rad lies outside the hard range")]
    OutsideHard {
        /// The axis, 0-based.
        axis: usize,
        /// The pose there [rad].
        value: f64,
    },
    /// The platform is not at rest.
    #[error("cannot resume: the platform moves at {speed} rad/s")]
    Moving {
        /// The largest speed [rad/s].
        speed: f64,
    },
}

/// The last valid measurement and the model there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Valid {
    x: Vec3,
    xdot: Vec3,
    terms: Terms,
    /// `H⁻¹` at `x`.
    h_inv: Mat3,
}

/// Between a controller and the motors: checks every tick, shapes the controller's
/// torques to the [`Profile`], stops on a fault, holds after it, and resumes only on
/// [`Supervisor::reset`]. Allocates nothing and never panics.
#[derive(Debug, Clone, PartialEq)]
pub struct Supervisor {
    profile: Profile,
    settings: Settings,
    state: State,
    observer: MomentumObserver,
    /// The first fault since the last reset, with its time [s].
    cause: Option<(f64, Fault)>,
    last_t: Option<f64>,
    /// The previous measurement's bits, how many ticks it has repeated, and whether it
    /// has been found frozen.
    previous: Option<([u64; 6], u32, bool)>,
    valid: Option<Valid>,
    /// The time [s] of the last trusted measurement.
    trusted: Option<f64>,
    /// The inconsistency that made the sensor untrusted until a reset, if one has.
    distrusted: Option<Fault>,
    /// The last trusted measurements, for the pose-rate consistency.
    window: Window,
    /// The interaction estimate at the previous tick [N·m].
    estimate: Option<Vec3>,
    /// The estimates of the last [`RECENT`] ticks the observer ran, a ring.
    recent: [Vec3; RECENT],
    /// Ticks the observer ran (the ring's write position is this modulo [`RECENT`]).
    observed_ticks: usize,
    /// While the observer has a gap: the estimate of [`RECENT`] observed ticks before it
    /// stopped running, which no undetected sensor fault had reached yet.
    held_interaction: Option<Vec3>,
    /// Whether the observer missed a tick's momentum balance since it last ran (it then
    /// starts afresh at the next trusted tick).
    observer_gap: bool,
    /// When the controller's torque went beyond `max_torque` [s], if it is.
    saturated_since: Option<f64>,
    /// The torques sent at the previous tick [N·m].
    tau: Option<Vec3>,
    rest_ticks: u32,
    /// The pose a hold keeps [rad].
    hold: Option<Vec3>,
}

impl Supervisor {
    /// A supervisor of `profile` (validated by the caller, [`Profile::validate`]) with
    /// `settings`, running.
    #[must_use]
    pub fn new(profile: Profile, settings: Settings) -> Self {
        Self {
            profile,
            settings,
            state: State::Running,
            observer: MomentumObserver::new(Vec3::repeat(settings.observer_gain), settings.period),
            cause: None,
            last_t: None,
            previous: None,
            valid: None,
            trusted: None,
            distrusted: None,
            window: Window::default(),
            estimate: None,
            recent: [Vec3::zeros(); RECENT],
            observed_ticks: 0,
            held_interaction: None,
            observer_gap: false,
            saturated_since: None,
            tau: None,
            rest_ticks: 0,
            hold: None,
        }
    }

    /// The profile it enforces.
    #[must_use]
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The state after the last tick.
    #[must_use]
    pub fn state(&self) -> State {
        self.state
    }

    /// The first fault since the last reset and when [s] it was detected.
    #[must_use]
    pub fn cause(&self) -> Option<(f64, Fault)> {
        self.cause
    }

    /// The interaction estimate of the supervisor's momentum observer [N·m], per actuator.
    #[must_use]
    pub fn interaction(&self) -> Option<Vec3> {
        self.estimate
    }

    /// Resumes running from any state, forgetting the fault, if `measured` is valid, inside
    /// the hard range and at rest (the shaping brings a pose between the soft and hard
    /// ends back inside the soft range). The torque-rate limit carries on from the last
    /// torques sent. The caller resets its controller too.
    ///
    /// # Errors
    /// [`ResetRefused`], the state unchanged.
    pub fn reset(&mut self, measured: &Measurement) -> Result<(), ResetRefused> {
        if let Some(fault) = measurement_fault(measured) {
            return Err(ResetRefused::Measurement(fault));
        }
        if let Some(beyond) = self.profile.hard.beyond(&measured.x) {
            let (axis, value) = (beyond.axis, beyond.value);
            return Err(ResetRefused::OutsideHard { axis, value });
        }
        let speed = measured.xdot.amax();
        if speed >= self.settings.rest_speed {
            return Err(ResetRefused::Moving { speed });
        }
        let tau = self.tau;
        *self = Self::new(self.profile, self.settings);
        self.tau = tau;
        Ok(())
    }

    /// One tick of `controller` behind the supervisor, on `model` (the controller's):
    /// evaluated at `measured`, the controller steps on it while the state passes its
    /// torques on (not where the model refused the measurement); then the supervisor
    /// decides what reaches the motors, as [`Supervisor::step`] does, but where the
    /// measurement is not trusted it evaluates `model` again at the state it predicts, so
    /// that a stop's torques (and its next prediction) follow the platform as it moves.
    /// The loop a firmware, the simulator and the bindings run.
    pub fn tick<M: Model + ?Sized, C: Controller + ?Sized>(
        &mut self,
        model: &M,
        controller: &mut C,
        measured: &Measurement,
        reference: &Reference,
    ) -> Decision {
        let terms = model.terms(&measured.x, &measured.xdot);
        let terms = terms.as_ref().map_err(|e| *e);
        let command = match terms {
            Ok(terms) if self.state.passes_controller() => {
                controller.step(measured, reference, terms)
            }
            Ok(_) => Ok(Vec3::zeros()),
            Err(error) => Err(error),
        };
        let at = |x: &Vec3, xdot: &Vec3| model.terms(x, xdot);
        self.decide(measured, terms, command, Some(&at))
    }

    /// One tick: `measured` is this tick's measurement, `model` the controller's model
    /// evaluated there, `command` the controller's torques [N·m]. Where the measurement is
    /// not trusted, the stop's torques use the model at the last trusted state
    /// ([`Supervisor::tick`] evaluates it at the predicted state instead).
    pub fn step(
        &mut self,
        measured: &Measurement,
        model: Result<&Terms, ModelError>,
        command: Result<Vec3, ModelError>,
    ) -> Decision {
        self.decide(measured, model, command, None)
    }

    /// [`Supervisor::step`], with `at` (where given) the model to evaluate at the predicted
    /// state `(x, xdot)` on an untrusted tick.
    fn decide(
        &mut self,
        measured: &Measurement,
        model: Result<&Terms, ModelError>,
        command: Result<Vec3, ModelError>,
        at: Option<&ModelAt<'_>>,
    ) -> Decision {
        let mut fault = self.timing(measured.t);
        if fault.is_some() {
            // Across a gap of missed ticks neither the rate's integral nor the momentum
            // balance is known: the pose-rate window and the observer start again.
            self.window.clear();
            self.restart_observer();
            self.observer_gap = true;
        }
        let invalid = measurement_fault(measured);
        fault = fault.or(invalid);
        let model = match (invalid, model) {
            (Some(_), _) => None,
            (None, Ok(terms)) => Some(terms),
            (None, Err(error)) => {
                fault = fault.or(Some(Fault::ModelRefused(error)));
                None
            }
        };
        let candidate = model.and_then(|terms| match terms.h.try_inverse() {
            Some(h_inv) => Some(Valid {
                x: measured.x,
                xdot: measured.xdot,
                terms: *terms,
                h_inv,
            }),
            None => {
                fault = fault.or(Some(Fault::ModelRefused(ModelError::NonFiniteOutput {
                    output: "h",
                })));
                None
            }
        });
        // A frozen, jumping or inconsistent sensor is not trusted either; a pose beyond a
        // limit is. A pose that disagrees with the rate (and does not jump) looks plausible
        // on its own: once seen, the pose is not trusted again before a reset, and the rate
        // is (the choice docs/safety.md explains). The rate is usable where it is itself
        // finite and within its bound and the reading is not frozen.
        let mut rate_usable = measured
            .xdot
            .iter()
            .all(|v| v.is_finite() && v.abs() <= bounds::RATE.max_abs);
        let candidate = candidate.filter(|_| {
            let frozen = self.frozen(measured);
            let jump = self.jump(measured);
            if self.distrusted.is_none() && frozen.is_none() && jump.is_none() {
                self.distrusted = self.window.inconsistent(measured, &self.settings);
            }
            rate_usable &= frozen.is_none();
            let implausible = frozen.or(jump).or(self.distrusted);
            fault = fault.or(implausible);
            implausible.is_none()
        });
        let fresh = candidate.is_some();
        let mut observing = fresh;
        match candidate {
            Some(c) => {
                self.valid = Some(c);
                self.trusted = Some(measured.t);
                self.window.push(measured);
                self.held_interaction = None;
                if core::mem::take(&mut self.observer_gap) {
                    // The observer missed untrusted ticks' momentum balance: its integral
                    // would carry their gap as a bias.
                    self.restart_observer();
                }
                // The observer runs at every trusted tick (its integral needs each), whatever
                // else this tick finds.
                let interaction = self.interaction_fault(&measured.xdot);
                fault = fault.or_else(|| self.limits(measured)).or(interaction);
            }
            None => {
                self.window.clear();
                if self.held_interaction.is_none() {
                    // The oldest estimate kept: the slot written next once the ring is full.
                    let at = if self.observed_ticks >= RECENT {
                        self.observed_ticks % RECENT
                    } else {
                        0
                    };
                    self.held_interaction = self.recent.get(at).copied();
                }
                self.predict(rate_usable.then_some(&measured.xdot));
                let mut moved = false;
                if let (Some(at), Some(v)) = (at, &mut self.valid) {
                    // The model where the platform is predicted to be; where it refuses
                    // that state, the last one's.
                    let terms = at(&v.x, &v.xdot).ok();
                    if let Some((terms, h_inv)) =
                        terms.and_then(|t| t.h.try_inverse().map(|h_inv| (t, h_inv)))
                    {
                        (v.terms, v.h_inv, moved) = (terms, h_inv, true);
                    }
                }
                // Dead-reckoned on a usable rate with the model there, the observer carries
                // on, and the interaction and spasm checks with it (a stop then resists the
                // interaction as it is, not as it was, and yields to a spasm); otherwise
                // it has a gap, and the stop resists the held estimate.
                observing = moved && rate_usable && !self.observer_gap;
                match self.valid {
                    Some(v) if observing => {
                        // A spasm decides the response over the distrust found again at
                        // every such tick.
                        fault = match self.interaction_fault(&v.xdot) {
                            Some(spasm @ Fault::Spasm { .. }) => Some(spasm),
                            other => fault.or(other),
                        };
                        // The next gap holds the estimate from before it.
                        self.held_interaction = None;
                    }
                    _ => self.observer_gap = true,
                }
            }
        }
        fault = fault.or_else(|| self.command_fault(measured.t, &command));
        self.transition(measured.t, fault);
        let tau = self.law(command, observing);
        let tau = self.limit_torque(tau);
        if observing && let Some(v) = self.valid {
            self.observer.advance(&v.terms, &tau);
        }
        self.tau = Some(tau);
        Decision {
            tau,
            state: self.state,
            fault,
        }
    }

    fn timing(&mut self, t: f64) -> Option<Fault> {
        let previous = self.last_t.replace(t);
        let gap = t - previous?;
        let late = self.settings.period * (1.0 + self.settings.late_tolerance);
        let on_time = gap > 0.0 && gap <= late;
        (!on_time).then_some(Fault::LateTick { gap })
    }

    fn frozen(&mut self, measured: &Measurement) -> Option<Fault> {
        let (x, xdot) = (&measured.x, &measured.xdot);
        let bits = [x.x, x.y, x.z, xdot.x, xdot.y, xdot.z].map(f64::to_bits);
        let (repeats, flagged) = match self.previous {
            Some((before, n, flagged)) if before == bits => (n.saturating_add(1), flagged),
            _ => (0, false),
        };
        let should_move = measured.xdot.amax() >= self.settings.rest_speed
            || self.predicted_acceleration().amax() > self.settings.freeze_acceleration;
        // Once found frozen, a reading stays untrusted until it changes.
        let frozen = repeats >= self.settings.frozen_ticks && (should_move || flagged);
        self.previous = Some((bits, repeats, frozen));
        frozen.then_some(Fault::FrozenMeasurement { ticks: repeats })
    }

    /// Starts the momentum observer afresh (it converges at its gain's rate), forgetting
    /// its estimate so that the restart is not read as a spasm's rise.
    fn restart_observer(&mut self) {
        self.observer.reset();
        self.estimate = None;
    }

    /// Where the measurement or the model cannot be trusted this tick: the last valid state
    /// moved on by one period, at the measured `rate` where it is still usable (only the
    /// pose is wrong), else under the torques sent by the model there (the stop then brakes
    /// on the prediction).
    fn predict(&mut self, rate: Option<&Vec3>) {
        let a = self.predicted_acceleration();
        if let Some(v) = &mut self.valid {
            let xdot = match rate {
                Some(rate) => *rate,
                None => v.xdot + a * self.settings.period,
            };
            let x = v.x + xdot * self.settings.period;
            // A prediction that is not finite is no prediction: the state stays as it was.
            if x.iter().chain(xdot.iter()).all(|c| c.is_finite()) {
                (v.x, v.xdot) = (x, xdot);
            }
        }
    }

    /// The acceleration the previous torques give at the last valid state by the model,
    /// with the observed interaction (the held one while the measurement is not trusted
    /// and the observer has not run on the prediction).
    fn predicted_acceleration(&self) -> Vec3 {
        let interaction = self
            .held_interaction
            .or(self.estimate)
            .unwrap_or_else(Vec3::zeros);
        match (self.valid, self.tau) {
            (Some(v), Some(tau)) => v.h_inv * (tau - v.terms.c_xdot - v.terms.g + interaction),
            _ => Vec3::zeros(),
        }
    }

    /// The measured pose's distance from the expected one (the last trusted pose, moved on
    /// by the prediction over any untrusted ticks since) beyond what a speed allows in the
    /// time since the last trusted measurement: the larger of the speed limit and the
    /// measured and expected rates (an external push may exceed the limit), by the
    /// tolerance.
    fn jump(&self, measured: &Measurement) -> Option<Fault> {
        let t = self.trusted?;
        let expected = self.valid?;
        let s = &self.settings;
        let elapsed = (measured.t - t).max(s.period);
        let columns = axes([
            &measured.x,
            &expected.x,
            &measured.xdot,
            &expected.xdot,
            &self.profile.max_speed,
        ]);
        columns.into_iter().enumerate().find_map(
            |(axis, [x, x_expected, rate, rate_expected, max_speed])| {
                let step = x - x_expected;
                let speed = max_speed.max(rate.abs()).max(rate_expected.abs());
                let allowed = speed * (1.0 + s.speed_tolerance) * elapsed + s.jump_allowance;
                (step.abs() > allowed).then_some(Fault::Jump { axis, step })
            },
        )
    }

    /// The hard range and the speed limit.
    fn limits(&self, measured: &Measurement) -> Option<Fault> {
        if let Some(Beyond { axis, value, limit }) = self.profile.hard.beyond(&measured.x) {
            return Some(Fault::HardLimit { axis, value, limit });
        }
        let tolerance = 1.0 + self.settings.speed_tolerance;
        axes([&measured.xdot, &self.profile.max_speed])
            .into_iter()
            .enumerate()
            .find_map(|(axis, [value, limit])| {
                (value.abs() > limit * tolerance).then_some(Fault::Speed { axis, value, limit })
            })
    }

    /// The observer's estimate at the valid state with the rate `xdot` [rad/s], kept, and
    /// the spasm or interaction it shows.
    fn interaction_fault(&mut self, xdot: &Vec3) -> Option<Fault> {
        let v = self.valid?;
        let estimate = self.observer.estimate(&v.terms, xdot);
        let before = self.estimate.replace(estimate);
        if let Some(slot) = self.recent.get_mut(self.observed_ticks % RECENT) {
            *slot = estimate;
        }
        self.observed_ticks = self.observed_ticks.wrapping_add(1);
        let p = &self.profile;
        let spasm = before.and_then(|before| {
            axes([&estimate, &before]).into_iter().enumerate().find_map(
                |(actuator, [value, before])| {
                    let rate = (value - before) / self.settings.period;
                    let fast = value.abs() > p.spasm.magnitude && rate.abs() > p.spasm.rate;
                    fast.then_some(Fault::Spasm {
                        actuator,
                        value,
                        rate,
                    })
                },
            )
        });
        spasm.or_else(|| {
            axes([&estimate, &p.max_interaction])
                .into_iter()
                .enumerate()
                .find_map(|(actuator, [value, limit])| {
                    (value.abs() > limit).then_some(Fault::Interaction {
                        actuator,
                        value,
                        limit,
                    })
                })
        })
    }

    fn command_fault(&mut self, t: f64, command: &Result<Vec3, ModelError>) -> Option<Fault> {
        if !self.state.passes_controller() {
            return None;
        }
        let tau = match command {
            Err(error) => return Some(Fault::ControllerFailed(*error)),
            Ok(tau) => tau,
        };
        if let Some(axis) = tau.iter().position(|v| !v.is_finite()) {
            return Some(Fault::ControllerFailed(ModelError::NonFiniteOutput {
                output: TORQUE_NAMES.get(axis).copied().unwrap_or("tau"),
            }));
        }
        let beyond = axes([tau, &self.profile.max_torque])
            .into_iter()
            .position(|[tau, max]| tau.abs() > max);
        match (beyond, self.saturated_since) {
            (None, _) => {
                self.saturated_since = None;
                None
            }
            (Some(_), None) => {
                self.saturated_since = Some(t);
                None
            }
            (Some(actuator), Some(since)) => {
                let duration = t - since;
                (duration >= self.settings.saturation_time)
                    .then_some(Fault::Saturated { actuator, duration })
            }
        }
    }

    fn transition(&mut self, t: f64, fault: Option<Fault>) {
        if let Some(fault) = fault {
            self.cause.get_or_insert((t, fault));
            let before = self.state;
            // A spasm is yielded to from any state, and compliance lasts through any other
            // fault (a distrusted sensor's, found again each tick, or the interaction the
            // spasm itself makes), inside the soft range, until calm and at rest.
            self.state = match (before, fault) {
                (_, Fault::Spasm { .. }) | (State::Compliant, _) => State::Compliant,
                (State::Holding, _) => State::Holding,
                _ => State::Stopping,
            };
            if before != self.state {
                self.rest_ticks = 0;
            }
        }
        // At rest by the measurement, or by the prediction where it is not trusted.
        let at_rest = self
            .valid
            .is_some_and(|v| v.xdot.amax() < self.settings.rest_speed);
        // Compliant ends only once calm too: the estimate below the spasm's magnitude.
        let calm = self.state != State::Compliant
            || self
                .estimate
                .is_none_or(|e| e.amax() < self.profile.spasm.magnitude);
        self.rest_ticks = if at_rest && calm {
            self.rest_ticks.saturating_add(1)
        } else {
            0
        };
        let settled = self.rest_ticks >= self.settings.rest_ticks;
        if matches!(self.state, State::Stopping | State::Compliant) && settled {
            self.state = State::Holding;
            self.hold = self.valid.map(|v| self.profile.hard.clamp(&v.x));
        }
    }

    /// The torques of the current state, before the torque and rate limits.
    fn law(&mut self, command: Result<Vec3, ModelError>, observing: bool) -> Vec3 {
        let Some(v) = self.valid else {
            // Nothing valid yet: nothing to brake or hold against.
            return command.unwrap_or_else(|_| Vec3::zeros());
        };
        let a_max = self.profile.max_acceleration;
        let saturate = |a: Vec3| a.zip_map(&a_max, |a, max| a.max(-max).min(max));
        let interaction = self.estimate.unwrap_or_else(Vec3::zeros);
        // A stop and a hold resist the observed interaction; where the observer has a gap,
        // the estimate from before any undetected sensor fault reached it (the latest may
        // be a phantom of that fault's, and a stop must not push on one).
        let resisted = match (observing, self.held_interaction) {
            (true, _) | (false, None) => interaction,
            (false, Some(held)) => held,
        };
        let torque = |a: Vec3| v.terms.h * a + v.terms.c_xdot + v.terms.g;
        match self.state {
            State::Running | State::Limiting => {
                let command = command.unwrap_or_else(|_| Vec3::zeros());
                let (tau, changed) = self.shaped(&v, command, &interaction);
                self.state = if changed || self.limit_torque(tau) != tau {
                    State::Limiting
                } else {
                    State::Running
                };
                tau
            }
            State::Stopping => torque(saturate(-v.xdot * self.settings.stop_damping)) - resisted,
            State::Holding => {
                let hold = *self.hold.get_or_insert(self.profile.hard.clamp(&v.x));
                let (kp, kd) = self.settings.hold_gains;
                torque(saturate(-(v.x - hold) * kp - v.xdot * kd)) - resisted
            }
            State::Compliant => {
                // Yielding inside the soft range (the interaction not resisted), held at
                // its ends.
                let yielding = torque(-v.xdot * self.settings.compliant_damping);
                self.shaped(&v, yielding, &interaction).0
            }
        }
    }

    /// `tau` shaped ([`Supervisor::shape`]) on the acceleration it gives with the observed
    /// `interaction` acting too, `Ĥ⁻¹ (tau − Ĉ ẋ − Ĝ + interaction)`; and whether the
    /// shaping acted (if not, `tau` itself).
    fn shaped(&self, v: &Valid, tau: Vec3, interaction: &Vec3) -> (Vec3, bool) {
        let actual = v.h_inv * (tau - v.terms.c_xdot - v.terms.g + interaction);
        match self.shape(&actual, &v.x, &v.xdot) {
            (a, true) => (
                v.terms.h * a + v.terms.c_xdot + v.terms.g - interaction,
                true,
            ),
            (_, false) => (tau, false),
        }
    }

    /// `wanted` accelerations bounded, axis by axis, by the acceleration limit and by a
    /// speed loop toward the largest speed that can still stop at the soft range's ends
    /// (braking at `brake_fraction · max_acceleration`), capped at
    /// `speed_fraction · max_speed`; and whether any bound acted.
    fn shape(&self, wanted: &Vec3, x: &Vec3, xdot: &Vec3) -> (Vec3, bool) {
        let (p, s) = (&self.profile, &self.settings);
        let lag = 4.0 / s.speed_gain;
        let columns = axes([
            wanted,
            x,
            xdot,
            &p.soft.lower,
            &p.soft.upper,
            &p.max_speed,
            &p.max_acceleration,
        ]);
        let shaped = columns.map(|[wanted, x, xdot, lower, upper, max_speed, max_acc]| {
            let brake = s.brake_fraction * max_acc;
            let cap = s.speed_fraction * max_speed;
            let up = stoppable(upper - x, brake, lag).min(cap);
            let down = stoppable(x - lower, brake, lag).min(cap);
            let hi = (s.speed_gain * (up - xdot)).min(max_acc);
            let lo = (s.speed_gain * (-down - xdot)).max(-max_acc);
            wanted.min(hi).max(lo)
        });
        let shaped = Vec3::from(shaped);
        (shaped, shaped != *wanted)
    }

    /// `tau` clamped to `max_torque` and moved at most `max_torque_rate · period` from the
    /// previous tick's torques; a non-finite component becomes the previous value (zero
    /// at the first tick).
    fn limit_torque(&self, tau: Vec3) -> Vec3 {
        let p = &self.profile;
        let before = self.tau.unwrap_or_else(Vec3::zeros);
        let columns = axes([&tau, &before, &p.max_torque, &p.max_torque_rate]);
        Vec3::from(columns.map(|[tau, before, max, max_rate]| {
            if !tau.is_finite() {
                return before;
            }
            let v = tau.max(-max).min(max);
            match self.tau {
                Some(_) => {
                    let step = max_rate * self.settings.period;
                    v.max(before - step).min(before + step)
                }
                None => v,
            }
        }))
    }
}

/// The model evaluated at a state `(x, xdot)`.
type ModelAt<'a> = dyn Fn(&Vec3, &Vec3) -> Result<Terms, ModelError> + 'a;

/// The observed ticks an interaction estimate is kept: more than any sensor fault takes to
/// be detected (the frozen check's 4 ticks), so the oldest predates the fault.
pub const RECENT: usize = 8;

/// The trusted ticks over which the pose and the rate must agree.
pub const WINDOW: usize = 10;

/// The last [`WINDOW`] trusted measurements `(t, x, xdot)`, a ring.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Window {
    entries: [(f64, Vec3, Vec3); WINDOW],
    len: usize,
    next: usize,
}

impl Window {
    fn clear(&mut self) {
        self.len = 0;
        self.next = 0;
    }

    fn push(&mut self, m: &Measurement) {
        if let Some(slot) = self.entries.get_mut(self.next) {
            *slot = (m.t, m.x, m.xdot);
        }
        self.next = (self.next + 1) % WINDOW;
        self.len = (self.len + 1).min(WINDOW);
    }

    /// Whether `m` (not yet pushed), with the window's entries once full, shows a pose
    /// change over them that the rate's trapezoidal integral does not explain.
    fn inconsistent(&self, m: &Measurement, s: &Settings) -> Option<Fault> {
        if self.len < WINDOW {
            return None;
        }
        // Once full, the oldest entry is the one written next.
        let at = |k: usize| self.entries.get((self.next + k) % WINDOW).copied();
        let (start, x0, v_start) = at(0)?;
        let (mut integral, mut t0, mut v0) = (Vec3::zeros(), start, v_start);
        for k in 1..=WINDOW {
            let (t1, v1) = match at(k) {
                Some((t1, _, v1)) if k < WINDOW => (t1, v1),
                _ => (m.t, m.xdot),
            };
            integral += (v0 + v1) * (0.5 * (t1 - t0));
            (t0, v0) = (t1, v1);
        }
        // A clock that did not advance is the timing check's fault, not this one's.
        let span = m.t - start;
        if span.is_nan() || span <= 0.0 {
            return None;
        }
        axes([&m.x, &x0, &integral])
            .into_iter()
            .enumerate()
            .find_map(|(axis, [x, x0, integral])| {
                let discrepancy = (x - x0 - integral) / span;
                (discrepancy.abs() > s.consistency_rate)
                    .then_some(Fault::Inconsistent { axis, discrepancy })
            })
    }
}

/// The actuators' torque names, for a non-finite torque's message.
const TORQUE_NAMES: [&str; 3] = ["tau[0]", "tau[1]", "tau[2]"];

/// The signed speed `v` [rad/s] that stops within `d` [rad] when braking at `a` [rad/s²]
/// begins after a lag `lag` [s] (the speed loop's time constant): `v·lag + v²/(2a) = d`,
/// so `v = a (sqrt(lag² + 2d/a) − lag)`, which near the end is `d / lag` (a position loop,
/// no overshoot) and far from it `sqrt(2 a d)`; negative (a speed back inside) beyond it.
fn stoppable(d: f64, a: f64, lag: f64) -> f64 {
    let v = a * (crate::real::Real::sqrt(lag * lag + 2.0 * d.abs() / a) - lag);
    if d >= 0.0 { v } else { -v }
}

/// The first non-finite or out-of-bounds component of a measurement.
fn measurement_fault(measured: &Measurement) -> Option<Fault> {
    let t = measured.t;
    if !t.is_finite() {
        return Some(Fault::NonFiniteMeasurement {
            input: "t",
            axis: 0,
        });
    }
    for (input, v, bound) in [
        ("x", &measured.x, &bounds::POSE),
        ("xdot", &measured.xdot, &bounds::RATE),
    ] {
        for (axis, value) in v.iter().copied().enumerate() {
            if !value.is_finite() {
                return Some(Fault::NonFiniteMeasurement { input, axis });
            }
            if value.abs() > bound.max_abs {
                return Some(Fault::MeasurementOutOfRange { input, axis, value });
            }
        }
    }
    None
}
