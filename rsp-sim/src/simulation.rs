//! The closed loop (docs/model.md §9): the plant on its true model, integrated by fixed-step RK4
//! with several sub-steps per control period and the controller's torques held constant
//! over the period (zero-order hold); the controller runs once per period on seeded noisy
//! measurements; disturbances are added to the actuator torques. The plant is asked for
//! its forward dynamics once per RK4 stage (a [`Plant`]; for one [`Model`], through
//! [`Model::forward_dynamics`]), the ankle's moment passed to it as it is; the controller's
//! model's full bundle is evaluated once per tick.
//!
//! [`Run`] is one closed loop without its plant; [`Lockstep`] steps several of them
//! together, a stage at a time, so that a plant can evaluate all their stages in one batch;
//! [`Simulation`] is one run on one [`Model`].
//!
//! A run ends early, as [`Outcome::Unstable`] with the tick, the time and an
//! [`Instability`] saying which side failed: the plant (its pose left the workspace box, or
//! its state turned non-finite or reached a pose its own model rejects), the controller's
//! model (it refused the measured state), or the control law (it returned no finite
//! torque). Never a panic or a hang.

use nalgebra::SVector;
use rsp_runtime::control::{Controller, ExternalEstimate, Measurement, Reference};
use rsp_runtime::resistance::{joint_image, sagittal_moment};
use rsp_runtime::safety::{Decision, Supervisor};
use rsp_runtime::{Mat3, Model, ModelError, Terms, Vec3};

use crate::faults::Faults;
use crate::lockstep::Lockstep;
use crate::plant::Shared;
use crate::{Ankle, Disturbance, Noise, Trajectory};

/// Timing and limits of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Control period [s] (1 ms at 1 kHz).
    pub period: f64,
    /// RK4 steps of the plant per control period.
    pub substeps: usize,
    /// Run length [s].
    pub duration: f64,
    /// Actuator torque limits [N·m] per joint, if any (the controller's command is clipped).
    pub torque_limit: Option<Vec3>,
    /// Half-widths of the workspace box `|x_i| ≤ workspace_i` [rad]; leaving it ends the run.
    pub workspace: Vec3,
    /// What the controller measures.
    pub measurement: MeasurementModel,
}

impl Settings {
    /// Number of control ticks in a run.
    pub fn ticks(&self) -> usize {
        (self.duration / self.period).round() as usize
    }
}

/// What the controller measures every period (docs/model.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeasurementModel {
    /// `x` and `xdot`, each with its own noise.
    #[default]
    PoseAndRate,
    /// `x` only, with noise; the controller's `xdot` is the backward difference
    /// `(x_m(k) − x_m(k−1)) / T` of the measured pose (zero on the first tick, when the
    /// robot starts at rest), as an encoder-based controller has it.
    PoseOnly,
}

/// One control tick's record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Desired pose [rad].
    pub x_d: Vec3,
    /// True pose [rad].
    pub x: Vec3,
    /// Tracking error `z1 = x − x_d` [rad]: the controllers' `z1` (docs/model.md §8), one sign
    /// convention on both sides of the loop. docs/model.md's `e_x = x_d − x` is its negative;
    /// its norm, what the metrics report, is the same.
    pub e: Vec3,
    /// True rate [rad/s].
    pub xdot: Vec3,
    /// Applied actuator torques (after limits) [N·m].
    pub tau: Vec3,
    /// Disturbance torques at the tick [N·m].
    pub disturbance: Vec3,
    /// What the controller measured at the tick (the last measurement, at a tick the loop
    /// missed; zero before the first): the pose [rad] and rate [rad/s] a robot's log holds.
    pub measured: Measurement,
    /// The ankle's resistance `F_r` [N·m] at the tick (zero without an ankle).
    pub resistance: f64,
    /// Its joint-space image `J_a^-T m` [N·m].
    pub external: Vec3,
    /// The controller's estimate of `external`, if it makes one.
    pub estimate: Option<ExternalEstimate>,
    /// The supervisor's decision at the tick, in a supervised run ([`Run::supervised`]).
    pub supervised: Option<Decision>,
}

