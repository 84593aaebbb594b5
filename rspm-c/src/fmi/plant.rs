//! The plant unit: the scenario's robot, ankle and disturbance integrated a control period
//! at a time by the simulator's own run, under the torques given as inputs.

use std::cell::Cell;
use std::mem::ManuallyDrop;
use std::ptr::NonNull;
use std::rc::Rc;

use rsp_experiment::batch_plant::BatchPlant;
use rsp_experiment::results::instability;
use rsp_experiment::run::noise;
use rsp_experiment::scenario::Scenario;
use rsp_model::shipped;
use rsp_runtime::control::{Controller, Measurement, Reference};
use rsp_runtime::{Model, ModelError, Terms, Vec3};
use rsp_sim::{
    Disturbance, Instability, Lockstep, Noise, Outcome, Run, Sensor, Settings, Trajectory,
};

use super::description::{PLANT_MEASURED, PLANT_MOMENT, PLANT_STATE};

/// The "controller" of the plant's run: the torques the unit was given.
struct Held(Rc<Cell<Vec3>>);

impl Controller for Held {
    fn name(&self) -> &'static str {
        "fmu-input"
    }

    fn reset(&mut self) {}

    fn step(&mut self, _: &Measurement, _: &Reference, _: &Terms) -> Result<Vec3, ModelError> {
        Ok(self.0.get())
    }
}

/// What the run borrows.
struct Parts {
    model: Box<dyn Model>,
    held: Held,
    trajectory: Trajectory,
    disturbance: Disturbance,
}

/// The plant unit's working parts.
pub struct PlantUnit {
    /// Borrows `*parts`; dropped before it (in `Drop`).
    lockstep: ManuallyDrop<Lockstep<'static, BatchPlant, dyn Model, Held>>,
    /// From `Box::into_raw`: never moved, nor touched while `lockstep` lives; freed in
    /// `Drop`.
    parts: NonNull<Parts>,
    torque: Rc<Cell<Vec3>>,
    sensor: Sensor,
}

impl Drop for PlantUnit {
    fn drop(&mut self) {
        // SAFETY: `lockstep` is dropped once, here, before the parts it borrows; `parts`
        // came from `Box::into_raw` and is freed once.
        unsafe {
            ManuallyDrop::drop(&mut self.lockstep);
            drop(Box::from_raw(self.parts.as_ptr()));
        }
    }
}

fn vec3(reals: &[f64], at: usize) -> Vec3 {
    Vec3::from_iterator(reals.iter().skip(at).take(3).copied())
}

fn put(reals: &mut [f64], at: usize, v: &Vec3) {
    for (slot, value) in reals.iter_mut().skip(at).zip(v.iter()) {
        *slot = *value;
    }
}

impl PlantUnit {
    /// The plant of `scenario` at rest at home, run until `stop` [s] (at most
    /// `rsp_experiment::scenario::MAX_TICKS` ticks); its outputs at the start written to
    /// `reals`.
    pub fn new(scenario: &Scenario, stop: f64, reals: &mut [f64]) -> Self {
        let torque = Rc::new(Cell::new(Vec3::zeros()));
        let parts = Box::new(Parts {
            model: Box::new(shipped::parametric(&scenario.plant)),
            held: Held(Rc::clone(&torque)),
            trajectory: scenario.trajectory.clone(),
            disturbance: scenario.disturbance.clone(),
        });
        let settings = Settings {
            duration: stop,
            ..scenario.settings
        };
        let parts = NonNull::from(Box::leak(parts));
        let p = parts.as_ptr();
        // SAFETY: `*p` is a leaked box, freed only in `Drop` after `lockstep`, and never
        // read or written but through these references, which are to disjoint fields.
        let run = unsafe {
            Run::new(
                &*(*p).model,
                &mut (*p).held,
                (&(*p).trajectory, &(*p).disturbance),
                Noise::none(),
                settings,
                scenario.ankle,
            )
        };
        let lockstep = ManuallyDrop::new(Lockstep::new(
            BatchPlant::new(&[&scenario.plant]),
            vec![run],
        ));
        let s = &scenario.settings;
        let mut sensor = Sensor::new(noise(scenario), s.measurement, s.period);
        let measured = sensor.measure(0.0, &Vec3::zeros(), &Vec3::zeros());
        put(reals, PLANT_MEASURED, &measured.x);
        put(reals, PLANT_MEASURED + 3, &measured.xdot);
        Self {
            lockstep,
            parts,
            torque,
            sensor,
        }
    }

    /// One control period from time `t` [s] under the inputs in `reals`; the outputs at
    /// its end written back.
    pub fn step(&mut self, t: f64, period: f64, reals: &mut [f64]) -> Result<(), String> {
        self.torque.set(vec3(reals, 0));
        if let Some(run) = self.lockstep.runs_mut().first_mut() {
            run.set_external_moment(vec3(reals, PLANT_MOMENT));
        }
        // `None` until the run reports its tick (a message is made only for a failure).
        let mut result = None;
        self.lockstep.step(|_, tick| {
            result = Some(tick.map(|_| ()).map_err(|reason| {
                // The run's "controller" model is the plant's own, at the true state.
                let reason = match reason {
                    Instability::ControllerModel { error, .. } => Instability::Plant(error),
                    other => other,
                };
                let outcome = Outcome::Unstable { tick: 0, t, reason };
                instability(&outcome).unwrap_or_default()
            }));
        });
        result.unwrap_or_else(|| {
            Err("the plant's run has ended (its stop time is reached)".to_owned())
        })?;
        let (x, xdot) = self
            .lockstep
            .runs()
            .first()
            .map(Run::plant_state)
            .ok_or("the plant's run is missing")?;
        put(reals, PLANT_STATE, &x);
        put(reals, PLANT_STATE + 3, &xdot);
        let measured = self.sensor.measure(t + period, &x, &xdot);
        put(reals, PLANT_MEASURED, &measured.x);
        put(reals, PLANT_MEASURED + 3, &measured.xdot);
        Ok(())
    }
}
