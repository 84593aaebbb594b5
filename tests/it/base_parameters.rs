//! The base parameters' decomposition on a planted dependence, and their formulas' digits.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_model::base_parameters::{BaseParameter, BaseParameters, RANK_TOLERANCE};
use rsp_model::params::STANDARD_PARAMETERS;
use rsp_model::rsp_runtime::regressor::StandardParameters;

#[test]
fn the_decomposition_finds_a_planted_dependence_and_its_coefficients() {
    // Columns: a, b, 2a - 3b (dependent), zero, c.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut w = DMatrix::from_fn(30, 5, |_, _| rng.random_range(-1.0..1.0));
    for i in 0..30 {
        w[(i, 2)] = 2.0 * w[(i, 0)] - 3.0 * w[(i, 1)];
        w[(i, 3)] = 0.0;
    }
    let b = BaseParameters::of_stacked(&w, 10);
    assert_eq!(b.len(), 3);
    assert_eq!(b.unidentifiable, vec![3]);
    // Whichever two of columns 0-2 lead, the third is absorbed with its coefficients:
    // every base value reproduces W pi for any pi.
    let pi = DVector::from_fn(5, |i, _| [0.3, -1.2, 0.7, 5.0, 2.2][i]);
    let tau = &w * &pi;
    let leads: Vec<usize> = b.parameters.iter().map(|p| p.lead).collect();
    let w_b = DMatrix::from_fn(30, 3, |i, j| w[(i, leads[j])]);
    let mut full = StandardParameters::zeros();
    full.rows_mut(0, 5).copy_from(&pi);
    assert!((w_b * b.values(&full) - tau).amax() < 1e-12);
    assert!(b.pivots[3] <= RANK_TOLERANCE && b.pivots[2] > 0.1);
    // Scaled to unit norm, every column ties for the first pivot: the first one leads.
    assert_eq!(leads[0], 0);
}

#[test]
fn formulas_name_the_parameters_with_six_significant_digits() {
    let base = BaseParameters {
        parameters: vec![BaseParameter {
            lead: 4,
            terms: vec![(5, 1.0), (6, -0.5), (7, 0.0123456789), (8, 123.456789)],
        }],
        unidentifiable: Vec::new(),
        pivots: vec![1.0],
        states: 1,
    };
    let [a, b, c, d, e] = [4, 5, 6, 7, 8].map(|k| STANDARD_PARAMETERS[k]);
    assert_eq!(
        base.formulas(),
        vec![format!(
            "{a} + 1 {b} - 0.5 {c} + 0.0123457 {d} + 123.457 {e}"
        )]
    );
}
