//! Command-line interface. Degrees appear only here, labelled, at the edge.

mod base_params;
mod bench;
mod eval;
mod excite;
pub mod export_fmu;
mod export_mjcf;
mod faults;
mod identify;
mod pose;
mod precision;
mod regen;
mod replay;
mod reproduce;
mod simulate;
pub mod stdio;
mod sweep;
mod validate_identification;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand, ValueEnum};
use rsp_experiment::scenario::ControllerKind;
use rsp_model::{ModelParams, model_file};

#[derive(Debug, Parser)]
#[command(
    name = "rspm",
    version,
    about = "Dynamics and control of a 3-RCC spherical parallel manipulator"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Which implementation of the model evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Implementation {
    /// The numeric nalgebra reference.
    Numeric,
    /// The closed-form code generated from `generated/*.json`.
    Generated,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// Model file (TOML, docs/model-file.md); default: the built-in models/ankle-3rcc.toml.
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
}

impl ModelArgs {
    /// The model file named, if any.
    fn path(&self) -> Option<PathBuf> {
        self.model.clone()
    }

    /// Whether the built-in default model is meant.
    fn is_default(&self) -> bool {
        self.model.is_none()
    }

    fn load(&self) -> anyhow::Result<ModelParams> {
        Ok(match &self.model {
            Some(path) => model_file::load(path)?,
            None => model_file::load_default()?,
        })
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate the model on JSON lines {"x":[3],"xdot":[3],"xddot":[3]} (rad, rad/s, rad/s²).
    ///
    /// Writes one JSON line per input with theta, beta, j_sigma, h, c, c_xdot, g, hdot_xdot
    /// and tau (SI, radians; matrices as arrays of rows). Every component of x must lie
    /// within ±2π rad, of xdot within ±1e3 rad/s, of xddot within ±1e6 rad/s². A bad line
    /// yields {"line": N, "error": "..."} and the run goes on; the exit status is 1 if any
    /// failed. A line longer than 64 KiB (e.g. /dev/zero) is not JSON lines: reading stops
    /// there with an error and exit status 2.
    Eval(eval::Args),
    /// Inverse kinematics of one pose given in degrees.
    Ik(pose::IkArgs),
    /// Forward kinematics of one set of joint angles given in degrees.
    Fk(pose::FkArgs),
    /// Regenerate the JSON expression graphs from a model file (needs the pinned CasADi:
    /// `scripts/setup-python.sh`). Rebuild afterwards to compile them.
    Regen(regen::Args),
    /// Run a scenario file's closed-loop simulation: prints a table, writes a CSV per
    /// controller and results.json.
    Simulate(simulate::Args),
    /// Reproduce the paper's Table IV and the robustness runs: prints the tables and writes
    /// report.md with figures, and results.json.
    Reproduce(reproduce::Args),
    /// Inject every fault of a catalogue (sensor, actuators, spasm, late ticks, a reference
    /// beyond the range of motion) into Table V's case 1 for every controller, with and
    /// without the safety supervisor: writes faults.json (a row per run), report.md and a
    /// figure (docs/safety.md).
    Faults(faults::Args),
    /// Run a sweep file's perturbed runs (on every core, or one shard of a job array),
    /// writing rows.parquet, summary.json and report.md with figures (docs/sweep-file.md);
    /// `sweep merge` combines shards, `sweep case` writes one run as a scenario file.
    Sweep(sweep::Args),
    /// Write a run (a CSV of `rspm simulate`, or its output folder) as one self-contained
    /// HTML page: the robot in 3D at every frame, the desired pose as a ghost, the pose,
    /// error and torques, and the error-norm history (docs/replay.md).
    Replay(replay::Args),
    /// Time the generated model against the numeric reference and CasADi's own C, and one
    /// STBC tick: ns per call and ratios, in a few seconds.
    Bench(bench::Args),
    /// The generated model in single precision (f32) against the numeric reference over
    /// the workspace: max and RMS relative error per output of terms and ik.
    Precision(precision::Args),
    /// The base parameters of a model file: the combinations of its bodies' standard
    /// parameters (mass, first moment, inertia about O) and joint friction that the joint
    /// torques determine, with their formulas and values (docs/model.md §11).
    BaseParams(base_params::Args),
    /// Identify a robot from its log (a CSV of time, pose and torques; `simulate`'s run
    /// CSV is one): its base parameters by weighted least squares with their standard
    /// errors, and the physically consistent full set written as a model file that `regen`
    /// and `simulate` take (docs/identification.md).
    Identify(identify::Args),
    /// Design a motion for identification: a finite Fourier series per axis whose stacked
    /// base regressor is as well conditioned as the workspace, the joint-rate and torque
    /// limits and a patient's profile allow, written as a scenario file; reports the
    /// condition number before and after (docs/identification.md).
    Excite(excite::Args),
    /// Validate identification against a robot the fit never sees: the real robot of
    /// scenarios/identification/ logged at 0 to 0.1 % noise with an encoder's quantisation
    /// (on rsp-sim, and on other plants' logs), identified, its held-out torque error, and
    /// Table IV's upper-bound motion with STBC and CTC believing the nominal, the identified
    /// and the true model; and the patient's ankle from the momentum observer in Table V's
    /// four cases: writes report.md, validation.json and figures/ (docs/identification.md).
    ValidateIdentification(validate_identification::Args),
    /// Write the robot of a model file as a MuJoCo model (MJCF): the seven bodies, the
    /// revolute joints, the loops closed by equality constraints, motors on the proximal
    /// joints (docs/python.md).
    ExportMjcf(export_mjcf::Args),
    /// Write a scenario's controller or plant as an FMI 2.0 co-simulation unit (an .fmu for
    /// Simulink, OpenModelica, ADAMS or fmpy): the controller inputs the measured pose and
    /// rates and outputs the torques; the plant inputs the torques and outputs the pose
    /// (docs/fmi.md).
    ExportFmu(export_fmu::Args),
}

impl Command {
    /// Whether the command prints its result on standard output.
    fn writes_to_stdout(&self) -> bool {
        match self {
            Command::Regen(_) | Command::Replay(_) => false,
            Command::ExportMjcf(args) => args.to_stdout(),
            Command::Sweep(args) => args.to_stdout(),
            _ => true,
        }
    }
}

/// The parser of a controller's name (`--controller NAME`), listing every name.
fn controller_kind() -> impl TypedValueParser<Value = ControllerKind> {
    PossibleValuesParser::new(ControllerKind::EVERY.map(ControllerKind::name))
        .try_map(|name| ControllerKind::from_name(&name).ok_or("not a controller"))
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    if cli.command.writes_to_stdout() {
        // Refused before any work rather than after it.
        stdio::stdout()?;
    }
    match cli.command {
        Command::Eval(args) => eval::run(&args),
        Command::Ik(args) => pose::ik(&args),
        Command::Fk(args) => pose::fk(&args),
        Command::Regen(args) => regen::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Faults(args) => faults::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Replay(args) => replay::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Precision(args) => precision::run(&args),
        Command::BaseParams(args) => base_params::run(&args),
        Command::Identify(args) => identify::run(&args),
        Command::Excite(args) => excite::run(&args),
        Command::ValidateIdentification(args) => validate_identification::run(&args),
        Command::ExportMjcf(args) => export_mjcf::run(&args),
        Command::ExportFmu(args) => export_fmu::run(&args),
    }
}