/// Why a run stopped early: the plant, the controller's model or the control law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Instability {
    /// The plant's pose left the workspace box `|x_i| ≤ workspace_i` at the end of the
    /// tick.
    LeftWorkspace {
        /// The axis, 0-based (`phi`, `theta`, `psi`).
        axis: usize,
        /// The plant's pose on that axis [rad].
        value: f64,
        /// The box's half-width on that axis [rad].
        limit: f64,
    },
    /// The plant's own model rejected its state (unreachable or singular pose), or the
    /// state turned non-finite.
    Plant(ModelError),
    /// The controller's model refused the measured state (the plant may be well inside its
    /// own workspace: the controller's model is not the plant's).
    ControllerModel {
        /// Why the model refused it.
        error: ModelError,
        /// The measured pose it refused [rad].
        x: Vec3,
    },
    /// The control law failed on a model evaluation that succeeded: no finite torque, or
    /// a solve inside it (the LPM's `J_a^-T m`) was singular.
    Controller(ModelError),
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// It reached its duration.
    Completed,
    /// It stopped during tick `tick`, which starts at time `t` [s]: the ticks before it
    /// were recorded, this one was not.
    Unstable {
        /// The tick, 0-based.
        tick: usize,
        /// When [s]: `tick · period`.
        t: f64,
        /// Why.
        reason: Instability,
    },
}

/// One closed loop without its plant: the controller on its model, the reference, the
/// disturbances, the noise and the plant's state. A [`Lockstep`] (or a [`Simulation`])
/// asks its plant for the forward dynamics at the stages [`Run`] names.
pub struct Run<'a, M: ?Sized, C: ?Sized> {
    controller_model: &'a M,
    controller: &'a mut C,
    trajectory: &'a Trajectory,
    disturbance: &'a Disturbance,
    noise: Noise,
    settings: Settings,
    ankle: Option<Ankle>,
    supervisor: Option<Supervisor>,
    faults: Faults,
    /// The torques sent to the actuators at the last tick the loop ran [N·m].
    sent: Vec3,
    /// A moment on the platform from outside the run [N·m] (about O, world frame), held
    /// until changed: what a co-simulation's environment applies.
    external_moment: Vec3,
    tick: usize,
    /// The last tick the loop ran and its measured pose (for [`MeasurementModel::PoseOnly`]).
    previous_pose: Option<(usize, Vec3)>,
    /// The last measurement the loop made.
    last_measured: Measurement,
    /// `[x, xdot, z]` of the plant, `z` the ankle's hysteresis state [N·m].
    state: SVector<f64, 7>,
}

/// A tick's start before the control ([`Run::measure_tick`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Measured {
    t: f64,
    reference: Reference,
    /// What the controller measures; `None` at a missed tick.
    measured: Option<Measurement>,
}

/// A tick in progress: what the controller commanded, the held torques and the ankle's
/// moment at the tick's start (the plant's integration over the period is the
/// [`Lockstep`]'s).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tick {
    /// The tick's start [s].
    pub(crate) t: f64,
    reference: Reference,
    /// The plant's state at the start of the tick.
    x: Vec3,
    xdot: Vec3,
    /// The held actuator torques [N·m].
    pub(crate) tau: Vec3,
    supervised: Option<Decision>,
    /// What the controller measured (the last measurement at a missed tick).
    measured: Measurement,
    resistance: f64,
    moment: Vec3,
    /// The joint image of `moment`, once the first stage has given `J_a`.
    external: Vec3,
}

fn split(y: &SVector<f64, 7>) -> (Vec3, Vec3, f64) {
    (
        y.fixed_rows::<3>(0).into_owned(),
        y.fixed_rows::<3>(3).into_owned(),
        y.fixed_rows::<1>(6).x,
    )
}

/// The ankle's resistance `F_r` [N·m] at a plant state and the moment it exerts on the
/// platform [N·m] (zero without an ankle).
fn ankle_moment(ankle: &Option<Ankle>, x: &Vec3, xdot: &Vec3, z: f64) -> (f64, Vec3) {
    match ankle {
        None => (0.0, Vec3::zeros()),
        Some(a) => {
            let f_r = a.torque(x.y, xdot.y, z);
            (f_r, sagittal_moment(f_r))
        }
    }
}

