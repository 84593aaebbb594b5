//! What every benchmark runs (`benches/model.rs`, `rspm bench`): the seeded workspace
//! states, and one control tick.

use rand::{Rng, SeedableRng};

/// 256 states `(x [rad], xdot [rad/s])`, uniform in the spec's workspace box
/// ([`crate::workspace`]) and |xdot_i| ≤ 2 rad/s, seed 7.
pub fn states() -> Vec<([f64; 3], [f64; 3])> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let half: [f64; 3] = crate::workspace::half_widths().into();
    (0..256)
        .map(|_| {
            (
                half.map(|a| rng.random_range(-a..a)),
                [0; 3].map(|_| rng.random_range(-2.0..2.0)),
            )
        })
        .collect()
}

/// One STBC tick at `state`: the controller's model once, then the control law, towards a
/// reference 1 % short of the state.
pub fn stbc_tick(
    model: &impl rsp_runtime::Model,
    stbc: &mut rsp_runtime::control::Stbc,
    terms: &mut rsp_runtime::Terms,
    state: &([f64; 3], [f64; 3]),
) -> Result<rsp_runtime::Vec3, rsp_runtime::ModelError> {
    use rsp_runtime::control::{Controller, Measurement, Reference};
    let (x, xdot) = (
        rsp_runtime::Vec3::from(state.0),
        rsp_runtime::Vec3::from(state.1),
    );
    let reference = Reference {
        x: x * 0.99,
        xdot,
        xddot: rsp_runtime::Vec3::zeros(),
    };
    model.terms(&x, &xdot, terms)?;
    stbc.step(&Measurement { t: 0.0, x, xdot }, &reference, terms)
}
