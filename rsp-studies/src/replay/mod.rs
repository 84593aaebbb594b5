//! A run as a self-contained 3D replay: one HTML file that opens from disk with no network
//! and no server (`rspm replay`, and `rspm reproduce`'s `replays/`; `docs/replay.md`).
//!
//! The page draws the base with the actuated axes `u_i`, each limb's proximal arc
//! `u_i → w_i` and distal arc `w_i → v_i`, the moving platform with a foot plate, and the
//! desired pose as a translucent ghost. Everything it draws is computed here, in Rust,
//! from the model's parameters and its inverse kinematics ([`rsp_model::numeric::pose`]) at
//! each frame, and embedded in the page as data; the page's script only places it.
//!
//! Frames are the run's own samples, picked at a display rate ([`DEFAULT_FPS`]): for
//! each instant `t_0 + k / fps` the sample nearest to it, never an interpolation. The
//! error-norm history keeps, of every bin of samples, the one with the largest error.
//! Both are built one sample at a time ([`Recorder`]), so a CSV of any length is read in
//! bounded memory.

mod csv;
mod page;
mod select;

use rsp_runtime::{ModelError, Vec3};
use rsp_sim::Sample;

use rsp_model::params::ModelParams;

pub use csv::read_csv;
pub use page::encode_base64;
pub use select::{RunCsv, choose_csv, run_csvs};

/// The display rate a replay's frames are picked at [frames/s].
pub const DEFAULT_FPS: f64 = 50.0;

/// The most frames a replay holds (5 minutes at [`DEFAULT_FPS`]); a longer run keeps
/// every other frame, as often as needed, so its display rate halves
/// ([`Recorder::fps`] says the rate it ends at).
pub const MAX_FRAMES: usize = 15_000;

/// The most points of the error-norm history.
pub const MAX_HISTORY: usize = 4_000;

/// The largest accepted |t| of a sample [s] (`rsp_runtime::bounds::TIME`).
pub const MAX_TIME_S: f64 = rsp_runtime::bounds::TIME.max_abs;

/// What names a replay.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Meta {
    /// The page's title, e.g. `table4-upper / stbc`.
    pub title: String,
    /// Where the samples came from (a CSV's path, or the run in `rspm reproduce`).
    pub source: String,
}

/// Why a replay could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A file could not be read.
    #[error("{file}: cannot read")]
    Io {
        /// The file.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A line of a run CSV is not what `rspm simulate` writes.
    #[error("{file}, line {line}{}: {message}", column.as_ref().map(|(n, name)| format!(", column {n} ({name})")).unwrap_or_default())]
    Csv {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// The 1-based column and its header name, where one column is at fault.
        column: Option<(usize, String)>,
        /// What is wrong.
        message: String,
    },
    /// A run with no sample.
    #[error("{origin}: no samples: a replay needs at least one")]
    NoSamples {
        /// The file or run.
        origin: String,
    },
    /// A sample of a run trace that a replay cannot show (the CSV reader names the line).
    #[error("{origin}: sample {index} (t = {t} s): {message}")]
    Sample {
        /// The run.
        origin: String,
        /// The 0-based sample.
        index: usize,
        /// Its time [s].
        t: f64,
        /// What is wrong.
        message: String,
    },
    /// The model rejects a frame's pose: the run was made with another model, or the
    /// pose is beyond this model's thresholds.
    #[error(
        "{origin}: the model `{model}` rejects the pose at t = {t} s (phi, theta, psi = {:.4}°, {:.4}°, {:.4}°): {source}",
        x_deg[0], x_deg[1], x_deg[2]
    )]
    Pose {
        /// The file or run.
        origin: String,
        /// The model's name.
        model: String,
        /// The frame's time [s].
        t: f64,
        /// The pose [deg] (for the message only).
        x_deg: [f64; 3],
        /// The model's reason (boxed: the error stays small on its way up).
        #[source]
        source: Box<ModelError>,
    },
    /// A run folder with no run CSV.
    #[error(
        "{dir}: no run CSV (`<scenario>-<controller>.csv`, as `rspm simulate --out DIR` writes)"
    )]
    NoRuns {
        /// The folder.
        dir: String,
    },
    /// A run folder with several runs and no (or an ambiguous) choice.
    #[error("{dir}: {reason}; the runs here: {}", choices.join(", "))]
    Choose {
        /// The folder.
        dir: String,
        /// Why no run was picked.
        reason: String,
        /// The run CSVs there, with their controllers.
        choices: Vec<String>,
    },
}

/// The part of a sample a replay shows.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Frame {
    /// Time [s].
    t: f64,
    /// Pose [rad].
    x: Vec3,
    /// Desired pose [rad].
    x_d: Vec3,
    /// `|e_x|` [rad].
    e_norm: f64,
    /// Actuator torques [N·m].
    tau: Vec3,
}

impl Frame {
    fn of(s: &Sample) -> Self {
        Self {
            t: s.t,
            x: s.x,
            x_d: s.x_d,
            e_norm: s.e.norm(),
            tau: s.tau,
        }
    }
}

/// A replay being built one sample at a time: the frames at the display rate and the
/// error-norm history, in memory bounded by [`MAX_FRAMES`] and [`MAX_HISTORY`].
#[derive(Debug, Clone)]
pub struct Recorder {
    /// The display rate [frames/s]: the one asked for, halved each time the frames are.
    fps: f64,
    /// Time between two frame instants [s].
    interval: f64,
    /// The first sample's time [s].
    t0: f64,
    /// The index of the next frame instant `t0 + k·interval` (a float: exact to 2⁵³).
    k: f64,
    frames: Vec<Frame>,
    previous: Option<Frame>,
    /// Width of a history bin [s].
    bin: f64,
    /// Per bin (its index), the sample of the largest error: `(bin, t, |e_x|)`.
    history: Vec<(f64, f64, f64)>,
    samples: usize,
}

