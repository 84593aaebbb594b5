//! The validation rules of a model file, each producing a [`Problem`] that names its field.

use nalgebra::{Matrix3, Vector3};
use rsp_runtime::{Check, ModelError};

use super::body_from;
use super::bounds::{
    COULOMB_FRICTION, COULOMB_RATE, MAX_ABS_AZIMUTH_DEG, MAX_COM_M, MAX_COND_THRESHOLD,
    MAX_GRAVITY_M_S2, MAX_GYRATION_M, MAX_INERTIA_KG_M2, MAX_MASS_KG, MAX_NAME_LEN, MIN_MASS_KG,
    MIN_THRESHOLD, VISCOUS_FRICTION,
};
use crate::params::{Body, JointFriction, Limb, Limits, ModelParams};
use crate::problems::{Problem, Problems, num};

/// Tolerance on `‖a‖ = 1` for explicit unit vectors and on `u·w0 = cos(alpha1)`.
pub const AXIS_TOLERANCE: f64 = 1e-9;

/// Relative tolerance for the symmetry of an inertia tensor and its triangle inequality.
pub const INERTIA_TOLERANCE: f64 = 1e-12;

/// Smallest `|u_i × v_i0|`: below it limb i's platform axis is its actuated axis, and its
/// loop closure fixes no `Theta_i`.
pub const PARALLEL_TOLERANCE: f64 = 1e-9;

impl Problems {
    /// An arc angle given in degrees, which must lie in (0°, 180°); returned in radians.
    pub fn arc(&mut self, field: &str, degrees: f64) -> f64 {
        self.open_half_turn(field, "an arc angle", degrees)
    }

    /// The cone half-angle `gamma` of the actuated axes [deg], in (0°, 180°): at 0° or
    /// 180° every `u_i` is the base normal. Returned in radians.
    pub fn cone_half_angle(&mut self, field: &str, degrees: f64) -> f64 {
        self.open_half_turn(field, "a cone half-angle", degrees)
    }

    fn open_half_turn(&mut self, field: &str, what: &str, degrees: f64) -> f64 {
        if self.finite(field, degrees).is_finite() && !(degrees > 0.0 && degrees < 180.0) {
            self.push(
                field,
                format!("{what} must lie in (0°, 180°), got {}°", num(degrees)),
            );
        }
        degrees.to_radians()
    }

    /// The azimuths `eta_i` [deg]: within one turn either way, and distinct modulo 360°
    /// (two limbs at one azimuth share their actuated axis). Returned in radians.
    pub fn azimuths(&mut self, field: &str, degrees: &[f64; 3]) -> [f64; 3] {
        let before = self.len();
        for (i, &eta) in degrees.iter().enumerate() {
            let name = format!("{field}[{i}]");
            if self.finite(&name, eta).is_finite() && eta.abs() > MAX_ABS_AZIMUTH_DEG {
                self.push(
                    name,
                    format!(
                        "an azimuth must lie within ±{MAX_ABS_AZIMUTH_DEG}°, got {}°",
                        num(eta)
                    ),
                );
            }
        }
        if self.len() == before {
            for (i, j) in [(0, 1), (0, 2), (1, 2)] {
                let apart = (degrees[i] - degrees[j]).rem_euclid(360.0);
                if apart.min(360.0 - apart) < 1e-9 {
                    self.push(
                        field,
                        format!(
                            "eta_{} = {}° and eta_{} = {}° are the same azimuth: limbs {} and {} \
                             would share their actuated axis",
                            i + 1,
                            num(degrees[i]),
                            j + 1,
                            num(degrees[j]),
                            i + 1,
                            j + 1
                        ),
                    );
                }
            }
        }
        degrees.map(f64::to_radians)
    }

    pub fn permutation(&mut self, field: &str, indices: &[usize; 3]) {
        let mut sorted = *indices;
        sorted.sort_unstable();
        if sorted != [1, 2, 3] {
            self.push(
                field,
                format!("must be a permutation of [1, 2, 3], got {indices:?}"),
            );
        }
    }

    /// Three unit vectors (within [`AXIS_TOLERANCE`]).
    pub fn unit_vectors(&mut self, field: &str, rows: &[[f64; 3]; 3]) -> [Vector3<f64>; 3] {
        let mut out = [Vector3::zeros(); 3];
        for (i, (row, slot)) in rows.iter().zip(out.iter_mut()).enumerate() {
            let name = format!("{field}[{i}]");
            let finite = self.finite_vec(&name, row);
            let v = Vector3::from(*row);
            if finite && (v.norm() - 1.0).abs() > AXIS_TOLERANCE {
                let norm = match norm(row) {
                    Ok(norm) => format!("its norm is {norm:.12}"),
                    Err(largest) => format!("it has a component of {}", num(largest)),
                };
                self.push(name, format!("must be a unit vector, but {norm}"));
            }
            *slot = v;
        }
        out
    }

