//! The closed loop (spec §9): the plant on its true model, integrated by fixed-step RK4
//! with several sub-steps per control period and the controller's torques held constant
//! over the period (zero-order hold); the controller runs once per period on seeded noisy
//! measurements; disturbances are added to the actuator torques. The plant is evaluated
//! once per RK4 stage through [`Model::forward_dynamics`] (for the generated model one
//! graph evaluation, the 3×3 solve inside it), the ankle's moment passed to it as it is;
//! the controller's model's full bundle once per tick.
//!
//! A run ends early, as [`Outcome::Unstable`], when the plant's state turns non-finite,
//! leaves the workspace box, reaches a pose the plant's model rejects (unreachable or
//! singular), or the controller cannot evaluate its model: never a panic or a hang.

mod disturbance;
mod noise;
mod trajectory;

pub use disturbance::{Disturbance, Pulse, Sine};
pub use noise::Noise;
pub use trajectory::{Sinusoid, Trajectory};

use nalgebra::SVector;

use crate::control::{Controller, ExternalEstimate, Measurement};
use crate::error::ModelError;
use crate::integrate::rk4_from;
use crate::model::{Acceleration, Model, Terms};
use crate::resistance::{Ankle, joint_image, sagittal_moment};
use crate::types::Vec3;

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

/// What the controller measures every period (spec §9).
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
    /// Tracking error `e_x = x_d − x` [rad].
    pub e: Vec3,
    /// True rate [rad/s].
    pub xdot: Vec3,
    /// Applied actuator torques (after limits) [N·m].
    pub tau: Vec3,
    /// Disturbance torques at the tick [N·m].
    pub disturbance: Vec3,
    /// The ankle's resistance `F_r` [N·m] at the tick (zero without an ankle).
    pub resistance: f64,
    /// Its joint-space image `J_a^-T m` [N·m].
    pub external: Vec3,
    /// The controller's estimate of `external`, if it makes one.
    pub estimate: Option<ExternalEstimate>,
}

/// Why a run stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Instability {
    /// The plant's model rejected the state.
    Plant(ModelError),
    /// The controller's model rejected the measurement.
    Controller(ModelError),
    /// The state left the workspace box on this axis (0-based).
    LeftWorkspace(usize),
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// It reached its duration.
    Completed,
    /// It stopped at time `t` [s].
    Unstable {
        /// When [s].
        t: f64,
        /// Why.
        reason: Instability,
    },
}

/// The closed loop at one instant.
pub struct Simulation<'a, P, M, C: ?Sized> {
    plant: &'a P,
    controller_model: &'a M,
    controller: &'a mut C,
    trajectory: &'a Trajectory,
    disturbance: &'a Disturbance,
    noise: Noise,
    settings: Settings,
    ankle: Option<Ankle>,
    tick: usize,
    /// The previous tick's measured pose (for [`MeasurementModel::PoseOnly`]).
    previous_pose: Option<Vec3>,
    /// `[x, xdot, z]` of the plant, `z` the ankle's hysteresis state [N·m].
    state: SVector<f64, 7>,
    /// The controller's model at the latest measurement.
    controller_terms: Terms,
}

fn split(y: &SVector<f64, 7>) -> (Vec3, Vec3, f64) {
    (
        y.fixed_rows::<3>(0).into_owned(),
        y.fixed_rows::<3>(3).into_owned(),
        y.fixed_rows::<1>(6).x,
    )
}

