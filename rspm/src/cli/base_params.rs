//! `rspm base-params`: the base parameters of a model file, with their formulas in the
//! standard parameters and their values for the file's bodies and friction
//! (`rsp_model::base_parameters` says how they are found).

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use rsp_model::base_parameters::{
    BaseParameters, PIVOT_TIE, RANK_TOLERANCE, Sampling, ZERO_COLUMN,
};
use rsp_model::params::{STANDARD_PARAMETER_UNITS, STANDARD_PARAMETERS};
use rsp_model::regressor::GeneratedRegressor;
use serde_json::json;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArgs,
    /// Seeded states the regressor is stacked over (24 to 100,000: at least twice as many
    /// equations as standard parameters).
    #[arg(long, default_value_t = Sampling::DEFAULT_STATES, value_name = "N",
          value_parser = clap::value_parser!(u32).range(24..=100_000))]
    states: u32,
    /// The states' seed.
    #[arg(long, default_value_t = Sampling::default().seed, value_name = "SEED")]
    seed: u64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let params = args.model.load()?;
    let sampling = Sampling {
        states: args.states as usize,
        seed: args.seed,
        ..Sampling::default()
    };
    let base = BaseParameters::of(&GeneratedRegressor::new(&params), &sampling)
        .context("the base parameters cannot be found")?;
    let values = base.values(&params.standard_parameters());
    let formulas = base.formulas();
    let mut out = super::stdio::stdout()?;
    let unit = |k: usize| STANDARD_PARAMETER_UNITS[k];
    if args.json {
        let parameters: Vec<_> = base
            .parameters
            .iter()
            .zip(&formulas)
            .zip(values.iter())
            .zip(&base.pivots)
            .map(|(((b, formula), value), pivot)| {
                json!({
                    "lead": STANDARD_PARAMETERS[b.lead],
                    "units": unit(b.lead),
                    "formula": formula,
                    "terms": b.terms.iter().map(|(k, c)| json!({
                        "parameter": STANDARD_PARAMETERS[*k],
                        "coefficient": c,
                    })).collect::<Vec<_>>(),
                    "value": value,
                    "pivot": pivot,
                })
            })
            .collect();
        let report = json!({
            "model": params.name,
            "standard_parameters": STANDARD_PARAMETERS.len(),
            "base_parameters": base.len(),
            "states": base.states,
            "seed": sampling.seed,
            "rank_tolerance": RANK_TOLERANCE,
            "zero_column_tolerance": ZERO_COLUMN,
            "pivot_tie_tolerance": PIVOT_TIE,
            "pivots": base.pivots,
            "unidentifiable": base.unidentifiable.iter().map(|k| STANDARD_PARAMETERS[*k]).collect::<Vec<_>>(),
            "parameters": parameters,
        });
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        out,
        "Base parameters of `{}`: {} of the {} standard parameters' combinations are determined \
         by the joint torques.\n\nFound by QR with column pivoting of the regressor stacked over {} \
         seeded states (seed {}; poses in the workspace box, rates to {} rad/s, accelerations to \
         {} rad/s²): a column below {ZERO_COLUMN:e} of the largest column's norm is zero; after \
         scaling the others to unit norm, a pivot at or below {RANK_TOLERANCE:e} is a dependent \
         column, and of remaining columns whose norms are within {PIVOT_TIE:e} of the largest the \
         first standard parameter's leads. The pivots fall from {:.3e} (the last base parameter's) to {:.3e} (the first \
         dependent column's).\n",
        params.name,
        base.len(),
        STANDARD_PARAMETERS.len(),
        base.states,
        sampling.seed,
        sampling.rate,
        sampling.acceleration,
        base.pivots
            .get(base.len().wrapping_sub(1))
            .copied()
            .unwrap_or(f64::NAN),
        base.pivots.get(base.len()).copied().unwrap_or(0.0),
    )?;
    writeln!(
        out,
        "| # | base parameter | value | unit | pivot |\n| --- | --- | --- | --- | --- |"
    )?;
    // In the standard parameters' order, so that each body's combinations stand together.
    for (row, i) in base.by_lead().into_iter().enumerate() {
        writeln!(
            out,
            "| {} | {} | {:.6e} | {} | {:.3e} |",
            row + 1,
            formulas[i],
            values[i],
            unit(base.parameters[i].lead),
            base.pivots[i]
        )?;
    }
    let unidentifiable: Vec<&str> = base
        .unidentifiable
        .iter()
        .map(|k| STANDARD_PARAMETERS[*k])
        .collect();
    writeln!(
        out,
        "\nNo effect on the torques at all (zero columns): {}.",
        unidentifiable.join(", ")
    )?;
    Ok(ExitCode::SUCCESS)
}
