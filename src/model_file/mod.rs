//! Model files: loading, validation and resolution into [`ModelParams`].
//!
//! A model file is TOML in the schema of [`schema`]. [`load`] reads one, and either
//! returns the resolved parameters or an error that names the file, every offending
//! field and the reason.

pub mod bounds;
mod checks;
mod perturb;
pub mod schema;

use std::path::Path;

use crate::bounded_read::TextError;

use nalgebra::{Matrix3, Vector3};

pub use crate::problems::Problem;
use crate::problems::Problems;
pub use perturb::{ETA_SPACING_DEG, InertiaReading, KinematicReading, PartScales, Perturbation};
pub use schema::{Axes, BodySpec, FrictionSpec, ModelFile, SCHEMA_VERSION};

use crate::params::{Body, Limb, ModelParams};

/// The default robot's model file (`models/ankle-3rcc.toml`), compiled in so that `rspm`
/// runs from any folder.
pub const DEFAULT_TEXT: &str = include_str!("../../models/ankle-3rcc.toml");

/// Where [`DEFAULT_TEXT`] lives in the repository (`rspm regen`'s default model file).
pub const DEFAULT_PATH: &str = "models/ankle-3rcc.toml";

/// How errors, reports and outputs name [`DEFAULT_TEXT`].
pub const DEFAULT_ORIGIN: &str = "models/ankle-3rcc.toml (built in)";

/// The default robot, resolved from [`DEFAULT_TEXT`].
pub fn load_default() -> Result<ModelParams, ModelFileError> {
    load_str(DEFAULT_TEXT, DEFAULT_ORIGIN)
}