impl<'a, M: Model + ?Sized, C: Controller + ?Sized> Run<'a, M, C> {
    /// A run from rest at home (`x = xdot = 0`), the controller on `controller_model`;
    /// with an ankle strapped to the platform if `ankle` is given (its hysteresis starting
    /// at zero).
    pub fn new(
        controller_model: &'a M,
        controller: &'a mut C,
        (trajectory, disturbance): (&'a Trajectory, &'a Disturbance),
        noise: Noise,
        settings: Settings,
        ankle: Option<Ankle>,
    ) -> Self {
        controller.reset();
        Self {
            controller_model,
            controller,
            trajectory,
            disturbance,
            noise,
            settings,
            ankle,
            supervisor: None,
            faults: Faults::default(),
            sent: Vec3::zeros(),
            external_moment: Vec3::zeros(),
            tick: 0,
            previous_pose: None,
            last_measured: Measurement::default(),
            state: SVector::zeros(),
        }
    }

    /// The run with `supervisor` between the controller and the motors: its torques go to
    /// the plant (then the torque limit), and a measured state the controller's model
    /// refuses, or a controller that fails, is the supervisor's fault to handle, not the
    /// run's end. The controller is stepped only while the supervisor passes its torques.
    #[must_use]
    pub fn supervised(mut self, supervisor: Supervisor) -> Self {
        self.supervisor = Some(supervisor);
        self
    }

    /// The run with `faults` injected (`crate::faults`): in what is measured, what the
    /// actuators give, the patient's moment, the loop's ticks and the reference.
    #[must_use]
    pub fn with_faults(mut self, faults: Faults) -> Self {
        self.faults = faults;
        self
    }

    /// The supervisor, in a supervised run.
    pub fn supervisor(&self) -> Option<&Supervisor> {
        self.supervisor.as_ref()
    }

    /// Number of ticks in the run.
    pub fn ticks(&self) -> usize {
        self.settings.ticks()
    }

    /// Ticks completed.
    pub fn tick(&self) -> usize {
        self.tick
    }

    /// The plant's pose [rad] and rate [rad/s] now (after the ticks completed).
    pub fn plant_state(&self) -> (Vec3, Vec3) {
        let (x, xdot, _) = split(&self.state);
        (x, xdot)
    }

    /// Applies `moment` [N·m] (about O, world frame) to the platform from the next tick on,
    /// beside the ankle's: the environment of a co-simulation.
    pub fn set_external_moment(&mut self, moment: Vec3) {
        self.external_moment = moment;
    }

    /// The start time of the current tick [s].
    pub(crate) fn time(&self) -> f64 {
        self.tick as f64 * self.settings.period
    }

    /// What the controller measures of the true state `(x, xdot)` at this tick: the
    /// noisy readings as the sensor faults leave them, and with [`MeasurementModel::PoseOnly`]
    /// the rate differenced from that pose over the time since the last tick the loop ran.
    fn measure(&mut self, t: f64, x: &Vec3, xdot: &Vec3) -> Measurement {
        let (mx, mxdot) = self.noise.measure(x, xdot);
        let seen = self.faults.sense(Measurement {
            t,
            x: mx,
            xdot: mxdot,
        });
        let xdot = match self.settings.measurement {
            MeasurementModel::PoseAndRate => seen.xdot,
            MeasurementModel::PoseOnly => {
                self.previous_pose
                    .map_or_else(Vec3::zeros, |(tick, previous)| {
                        let ticks = self.tick.saturating_sub(tick).max(1) as f64;
                        (seen.x - previous) / (ticks * self.settings.period)
                    })
            }
        };
        self.previous_pose = Some((self.tick, seen.x));
        Measurement { t, x: seen.x, xdot }
    }

    /// The start of a tick, before the control: the reference and what the controller
    /// measures (nothing at a tick the loop misses, a late-tick fault).
    pub(crate) fn measure_tick(&mut self) -> Measured {
        let t = self.time();
        let (x, xdot, _) = split(&self.state);
        let reference = self.faults.refer(t, self.trajectory.at(t));
        let measured = (!self.faults.late(t)).then(|| self.measure(t, &x, &xdot));
        Measured {
            t,
            reference,
            measured,
        }
    }

