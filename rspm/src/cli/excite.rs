//! `rspm excite`: a motion designed for identification, written as a scenario file whose
//! trajectory is a finite Fourier series per axis (docs/identification.md).

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, anyhow, bail};
use rsp_experiment::output::{self, Inputs};
use rsp_experiment::scenario::{self, profile};
use rsp_identify::excite::{Design, Evaluated, Excitation, Limits, excite};
use rsp_model::workspace_box;
use rsp_runtime::Vec3;
use rsp_runtime::safety::Range;
use serde_json::json;

/// The share of the workspace box the motion stays in without a patient's profile: the
/// rest is room for the tracking error.
const BOX_SHARE: f64 = 0.9;

/// The share of a patient's soft range, `max_speed` and `max_acceleration` the motion keeps
/// to: the supervisor's shaping caps the speed at 95 % of `max_speed` and slows the motion
/// near the soft ends (docs/safety.md); within 80 % of each, the designed motion runs as
/// designed (`rspm/tests/it/excite_cli.rs` runs it supervised).
const PROFILE_SHARE: f64 = 0.8;

/// The scenario's control rate [Hz], at which the motion is checked.
const CONTROL_RATE_HZ: f64 = 1000.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArgs,
    /// A patient's profile (docs/safety.md): the motion stays within 80 % of its soft range,
    /// max_speed and max_acceleration and within its max_torque, and the scenario runs
    /// under the safety supervisor with it. Without one the motion stays in 90 % of the
    /// workspace box.
    #[arg(long, value_name = "PATIENT.toml")]
    profile: Option<PathBuf>,
    /// The largest actuated joint rate |thetadot_i| [deg/s].
    #[arg(long, default_value_t = 120.0, value_name = "DEG_S")]
    max_joint_rate_deg_s: f64,
    /// The largest actuator torque [N·m] of the nominal model's inverse dynamics along the
    /// motion (the lower of this and a profile's max_torque).
    #[arg(long, default_value_t = 5.0, value_name = "NM")]
    torque_limit_nm: f64,
    /// The series' base frequency [Hz]: the motion repeats every 1/f0.
    #[arg(long, default_value_t = Design::default().base_hz, value_name = "HZ")]
    base_hz: f64,
    /// Harmonics per axis (1 to 20).
    #[arg(long, default_value_t = Design::default().harmonics, value_name = "N")]
    harmonics: usize,
    /// Periods after the smooth start.
    #[arg(long, default_value_t = 2, value_name = "N",
          value_parser = clap::value_parser!(u32).range(1..=1000))]
    periods: u32,
    /// The smooth start's duration [s].
    #[arg(long, default_value_t = Design::default().ramp_s, value_name = "S")]
    ramp_s: f64,
    /// The search's iterations (Nelder–Mead steps).
    #[arg(long, default_value_t = Design::default().iterations, value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    iterations: u64,
    /// The seed of the starting coefficients.
    #[arg(long, default_value_t = Design::default().seed, value_name = "SEED")]
    seed: u64,
    /// The scenario's plant (its `plant_model`; default: the model file the motion is
    /// designed for), e.g. a simulated "real robot" whose log is to be identified. With
    /// `--model` too, the scenario's controllers believe `--model`'s robot.
    #[arg(long, value_name = "FILE")]
    plant: Option<PathBuf>,
    /// The scenario's name.
    #[arg(long, default_value = "excite", value_name = "NAME")]
    name: String,
    /// Where to write the scenario file (TOML, docs/scenario-file.md).
    #[arg(long, value_name = "SCENARIO.toml")]
    out: PathBuf,
    /// Print the report as one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    if args.plant.is_some() && args.model.is_default() {
        bail!(
            "--plant needs --model: the scenario's controllers believe the model file the \
             motion is designed for (the built-in default robot is models/ankle-3rcc.toml in \
             the repository)"
        );
    }
    for (flag, value) in [
        ("--torque-limit-nm", args.torque_limit_nm),
        ("--max-joint-rate-deg-s", args.max_joint_rate_deg_s),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            bail!("{flag} {value}: a limit is a positive number");
        }
    }
    let nominal = args.model.load()?;
    // The scenario's folder, made first: its paths are written relative to it, and it is
    // read back from there before it is written.
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let workspace = workspace_box::half_widths();
    let patient = match &args.profile {
        // The loader's reason names the file and its field.
        Some(path) => Some(
            profile::load(path, &path.display().to_string(), &workspace)
                .map_err(|p| anyhow!("{}", p.reason))?,
        ),
        None => None,
    };
    let joint_rate = args.max_joint_rate_deg_s.to_radians();
    let limits = Limits {
        range: patient.map_or(Range::symmetric(BOX_SHARE * workspace), |p| Range {
            lower: PROFILE_SHARE * p.soft.lower,
            upper: PROFILE_SHARE * p.soft.upper,
        }),
        max_speed: patient.map_or(Vec3::repeat(f64::INFINITY), |p| PROFILE_SHARE * p.max_speed),
        max_acceleration: patient.map_or(Vec3::repeat(f64::INFINITY), |p| {
            PROFILE_SHARE * p.max_acceleration
        }),
        max_joint_rate: Vec3::repeat(joint_rate),
        max_torque: patient.map_or(Vec3::repeat(args.torque_limit_nm), |p| {
            p.max_torque.inf(&Vec3::repeat(args.torque_limit_nm))
        }),
    };
    let design = Design {
        base_hz: args.base_hz,
        harmonics: args.harmonics,
        ramp_s: args.ramp_s,
        duration_s: args.ramp_s + f64::from(args.periods) / args.base_hz,
        check_hz: CONTROL_RATE_HZ,
        iterations: args.iterations,
        seed: args.seed,
        ..Design::default()
    };
    let excitation = excite(&nominal, &limits, &design).context("no excitation designed")?;
    let text = scenario_text(args, &design, &excitation, &nominal.name)?;
    // The scenario is read back as `simulate` reads it before it is written.
    let base = args.out.parent().unwrap_or(Path::new(""));
    scenario::parse(&text, &args.out.display().to_string(), base)
        .context("the designed scenario does not load")?;
    let mut inputs: Vec<PathBuf> = args.model.path().into_iter().collect();
    inputs.extend(args.profile.clone());
    inputs.extend(args.plant.clone());
    output::write_file(&args.out, text.as_bytes(), &Inputs::of(&inputs))?;
    let mut out = super::stdio::stdout()?;
    if args.json {
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&report_json(&excitation, &limits, &design))?
        )?;
    } else {
        print_report(&mut out, args, &excitation, &limits, &design)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `path` as written in a file in the folder `dir`: relative to it when both resolve,
/// otherwise absolute.
fn relative_to(path: &Path, dir: &Path) -> anyhow::Result<String> {
    let target = path
        .canonicalize()
        .with_context(|| format!("{} cannot be resolved", path.display()))?;
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let Ok(from) = dir.canonicalize() else {
        return Ok(target.display().to_string());
    };
    let common = from
        .components()
        .zip(target.components())
        .take_while(|(a, b)| a == b)
        .count();
    let mut relative = PathBuf::new();
    for _ in from.components().skip(common) {
        relative.push("..");
    }
    relative.extend(target.components().skip(common));
    Ok(relative.display().to_string())
}

/// The scenario file of `excitation`: CTC tracks the designed motion on the model file's
/// robot (the plant a lab replaces by its own), under the patient's supervisor if any.
fn scenario_text(
    args: &Args,
    design: &Design,
    excitation: &Excitation,
    model_name: &str,
) -> anyhow::Result<String> {
    let dir = args.out.parent().unwrap_or(Path::new(""));
    let designed = &excitation.designed;
    let mut s = String::new();
    writeln!(
        s,
        "# Designed by `rspm excite` for the model `{model_name}`: {} harmonics on {} Hz per \
         axis, whose column-scaled base regressor ({} base parameters, sampled at {} Hz) has \
         the condition number {:.2} (the seeded start's: {:.2}); docs/identification.md.",
        design.harmonics,
        design.base_hz,
        excitation.base_parameters,
        design.check_hz,
        designed.condition,
        excitation.start.condition
    )?;
    writeln!(s, "schema = {}", scenario::schema::SCHEMA_VERSION)?;
    writeln!(s, "name = {}", toml_string(&args.name))?;
    if let Some(model) = args.plant.clone().or_else(|| args.model.path()) {
        writeln!(
            s,
            "plant_model = {}",
            toml_string(&relative_to(&model, dir)?)
        )?;
    }
    // On another plant the controllers believe the model the motion was designed for,
    // as a lab's controller believes its nominal model (`run` refuses a plant without it).
    let believed = args.model.path().filter(|_| args.plant.is_some());
    writeln!(s, "duration_s = {:?}", design.duration_s)?;
    writeln!(s, "control_rate_hz = {:?}", design.check_hz)?;
    writeln!(s, "controllers = [\"ctc\"]")?;
    if let Some(model) = believed {
        writeln!(
            s,
            "\n[controller_model]\nmodel = {}",
            toml_string(&relative_to(&model, dir)?)
        )?;
    }
    if let Some(profile) = &args.profile {
        writeln!(
            s,
            "\n[safety]\nprofile = {}",
            toml_string(&relative_to(profile, dir)?)
        )?;
    }
    writeln!(s, "\n[trajectory]\nramp_s = {:?}", design.ramp_s)?;
    for (axis, terms) in ["phi", "theta", "psi"]
        .iter()
        .zip(&designed.trajectory.axes)
    {
        for term in terms {
            writeln!(
                s,
                "[[trajectory.terms]]\naxis = \"{axis}\"\namplitude_deg = {:?}\nfrequency_hz = \
                 {:?}\nphase_deg = {:?}",
                term.amplitude.to_degrees(),
                term.frequency,
                term.phase.to_degrees()
            )?;
        }
    }
    Ok(s)
}

/// A TOML basic string.
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

fn degrees(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z].map(f64::to_degrees)
}

