//! `rspm bench`'s batch section: ns per state of one function over the 4,000 seeded batch
//! states ([`rsp_model::bench_inputs::batch_states`]), through `rsp_runtime::batch` at every lane width
//! this CPU runs, beside per-state loops over the same states (the scalar function, CasADi's
//! C in both builds), all taking turns in the same rounds.

use std::cell::RefCell;
use std::hint::black_box;
use std::io::Write;

use rsp_model::bench_inputs::Soa;
use rsp_runtime::batch::{Kernel, Width};
use serde_json::json;

use super::{Case, median, race, ratio};

/// The rounds of one function's batch figures, each in ns per state.
pub(super) struct Row {
    /// The batch driver at each width the CPU runs, narrowest first.
    widths: Vec<(Width, Vec<f64>)>,
    /// The per-state loops by name; `None` where not built (CasADi's C without `casadi-c`).
    loops: Vec<(&'static str, Option<Vec<f64>>)>,
}

/// A case that evaluates `K` over all of `soa`'s states at `width` per pass, counted per
/// state, so that [`race`] reports ns per state. The widths share one `soa`: a caller
/// evaluating batch after batch reuses its buffers, and so do the cases.
fn width_case<'a, K: Kernel<I, O>, const I: usize, const O: usize>(
    width: Width,
    soa: &'a RefCell<Soa<I, O>>,
    passes: usize,
) -> anyhow::Result<Case<'a>> {
    // Checked once here: the buffers and the width do not change between passes.
    soa.borrow_mut()
        .run::<K>(width)
        .map_err(|e| anyhow::anyhow!("batch {} at {width}: {e}", K::NAME))?;
    let len = soa.borrow().len().max(1);
    Ok(Case {
        calls: passes * len,
        run: Box::new(move |n: usize| {
            let mut soa = soa.borrow_mut();
            for _ in 0..n / len {
                let _ = black_box(soa.run::<K>(black_box(width)));
            }
        }),
    })
}

/// Times `K` over `points` at every available width, and `loops` (each a per-state case
/// of `passes · points.len()` calls over the same states), in `rounds` rounds.
///
/// # Errors
/// A batch the driver refuses (it would not have been measured).
pub(super) fn measure<'a, K: Kernel<I, O>, const I: usize, const O: usize>(
    rounds: usize,
    passes: usize,
    points: &[[f64; I]],
    loops: Vec<(&'static str, Option<Case<'a>>)>,
) -> anyhow::Result<Row> {
    let soa = RefCell::new(Soa::<I, O>::new(points));
    let widths: Vec<Width> = Width::ALL.into_iter().filter(|w| w.available()).collect();
    let mut cases = widths
        .iter()
        .map(|&w| width_case::<K, I, O>(w, &soa, passes))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let names: Vec<(&'static str, bool)> = loops.iter().map(|(n, c)| (*n, c.is_some())).collect();
    cases.extend(loops.into_iter().filter_map(|(_, c)| c));
    let mut times = race(rounds, &mut cases).into_iter();
    let widths = widths.into_iter().zip(times.by_ref()).collect::<Vec<_>>();
    let loops = names
        .into_iter()
        .map(|(name, built)| (name, if built { times.next() } else { None }))
        .collect();
    Ok(Row { widths, loops })
}

impl Row {
    /// `{"widths": {name: ns}, <loop>: ns or null, "ratios": {"<loop>_over_<width>": r}}`.
    pub(super) fn json(&self) -> serde_json::Value {
        let mut row = serde_json::Map::new();
        row.insert(
            "widths".to_owned(),
            self.widths
                .iter()
                .map(|(w, t)| (w.name().to_owned(), json!(median(t.clone()))))
                .collect::<serde_json::Map<_, _>>()
                .into(),
        );
        let mut ratios = serde_json::Map::new();
        for (name, times) in &self.loops {
            row.insert((*name).to_owned(), json!(times.clone().map(median)));
            for (w, t) in &self.widths {
                ratios.insert(
                    format!("{name}_over_{}", w.name()),
                    json!(times.as_ref().map(|l| ratio(l, t))),
                );
            }
        }
        row.insert("ratios".to_owned(), ratios.into());
        row.into()
    }

    /// One line of ns per state, then one of each loop's ratio to the widest width.
    pub(super) fn print(&self, out: &mut impl Write, name: &str) -> std::io::Result<()> {
        write!(out, "{name:<16}")?;
        for (w, t) in &self.widths {
            write!(out, " {:>7}: {:>5.1}", w.name(), median(t.clone()))?;
        }
        for (loop_name, times) in &self.loops {
            let ns = times
                .clone()
                .map_or("–".to_owned(), |t| format!("{:.1}", median(t)));
            write!(out, "   {loop_name}: {ns}")?;
        }
        writeln!(out)?;
        if let Some((w, widest)) = self.widths.last() {
            write!(out, "{:<16} over {}:", "", w.name())?;
            for (loop_name, times) in &self.loops {
                let r = times
                    .as_ref()
                    .map_or("–".to_owned(), |t| format!("{:.2}x", ratio(t, widest)));
                write!(out, "   {loop_name} {r}")?;
            }
            writeln!(out)?;
        }
        Ok(())
    }
}