    /// Where this tick's control evaluates the controller's model: at the measured state,
    /// unless the tick is missed or a supervisor evaluates the model itself.
    pub(crate) fn terms_wanted<'m>(&self, m: &'m Measured) -> Option<&'m Measurement> {
        m.measured.as_ref().filter(|_| self.supervisor.is_none())
    }

    /// The rest of a tick's start: control (on `terms`, the controller's model at the
    /// measured state when it was evaluated elsewhere; else the run evaluates it), limit;
    /// or at a missed tick, the torques of the last tick held.
    pub(crate) fn begin(
        &mut self,
        m: Measured,
        terms: Option<Result<Terms, ModelError>>,
    ) -> Result<Tick, Instability> {
        let s = self.settings;
        let Measured { t, reference, .. } = m;
        let (x, xdot, z) = split(&self.state);
        let (sent, supervised) = match m.measured {
            None => (self.sent, None),
            Some(measured) => {
                self.last_measured = measured;
                let (command, supervised) = self.control(&measured, &reference, terms)?;
                let sent = match s.torque_limit {
                    Some(limit) => command.zip_map(&limit, |c, l| c.clamp(-l, l)),
                    None => command,
                };
                (sent, supervised)
            }
        };
        self.sent = sent;
        let tau = self.faults.actuate(t, sent);
        let (resistance, moment) = self.resistance(&x, &xdot, z, t);
        Ok(Tick {
            t,
            reference,
            x,
            xdot,
            tau,
            supervised,
            measured: self.last_measured,
            resistance,
            moment,
            external: Vec3::zeros(),
        })
    }

    /// The controller's torques at `measured` and, in a supervised run, the supervisor's
    /// decision (whose torques they then are).
    fn control(
        &mut self,
        measured: &Measurement,
        reference: &Reference,
        terms: Option<Result<Terms, ModelError>>,
    ) -> Result<(Vec3, Option<Decision>), Instability> {
        match &mut self.supervisor {
            None => {
                let terms = terms
                    .unwrap_or_else(|| self.controller_model.terms(&measured.x, &measured.xdot));
                let terms = terms.map_err(|error| Instability::ControllerModel {
                    error,
                    x: measured.x,
                })?;
                let command = self
                    .controller
                    .step(measured, reference, &terms)
                    .map_err(Instability::Controller)?;
                Ok((command, None))
            }
            Some(supervisor) => {
                let decision =
                    supervisor.tick(self.controller_model, self.controller, measured, reference);
                Ok((decision.tau, Some(decision)))
            }
        }
    }

    /// The ankle's resistance with the spasms' at time `t` [s] and plant state
    /// `(x, xdot, z)`, and its moment on the platform [N·m].
    fn resistance(&self, x: &Vec3, xdot: &Vec3, z: f64, t: f64) -> (f64, Vec3) {
        let (ankle, moment) = ankle_moment(&self.ankle, x, xdot, z);
        let (resistance, moment) = match self.faults.resistance(t) {
            0.0 => (ankle, moment),
            spasm => (ankle + spasm, sagittal_moment(ankle + spasm)),
        };
        // Added only where there is one, so that a run without keeps its bits (-0 + 0).
        match self.external_moment == Vec3::zeros() {
            true => (resistance, moment),
            false => (resistance, moment + self.external_moment),
        }
    }

    /// The RK4 sub-step [s].
    pub(crate) fn dt(&self) -> f64 {
        self.settings.period / self.settings.substeps.max(1) as f64
    }

    /// The RK4 stages of a period: four per sub-step.
    pub(crate) fn stages(&self) -> usize {
        4 * self.settings.substeps.max(1)
    }

    /// `[x, xdot, z]` of the plant now.
    pub(crate) fn state(&self) -> &SVector<f64, 7> {
        &self.state
    }

    /// Sets the plant's state, as the integration of the period leaves it.
    pub(crate) fn set_state(&mut self, state: SVector<f64, 7>) {
        self.state = state;
    }

    /// Whether the net torques at a stage differ from the held ones: the run has a
    /// disturbance, evaluated at each stage ([`Run::stage_torques`]).
    pub(crate) fn disturbed(&self) -> bool {
        !self.disturbance.is_empty()
    }

    /// The net actuator torques at a stage at `time` [s] of `tick`: the held torques plus
    /// the disturbance.
    pub(crate) fn stage_torques(&self, tick: &Tick, time: f64) -> Vec3 {
        tick.tau + self.disturbance.at(time)
    }

    /// Whether anything pushes on the platform: an ankle, a spasm, a moment from outside.
    /// Without, the moment at every stage is zero.
    pub(crate) fn resisted(&self) -> bool {
        self.ankle.is_some() || self.faults.spasms() || self.external_moment != Vec3::zeros()
    }

    /// The moment on the platform [N·m] at a stage at `time` [s] and state `(x, xdot, z)`.
    pub(crate) fn stage_moment(&self, x: &Vec3, xdot: &Vec3, z: f64, time: f64) -> Vec3 {
        self.resistance(x, xdot, z, time).1
    }

    /// The rate of the ankle's hysteresis state [N·m/s] at rate `theta_dot` [rad/s] and
    /// state `z` (zero without an ankle).
    pub(crate) fn hysteresis_rate(&self, theta_dot: f64, z: f64) -> f64 {
        self.ankle.map_or(0.0, |a| a.hysteresis_rate(theta_dot, z))
    }

    /// Takes `J_a` at the tick's state (the first stage's answer) for the sample's joint
    /// image of the ankle's moment, in a run with an ankle: the plant is evaluated once
    /// per stage, no more.
    pub(crate) fn first_stage(
        &self,
        tick: &mut Tick,
        j_a: impl FnOnce() -> Mat3,
    ) -> Result<(), Instability> {
        if self.ankle.is_some() {
            tick.external = joint_image(&j_a(), &tick.moment).map_err(Instability::Plant)?;
        }
        Ok(())
    }

    /// The end of a tick whose period is integrated: the plant's state checked, the
    /// sample made.
    pub(crate) fn end(&mut self, tick: &Tick) -> Result<Sample, Instability> {
        if !self.state.iter().all(|v| v.is_finite()) {
            return Err(Instability::Plant(ModelError::NonFiniteOutput {
                output: "state",
            }));
        }
        let (x_next, _, _) = split(&self.state);
        if let Some((axis, (&value, &limit))) = x_next
            .iter()
            .zip(self.settings.workspace.iter())
            .enumerate()
            .find(|(_, (v, w))| v.abs() > **w)
        {
            return Err(Instability::LeftWorkspace { axis, value, limit });
        }
        self.tick += 1;
        Ok(Sample {
            t: tick.t,
            x_d: tick.reference.x,
            x: tick.x,
            e: tick.x - tick.reference.x,
            xdot: tick.xdot,
            tau: tick.tau,
            disturbance: self.disturbance.at(tick.t),
            measured: tick.measured,
            resistance: tick.resistance,
            external: tick.external,
            estimate: self.controller.external_torque_estimate(),
            supervised: tick.supervised,
        })
    }
}