    /// The proximal arc closes: `u_i · w_i0 = cos(alpha1)`.
    pub fn proximal_closure(&mut self, limbs: &[Limb; 3], alpha1: f64) {
        for (i, limb) in limbs.iter().enumerate() {
            let uw = limb.u.dot(&limb.w0);
            if (uw - alpha1.cos()).abs() > AXIS_TOLERANCE {
                self.push(
                    format!("kinematics.axes.w0[{i}]"),
                    format!(
                        "the proximal arc does not close: u·w0 = {uw:.12} but cos(alpha1) = {:.12}",
                        alpha1.cos()
                    ),
                );
            }
        }
    }

    /// No limb's platform axis is parallel to its actuated axis: `w_i` would then keep its
    /// angle to `v_i` whatever `Theta_i`, so the loop closure fixes no `Theta_i`.
    /// In the explicit form the platform axes are `kinematics.axes.v0`.
    pub fn limb_axes(&mut self, limbs: &[Limb; 3]) {
        for (i, limb) in limbs.iter().enumerate() {
            if limb.u.cross(&limb.v0).norm() < PARALLEL_TOLERANCE {
                let n = i + 1;
                self.push(
                    format!("kinematics.axes.v0[{i}]"),
                    format!(
                        "is parallel to u[{i}]: limb {n}'s loop closure would fix no Theta_{n}"
                    ),
                );
            }
        }
    }

    /// [`Self::limb_axes`] for the cones form, where `v_i0 = u_k`, `k = platform_axis_of_limb[i]`
    /// (a valid permutation): the fault is either `k = i` or the cone that makes `u_i` and
    /// `u_k` parallel.
    pub fn cone_limb_axes(
        &mut self,
        u: &[Vector3<f64>; 3],
        platform_axis_of_limb: &[usize; 3],
        gamma_deg: f64,
        eta_deg: &[f64; 3],
    ) {
        for (i, &k) in platform_axis_of_limb.iter().enumerate() {
            let n = i + 1;
            if k == n {
                self.push(
                    "kinematics.axes.platform_axis_of_limb",
                    format!(
                        "limb {n} takes its own actuated axis as its platform axis (v_{n}0 = u_{n}): \
                         its loop closure would fix no Theta_{n}"
                    ),
                );
            } else if let Some(uk) = u.get(k.wrapping_sub(1))
                && u[i].cross(uk).norm() < PARALLEL_TOLERANCE
            {
                self.push(
                    "kinematics.axes",
                    format!(
                        "gamma_deg = {}° and eta_deg = {} make u_{n} and u_{k} parallel, and \
                         v_{n}0 = u_{k}: limb {n}'s loop closure would fix no Theta_{n}",
                        num(gamma_deg),
                        format_args!(
                            "[{}°, {}°, {}°]",
                            num(eta_deg[0]),
                            num(eta_deg[1]),
                            num(eta_deg[2])
                        )
                    ),
                );
            }
        }
    }

    /// `name`, which becomes the stem of the generated files and a module name: a
    /// lowercase ASCII letter, then lowercase letters, digits, `-` or `_`.
    pub fn model_name(&mut self, field: &str, name: &str) {
        let mut chars = name.chars();
        let well_formed = chars.next().is_some_and(|c| c.is_ascii_lowercase())
            && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_');
        if !well_formed || name.len() > MAX_NAME_LEN {
            self.push(
                field,
                format!(
                    "must be a lowercase ASCII letter followed by at most {} lowercase letters, \
                     digits, `-` or `_` (it names the generated files), got {name:?}",
                    MAX_NAME_LEN - 1
                ),
            );
        }
    }

    /// Gravity: finite and at most [`MAX_GRAVITY_M_S2`].
    pub fn gravity(&mut self, field: &str, g: &[f64; 3]) {
        if !self.finite_vec(field, g) {
            return;
        }
        let size = match norm(g) {
            Ok(norm) if norm <= MAX_GRAVITY_M_S2 => return,
            Ok(norm) => format!("|g| = {} m/s²", num(norm)),
            Err(largest) => format!("a component of {} m/s²", num(largest)),
        };
        self.push(
            field,
            format!("{size} is above {MAX_GRAVITY_M_S2} m/s²: is it in mm/s²? the file takes m/s²"),
        );
    }

