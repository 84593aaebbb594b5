//! rsp-sim's integration tests against independent truths: each run alone (for the lockstep),
//! closed-form motion of linear plants (for the RK4 closed loop), the smooth start's
//! polynomial and finite differences (for the trajectories), the standard disturbance's
//! definition (docs/model.md §9), the noise's documented distribution, and metrics computed by
//! hand.

mod ankle;
mod disturbance;
mod lockstep;
mod metrics;
mod noise;
mod rk4;
mod support;
mod trajectory;