/// One closed loop on one [`Model`] as its plant: a [`Lockstep`] of one run.
pub struct Simulation<'a, P, M: ?Sized, C: ?Sized> {
    inner: Lockstep<'a, Shared<'a, P>, M, C>,
}

impl<'a, P: Model, M: Model + ?Sized, C: Controller + ?Sized> Simulation<'a, P, M, C> {
    /// `run` with its plant on `plant`.
    pub fn new(plant: &'a P, run: Run<'a, M, C>) -> Self {
        Self {
            inner: Lockstep::new(Shared(plant), vec![run]),
        }
    }

    /// Number of ticks in the run.
    pub fn ticks(&self) -> usize {
        self.inner.runs().first().map_or(0, Run::ticks)
    }

    /// One control period: measure, control, integrate; `None` once the run has ended
    /// (its duration reached, or an instability returned before). Allocates nothing.
    pub fn step(&mut self) -> Option<Result<Sample, Instability>> {
        let mut result = None;
        self.inner.step(|_, tick| result = Some(tick.copied()));
        result
    }

    /// Runs to the end (or the first instability), handing each tick's sample to
    /// `record` as it is made (so that memory does not grow with the run).
    pub fn run(self, mut record: impl FnMut(&Sample)) -> Outcome {
        let outcomes = self.inner.run(|_, sample| record(sample));
        outcomes.first().copied().unwrap_or(Outcome::Completed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MetricsAccumulator, Sinusoid};
    use rsp_runtime::control::test_model::Toy;
    use rsp_runtime::{Dynamics, Kinematics, Terms};

    /// Records what it measures; fails on the tick `fail_at` if given.
    struct Recorder {
        seen: [Measurement; 3],
        ticks: usize,
        fail_at: Option<usize>,
    }

    impl Controller for Recorder {
        fn name(&self) -> &'static str {
            "recorder"
        }

        fn reset(&mut self) {
            self.ticks = 0;
        }

        fn step(&mut self, m: &Measurement, _: &Reference, t: &Terms) -> Result<Vec3, ModelError> {
            if Some(self.ticks) == self.fail_at {
                return Err(ModelError::NonFiniteOutput { output: "tau" });
            }
            if let Some(slot) = self.seen.get_mut(self.ticks) {
                *slot = *m;
            }
            self.ticks += 1;
            // Hold against gravity and push a little, so the pose moves.
            Ok(t.g + Vec3::new(0.01, -0.02, 0.005))
        }
    }

