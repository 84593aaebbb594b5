//! Identification of a robot's dynamics from its own data (docs/identification.md).
//!
//! A log of the robot ([`log`]: time, pose, optionally rates, actuator torques) is
//! smoothed and differentiated by a zero-phase filter ([`filter`]); the base regressor of
//! the nominal model file, stacked over the log's samples, gives the base parameters by
//! weighted least squares with their standard errors ([`estimate`]); the physically
//! consistent full set of standard parameters closest to the nominal one that reproduces
//! them ([`consistent`]) is written as a model file ([`model_out`]).
//!
//! Beside it: the design of the motion to log ([`excite`]: a Fourier series per axis whose
//! stacked base regressor is well conditioned within the limits) and the patient's ankle
//! from a resistance along an exercise ([`ankle`]: the LPM's fit, the loop's area).
//!
//! Depends on `rsp-model` (the regressor, the base parameters, model files), `rsp-sim` (the
//! trajectories) and `rsp-runtime`; argmin searches the excitation.

pub mod ankle;
pub mod consistent;
pub mod estimate;
pub mod excite;
pub mod filter;
pub mod log;
pub mod model_out;

use nalgebra::DVector;
use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::params::{ModelParams, STANDARD_PARAMETER_UNITS};
use rsp_model::regressor::{BaseRegressor, GeneratedRegressor};

use consistent::Consistent;
use estimate::{Estimate, Filtered};
use filter::Filter;
use log::RobotLog;

/// What a log's torque at a sample is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TorqueTiming {
    /// The torque held from its sample to the next (a zero-order hold, as a digital
    /// controller and `rspm simulate` apply it): the torque acting at sample `k` is the
    /// mean of the two held on either side of it, `(tau_{k−1} + tau_k) / 2`.
    #[default]
    Held,
    /// The torque measured at its sample's instant.
    Sampled,
}

/// How a log is turned into an estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The zero-phase filter's cut-off [Hz].
    pub cutoff_hz: f64,
    /// Every how many samples the regressor is evaluated.
    pub decimation: usize,
    /// What the torque columns hold.
    pub torques: TorqueTiming,
}

impl Default for Options {
    /// 20 Hz, every sample, held torques.
    fn default() -> Self {
        Self {
            cutoff_hz: 20.0,
            decimation: 1,
            torques: TorqueTiming::Held,
        }
    }
}

/// One identification: the base parameters of the nominal robot, their estimate, the
/// consistent full set and the robot it makes.
#[derive(Debug, Clone)]
pub struct Identification {
    /// The nominal robot's base parameters.
    pub base: BaseParameters,
    /// Their values in the nominal robot.
    pub nominal: DVector<f64>,
    /// Their estimate from the log.
    pub estimate: Estimate,
    /// The physically consistent full set.
    pub consistent: Consistent,
    /// The nominal robot with the consistent set's bodies and friction.
    pub identified: ModelParams,
    /// The identified robot's torque prediction error on the log it was fitted to,
    /// per joint (NRMSE, [`estimate::nrmse`]).
    pub fit_nrmse: [f64; 3],
}

/// One base parameter of an identification, as a report's row.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseRow {
    /// Its index among the base parameters.
    pub index: usize,
    /// Its formula in the standard parameters ([`BaseParameters::formulas`]).
    pub formula: String,
    /// Its lead's unit.
    pub unit: &'static str,
    /// The nominal model's value.
    pub nominal: f64,
    /// The estimate.
    pub estimate: f64,
    /// The estimate's standard error.
    pub sigma: f64,
    /// The physically consistent set's value.
    pub consistent: f64,
}

impl Identification {
    /// Each base parameter's row, in the order of their leads among the standard
    /// parameters (each body's together).
    pub fn rows(&self) -> Vec<BaseRow> {
        let formulas = self.base.formulas();
        self.base
            .by_lead()
            .into_iter()
            .map(|k| BaseRow {
                index: k,
                formula: formulas[k].clone(),
                unit: STANDARD_PARAMETER_UNITS[self.base.parameters[k].lead],
                nominal: self.nominal[k],
                estimate: self.estimate.values[k],
                sigma: self.estimate.sigma[k],
                consistent: self.consistent.base[k],
            })
            .collect()
    }
}

