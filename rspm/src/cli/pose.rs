//! `rspm ik` and `rspm fk`: one pose at a terminal, in degrees.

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
    /// Initial guess for the pose phi theta psi [deg] (default: home).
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
    let guess = match args.guess_deg.as_deref() {
        None => Vec3::zeros(),
        Some(values) => radians(
            values
                .try_into()
                .map_err(|_| anyhow!("--guess-deg takes 3 angles, got {}", values.len()))?,
        ),
    };
    let theta = radians([args.theta1_deg, args.theta2_deg, args.theta3_deg]);
    let x = model.forward_kinematics(&theta, &guess)?;
    report(&model, &x)?;
    Ok(ExitCode::SUCCESS)
}
