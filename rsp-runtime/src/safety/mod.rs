//! A safety supervisor between any controller and the motors.
//!
//! Once per tick, [`Supervisor::tick`] evaluates the controller's model at the
//! measurement, steps the controller, and returns the torques to send
//! ([`Supervisor::step`] takes the model's terms and the controller's torques instead). It
//! checks, in this order (the first failure is the tick's [`Fault`]):
//! - the tick's timing (a tick later than the period allows, or not after the one before);
//! - the measurement: finite, within `rsp_runtime::bounds`, the model accepting the pose;
//!   not frozen (bit-identical for several ticks while the platform should move), not
//!   jumping (farther from the expected pose than the speed allows since the last trusted
//!   tick), and consistent with the measured rate (the pose's change over the last ten
//!   trusted ticks against the rate's integral);
//! - the patient's [`Profile`]: the pose inside the hard range, the speed within its limit
//!   (by a tolerance), the interaction torque of its own momentum observer within its limit,
//!   and no spasm (the estimate rising fast beyond a magnitude);
//! - the controller's torques: a result, finite, and not beyond the torque limit for longer
//!   than a set time.
//!
//! Its [`State`]s: **running** passes the controller's torques bit for bit; **limiting**
//! shapes them so that the motion stays inside the soft range (a speed loop toward the
//! largest speed that can still brake to the soft end), the speed and the acceleration
//! limits, through the model (`tau = Ĥ a + Ĉ ẋ + Ĝ` with the acceleration bounded axis by
//! axis); a fault starts a **protective stop** (saturated damping at the acceleration
//! limit, resisting the observed interaction), which ends **holding** the pose once at
//! rest; a spasm makes it **compliant** instead (gravity compensated and damped, no
//! stiffness, still kept inside the soft range), holding once calm and at rest.
//! Only [`Supervisor::reset`], at rest inside the hard range, resumes running. In every
//! state the torques are clamped to the torque limit and their change per tick to the
//! torque-rate limit.
//!
//! Where the measurement or the model cannot be trusted at a tick, the stop brakes on a
//! prediction from the last trusted state: dead-reckoned on the measured rate where that
//! is still usable, else by the model under the torques sent; [`Supervisor::tick`]
//! evaluates the model at that predicted state, and on a usable rate its observer carries
//! on there. [`Profile::validate`] checks
//! that the hard range leaves room, beyond the soft one, for a stop begun there at full
//! speed. What software alone cannot give (an independent channel, a hardware stop) is
//! in docs/safety.md.

mod profile;
mod supervisor;

pub use profile::{Beyond, Problem, Profile, ProfileError, Range, SpasmThresholds};
pub use supervisor::{Decision, Fault, ResetRefused, Settings, State, Supervisor};

#[cfg(test)]
mod tests;
