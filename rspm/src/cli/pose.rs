//! `rspm ik` and `rspm fk`: one pose at a terminal, in degrees.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::io::Write;
use std::process::ExitCode;

use anyhow::anyhow;
use clap::ArgAction;
use rsp_model::NumericModel;
use rsp_runtime::{Model, Vec3};

use super::ModelArgs;

/// The largest magnitude of an angle on these command lines [deg]: one turn either way.
/// Anything beyond is a slip (radians are never that large, degrees need not be).
pub const MAX_ABS_DEG: f64 = 360.0;

#[derive(Debug, clap::Args)]
pub struct IkArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Platform angle phi [deg] (XYZ Euler; inversion), within ±360°.
    #[arg(value_name = "PHI_DEG", value_parser = angle_deg, allow_negative_numbers = true)]
    phi_deg: f64,
    /// Platform angle theta [deg] (dorsiflexion), within ±360°.
    #[arg(value_name = "THETA_DEG", value_parser = angle_deg, allow_negative_numbers = true)]
    theta_deg: f64,
    /// Platform angle psi [deg] (adduction), within ±360°.
    #[arg(value_name = "PSI_DEG", value_parser = angle_deg, allow_negative_numbers = true)]
    psi_deg: f64,
}

#[derive(Debug, clap::Args)]
pub struct FkArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Actuated joint angle Theta_1 [deg], within ±360°.
    #[arg(value_name = "THETA1_DEG", value_parser = angle_deg, allow_negative_numbers = true)]
    theta1_deg: f64,
    /// Actuated joint angle Theta_2 [deg], within ±360°.
    #[arg(value_name = "THETA2_DEG", value_parser = angle_deg, allow_negative_numbers = true)]
    theta2_deg: f64,
    /// Actuated joint angle Theta_3 [deg], within ±360°.
    #[arg(value_name = "THETA3_DEG", value_parser = angle_deg, allow_negative_numbers = true)]
    theta3_deg: f64,
    /// Initial guess for the pose phi theta psi [deg] (default: home, then 26 others
    /// until one solves).
    #[arg(
        long,
        num_args = 3,
        value_names = ["PHI", "THETA", "PSI"],
        value_parser = angle_deg,
        action = ArgAction::Set,
        allow_negative_numbers = true
    )]
    guess_deg: Option<Vec<f64>>,
}

/// Parses one angle [deg]: a finite number within ±[`MAX_ABS_DEG`].
fn angle_deg(text: &str) -> Result<f64, String> {
    let text = text.trim();
    let value: f64 = text.parse().map_err(|_| "not a number".to_owned())?;
    if !value.is_finite() {
        return Err(format!("{text} is not a finite angle"));
    }
    if value.abs() > MAX_ABS_DEG {
        return Err(format!(
            "{text}° lies outside ±{MAX_ABS_DEG}° (one turn either way)"
        ));
    }
    Ok(value)
}

fn radians(degrees: [f64; 3]) -> Vec3 {
    Vec3::from(degrees.map(f64::to_radians))
}

fn degrees(v: &Vec3) -> String {
    // `+ 0.0` prints −0 as 0.
    let d = v.map(|a| a.to_degrees() + 0.0);
    format!("{:>10.4} {:>10.4} {:>10.4}", d.x, d.y, d.z)
}

/// Prints the pose's kinematics; a closed standard output is an error, not a panic.
fn report(model: &NumericModel, x: &Vec3) -> anyhow::Result<()> {
    let k = model.kinematics(x)?;
    let mut out = super::stdio::stdout()?;
    writeln!(out, "model         {}", model.params().name)?;
    writeln!(out, "x [deg]       {}", degrees(x))?;
    writeln!(out, "Theta [deg]   {}", degrees(&k.theta))?;
    writeln!(out, "beta [deg]    {}", degrees(&k.beta))?;
    writeln!(out, "J_sigma (thetadot = J_sigma · xdot, rows per limb)")?;
    for row in k.j_sigma.row_iter() {
        writeln!(
            out,
            "              {:>10.6} {:>10.6} {:>10.6}",
            row[0], row[1], row[2]
        )?;
    }
    Ok(())
}

pub fn ik(args: &IkArgs) -> anyhow::Result<ExitCode> {
    let model = NumericModel::new(args.model.load()?);
    let x = radians([args.phi_deg, args.theta_deg, args.psi_deg]);
    report(&model, &x)?;
    Ok(ExitCode::SUCCESS)
}

pub fn fk(args: &FkArgs) -> anyhow::Result<ExitCode> {
    let model = NumericModel::new(args.model.load()?);
    let theta = radians([args.theta1_deg, args.theta2_deg, args.theta3_deg]);
    let x = match args.guess_deg.as_deref() {
        None => fk_from_starting_guesses(&model, &theta)?,
        Some(values) => {
            let guess = radians(
                values
                    .try_into()
                    .map_err(|_| anyhow!("--guess-deg takes 3 angles, got {}", values.len()))?,
            );
            model.forward_kinematics(&theta, &guess)?
        }
    };
    report(&model, &principal(&x))?;
    Ok(ExitCode::SUCCESS)
}

/// The angle of the starting guesses of `fk` without `--guess-deg` [deg].
const GUESS_STEP_DEG: f64 = 30.0;

/// The starting guesses of `fk` without `--guess-deg` [rad]: home, then every other
/// combination of −[`GUESS_STEP_DEG`], 0 and +[`GUESS_STEP_DEG`] per angle, those that
/// turn fewer axes first (27 in all). Newton's method from home alone can end on a
/// singular or another working mode's pose where the pose itself is regular.
fn starting_guesses() -> Vec<Vec3> {
    let level = |digit: usize| [0.0, -GUESS_STEP_DEG, GUESS_STEP_DEG][digit % 3];
    let mut guesses: Vec<Vec3> = (0..27)
        .map(|n| radians([level(n / 9), level(n / 3), level(n)]))
        .collect();
    guesses.sort_by_key(|g| g.iter().filter(|c| **c != 0.0).count());
    guesses
}

/// The first pose that forward kinematics finds from [`starting_guesses`], or an error
/// that says what was tried and why the solve from home failed.
fn fk_from_starting_guesses(model: &NumericModel, theta: &Vec3) -> anyhow::Result<Vec3> {
    let guesses = starting_guesses();
    let mut from_home = None;
    for guess in &guesses {
        match model.forward_kinematics(theta, guess) {
            Ok(x) => return Ok(x),
            Err(e) => {
                from_home.get_or_insert(e);
            }
        }
    }
    let why = from_home.map_or_else(String::new, |e| format!("; from home: {e}"));
    Err(anyhow!(
        "no pose found from {} starting guesses (home, and every combination of \
         -{GUESS_STEP_DEG}°, 0 and {GUESS_STEP_DEG}° per angle; --guess-deg gives another){why}",
        guesses.len()
    ))
}

/// The same orientation as `x` [rad] with each angle in [−π, π) and theta within
/// [−π/2, π/2] (XYZ Euler angles `(phi, theta, psi)` and `(phi + π, π − theta, psi + π)`
/// are one rotation), so that a solve that wandered a turn away prints as the pose.
fn principal(x: &Vec3) -> Vec3 {
    let wrap = |a: f64| (a + PI).rem_euclid(TAU) - PI;
    let (phi, theta, psi) = (wrap(x.x), wrap(x.y), wrap(x.z));
    if theta.abs() <= FRAC_PI_2 {
        Vec3::new(phi, theta, psi)
    } else {
        Vec3::new(wrap(phi + PI), wrap(PI - theta), wrap(psi + PI))
    }
}
