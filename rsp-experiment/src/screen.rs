//! Which lanes of a batch of generated-model evaluations clearly pass every check the
//! generated model makes of one evaluation, found by passes down the batch's columns that
//! compile to vector code (`rsp_runtime::checks::{mark_non_finite, Screen}`): the plant's
//! and the controllers' models' batches (`crate::batch_plant`, `crate::batch_terms`) check
//! only the lanes it marks one by one, with the same errors. Also how both read one lane's
//! outputs back ([`entries`]).

use rsp_runtime::Limits;
use rsp_runtime::checks::{Screen, mark_non_finite};

/// Below this many lanes, checking each lane alone costs less than the passes.
const SCREENED_FROM: usize = 4;

/// Where a kernel's columns hold what the checks read: the inputs checked finite (`x`,
/// whose second column is the pitch, first), the value outputs, then the diagnostics
/// `reach_excess` (3), `j_theta` (3), `j_x` (9).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    /// The input columns checked finite, from the first.
    pub inputs: usize,
    /// The value output columns, from the first; the diagnostics follow them.
    pub values: usize,
}

/// The screens of a batch's runs, and the marks of the last [`Screens::clear`].
#[derive(Debug, Clone)]
pub(crate) struct Screens {
    each: Vec<Screen>,
    /// The one screen of every run, if they share their thresholds.
    shared: Option<Screen>,
    /// Zero for each run whose evaluation clearly passes, NaN for the others.
    poison: Vec<f64>,
}

impl Screens {
    /// The screens of runs with thresholds `limits` (`None`: a run not checked here).
    pub(crate) fn new(limits: &[Option<Limits>]) -> Self {
        let first = limits.iter().flatten().next().copied();
        let shared = first
            .filter(|f| limits.iter().flatten().all(|l| l == f))
            .map(|f| Screen::new(&f));
        Self {
            each: limits
                .iter()
                .map(|l| Screen::new(&l.unwrap_or_default()))
                .collect(),
            shared,
            poison: vec![f64::NAN; limits.len()],
        }
    }

    /// Marks each run whose evaluation in the columns of `input` and `output` (`len`
    /// values each, run `i` in lane `i`) may fail a check; whether run `lane` clearly
    /// passes is then [`Screens::clear_lane`].
    pub(crate) fn clear(&mut self, layout: Layout, len: usize, input: &[f64], output: &[f64]) {
        let poison = &mut self.poison;
        let n = poison.len();
        if n < SCREENED_FROM {
            poison.fill(f64::NAN);
            return;
        }
        poison.fill(0.0);
        let inputs = input.chunks_exact(len.max(1)).take(layout.inputs);
        let values = output.chunks_exact(len.max(1)).take(layout.values);
        mark_non_finite(inputs.chain(values), poison);
        let (reach, j_theta, j_x) = (layout.values, layout.values + 3, layout.values + 6);
        let mark = |screen: &Screen, lanes: core::ops::Range<usize>, poison: &mut [f64]| {
            let at = |k: usize| part(output, len, k, lanes.clone());
            screen.mark(
                part(input, len, 1, lanes.clone()),
                core::array::from_fn(|k| at(reach + k)),
                core::array::from_fn(|k| at(j_theta + k)),
                core::array::from_fn(|k| at(j_x + k)),
                poison,
            );
        };
        match &self.shared {
            Some(screen) => mark(screen, 0..n, poison),
            None => {
                for (lane, (screen, p)) in self.each.iter().zip(poison.iter_mut()).enumerate() {
                    mark(screen, lane..lane + 1, core::slice::from_mut(p));
                }
            }
        }
    }

    /// Whether run `lane`'s evaluation clearly passes every check (at the last
    /// [`Screens::clear`]); a run it does not clear must be checked alone.
    pub(crate) fn clear_lane(&self, lane: usize) -> bool {
        self.poison.get(lane) == Some(&0.0)
    }
}

/// Lanes `lanes` of column `k` of `columns`, `len` values each (empty past the end).
fn part(columns: &[f64], len: usize, k: usize, lanes: core::ops::Range<usize>) -> &[f64] {
    let (start, end) = (k * len + lanes.start, k * len + lanes.end);
    columns.get(start..end).unwrap_or_default()
}

/// The `N` entries of a lane's outputs `o` from `at` (NaN past its end, which the
/// batches' layout tests exclude).
pub(crate) fn entries<const N: usize>(o: &[f64], at: usize) -> [f64; N] {
    o.get(at..at + N)
        .and_then(|e| e.try_into().ok())
        .unwrap_or([f64::NAN; N])
}
