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

/// The shipped scenario `scenarios/<name>.toml`.
pub fn load(name: &str) -> rsp_experiment::scenario::Scenario {
    rsp_experiment::scenario::load(
        rsp_test_support::root()
            .join("scenarios")
            .join(format!("{name}.toml")),
    )
    .unwrap()
}