    /// 10 ms of the toy model at rest with `recorder`, recording every sample.
    fn run_toy(
        recorder: &mut Recorder,
        measurement: MeasurementModel,
        mut record: impl FnMut(&Sample),
    ) -> Outcome {
        let trajectory = Trajectory {
            ramp: 0.0,
            axes: Default::default(),
        };
        let disturbance = Disturbance::default();
        Simulation::new(
            &Toy,
            Run::new(
                &Toy,
                recorder,
                (&trajectory, &disturbance),
                Noise::none(),
                settings(measurement),
                None,
            ),
        )
        .run(|s| record(s))
    }

    fn recorder(fail_at: Option<usize>) -> Recorder {
        Recorder {
            seen: [Measurement::default(); 3],
            ticks: 0,
            fail_at,
        }
    }

    fn settings(measurement: MeasurementModel) -> Settings {
        Settings {
            period: 1e-3,
            substeps: 4,
            duration: 0.01,
            torque_limit: None,
            workspace: Vec3::repeat(1.0),
            measurement,
        }
    }

    #[test]
    fn pose_only_measures_the_backward_difference_of_the_pose() {
        let mut c = recorder(None);
        let mut truth = Vec::new();
        let outcome = run_toy(&mut c, MeasurementModel::PoseOnly, |s| truth.push(*s));
        assert_eq!(outcome, Outcome::Completed);
        let [m0, m1, m2] = c.seen;
        // Tick 0: at rest, no previous pose: zero rate. Then (x(k) − x(k−1)) / T exactly.
        assert_eq!(m0.xdot, Vec3::zeros());
        let (x1, x2) = (truth[1].x, truth[2].x);
        assert_eq!(m1.x, x1);
        assert_eq!(m1.xdot, (x1 - truth[0].x) / 1e-3);
        assert_eq!(m2.xdot, (x2 - x1) / 1e-3);
        assert!(m2.xdot.norm() > 0.0 && m2.xdot != truth[2].xdot);
    }

    #[test]
    fn a_run_that_fails_on_its_first_tick_records_nothing() {
        let mut c = recorder(Some(0));
        let mut metrics = MetricsAccumulator::default();
        let outcome = run_toy(&mut c, MeasurementModel::PoseAndRate, |s| metrics.add(s));
        assert!(matches!(
            outcome,
            Outcome::Unstable {
                tick: 0,
                t: 0.0,
                reason: Instability::Controller(_)
            }
        ));
        assert_eq!(metrics.metrics(), None);
    }

    #[test]
    fn the_sample_error_is_the_controllers_z1() {
        // A moving reference and a controller that cannot follow it exactly, no noise: the
        // measurement is the true state, so the sample's error must be the z1 the
        // controllers compute from it, x − x_d, component by component and bit for bit.
        let trajectory = Trajectory {
            ramp: 0.0,
            axes: [
                vec![Sinusoid {
                    amplitude: 0.1,
                    frequency: 5.0,
                    phase: 0.3,
                }],
                vec![],
                vec![Sinusoid {
                    amplitude: -0.05,
                    frequency: 3.0,
                    phase: 0.0,
                }],
            ],
        };
        let disturbance = Disturbance::default();
        let mut c = recorder(None);
        let mut samples = Vec::new();
        let outcome = Simulation::new(
            &Toy,
            Run::new(
                &Toy,
                &mut c,
                (&trajectory, &disturbance),
                Noise::none(),
                settings(MeasurementModel::PoseAndRate),
                None,
            ),
        )
        .run(|s| samples.push(*s));
        assert_eq!(outcome, Outcome::Completed);
        assert_eq!(samples.len(), 10);
        for s in &samples {
            let measured = Measurement {
                t: s.t,
                x: s.x,
                xdot: s.xdot,
            };
            let (z1, _) = rsp_runtime::control::errors(&measured, &trajectory.at(s.t));
            assert_eq!(s.e, z1);
            assert_eq!(s.e, s.x - s.x_d);
        }
        // The reference moves away from the platform at rest: z1 = −x_d on the first tick.
        let first = samples[0];
        assert_eq!(first.e, -first.x_d);
        assert!(first.x_d.x > 0.0 && first.e.x < 0.0);
    }

