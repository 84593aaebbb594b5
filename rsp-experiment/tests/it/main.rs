//! The experiment layer's tests: scenario files and their mutations, closed-loop runs
//! (alone and in lockstep, on every plant path), instabilities, the ankle's resistance and
//! TDE's stability condition.

mod instability;
mod lockstep;
mod resistance;
mod safety;
mod scenario;
mod scenario_mutations;
mod simulation;
mod tde_stability;
