//! A run's results as files and text: its CSV time series, `results.json`, `summary.csv`,
//! the printed table, and what an instability was.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use rsp_runtime::safety::{Fault, State};
use rsp_sim::{Instability, Outcome, Sample};

use crate::error::{Error, io};
use crate::run::RunResult;

/// The CSV header: SI units, radians, as the columns say. `x_*` and `xdot_*` are the
/// plant's true state; `xm_*` and `xmdot_*` what the controller measured of it (noise and
/// quantisation included; at a tick the loop missed, its last measurement), the columns a
/// robot's own log would hold.
pub const CSV_HEADER: &str = "t_s,xd_phi_rad,xd_theta_rad,xd_psi_rad,x_phi_rad,x_theta_rad,x_psi_rad,\
e_phi_rad,e_theta_rad,e_psi_rad,xdot_phi_rad_s,xdot_theta_rad_s,xdot_psi_rad_s,\
tau1_nm,tau2_nm,tau3_nm,d1_nm,d2_nm,d3_nm,\
xm_phi_rad,xm_theta_rad,xm_psi_rad,xmdot_phi_rad_s,xmdot_theta_rad_s,xmdot_psi_rad_s";

/// The columns a supervised run's CSV has after [`CSV_HEADER`]'s: the supervisor's state
/// after the tick (`rsp_runtime::safety::State::name`: `running`, `limiting`, `stopping`,
/// `holding`, `compliant`) and the fault it detected at the tick (`Fault::name`: `jump`,
/// `late_tick`, …), empty where none. At a tick the loop missed (a late-tick fault) the
/// supervisor did not run: its state is the one before, and the fault empty.
pub const SUPERVISOR_COLUMNS: &str = "supervisor_state,supervisor_fault";

/// A run's time series, written one sample at a time as the run makes them.
#[derive(Debug)]
pub struct CsvWriter {
    out: std::io::BufWriter<std::fs::File>,
    path: std::path::PathBuf,
    error: Option<std::io::Error>,
    /// In a supervised run, its supervisor's columns.
    supervisor: Option<SupervisorColumns>,
}

/// A supervised run's [`SUPERVISOR_COLUMNS`] tick by tick: the state after each tick (the
/// one before at a tick the loop missed) and the fault's name, empty where none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorColumns {
    state: State,
}

impl Default for SupervisorColumns {
    fn default() -> Self {
        Self {
            state: State::Running,
        }
    }
}

impl SupervisorColumns {
    /// The columns of the next sample, `s`.
    pub fn next(&mut self, s: &Sample) -> (State, &'static str) {
        if let Some(d) = &s.supervised {
            self.state = d.state;
        }
        let fault = s.supervised.and_then(|d| d.fault);
        (self.state, fault.as_ref().map_or("", Fault::name))
    }
}

impl CsvWriter {
    /// Creates `path` and writes the header, with [`SUPERVISOR_COLUMNS`] for a
    /// `supervised` run.
    pub fn create(path: &Path, supervised: bool) -> Result<Self, Error> {
        let file = std::fs::File::create(path)
            .map_err(io(|| format!("cannot create {}", path.display())))?;
        let mut out = std::io::BufWriter::new(file);
        let header = if supervised {
            format!("{CSV_HEADER},{SUPERVISOR_COLUMNS}")
        } else {
            CSV_HEADER.to_string()
        };
        writeln!(out, "{header}").map_err(io(|| format!("writing {}", path.display())))?;
        Ok(Self {
            out,
            path: path.to_path_buf(),
            error: None,
            supervisor: supervised.then(SupervisorColumns::default),
        })
    }

    /// Appends one sample; the first write error is kept for [`CsvWriter::finish`].
    pub fn write(&mut self, s: &Sample) {
        let supervisor = self.supervisor.as_mut().map(|c| c.next(s));
        if self.error.is_none()
            && let Err(e) = write_row(&mut self.out, s, supervisor)
        {
            self.error = Some(e);
        }
    }

    /// Flushes, reporting the first error of any write.
    pub fn finish(mut self) -> Result<(), Error> {
        let result = match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        };
        result.map_err(io(|| format!("writing {}", self.path.display())))
    }
}

/// One row: `s`'s numbers, then the supervisor's state and fault name in a supervised run.
fn write_row(
    out: &mut impl Write,
    s: &Sample,
    supervisor: Option<(State, &str)>,
) -> std::io::Result<()> {
    write!(out, "{}", s.t)?;
    let (xm, xmdot) = (&s.measured.x, &s.measured.xdot);
    for v in [
        &s.x_d,
        &s.x,
        &s.e,
        &s.xdot,
        &s.tau,
        &s.disturbance,
        xm,
        xmdot,
    ] {
        for c in v.iter() {
            write!(out, ",{c}")?;
        }
    }
    if let Some((state, fault)) = supervisor {
        write!(out, ",{},{fault}", state.name())?;
    }
    writeln!(out)
}

