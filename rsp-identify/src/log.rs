//! A robot's log: what identification reads (docs/identification.md, "The log").
//!
//! A CSV whose header names its columns: `t_s` [s], the pose `x_phi_rad`,
//! `x_theta_rad`, `x_psi_rad` [rad], the actuator torques `tau1_nm`, `tau2_nm`, `tau3_nm`
//! [N·m], and optionally the rates `xdot_phi_rad_s`, `xdot_theta_rad_s`, `xdot_psi_rad_s`
//! [rad/s] (without them the filter differentiates the pose). Any other column is
//! ignored, so a robot's own log with these names is one. `rspm simulate`'s CSV is one
//! too: where a log has the measured pose `xm_*` (and rates `xmdot_*`) beside the true
//! state, those are read, what the robot's sensors gave its controller. A log may give the
//! pose in joint space instead, the actuated angles `theta1_rad`, `theta2_rad`,
//! `theta3_rad` (and optionally their rates `thetadot1_rad_s`, …), as a robot's encoders
//! measure it; [`RobotLog::in_task_space`] maps it to the task space through the forward
//! kinematics. Samples are uniform in time; every number is finite and within
//! `rsp_runtime::bounds`.

use std::borrow::Cow;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use rsp_model::{ModelParams, NumericModel};
use rsp_runtime::bounds::{self, Bound};
use rsp_runtime::{Model, Vec3};
use sha2::{Digest, Sha256};

use crate::IdentifyError;

/// The time column.
pub const TIME: &str = "t_s";
/// The pose columns.
pub const POSE: [&str; 3] = ["x_phi_rad", "x_theta_rad", "x_psi_rad"];
/// The rate columns (optional).
pub const RATE: [&str; 3] = ["xdot_phi_rad_s", "xdot_theta_rad_s", "xdot_psi_rad_s"];
/// The measured pose columns of a simulated run, read in place of [`POSE`] where present.
pub const MEASURED_POSE: [&str; 3] = ["xm_phi_rad", "xm_theta_rad", "xm_psi_rad"];
/// The measured rate columns of a simulated run, read in place of [`RATE`] where present.
pub const MEASURED_RATE: [&str; 3] = ["xmdot_phi_rad_s", "xmdot_theta_rad_s", "xmdot_psi_rad_s"];
/// The joint-space pose columns, read where a log has no task-space pose.
pub const JOINT: [&str; 3] = ["theta1_rad", "theta2_rad", "theta3_rad"];
/// The joint-space rate columns (optional).
pub const JOINT_RATE: [&str; 3] = ["thetadot1_rad_s", "thetadot2_rad_s", "thetadot3_rad_s"];
/// The torque columns.
pub const TORQUE: [&str; 3] = ["tau1_nm", "tau2_nm", "tau3_nm"];

/// The fewest samples a log must hold.
pub const MIN_SAMPLES: usize = 100;
/// The most samples read (1,000 s at 1 kHz; an identification of that many holds about
/// 4 GB): beyond it the file is refused.
pub const MAX_SAMPLES: usize = 1_000_000;
/// The longest line read [bytes].
const MAX_LINE: usize = 64 * 1024;
/// How far a sample's time step may differ from the log's first, relative to it.
pub const STEP_TOLERANCE: f64 = 1e-6;

/// The coordinates of a log's poses and rates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coordinates {
    /// The platform's XYZ Euler angles `x` [rad] and their rates [rad/s].
    #[default]
    Task,
    /// The actuated joints' angles `theta_i` [rad] and their rates [rad/s].
    Joint,
}

/// A log, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLog {
    /// Sample times [s], uniform.
    pub t: Vec<f64>,
    /// Poses [rad], in [`RobotLog::coordinates`].
    pub x: Vec<Vec3>,
    /// Rates [rad/s], if the log has them.
    pub xdot: Option<Vec<Vec3>>,
    /// The poses' coordinates.
    pub coordinates: Coordinates,
    /// Actuator torques [N·m].
    pub tau: Vec<Vec3>,
    /// The file, as given.
    pub file: String,
    /// The file's SHA-256, hex.
    pub sha256: String,
}

