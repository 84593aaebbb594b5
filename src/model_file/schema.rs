//! The model file's serde schema (format version 1), field for field.
//!
//! Units are in the field names; degrees appear only where a name ends in `_deg`.
//! See `docs/model-file.md` for the prose description.

use serde::{Deserialize, Serialize};

use crate::params::{JointFriction, Limits, WorkingMode};

/// The version of the model-file format this build reads.
pub const SCHEMA_VERSION: u32 = 1;

/// A whole model file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Format version; must equal [`SCHEMA_VERSION`].
    pub schema: u32,
    /// Short name of the robot.
    pub name: String,
    /// Free text: where the numbers come from.
    #[serde(default)]
    pub description: String,
    /// Gravitational acceleration in the world frame [m/s²].
    #[serde(deserialize_with = "crate::exact_length::array")]
    pub gravity_m_s2: [f64; 3],
    /// Arcs, axes and working mode.
    pub kinematics: KinematicsSpec,
    /// Singularity thresholds; defaults if absent.
    #[serde(default)]
    pub singularity: Singularity,
    /// The three kinds of body.
    pub bodies: Bodies,
    /// The actuated joints' friction; none if absent.
    #[serde(default)]
    pub friction: FrictionSpec,
}

/// Arcs, axes and working mode.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KinematicsSpec {
    /// Proximal arc (between `u_i` and `w_i`) [deg], in (0°, 180°).
    pub alpha1_deg: f64,
    /// Distal arc (between `w_i` and `v_i`) [deg], in (0°, 180°).
    pub alpha2_deg: f64,
    /// The inverse-kinematics root, `"plus"` or `"minus"`.
    pub working_mode: WorkingMode,
    /// The joint axes at home.
    pub axes: Axes,
}

/// The joint axes, in one of two forms. Read through [`AxesTable`], a plain table, so that
/// an error in one of its arrays names the array's key and line (serde's tagged enums
/// buffer their fields and lose both).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "form", rename_all = "lowercase", try_from = "AxesTable")]
pub enum Axes {
    /// The default robot's description (docs/model.md §2): `u_i` on a cone of half-angle
    /// `gamma` about the base normal at azimuths `eta_i`,
    /// `u_i = [−sin eta_i sin gamma, −cos eta_i sin gamma, cos gamma]`;
    /// `v_i0 = u_k` with `k = platform_axis_of_limb[i]`; `w_i0` by the corrected Eq. (2).
    Cones {
        /// Cone half-angle of the actuated axes [deg].
        gamma_deg: f64,
        /// Azimuths `eta_1..3` [deg].
        eta_deg: [f64; 3],
        /// For limb i, the 1-based index k with `v_i0 = u_k` (the default robot: `[3, 1, 2]`).
        platform_axis_of_limb: [usize; 3],
    },
    /// Any spherical manipulator: the axes as unit vectors in the world frame at home.
    Explicit {
        /// Actuated axes `u_1..3`.
        u: [[f64; 3]; 3],
        /// Platform axes at home `v_10..30`.
        v0: [[f64; 3]; 3],
        /// Intermediate axes at `Theta_i = 0`, `w_10..30`; `u_i · w_i0 = cos(alpha1)`.
        w0: [[f64; 3]; 3],
    },
}

/// The `[kinematics.axes]` table as written: its `form` and the fields of either form.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxesTable {
    form: AxesForm,
    #[serde(default)]
    gamma_deg: Option<f64>,
    #[serde(default, deserialize_with = "some_array")]
    eta_deg: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "some_array")]
    platform_axis_of_limb: Option<[usize; 3]>,
    #[serde(default, deserialize_with = "some_rows")]
    u: Option<[[f64; 3]; 3]>,
    #[serde(default, deserialize_with = "some_rows")]
    v0: Option<[[f64; 3]; 3]>,
    #[serde(default, deserialize_with = "some_rows")]
    w0: Option<[[f64; 3]; 3]>,
}

/// The forms of [`Axes`].
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum AxesForm {
    Cones,
    Explicit,
}

fn some_array<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    crate::exact_length::array(d).map(Some)
}

fn some_rows<'de, D, T, const R: usize, const C: usize>(
    d: D,
) -> Result<Option<[[T; C]; R]>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    crate::exact_length::rows(d).map(Some)
}

impl TryFrom<AxesTable> for Axes {
    type Error = String;