fn evaluated_json(e: &Evaluated) -> serde_json::Value {
    json!({
        "condition": e.condition,
        "load": e.load,
        "x_min_deg": degrees(&e.peaks.x_min),
        "x_max_deg": degrees(&e.peaks.x_max),
        "xdot_deg_s": degrees(&e.peaks.xdot),
        "xddot_deg_s2": degrees(&e.peaks.xddot),
        "thetadot_deg_s": degrees(&e.peaks.thetadot),
        "tau_nm": e.peaks.tau.as_slice(),
    })
}

fn report_json(excitation: &Excitation, limits: &Limits, design: &Design) -> serde_json::Value {
    json!({
        "base_parameters": excitation.base_parameters,
        "harmonics": design.harmonics,
        "base_hz": design.base_hz,
        "duration_s": design.duration_s,
        "evaluations": excitation.evaluations,
        "start": evaluated_json(&excitation.start),
        "designed": evaluated_json(&excitation.designed),
        "limits": {
            "range_lower_deg": degrees(&limits.range.lower),
            "range_upper_deg": degrees(&limits.range.upper),
            "max_speed_deg_s": degrees(&limits.max_speed).map(|v| v.is_finite().then_some(v)),
            "max_acceleration_deg_s2": degrees(&limits.max_acceleration).map(|v| v.is_finite().then_some(v)),
            "max_joint_rate_deg_s": degrees(&limits.max_joint_rate),
            "max_torque_nm": limits.max_torque.as_slice(),
        },
    })
}

