//! `rspm identify`: a robot's standard parameters from its log, written as a model file
//! (docs/identification.md).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use rsp_experiment::output::{self, Inputs};
use rsp_identify::log::RobotLog;
use rsp_identify::{
    BaseRow, Identification, Options, TorqueTiming, identify, model_out, prediction_error,
};
use rsp_model::model_file;
use serde_json::json;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The log: `rspm simulate`'s CSV, or any CSV with the columns t_s, x_phi_rad,
    /// x_theta_rad, x_psi_rad, tau1_nm, tau2_nm, tau3_nm (and optionally the xdot_*_rad_s
    /// rates); docs/identification.md.
    #[arg(value_name = "RUN.csv")]
    run: PathBuf,
    #[command(flatten)]
    model: super::ModelArgs,
    /// Where to write the identified model file (TOML, docs/model-file.md).
    #[arg(long, value_name = "IDENTIFIED.toml")]
    out: PathBuf,
    /// A second log of the same robot, not fitted: the identified and the nominal model's
    /// torque prediction error on it.
    #[arg(long, value_name = "HELD_OUT.csv")]
    validate: Option<PathBuf>,
    /// The zero-phase filter's cut-off [Hz].
    #[arg(long, default_value_t = Options::default().cutoff_hz, value_name = "HZ")]
    cutoff_hz: f64,
    /// What the torque columns hold: `held` from each sample to the next (a digital
    /// controller's zero-order hold, as `simulate` writes them), or `sampled` at each
    /// sample's instant.
    #[arg(long, default_value = "held", value_name = "TIMING", value_parser = ["held", "sampled"])]
    torques: String,
    /// The identified model's name (default: the nominal's with `-identified`).
    #[arg(long, value_name = "NAME")]
    name: Option<String>,
    /// Print the report as one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (nominal_text, origin) = match args.model.path() {
        Some(path) => (model_file::read(&path)?, path.display().to_string()),
        None => (
            model_file::DEFAULT_TEXT.to_owned(),
            model_file::DEFAULT_ORIGIN.to_owned(),
        ),
    };
    let nominal_file = model_file::parse(&nominal_text, &origin)?;
    let nominal = model_file::load_str(&nominal_text, &origin)?;
    let options = Options {
        cutoff_hz: args.cutoff_hz,
        torques: if args.torques == "sampled" {
            TorqueTiming::Sampled
        } else {
            TorqueTiming::Held
        },
        ..Options::default()
    };
    let log = RobotLog::read(&args.run)?;
    let id = identify(&log, &nominal, &options)
        .with_context(|| format!("{} cannot be identified", args.run.display()))?;
    let name = args
        .name
        .clone()
        .unwrap_or_else(|| format!("{}-identified", nominal.name));
    let description = format!(
        "Identified by `rspm identify` from {} (sha256 {}, {} samples at {} Hz, zero-phase \
         Butterworth at {} Hz) starting from the model `{}`: {} base parameters by weighted \
         least squares, the physically consistent full set nearest the nominal one.",
        log.file,
        log.sha256,
        log.len(),
        (1.0 / log.step()).round(),
        options.cutoff_hz,
        nominal.name,
        id.base.len(),
    );
    let text = model_out::model_file_text(&nominal_file, &id.identified, &name, description)?;
    // The held-out log is read and predicted before anything is written.
    let held_out = match &args.validate {
        Some(path) => {
            let log = RobotLog::read(path)?;
            Some((
                prediction_error(&nominal, &log, &options)?,
                prediction_error(&id.identified, &log, &options)?,
            ))
        }
        None => None,
    };
    let mut inputs = vec![args.run.clone()];
    inputs.extend(args.model.path());
    inputs.extend(args.validate.clone());
    output::write_file(&args.out, text.as_bytes(), &Inputs::of(&inputs))?;
    let mut out = super::stdio::stdout()?;
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&report_json(&id, held_out))?
        )?;
    } else {
        print_report(
            &mut out,
            &args.out.display().to_string(),
            &log,
            &id,
            held_out,
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

fn report_json(id: &Identification, held_out: Option<([f64; 3], [f64; 3])>) -> serde_json::Value {
    json!({
        "samples": id.estimate.samples,
        "condition": id.estimate.condition,
        "joint_sigma_nm": id.estimate.joint_sigma,
        "fit_nrmse": id.fit_nrmse,
        "base_parameters": id.rows().iter().map(|BaseRow { formula, unit, nominal, estimate, sigma, consistent, .. }| json!({
            "formula": formula, "units": unit, "nominal": nominal, "estimate": estimate,
            "sigma": sigma, "consistent": consistent,
        })).collect::<Vec<_>>(),
        "consistent": {
            "worst_sigma": id.consistent.worst_sigma,
            "min_pseudo_inertia_eigenvalue": id.consistent.min_eigenvalue,
            "iterations": id.consistent.iterations,
        },
        "held_out_nrmse": held_out.map(|(nominal, identified)| json!({
            "nominal": nominal, "identified": identified,
        })),
    })
}

fn print_report(
    out: &mut impl Write,
    written: &str,
    log: &RobotLog,
    id: &Identification,
    held_out: Option<([f64; 3], [f64; 3])>,
) -> std::io::Result<()> {
    writeln!(
        out,
        "Identified from {} ({} samples at {} Hz; {} fitted): {} base parameters, the weighted, \
         column-scaled regressor's condition number {:.1}.\n",
        log.file,
        log.len(),
        (1.0 / log.step()).round(),
        id.estimate.samples,
        id.base.len(),
        id.estimate.condition
    )?;
    writeln!(
        out,
        "| base parameter | unit | nominal | estimate ± σ | consistent set |\n| --- | --- | --- | --- | --- |"
    )?;
    for BaseRow {
        formula,
        unit,
        nominal,
        estimate,
        sigma,
        consistent,
        ..
    } in id.rows()
    {
        writeln!(
            out,
            "| {formula} | {unit} | {nominal:.6e} | {estimate:.6e} ± {sigma:.2e} | {consistent:.6e} |"
        )?;
    }
    let [a, b, c] = id.estimate.joint_sigma;
    let [f1, f2, f3] = id.fit_nrmse;
    writeln!(
        out,
        "\nResidual σ per joint: {a:.3e}, {b:.3e}, {c:.3e} N·m. The consistent set (every body's \
         pseudo-inertia positive definite, friction non-negative; {} iterations) lies within \
         {:.2} σ of the estimate, and predicts the fitted torques to an NRMSE of {f1:.3e}, \
         {f2:.3e}, {f3:.3e}.",
        id.consistent.iterations, id.consistent.worst_sigma
    )?;
    if let Some((nominal, identified)) = held_out {
        writeln!(
            out,
            "Held-out log, torque NRMSE per joint: nominal {:.3e}, {:.3e}, {:.3e}; identified \
             {:.3e}, {:.3e}, {:.3e}.",
            nominal[0], nominal[1], nominal[2], identified[0], identified[1], identified[2]
        )?;
    }
    writeln!(out, "Wrote {written}.")
}