impl Recorder {
    /// A recorder at the display rate `fps` [frames/s] (finite, positive).
    pub fn new(fps: f64) -> Self {
        let interval = 1.0 / fps;
        Self {
            fps,
            interval,
            t0: 0.0,
            k: 1.0,
            frames: Vec::new(),
            previous: None,
            bin: interval / 16.0,
            history: Vec::new(),
            samples: 0,
        }
    }

    /// Number of samples seen.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The display rate of the frames so far [frames/s]: the one asked for, or, after more
    /// than [`MAX_FRAMES`], that rate halved as often as needed.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Adds the next sample. Refuses a non-finite value (naming it), a time beyond
    /// ±[`MAX_TIME_S`], and a time not after the previous sample's.
    pub fn push(&mut self, s: &Sample) -> Result<(), String> {
        for (name, v) in [
            ("t", &Vec3::repeat(s.t)),
            ("x_d", &s.x_d),
            ("x", &s.x),
            ("e", &s.e),
            ("tau", &s.tau),
        ] {
            if let Some(i) = v.iter().position(|c| !c.is_finite()) {
                return Err(format!("{name}[{i}] is not finite"));
            }
        }
        if s.t.abs() > MAX_TIME_S {
            return Err(format!(
                "t = {:?} s is beyond ±{MAX_TIME_S:e} s, not a run's time",
                s.t
            ));
        }
        let f = Frame::of(s);
        match self.previous {
            None => {
                self.t0 = f.t;
                self.frames.push(f);
            }
            Some(p) if f.t <= p.t => {
                return Err(format!(
                    "t = {} s is not after the previous sample's {} s",
                    f.t, p.t
                ));
            }
            Some(p) => self.frame(p, f),
        }
        self.history_add(&f);
        self.previous = Some(f);
        self.samples += 1;
        Ok(())
    }

    /// Picks frames among `p` and `f` for the instants in `(p.t, f.t]`: the first such
    /// instant may be nearer `p`, the last nearer `f`; any between pick one of the two.
    fn frame(&mut self, p: Frame, f: Frame) {
        let at = |k: f64| self.t0 + k * self.interval;
        let mut last = ((f.t - self.t0) / self.interval).floor();
        while last >= self.k && at(last) > f.t {
            last -= 1.0;
        }
        if last < self.k {
            return;
        }
        let first = at(self.k);
        let newest = self.frames.last().map_or(f64::NEG_INFINITY, |l| l.t);
        if first - p.t <= f.t - first && p.t > newest {
            self.frames.push(p);
        }
        let final_instant = at(last);
        if final_instant - p.t > f.t - final_instant {
            self.frames.push(f);
        }
        self.k = last + 1.0;
        if self.frames.len() > MAX_FRAMES {
            self.frames = self.frames.iter().step_by(2).copied().collect();
            self.interval *= 2.0;
            self.fps /= 2.0;
            let newest = self.frames.last().map_or(self.t0, |l| l.t);
            self.k = ((newest - self.t0) / self.interval).floor() + 1.0;
        }
    }

    fn history_add(&mut self, f: &Frame) {
        let bin = ((f.t - self.t0) / self.bin).floor();
        match self.history.last_mut() {
            Some(last) if last.0 == bin => {
                if f.e_norm > last.2 {
                    *last = (bin, f.t, f.e_norm);
                }
            }
            _ => self.history.push((bin, f.t, f.e_norm)),
        }
        if self.history.len() > MAX_HISTORY {
            self.bin *= 2.0;
            let mut merged: Vec<(f64, f64, f64)> = Vec::with_capacity(MAX_HISTORY / 2 + 1);
            for &(b, t, e) in &self.history {
                let b = (b / 2.0).floor();
                match merged.last_mut() {
                    Some(last) if last.0 == b => {
                        if e > last.2 {
                            *last = (b, t, e);
                        }
                    }
                    _ => merged.push((b, t, e)),
                }
            }
            self.history = merged;
        }
    }

    /// The frames: every picked one, and the run's last sample.
    fn finish(mut self) -> (Vec<Frame>, Vec<(f64, f64)>, f64) {
        if let Some(p) = self.previous
            && self.frames.last().is_some_and(|l| l.t < p.t)
        {
            self.frames.push(p);
        }
        let history = self.history.iter().map(|&(_, t, e)| (t, e)).collect();
        (self.frames, history, self.fps)
    }
}

/// The replay page of `samples` (a run's samples in time order) on the robot `params`,
/// at the display rate `fps` [frames/s].
pub fn html(
    params: &ModelParams,
    samples: &[Sample],
    meta: &Meta,
    fps: f64,
) -> Result<String, ReplayError> {
    let mut rec = Recorder::new(fps);
    for (index, s) in samples.iter().enumerate() {
        rec.push(s).map_err(|message| ReplayError::Sample {
            origin: meta.source.clone(),
            index,
            t: s.t,
            message,
        })?;
    }
    html_of(params, rec, meta)
}

/// The replay page of what `recorder` collected (see [`html`]).
pub fn html_of(
    params: &ModelParams,
    recorder: Recorder,
    meta: &Meta,
) -> Result<String, ReplayError> {
    if recorder.samples() == 0 {
        return Err(ReplayError::NoSamples {
            origin: meta.source.clone(),
        });
    }
    let samples = recorder.samples();
    let (frames, history, fps) = recorder.finish();
    page::render(params, &frames, &history, samples, fps, meta)
}