/// Why a model file could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelFileError {
    /// The file could not be read. The cause is the error's `source`, not part of its
    /// message, so that a report of the chain names it once.
    #[error("{origin}: cannot read the model file")]
    Io {
        /// The file's path as given.
        origin: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than any model file ([`MAX_FILE_BYTES`]).
    #[error("{origin}: larger than {MAX_FILE_BYTES} bytes, so not a model file")]
    TooLarge {
        /// The file's path as given.
        origin: String,
    },
    /// The file is not UTF-8 text.
    #[error("{origin}: not UTF-8 text: byte 0x{byte:02x} at line {line}, column {column}")]
    NotText {
        /// The file's path as given.
        origin: String,
        /// The first byte that is not part of UTF-8 text.
        byte: u8,
        /// Its 1-based line.
        line: usize,
        /// Its 1-based column, in bytes.
        column: usize,
    },
    /// The file is not valid TOML of this schema (syntax, a missing or unknown field, a
    /// wrong type); the message names the line and the field.
    #[error("{origin}: {message}")]
    Parse {
        /// The file's path as given.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// The file parsed but describes no valid robot.
    #[error("{origin}: invalid model:{}", list(problems))]
    Invalid {
        /// The file's path as given.
        origin: String,
        /// Every problem found.
        problems: Vec<Problem>,
    },
}

fn list(problems: &[Problem]) -> String {
    problems.iter().map(|p| format!("\n  - {p}")).collect()
}

/// Reads, validates and resolves the model file at `path`.
pub fn load(path: impl AsRef<Path>) -> Result<ModelParams, ModelFileError> {
    let path = path.as_ref();
    load_str(&read(path)?, &path.display().to_string())
}

/// The largest model file read [bytes]; the shipped ones have about 2,500.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// The text of the model file at `path`: at most [`MAX_FILE_BYTES`] (so that a device or
/// a stray large file cannot exhaust memory), and UTF-8.
pub fn read(path: &Path) -> Result<String, ModelFileError> {
    let origin = path.display().to_string();
    crate::bounded_read::read_bounded(path, MAX_FILE_BYTES).map_err(|e| match e {
        TextError::TooLarge { .. } => ModelFileError::TooLarge { origin },
        TextError::NotUtf8 { byte, line, column } => ModelFileError::NotText {
            origin,
            byte,
            line,
            column,
        },
        TextError::Io(source) => ModelFileError::Io { origin, source },
    })
}

/// Parses, validates and resolves model-file text; `origin` names it in errors.
pub fn load_str(text: &str, origin: &str) -> Result<ModelParams, ModelFileError> {
    parse(text, origin)?
        .resolve()
        .map_err(|problems| ModelFileError::Invalid {
            origin: origin.to_owned(),
            problems,
        })
}

/// Parses model-file text; `origin` names it in errors.
pub fn parse(text: &str, origin: &str) -> Result<ModelFile, ModelFileError> {
    toml::from_str(text).map_err(|e| ModelFileError::Parse {
        origin: origin.to_owned(),
        message: crate::bounded_read::toml_error(text, &e),
    })
}

impl ModelFile {
    /// Validates the file and resolves it into parameters, or lists every problem.
    pub fn resolve(&self) -> Result<ModelParams, Vec<Problem>> {
        let mut p = Problems::default();
        if self.schema != SCHEMA_VERSION {
            p.push(
                "schema",
                format!(
                    "unsupported model-file version {} (this build reads version {SCHEMA_VERSION})",
                    self.schema
                ),
            );
        }
        p.model_name("name", &self.name);
        p.gravity("gravity_m_s2", &self.gravity_m_s2);
        let k = &self.kinematics;
        let alpha1 = p.arc("kinematics.alpha1_deg", k.alpha1_deg);
        let alpha2 = p.arc("kinematics.alpha2_deg", k.alpha2_deg);
        let limbs = self.limbs(alpha1, &mut p);
        p.limits(&self.singularity.into());
        let proximal = p.body("bodies.proximal", &self.bodies.proximal);
        let distal = p.body("bodies.distal", &self.bodies.distal);
        let platform = p.body("bodies.platform", &self.bodies.platform);
        let friction = p.friction("friction", &self.friction);
        p.into_result()?;
        let params = ModelParams {
            name: self.name.clone(),
            limbs,
            alpha1,
            alpha2,
            working_mode: k.working_mode,
            gravity: Vector3::from(self.gravity_m_s2),
            proximal,
            distal,
            platform,
            friction,
            limits: self.singularity.into(),
        };
        checks::home_pose(&params)?;
        Ok(params)
    }

    /// The limb axes in explicit form, checked.
    fn limbs(&self, alpha1: f64, p: &mut Problems) -> [Limb; 3] {
        let before = p.len();
        match &self.kinematics.axes {
            Axes::Cones {
                gamma_deg,
                eta_deg,
                platform_axis_of_limb,
            } => {
                let gamma = p.cone_half_angle("kinematics.axes.gamma_deg", *gamma_deg);
                let eta = p.azimuths("kinematics.axes.eta_deg", eta_deg);
                p.permutation(
                    "kinematics.axes.platform_axis_of_limb",
                    platform_axis_of_limb,
                );
                let u = eta.map(|eta| cone_axis(gamma, eta));
                let w0 = eta.map(|eta| reference_w0(alpha1, gamma, eta));
                // An out-of-range index is reported by `permutation` above.
                let v0 = platform_axis_of_limb.map(|k| {
                    u.get(k.wrapping_sub(1))
                        .copied()
                        .unwrap_or_else(Vector3::zeros)
                });
                if p.len() == before {
                    p.cone_limb_axes(&u, platform_axis_of_limb, *gamma_deg, eta_deg);
                }
                limbs_from(u, v0, w0)
            }
            Axes::Explicit { u, v0, w0 } => {
                let u = p.unit_vectors("kinematics.axes.u", u);
                let v0 = p.unit_vectors("kinematics.axes.v0", v0);
                let w0 = p.unit_vectors("kinematics.axes.w0", w0);
                let limbs = limbs_from(u, v0, w0);
                p.proximal_closure(&limbs, alpha1);
                if p.len() == before {
                    p.limb_axes(&limbs);
                }
                limbs
            }
        }
    }
}

fn limbs_from(u: [Vector3<f64>; 3], v0: [Vector3<f64>; 3], w0: [Vector3<f64>; 3]) -> [Limb; 3] {
    let [u1, u2, u3] = u;
    let [v1, v2, v3] = v0;
    let [w1, w2, w3] = w0;
    [
        Limb {
            u: u1,
            v0: v1,
            w0: w1,
        },
        Limb {
            u: u2,
            v0: v2,
            w0: w2,
        },
        Limb {
            u: u3,
            v0: v3,
            w0: w3,
        },
    ]
}

/// Eq. (1): `u_i = [−sin eta sin gamma, −cos eta sin gamma, cos gamma]`.
fn cone_axis(gamma: f64, eta: f64) -> Vector3<f64> {
    let (sg, cg) = gamma.sin_cos();
    let (se, ce) = eta.sin_cos();
    Vector3::new(-se * sg, -ce * sg, cg)
}

/// The reference axis `w_i0` at `Theta_i = 0`: Eq. (2) with its typos corrected and its
/// rotation sense reversed (docs/model.md §2), so that `u_i · w_i0 = cos(alpha1)`.
fn reference_w0(alpha1: f64, gamma: f64, eta: f64) -> Vector3<f64> {
    let (s1, c1) = alpha1.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    let (se, ce) = eta.sin_cos();
    Vector3::new(-s1 * ce - c1 * se * sg, s1 * se - c1 * ce * sg, c1 * cg)
}

/// Converts one body's data, unchecked (see `Problems::body`).
fn body_from(spec: &BodySpec) -> Body {
    Body {
        mass: spec.mass_kg,
        com: Vector3::from(spec.com_m),
        inertia: Matrix3::from_row_slice(spec.inertia_kg_m2.as_flattened()),
    }
}