    fn try_from(t: AxesTable) -> Result<Self, String> {
        let need = |form: &str, key: &str| format!("the {form} form needs `{key}`");
        let foreign = |form: &str, keys: &[(&str, bool)]| {
            keys.iter().find(|(_, present)| *present).map(|(key, _)| {
                format!("`{key}` is not a field of the {form} form (`form = \"{form}\"`)")
            })
        };
        match t.form {
            AxesForm::Cones => {
                let extra = [
                    ("u", t.u.is_some()),
                    ("v0", t.v0.is_some()),
                    ("w0", t.w0.is_some()),
                ];
                if let Some(message) = foreign("cones", &extra) {
                    return Err(message);
                }
                Ok(Axes::Cones {
                    gamma_deg: t.gamma_deg.ok_or_else(|| need("cones", "gamma_deg"))?,
                    eta_deg: t.eta_deg.ok_or_else(|| need("cones", "eta_deg"))?,
                    platform_axis_of_limb: t
                        .platform_axis_of_limb
                        .ok_or_else(|| need("cones", "platform_axis_of_limb"))?,
                })
            }
            AxesForm::Explicit => {
                let extra = [
                    ("gamma_deg", t.gamma_deg.is_some()),
                    ("eta_deg", t.eta_deg.is_some()),
                    ("platform_axis_of_limb", t.platform_axis_of_limb.is_some()),
                ];
                if let Some(message) = foreign("explicit", &extra) {
                    return Err(message);
                }
                Ok(Axes::Explicit {
                    u: t.u.ok_or_else(|| need("explicit", "u"))?,
                    v0: t.v0.ok_or_else(|| need("explicit", "v0"))?,
                    w0: t.w0.ok_or_else(|| need("explicit", "w0"))?,
                })
            }
        }
    }
}

/// The bodies. All three limbs use the same proximal and the same distal part.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Bodies {
    /// Proximal link (frame: `e_x` on the `u`–`w` bisector, `e_y = normalize(u × w)`).
    pub proximal: BodySpec,
    /// Distal link (frame: `e_x` on the `w`–`v` bisector, `e_y = normalize(w × v)`).
    pub distal: BodySpec,
    /// Moving platform (frame `Q(x)`).
    pub platform: BodySpec,
}

/// One body's inertial data, in its own frame (docs/model.md §5).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass [kg], positive.
    pub mass_kg: f64,
    /// Centre of mass in the body frame [m].
    #[serde(deserialize_with = "crate::exact_length::array")]
    pub com_m: [f64; 3],
    /// Inertia tensor about the centre of mass in the body frame [kg·m²], rows.
    #[serde(deserialize_with = "crate::exact_length::rows")]
    pub inertia_kg_m2: [[f64; 3]; 3],
}

/// `[friction]`: each actuated joint's friction torque, opposing its rate `thetadot_i`:
/// `viscous_i·thetadot_i + coulomb_i·tanh(thetadot_i / coulomb_rate)` (docs/model.md §11).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Viscous coefficients of joints 1-3 [N·m·s/rad], non-negative; zero if absent.
    #[serde(default, deserialize_with = "crate::exact_length::array")]
    pub viscous_n_m_s_rad: [f64; 3],
    /// Coulomb torques of joints 1-3 [N·m], non-negative; zero if absent.
    #[serde(default, deserialize_with = "crate::exact_length::array")]
    pub coulomb_n_m: [f64; 3],
    /// The joint rate over which the Coulomb torque's sign is smoothed [rad/s], positive.
    #[serde(default = "defaults::coulomb_rate_rad_s")]
    pub coulomb_rate_rad_s: f64,
}

impl Default for FrictionSpec {
    fn default() -> Self {
        JointFriction::NONE.into()
    }
}

impl From<JointFriction> for FrictionSpec {
    fn from(f: JointFriction) -> Self {
        Self {
            viscous_n_m_s_rad: f.viscous.into(),
            coulomb_n_m: f.coulomb.into(),
            coulomb_rate_rad_s: f.coulomb_rate,
        }
    }
}

/// `[singularity]`: thresholds beyond which a reachable pose is reported as singular
/// (defaults: [`Limits::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Singularity {
    /// Smallest accepted `min_i |J_theta,ii|`.
    #[serde(default = "defaults::min_abs_j_theta")]
    pub min_abs_j_theta: f64,
    /// Largest accepted Frobenius condition number of `J_x`.
    #[serde(default = "defaults::max_cond_j_x")]
    pub max_cond_j_x: f64,
    /// Smallest accepted `|cos theta|`.
    #[serde(default = "defaults::min_abs_cos_theta")]
    pub min_abs_cos_theta: f64,
}

impl Default for Singularity {
    fn default() -> Self {
        Limits::default().into()
    }
}

impl From<Limits> for Singularity {
    fn from(l: Limits) -> Self {
        Self {
            min_abs_j_theta: l.min_abs_j_theta,
            max_cond_j_x: l.max_cond_j_x,
            min_abs_cos_theta: l.min_abs_cos_theta,
        }
    }
}

impl From<Singularity> for Limits {
    fn from(s: Singularity) -> Self {
        Self {
            min_abs_j_theta: s.min_abs_j_theta,
            max_cond_j_x: s.max_cond_j_x,
            min_abs_cos_theta: s.min_abs_cos_theta,
        }
    }
}

mod defaults {
    use super::{JointFriction, Limits};

    pub fn coulomb_rate_rad_s() -> f64 {
        JointFriction::DEFAULT_COULOMB_RATE
    }

    pub fn min_abs_j_theta() -> f64 {
        Limits::default().min_abs_j_theta
    }

    pub fn max_cond_j_x() -> f64 {
        Limits::default().max_cond_j_x
    }

    pub fn min_abs_cos_theta() -> f64 {
        Limits::default().min_abs_cos_theta
    }
}