/// Why a run went unstable, in words: which side failed (`left the workspace in …` and
/// `plant: …` the plant, `controller's model: …` the controller's model refusing the
/// measurement, `controller: …` the control law) and what it found.
pub fn instability(outcome: &Outcome) -> Option<String> {
    match outcome {
        Outcome::Completed => None,
        Outcome::Unstable { reason, .. } => Some(match reason {
            Instability::Plant(e) => format!("plant: {e}"),
            Instability::ControllerModel { error, x } => format!(
                "controller's model: {error}; the measured pose [{:.4}, {:.4}, {:.4}] rad",
                x.x, x.y, x.z
            ),
            Instability::Controller(e) => format!("controller: {e}"),
            Instability::LeftWorkspace { axis, value, limit } => format!(
                "left the workspace in {} ({value:.4} rad, {:.2e} rad beyond the box ±{limit:.4} rad)",
                ["phi", "theta", "psi"].get(*axis).unwrap_or(&"?"),
                value.abs() - limit
            ),
        }),
    }
}

/// The `results.json` entry of a run; the figures are `null` for a run that completed no
/// tick.
pub fn result_json(run: &RunResult) -> serde_json::Value {
    let m = run.metrics.as_ref();
    serde_json::json!({
        "scenario": run.scenario,
        "controller": run.controller.name(),
        "ticks": m.map_or(0, |m| m.ticks),
        "max_err_deg": m.map(|m| m.max_err_deg),
        "max_err_at_s": m.map(|m| m.max_err_at_s),
        "mean_err_deg": m.map(|m| m.mean_err_deg),
        "peak_tau_nm": m.map(|m| m.peak_tau_nm),
        "roughness_nm": m.map(|m| m.roughness_nm),
        "stable": run.stable(),
        "unstable_at_s": run.unstable_at(),
        "unstable_reason": instability(&run.outcome),
    })
}

/// The `results.json` of `runs`, with `extra` fields merged into each entry (the paper's
/// figures in `rspm reproduce`).
pub fn results_json(
    runs: &[&RunResult],
    extra: impl Fn(&RunResult) -> serde_json::Map<String, serde_json::Value>,
) -> String {
    let value = serde_json::Value::Array(
        runs.iter()
            .map(|r| {
                let mut entry = result_json(r);
                if let Some(map) = entry.as_object_mut() {
                    map.extend(extra(r));
                }
                entry
            })
            .collect(),
    );
    serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
}

/// The header of `summary.csv`: one row per run, the figures of `results.json`.
pub const SUMMARY_HEADER: &str = "scenario,controller,ticks,max_err_deg,max_err_at_s,mean_err_deg,peak_tau_nm,roughness_nm,stable,unstable_at_s";

/// `summary.csv` of `runs` (empty cells where a run has no figure).
pub fn summary_csv(runs: &[&RunResult]) -> String {
    let mut t = format!("{SUMMARY_HEADER}\n");
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in runs {
        let m = r.metrics.as_ref();
        let _ = writeln!(
            t,
            "{},{},{},{},{},{},{},{},{},{}",
            r.scenario,
            r.controller.name(),
            m.map_or(0, |m| m.ticks),
            opt(m.map(|m| m.max_err_deg)),
            opt(m.map(|m| m.max_err_at_s)),
            opt(m.map(|m| m.mean_err_deg)),
            opt(m.map(|m| m.peak_tau_nm)),
            opt(m.map(|m| m.roughness_nm)),
            r.stable(),
            opt(r.unstable_at()),
        );
    }
    t
}

/// A run's outcome in words.
pub fn outcome(r: &RunResult) -> String {
    match (r.unstable_at(), &r.metrics) {
        (None, _) => "stable".to_owned(),
        (Some(t), Some(_)) => format!(
            "unstable at t = {t:.3} s ({})",
            instability(&r.outcome).unwrap_or_default()
        ),
        (Some(_), None) => format!(
            "no tick completed ({})",
            instability(&r.outcome).unwrap_or_default()
        ),
    }
}

/// A plain-text table of runs.
pub fn table(runs: &[&RunResult]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{:<28} {:<16} {:>12} {:>13} {:>12} {:>13}  outcome",
        "scenario", "control", "max|e| deg", "mean|e| deg", "peak|tau| Nm", "roughness Nm"
    );
    for r in runs {
        let figures = match &r.metrics {
            Some(m) => format!(
                "{:>12.5} {:>13.5} {:>12.4} {:>13.5}",
                m.max_err_deg, m.mean_err_deg, m.peak_tau_nm, m.roughness_nm
            ),
            None => format!("{:>12} {:>13} {:>12} {:>13}", "–", "–", "–", "–"),
        };
        let _ = writeln!(
            t,
            "{:<28} {:<16} {figures}  {}",
            r.scenario,
            r.controller.name(),
            outcome(r)
        );
    }
    t
}
