//! The controller unit: the scenario's controller on its controller model, behind its
//! supervisor where it has one.

use rsp_experiment::batch_terms::LaneModel;
use rsp_experiment::run::build_controller;
use rsp_experiment::scenario::{ControllerKind, Gains, Scenario};
use rsp_runtime::control::{Controller, Measurement, Reference};
use rsp_runtime::safety::Supervisor;
use rsp_runtime::{Model, Vec3};

use super::description::{
    CONTROLLER_GAINS, CONTROLLER_REFERENCE, CONTROLLER_TAU, Slot, gain_slots,
};
use crate::gains::RspmGains;
use crate::safety::{RspmFault, RspmState};

/// The controller unit's working parts.
pub struct ControllerUnit {
    kind: ControllerKind,
    law: Box<dyn Controller + Send + Sync>,
    model: Box<dyn Model + Send + Sync>,
    scenario: Scenario,
    supervisor: Option<Supervisor>,
    /// The gains the law was built with.
    gains: Gains,
    /// Where each tunable gain's value lives in `gains`, in value-reference order.
    slots: Vec<Slot>,
    external_reference: bool,
}

/// The three values from `at`.
fn vec3(reals: &[f64], at: usize) -> Vec3 {
    Vec3::from_iterator(reals.iter().skip(at).take(3).copied())
}

/// Writes `v` at `at`.
fn put(reals: &mut [f64], at: usize, v: &Vec3) {
    for (slot, value) in reals.iter_mut().skip(at).zip(v.iter()) {
        *slot = *value;
    }
}

impl ControllerUnit {
    /// The unit of `kind` in `scenario`, with the gains in `reals` (checked as
    /// `rspm_controller_new` checks them).
    pub fn new(
        kind: ControllerKind,
        scenario: &Scenario,
        reals: &[f64],
        external_reference: bool,
    ) -> Result<Self, String> {
        let slots: Vec<Slot> = gain_slots(kind)
            .into_iter()
            .map(|(_, _, slot)| slot)
            .collect();
        let gains = gains(&slots, &scenario.gains, reals)?;
        let law = build(kind, &gains, scenario)?;
        Ok(Self {
            slots,
            kind,
            law,
            model: Box::new(LaneModel::new(&scenario.controller_model)),
            scenario: scenario.clone(),
            supervisor: scenario.supervisor(),
            gains,
            external_reference,
        })
    }

    /// One step from the inputs in `reals` at time `t` [s]: the torques and the reference
    /// written to their outputs, the supervisor's state and fault to `integers`.
    pub fn step(&mut self, t: f64, reals: &mut [f64], integers: &mut [i32]) -> Result<(), String> {
        let mut current = self.gains;
        let tuned = self
            .slots
            .iter()
            .zip(reals.iter().skip(CONTROLLER_GAINS))
            .any(|(slot, value)| slot.get(&mut current).to_bits() != value.to_bits());
        if tuned {
            // A tuned gain: the law starts again with it (its adaptation from zero).
            let gains = gains(&self.slots, &self.gains, reals)?;
            self.law = build(self.kind, &gains, &self.scenario)?;
            self.gains = gains;
        }
        let measured = Measurement {
            t,
            x: vec3(reals, 0),
            xdot: vec3(reals, 3),
        };
        let reference = if self.external_reference {
            Reference {
                x: vec3(reals, 6),
                xdot: vec3(reals, 9),
                xddot: vec3(reals, 12),
            }
        } else {
            self.scenario.trajectory.at(t)
        };
        let tau = match &mut self.supervisor {
            None => {
                let terms = self
                    .model
                    .terms(&measured.x, &measured.xdot)
                    .map_err(|e| format!("the controller's model at t = {t} s: {e}"))?;
                self.law
                    .step(&measured, &reference, &terms)
                    .map_err(|e| format!("{} at t = {t} s: {e}", self.law.name()))?
            }
            Some(supervisor) => {
                let d = supervisor.tick(&*self.model, &mut *self.law, &measured, &reference);
                if let [state, fault, ..] = integers {
                    *state = RspmState::of(d.state) as i32;
                    *fault = RspmFault::of(d.fault.as_ref()) as i32;
                }
                d.tau
            }
        };
        put(reals, CONTROLLER_TAU, &tau);
        put(reals, CONTROLLER_REFERENCE, &reference.x);
        Ok(())
    }
}

/// `base` with the gains at `slots` from `reals`, checked.
fn gains(slots: &[Slot], base: &Gains, reals: &[f64]) -> Result<Gains, String> {
    let mut gains = *base;
    for (slot, value) in slots.iter().zip(reals.iter().skip(CONTROLLER_GAINS)) {
        slot.set(&mut gains, *value);
    }
    RspmGains::from(&gains)
        .resolve()
        .map_err(|e| e.to_string())?;
    Ok(gains)
}

fn build(
    kind: ControllerKind,
    gains: &Gains,
    scenario: &Scenario,
) -> Result<Box<dyn Controller + Send + Sync>, String> {
    build_controller(kind, gains, scenario.lpm, scenario.settings.period).ok_or_else(|| {
        format!(
            "`{}` compensates the ankle: the scenario has no `[lpm]`",
            kind.name()
        )
    })
}