impl RobotLog {
    /// The sampling period [s].
    pub fn step(&self) -> f64 {
        match self.t.as_slice() {
            [a, b, ..] => b - a,
            _ => 0.0,
        }
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether it holds none (never, once read).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The log in task space: itself, or, for a log in joint space, each sample's pose by
    /// the forward kinematics of `robot` (Newton's method from the last sample's pose,
    /// the first from home) and its rates by `xdot = J_sigma⁻¹·thetadot`.
    ///
    /// # Errors
    /// A sample whose joint angles have no pose near the last one, or whose pose is
    /// singular; the message names the sample and its time.
    pub fn in_task_space(&self, robot: &ModelParams) -> Result<Cow<'_, Self>, IdentifyError> {
        if self.coordinates == Coordinates::Task {
            return Ok(Cow::Borrowed(self));
        }
        let model = NumericModel::new(robot.clone());
        let at = |k: usize, what: String| {
            IdentifyError::Data(format!(
                "{}: sample {} (t = {} s): {what}",
                self.file,
                k + 1,
                self.t.get(k).copied().unwrap_or(f64::NAN)
            ))
        };
        let mut x = Vec::with_capacity(self.len());
        let mut guess = Vec3::zeros();
        for (k, theta) in self.x.iter().enumerate() {
            guess = model.forward_kinematics(theta, &guess).map_err(|e| {
                at(
                    k,
                    format!("no pose for the joint angles {theta:?} rad: {e}"),
                )
            })?;
            x.push(guess);
        }
        let xdot = match &self.xdot {
            Some(rates) => Some(
                x.iter()
                    .zip(rates)
                    .enumerate()
                    .map(|(k, (x, thetadot))| {
                        let j_sigma = model
                            .kinematics(x)
                            .map_err(|e| at(k, e.to_string()))?
                            .j_sigma;
                        rsp_runtime::model::solve(&j_sigma, thetadot, "xdot")
                            .map_err(|e| at(k, e.to_string()))
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            None => None,
        };
        Ok(Cow::Owned(Self {
            x,
            xdot,
            coordinates: Coordinates::Task,
            ..self.clone()
        }))
    }

    /// Reads the log at `path`.
    ///
    /// # Errors
    /// An unreadable file, a header without the columns, a row that is short or holds a
    /// value that is not a finite number within its bound, times that are not uniform,
    /// fewer than [`MIN_SAMPLES`] or more than [`MAX_SAMPLES`] rows. Each names the
    /// file, the line and the column.
    pub fn read(path: &Path) -> Result<Self, IdentifyError> {
        let file = path.display().to_string();
        let io = |source| IdentifyError::Io {
            file: file.clone(),
            source,
        };
        let fail = |message: String| IdentifyError::Log {
            file: file.clone(),
            message,
        };
        let mut reader = BufReader::new(std::fs::File::open(path).map_err(io)?);
        let mut hash = Sha256::new();
        let mut bytes = Vec::new();
        let mut line = String::new();
        // Line `number` into `line`: whether there was one. Too long or not UTF-8 is an
        // error naming it.
        let mut read_line = |number: usize, line: &mut String| -> Result<bool, IdentifyError> {
            bytes.clear();
            let n = (&mut reader)
                .take(MAX_LINE as u64 + 1)
                .read_until(b'\n', &mut bytes)
                .map_err(io)?;
            hash.update(&bytes);
            if bytes.len() > MAX_LINE {
                return Err(fail(format!("line {number}: longer than {MAX_LINE} bytes")));
            }
            line.clear();
            line.push_str(std::str::from_utf8(&bytes).map_err(|e| {
                fail(format!(
                    "line {number}: not UTF-8 text (byte {} of the line)",
                    e.valid_up_to() + 1
                ))
            })?);
            Ok(n > 0)
        };
        if !read_line(1, &mut line)? {
            return Err(fail("empty: a log starts with a header line".into()));
        }
        let header: Vec<String> = line
            .trim_start_matches('\u{feff}')
            .trim_end()
            .split(',')
            .map(|s| s.trim().to_owned())
            .collect();
        let find = |name: &str| header.iter().position(|h| h == name);
        let need = |name: &str| {
            find(name).ok_or_else(|| {
                fail(format!(
                    "line 1: the header has no column `{name}` (a log needs `{TIME}`, {}, {}; \
                     docs/identification.md)",
                    POSE.join(", "),
                    TORQUE.join(", ")
                ))
            })
        };
        // All three columns of `names`, none, or an error naming the missing ones.
        let triple = |names: [&str; 3]| match names.map(find) {
            [Some(a), Some(b), Some(c)] => Ok(Some([a, b, c])),
            [None, None, None] => Ok(None),
            found => {
                let missing: Vec<String> = names
                    .iter()
                    .zip(found)
                    .filter(|(_, f)| f.is_none())
                    .map(|(n, _)| format!("no column `{n}`"))
                    .collect();
                Err(fail(format!(
                    "line 1: the header has some of the columns {} but {}",
                    names.join(", "),
                    missing.join(", ")
                )))
            }
        };
        let time = need(TIME)?;
        // The pose, and the rates that go with it: measured with measured, true with true.
        let (pose, coordinates, rates) =
            match (triple(MEASURED_POSE)?, triple(POSE)?, triple(JOINT)?) {
                (Some(measured), _, _) => (measured, Coordinates::Task, MEASURED_RATE),
                (None, Some(pose), _) => (pose, Coordinates::Task, RATE),
                (None, None, Some(joints)) => (joints, Coordinates::Joint, JOINT_RATE),
                (None, None, None) => {
                    return Err(fail(format!(
                        "line 1: the header has neither the pose columns {} nor the joint \
                         columns {} (docs/identification.md)",
                        POSE.join(", "),
                        JOINT.join(", ")
                    )));
                }
            };
        let torque = [need(TORQUE[0])?, need(TORQUE[1])?, need(TORQUE[2])?];
        let rate = triple(rates)?;
        let mut log = RobotLog {
            t: Vec::new(),
            x: Vec::new(),
            xdot: rate.map(|_| Vec::new()),
            coordinates,
            tau: Vec::new(),
            file: file.clone(),
            sha256: String::new(),
        };
        let mut number = 1;
        let mut first_step = None;
        while read_line(number + 1, &mut line)? {
            number += 1;
            if line.trim().is_empty() {
                continue;
            }
            if log.t.len() == MAX_SAMPLES {
                return Err(fail(format!("more than {MAX_SAMPLES} rows")));
            }
            let fields: Vec<&str> = line.trim_end().split(',').collect();
            let value = |column: usize, bound: &Bound| -> Result<f64, IdentifyError> {
                let name = &header[column];
                let field = fields.get(column).ok_or_else(|| {
                    fail(format!(
                        "line {number}: no value in column {} (`{name}`)",
                        column + 1
                    ))
                })?;
                match field.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() && v.abs() <= bound.max_abs => Ok(v),
                    Ok(v) if v.is_finite() => Err(fail(format!(
                        "line {number}, column {} (`{name}`): {v:?} {} lies outside ±{}",
                        column + 1,
                        bound.unit,
                        bound.text
                    ))),
                    _ => Err(fail(format!(
                        "line {number}, column {} (`{name}`): `{}` is not a finite number",
                        column + 1,
                        field.trim()
                    ))),
                }
            };
            let vector = |columns: [usize; 3], bound: &Bound| -> Result<Vec3, IdentifyError> {
                Ok(Vec3::new(
                    value(columns[0], bound)?,
                    value(columns[1], bound)?,
                    value(columns[2], bound)?,
                ))
            };
            let t = value(time, &bounds::TIME)?;
            log.x.push(vector(pose, &bounds::POSE)?);
            log.tau.push(vector(torque, &bounds::TORQUE)?);
            if let (Some(columns), Some(rates)) = (rate, log.xdot.as_mut()) {
                rates.push(vector(columns, &bounds::RATE)?);
            }
            if let Some(&last) = log.t.last() {
                let step = t - last;
                if step <= 0.0 {
                    return Err(fail(format!(
                        "line {number}: time {t} s does not follow {last} s: the samples must \
                         increase in time"
                    )));
                }
                let first = *first_step.get_or_insert(step);
                if (step - first).abs() > STEP_TOLERANCE * first {
                    return Err(fail(format!(
                        "line {number}: the time step {step:e} s differs from the log's first, \
                         {first:e} s, by more than {STEP_TOLERANCE:e} of it: the samples must be \
                         uniform in time"
                    )));
                }
            }
            log.t.push(t);
        }
        if log.t.len() < MIN_SAMPLES {
            return Err(fail(format!(
                "{} samples, fewer than the {MIN_SAMPLES} an identification needs",
                log.t.len()
            )));
        }
        log.sha256 = format!("{:x}", hash.finalize());
        Ok(log)
    }
}