    /// The toy model, refusing every pose beyond `reach` [rad] on any axis: a controller
    /// model with a tighter workspace than the plant's.
    struct Reach(f64);

    impl Model for Reach {
        fn kinematics(&self, x: &Vec3) -> Result<Kinematics, ModelError> {
            self.check(x)?;
            Toy.kinematics(x)
        }

        fn dynamics(&self, x: &Vec3, xdot: &Vec3) -> Result<Dynamics, ModelError> {
            self.check(x)?;
            Toy.dynamics(x, xdot)
        }

        fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
            self.check(x)?;
            Toy.terms(x, xdot)
        }
    }

    impl Reach {
        fn check(&self, x: &Vec3) -> Result<(), ModelError> {
            match x.amax() - self.0 {
                excess if excess > 0.0 => Err(ModelError::Unreachable { limb: 1, excess }),
                _ => Ok(()),
            }
        }
    }

    /// The toy plant pushed by [`Recorder`] for 10 ms, the controller on `model`, in the
    /// box `workspace`; the samples recorded.
    fn pushed(model: &impl Model, workspace: f64) -> (Outcome, Vec<Sample>) {
        let trajectory = Trajectory {
            ramp: 0.0,
            axes: Default::default(),
        };
        let disturbance = Disturbance::default();
        let mut c = recorder(None);
        let mut samples = Vec::new();
        let outcome = Simulation::new(
            &Toy,
            Run::new(
                model,
                &mut c,
                (&trajectory, &disturbance),
                Noise::none(),
                Settings {
                    workspace: Vec3::repeat(workspace),
                    ..settings(MeasurementModel::PoseAndRate)
                },
                None,
            ),
        )
        .run(|s| samples.push(*s));
        (outcome, samples)
    }

    #[test]
    fn a_plant_that_leaves_the_workspace_says_where_and_when() {
        // Unbounded, the push moves theta (the largest) past 1e-5 rad within the run.
        let (free, all) = pushed(&Toy, 1.0);
        assert_eq!(free, Outcome::Completed);
        let limit = 1e-5;
        let first_out = all
            .iter()
            .position(|s| s.x.amax() > limit)
            .unwrap_or_else(|| panic!("the push never left ±{limit} rad"));
        // The pose at the start of tick k is the end of tick k − 1: the run stops during
        // tick k − 1, having recorded the ticks before it, with the axis and the value.
        let tick = first_out - 1;
        let (outcome, samples) = pushed(&Toy, limit);
        let x = all[first_out].x;
        let axis = (0..3)
            .find(|&i| x[i].abs() > limit)
            .unwrap_or_else(|| panic!("no axis beyond ±{limit} rad"));
        assert_eq!(
            outcome,
            Outcome::Unstable {
                tick,
                t: tick as f64 * 1e-3,
                reason: Instability::LeftWorkspace {
                    axis,
                    value: x[axis],
                    limit,
                },
            }
        );
        assert!(tick > 0 && x[axis].abs() > limit);
        assert_eq!(samples.len(), tick);
    }

    #[test]
    fn a_controller_model_that_refuses_the_measurement_is_not_the_plant() {
        // The plant's box is wide; the controller's model reaches only 1e-5 rad: the run
        // stops on the first tick the measured pose is beyond it, naming the model's error
        // and the pose, while the plant is well inside its own workspace.
        let reach = 1e-5;
        let (_, all) = pushed(&Toy, 1.0);
        let tick = all
            .iter()
            .position(|s| s.x.amax() > reach)
            .unwrap_or_else(|| panic!("the push never left ±{reach} rad"));
        let x = all[tick].x;
        let (outcome, samples) = pushed(&Reach(reach), 1.0);
        assert_eq!(
            outcome,
            Outcome::Unstable {
                tick,
                t: tick as f64 * 1e-3,
                reason: Instability::ControllerModel {
                    error: ModelError::Unreachable {
                        limb: 1,
                        excess: x.amax() - reach,
                    },
                    x,
                },
            }
        );
        assert_eq!(samples.len(), tick);
        assert!(x.amax() < 1.0);
    }
}