/// The base parameters of `robot` (a log in its task space), its stacked, filtered base
/// regressor and the torques of `log`.
fn stacked(
    robot: &ModelParams,
    log: &RobotLog,
    options: &Options,
) -> Result<(BaseParameters, nalgebra::DMatrix<f64>, DVector<f64>), IdentifyError> {
    let base = BaseParameters::of(&GeneratedRegressor::new(robot), &Sampling::default())?;
    let regressor = BaseRegressor::new(robot, &base);
    let n = log.len();
    let rates = log.xdot.as_ref().map_or(n, Vec::len);
    if n < 2 || log.x.len() != n || log.tau.len() != n || rates != n {
        return Err(IdentifyError::Data(format!(
            "{}: {n} times, {} poses, {rates} rates and {} torques: a log's columns are one \
             sample each, two samples at least",
            log.file,
            log.x.len(),
            log.tau.len()
        )));
    }
    let filter = Filter::new(options.cutoff_hz, log.step()).map_err(IdentifyError::Data)?;
    // One period of the cut-off at each end, beyond the reflected extension's reach.
    let trim = (1.0 / (options.cutoff_hz * log.step())).ceil() as usize;
    let data = Filtered::of(log, &filter, options.torques);
    let (w, tau) = estimate::stacked(&regressor, &data, &filter, options.decimation, trim)?;
    Ok((base, w, tau))
}

/// Identifies the robot that made `log`, starting from the nominal robot `nominal`.
///
/// A log in joint space is first mapped to the task space by the nominal model's forward
/// kinematics ([`RobotLog::in_task_space`]).
///
/// # Errors
/// A cut-off the sampling rate cannot carry, a sample the nominal model refuses, a motion
/// that does not excite every base parameter, or an identified set that makes no model.
pub fn identify(
    log: &RobotLog,
    nominal: &ModelParams,
    options: &Options,
) -> Result<Identification, IdentifyError> {
    let log = log.in_task_space(nominal)?;
    let (base, w, tau) = stacked(nominal, &log, options)?;
    let estimate = estimate::weighted_least_squares(&w, &tau)?;
    let pi_nominal = nominal.standard_parameters();
    let consistent =
        consistent::consistent(&base, &estimate, &pi_nominal, nominal.friction.coulomb_rate)?;
    let identified = nominal
        .with_standard_parameters(&consistent.parameters)
        .ok_or_else(|| IdentifyError::Data("the consistent set has a body without mass".into()))?;
    let fit_nrmse = estimate::nrmse(&(&w * &consistent.base), &tau);
    Ok(Identification {
        nominal: base.values(&pi_nominal),
        base,
        estimate,
        consistent,
        identified,
        fit_nrmse,
    })
}

/// The torque prediction error (NRMSE per joint, [`estimate::nrmse`]) of `robot` on the
/// log `log`, filtered as `options` says; a log in joint space is mapped by `robot`'s own
/// forward kinematics.
///
/// # Errors
/// As [`identify`]'s filtering and evaluation.
pub fn prediction_error(
    robot: &ModelParams,
    log: &RobotLog,
    options: &Options,
) -> Result<[f64; 3], IdentifyError> {
    let log = log.in_task_space(robot)?;
    let (base, w, tau) = stacked(robot, &log, options)?;
    Ok(estimate::nrmse(
        &(&w * base.values(&robot.standard_parameters())),
        &tau,
    ))
}

/// Why an identification could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// The log could not be read.
    #[error("{file}: cannot read the log")]
    Io {
        /// The log's path.
        file: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The log is not a log this reader takes; the message names the line and column.
    #[error("{file}: {message}")]
    Log {
        /// The log's path.
        file: String,
        /// What is wrong, and where.
        message: String,
    },
    /// The data do not determine the base parameters.
    #[error("{0}")]
    Data(String),
    /// The model refused a sample or could not be built.
    #[error(transparent)]
    Model(#[from] rsp_runtime::ModelError),
    /// The base parameters of the nominal model could not be found.
    #[error(transparent)]
    Base(#[from] rsp_model::base_parameters::BaseError),
}