    /// The singularity thresholds: finite and within [`MIN_THRESHOLD`] and
    /// [`MAX_COND_THRESHOLD`]. Thresholds that refuse even the home pose are reported by
    /// [`home_pose`], which knows the value there.
    pub fn limits(&mut self, limits: &Limits) {
        for (name, value) in [
            ("min_abs_j_theta", limits.min_abs_j_theta),
            ("min_abs_cos_theta", limits.min_abs_cos_theta),
        ] {
            let field = format!("singularity.{name}");
            if self.finite(&field, value).is_finite() && value < MIN_THRESHOLD {
                self.push(
                    field,
                    format!(
                        "must be at least {MIN_THRESHOLD:e}, got {}: a smaller threshold passes \
                         poses that are singular to rounding",
                        num(value)
                    ),
                );
            }
        }
        let field = "singularity.max_cond_j_x";
        let value = limits.max_cond_j_x;
        if self.finite(field, value).is_finite() && value > MAX_COND_THRESHOLD {
            self.push(
                field,
                format!(
                    "must be at most {MAX_COND_THRESHOLD:e}, got {}: a larger threshold passes \
                     poses that are singular to rounding",
                    num(value)
                ),
            );
        }
    }

    /// The joints' friction: coefficients in [`VISCOUS_FRICTION`] and [`COULOMB_FRICTION`],
    /// the smoothing rate in [`COULOMB_RATE`].
    pub fn friction(&mut self, field: &str, spec: &super::FrictionSpec) -> JointFriction {
        for (i, v) in spec.viscous_n_m_s_rad.iter().enumerate() {
            self.in_range(
                &format!("{field}.viscous_n_m_s_rad[{i}]"),
                *v,
                &VISCOUS_FRICTION,
            );
        }
        for (i, c) in spec.coulomb_n_m.iter().enumerate() {
            self.in_range(&format!("{field}.coulomb_n_m[{i}]"), *c, &COULOMB_FRICTION);
        }
        self.in_range(
            &format!("{field}.coulomb_rate_rad_s"),
            spec.coulomb_rate_rad_s,
            &COULOMB_RATE,
        );
        JointFriction {
            viscous: spec.viscous_n_m_s_rad.into(),
            coulomb: spec.coulomb_n_m.into(),
            coulomb_rate: spec.coulomb_rate_rad_s,
        }
    }

    /// A body: a plausible mass, centre of mass and inertia tensor.
    pub fn body(&mut self, field: &str, spec: &super::BodySpec) -> Body {
        let body = body_from(spec);
        let mass_ok = self.mass(&format!("{field}.mass_kg"), body.mass);
        self.com(&format!("{field}.com_m"), &spec.com_m);
        self.inertia(
            &format!("{field}.inertia_kg_m2"),
            &body.inertia,
            mass_ok.then_some(body.mass),
        );
        body
    }

    /// A mass [kg] within [[`MIN_MASS_KG`], [`MAX_MASS_KG`]]; whether it is.
    fn mass(&mut self, field: &str, mass: f64) -> bool {
        let reason = if !mass.is_finite() {
            format!("must be a finite number, got {}", num(mass))
        } else if mass <= 0.0 {
            format!("must be positive, got {} kg", num(mass))
        } else if mass < MIN_MASS_KG {
            format!(
                "{} kg is below {MIN_MASS_KG:e} kg (a milligram): no link or platform is so light",
                num(mass)
            )
        } else if mass > MAX_MASS_KG {
            format!(
                "{} kg is above {MAX_MASS_KG} kg: is it in grams? the file takes kg",
                num(mass)
            )
        } else {
            return true;
        };
        self.push(field, reason);
        false
    }

    /// A centre of mass [m], finite and within [`MAX_COM_M`] of O.
    fn com(&mut self, field: &str, com: &[f64; 3]) {
        if !self.finite_vec(field, com) {
            return;
        }
        let place = match norm(com) {
            Ok(distance) if distance <= MAX_COM_M => return,
            Ok(distance) => format!("lies {} m from O", num(distance)),
            Err(largest) => format!("has a component of {} m", num(largest)),
        };
        self.push(
            field,
            format!("{place}, beyond {MAX_COM_M} m: is it in mm? the file takes m"),
        );
    }