fn join(a: &Vec3, b: &Vec3, z: f64) -> SVector<f64, 7> {
    let mut y = SVector::<f64, 7>::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(a);
    y.fixed_rows_mut::<3>(3).copy_from(b);
    y.fixed_rows_mut::<1>(6).fill(z);
    y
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

/// The plant's state derivative `[xdot, xddot, zdot]` at `y` and time `time` [s] under the
/// held actuator torques `tau` [N·m], and the plant's [`Acceleration`] there: one
/// [`Model::forward_dynamics`] evaluation.
fn rate<P: Model>(
    (plant, ankle, disturbance): (&P, &Option<Ankle>, &Disturbance),
    tau: &Vec3,
    time: f64,
    y: &SVector<f64, 7>,
) -> Result<(SVector<f64, 7>, Acceleration), ModelError> {
    let (x, xdot, z) = split(y);
    let (_, moment) = ankle_moment(ankle, &x, &xdot, z);
    let a = plant.forward_dynamics(&x, &xdot, &(tau + disturbance.at(time)), &moment)?;
    let zdot = ankle.map_or(0.0, |a| a.hysteresis_rate(xdot.y, z));
    Ok((join(&xdot, &a.xddot, zdot), a))
}

impl<'a, P: Model, M: Model, C: Controller + ?Sized> Simulation<'a, P, M, C> {
    /// A run from rest at home (`x = xdot = 0`): the plant on `plant`, the controller on
    /// `controller_model`; with an ankle strapped to the platform if `ankle` is given
    /// (its hysteresis starting at zero).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        plant: &'a P,
        controller_model: &'a M,
        controller: &'a mut C,
        trajectory: &'a Trajectory,
        disturbance: &'a Disturbance,
        noise: Noise,
        settings: Settings,
        ankle: Option<Ankle>,
    ) -> Self {
        controller.reset();
        Self {
            plant,
            controller_model,
            controller,
            trajectory,
            disturbance,
            noise,
            settings,
            ankle,
            tick: 0,
            previous_pose: None,
            state: SVector::zeros(),
            controller_terms: Terms::default(),
        }
    }

    /// Number of ticks in the run.
    pub fn ticks(&self) -> usize {
        self.settings.ticks()
    }

    /// What the controller measures of the true state `(x, xdot)` at this tick.
    fn measure(&mut self, t: f64, x: &Vec3, xdot: &Vec3) -> Measurement {
        let (mx, mxdot) = self.noise.measure(x, xdot);
        let xdot = match self.settings.measurement {
            MeasurementModel::PoseAndRate => mxdot,
            MeasurementModel::PoseOnly => self.previous_pose.map_or_else(Vec3::zeros, |previous| {
                (mx - previous) / self.settings.period
            }),
        };
        self.previous_pose = Some(mx);
        Measurement { t, x: mx, xdot }
    }

    /// One control period: measure, control, integrate. Allocates nothing.
    pub fn step(&mut self) -> Result<Sample, Instability> {
        let s = self.settings;
        let t = self.tick as f64 * s.period;
        let (x, xdot, z) = split(&self.state);
        let reference = self.trajectory.at(t);
        let measured = self.measure(t, &x, &xdot);
        self.controller_terms = self
            .controller_model
            .terms(&measured.x, &measured.xdot)
            .map_err(Instability::Controller)?;
        let command = self
            .controller
            .step(&measured, &reference, &self.controller_terms)
            .map_err(Instability::Controller)?;
        let tau = match s.torque_limit {
            Some(limit) => command.zip_map(&limit, |c, l| c.clamp(-l, l)),
            None => command,
        };
        let dt = s.period / s.substeps.max(1) as f64;
        let plant = (self.plant, &self.ankle, self.disturbance);
        // The first stage at the tick's state also gives J_a there, for the sample's joint
        // image of the ankle's moment: the plant is evaluated once per RK4 stage, no more.
        let (mut k1, first) = rate(plant, &tau, t, &self.state).map_err(Instability::Plant)?;
        let (resistance, moment) = ankle_moment(&self.ankle, &x, &xdot, z);
        let external = match self.ankle {
            None => Vec3::zeros(),
            Some(_) => joint_image(&first.j_a, &moment).map_err(Instability::Plant)?,
        };
        for k in 0..s.substeps.max(1) {
            let start = t + k as f64 * dt;
            if k > 0 {
                (k1, _) = rate(plant, &tau, start, &self.state).map_err(Instability::Plant)?;
            }
            self.state = rk4_from(start, &self.state, &k1, dt, |time, y| {
                rate(plant, &tau, time, y).map(|(derivative, _)| derivative)
            })
            .map_err(Instability::Plant)?;
        }
        if !self.state.iter().all(|v| v.is_finite()) {
            return Err(Instability::Plant(ModelError::NonFiniteOutput {
                output: "state",
            }));
        }
        let (x_next, _, _) = split(&self.state);
        if let Some(axis) = (0..3).find(|i| {
            let (v, w) = (
                x_next.get(*i).copied().unwrap_or(0.0),
                s.workspace.get(*i).copied().unwrap_or(0.0),
            );
            v.abs() > w
        }) {
            return Err(Instability::LeftWorkspace(axis));
        }
        self.tick += 1;
        Ok(Sample {
            t,
            x_d: reference.x,
            x,
            e: reference.x - x,
            xdot,
            tau,
            disturbance: self.disturbance.at(t),
            resistance,
            external,
            estimate: self.controller.external_torque_estimate(),
        })
    }

    /// Runs to the end (or the first instability), handing each tick's sample to
    /// `record` as it is made (so that memory does not grow with the run).
    pub fn run(mut self, mut record: impl FnMut(&Sample)) -> Outcome {
        while self.tick < self.ticks() {
            let t = self.tick as f64 * self.settings.period;
            match self.step() {
                Ok(sample) => record(&sample),
                Err(reason) => return Outcome::Unstable { t, reason },
            }
        }
        Outcome::Completed
    }
}

/// The figures reported per run (spec §9), and the torque roughness.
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
    use crate::control::test_model::Toy;
    use crate::control::{Measurement, Reference};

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
            &Toy,
            recorder,
            &trajectory,
            &disturbance,
            Noise::none(),
            settings(measurement),
            None,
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
                t: 0.0,
                reason: Instability::Controller(_)
            }
        ));
        assert_eq!(metrics.metrics(), None);
    }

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