fn print_report(
    out: &mut impl Write,
    args: &Args,
    excitation: &Excitation,
    limits: &Limits,
    design: &Design,
) -> std::io::Result<()> {
    let (start, designed) = (&excitation.start, &excitation.designed);
    writeln!(
        out,
        "Excitation: {} harmonics on {} Hz per axis, {} s ({} s start), {} evaluations of the \
         search.\nCondition number of the column-scaled base regressor ({} base parameters, \
         at {} Hz over the motion): seeded start {:.2}, designed {:.2}.\n",
        design.harmonics,
        design.base_hz,
        design.duration_s,
        design.ramp_s,
        excitation.evaluations,
        excitation.base_parameters,
        design.check_hz,
        start.condition,
        designed.condition
    )?;
    writeln!(
        out,
        "| peak (phi, theta, psi or joints 1-3) | limit | seeded start | designed |\n| --- | --- | --- | --- |"
    )?;
    let v = |v: &Vec3| format!("{:.2}, {:.2}, {:.2}", v.x, v.y, v.z);
    let d = |x: &Vec3| v(&x.map(f64::to_degrees));
    let rows = [
        (
            "lowest pose [deg]",
            d(&limits.range.lower),
            d(&start.peaks.x_min),
            d(&designed.peaks.x_min),
        ),
        (
            "highest pose [deg]",
            d(&limits.range.upper),
            d(&start.peaks.x_max),
            d(&designed.peaks.x_max),
        ),
        (
            "max |xdot| [deg/s]",
            d(&limits.max_speed),
            d(&start.peaks.xdot),
            d(&designed.peaks.xdot),
        ),
        (
            "max |xddot| [deg/s²]",
            d(&limits.max_acceleration),
            d(&start.peaks.xddot),
            d(&designed.peaks.xddot),
        ),
        (
            "max |thetadot| [deg/s]",
            d(&limits.max_joint_rate),
            d(&start.peaks.thetadot),
            d(&designed.peaks.thetadot),
        ),
        (
            "max |tau| [N·m]",
            v(&limits.max_torque),
            v(&start.peaks.tau),
            v(&designed.peaks.tau),
        ),
    ];
    for (what, limit, a, b) in rows {
        writeln!(out, "| {what} | {limit} | {a} | {b} |")?;
    }
    writeln!(
        out,
        "\nThe tightest limit is at {:.1} % (start {:.1} %). Wrote {}: `rspm simulate \
         --scenario {} --out DIR` runs it.",
        100.0 * designed.load,
        100.0 * start.load,
        args.out.display(),
        args.out.display()
    )
}