    /// Symmetric, positive definite, principal moments obeying the triangle inequality and
    /// within [`MAX_INERTIA_KG_M2`], and with `mass` (if valid) a radius of gyration within
    /// [`MAX_GYRATION_M`].
    fn inertia(&mut self, field: &str, i: &Matrix3<f64>, mass: Option<f64>) {
        if !i.iter().all(|v| v.is_finite()) {
            self.push(field, "every entry must be a finite number");
            return;
        }
        // No entry of a valid tensor exceeds its largest principal moment, and the
        // eigenvalues below square the entries: one far beyond the bound (10⁶ times it) is
        // refused as itself, before they could overflow.
        if let Some(big) = i.iter().find(|v| v.abs() > 1e6 * MAX_INERTIA_KG_M2) {
            self.push(
                field,
                format!(
                    "has an entry of {} kg·m², above {MAX_INERTIA_KG_M2} kg·m²: \
                     is it in g·mm² or kg·mm²? the file takes kg·m²",
                    num(*big)
                ),
            );
            return;
        }
        let scale = i.amax();
        let asymmetry = (i - i.transpose()).amax();
        if asymmetry > INERTIA_TOLERANCE * scale {
            self.push(
                field,
                format!(
                    "must be symmetric, but it differs from its transpose by {asymmetry:.3e} kg·m²"
                ),
            );
            return;
        }
        let mut moments = i.symmetric_eigenvalues();
        moments.as_mut_slice().sort_unstable_by(f64::total_cmp);
        let [smallest, middle, largest] = [moments.x, moments.y, moments.z];
        if smallest <= 0.0 {
            self.push(
                field,
                format!(
                    "must be positive definite, but its smallest principal moment is {smallest:.6e} kg·m²"
                ),
            );
        } else if smallest + middle < largest * (1.0 - INERTIA_TOLERANCE) {
            self.push(
                field,
                format!(
                    "principal moments {smallest:.6e}, {middle:.6e}, {largest:.6e} kg·m² break the \
                     triangle inequality ({smallest:.6e} + {middle:.6e} < {largest:.6e}): no rigid body has them"
                ),
            );
        } else if largest > MAX_INERTIA_KG_M2 {
            self.push(
                field,
                format!(
                    "its largest principal moment {largest:.6e} kg·m² is above {MAX_INERTIA_KG_M2} kg·m²: \
                     is it in g·mm² or kg·mm²? the file takes kg·m²"
                ),
            );
        } else if let Some(mass) = mass {
            let gyration = (largest / mass).sqrt();
            if gyration > MAX_GYRATION_M {
                self.push(
                    field,
                    format!(
                        "its largest principal moment {largest:.6e} kg·m² and the mass {} kg put \
                         the radius of gyration at {gyration:.3} m, beyond {MAX_GYRATION_M} m: \
                         is it in g·m²? the file takes kg·m²",
                        num(mass)
                    ),
                );
            }
        }
    }
}

/// The Euclidean norm of finite `values`, or, where it overflows, their largest magnitude
/// (so that a message names a number, not `inf`).
fn norm(values: &[f64]) -> Result<f64, f64> {
    let norm = values.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm.is_finite() {
        Ok(norm)
    } else {
        Err(values.iter().fold(0.0, |m, v| v.abs().max(m)))
    }
}

/// The resolved robot must reach its home pose `x = 0` in its working mode, within the
/// singularity thresholds. A threshold that refuses even home is named with the value
/// there; a non-finite value means the axes are degenerate.
pub fn home_pose(params: &ModelParams) -> Result<(), Vec<Problem>> {
    let error = match crate::numeric::pose::<f64>(params, &Vector3::zeros()) {
        Ok(_) => return Ok(()),
        Err(e) => e,
    };
    let (field, reason) = match error {
        ModelError::Unreachable { .. } => (
            "kinematics".to_owned(),
            format!("the axes do not close the loops at home (x = 0): {error}"),
        ),
        ModelError::Singular {
            check,
            value,
            threshold,
        } if value.is_finite() => {
            let name = match check {
                Check::JTheta => "min_abs_j_theta",
                Check::JxCondition => "max_cond_j_x",
                Check::EulerRate => "min_abs_cos_theta",
            };
            let value = if value.abs() >= 1e-3 {
                format!("{value:.6}")
            } else {
                format!("{value:.4e}")
            };
            (
                format!("singularity.{name}"),
                format!(
                    "{} refuses even the home pose x = 0, where {check} = {value}: \
                     the threshold is too strict, or the axes are nearly singular at home",
                    num(threshold)
                ),
            )
        }
        _ => (
            "kinematics.axes".to_owned(),
            format!("the axes are degenerate: at the home pose x = 0, {error}"),
        ),
    };
    Err(vec![Problem { field, reason }])
}
