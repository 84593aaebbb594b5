//! The numeric reference: the paper's route (Eqs. 16-35) evaluated with nalgebra.
//!
//! This is the implementation every generated function is checked against. It follows
//! docs/model.md §6 literally: body Jacobians stacked into `J` (42×3), `M`, `W` and `G_w` per
//! body, `H = (J^T A)⁻¹ J^T M J` with `J^T A = J_sigma^T`, and so on.
//!
//! `Jdot` and `Hdot` are exact: the pose and body computations are generic over the
//! scalar, and one pass in dual numbers `x + ε·xdot` yields each quantity together with
//! its time derivative along `xdot` (forward-mode automatic differentiation, accurate to
//! rounding). `tests/it/dynamics.rs` checks both against finite differences along a
//! trajectory.

mod bodies;
mod forward_kinematics;
mod pose;

use nalgebra::{Matrix3, RealField, SMatrix, Vector3};
use num_dual::Dual64;
use rsp_runtime::model::{ensure_finite, ensure_finite_output};
use rsp_runtime::regressor::{DynamicsRegressor, Regressor};
use rsp_runtime::{
    Acceleration, Dynamics, Kinematics, Mat3, Model, ModelError, Terms, ThroughTerms, Vec3,
};

use bodies::BODY_PARTS;
pub use bodies::{BODY_COUNT, BodyPose};
pub use pose::{LimbPose, Pose, frames, pose};
pub use rsp_runtime::checks::frobenius_condition;

use crate::params::{ModelParams, STANDARD_SLOTS, StandardSlot};

/// The stacked body Jacobian `J` of Eq. (29): rows `6j..6j+6` are body `j`'s twist
/// `[omega_j; v_j]` (Eq. 23 order).
pub type StackedJacobian = SMatrix<f64, 42, 3>;

/// Kinetic and potential energy of the mechanism [J].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// `½ Σ (omega_j^T I_j omega_j + m_j |v_j|²)`.
    pub kinetic: f64,
    /// `−Σ m_j g · r_j`, zero when every centre of mass is at `O`.
    pub potential: f64,
}

/// The numeric reference model of one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericModel {
    params: ModelParams,
}

/// Everything one dual-number pass yields, in `f64`.
struct Evaluation {
    pose: Pose<f64>,
    bodies: [BodyPose<f64>; BODY_COUNT],
    /// `d/dt` of each body's `(j_omega, j_v)` along `xdot`.
    bodies_dot: [(Mat3, Mat3); BODY_COUNT],
    /// `(J^T A)⁻¹ = J_sigma^-T`.
    j_sigma_t_inv: Mat3,
    h: Mat3,
    hdot: Mat3,
}

fn rows<T: RealField + Copy>(
    pose: &Pose<T>,
    row: impl Fn(&LimbPose<T>) -> Vector3<T>,
) -> Matrix3<T> {
    let [l1, l2, l3] = &pose.limbs;
    Matrix3::from_rows(&[
        row(l1).transpose(),
        row(l2).transpose(),
        row(l3).transpose(),
    ])
}

/// `J^T M J = Σ_j (J_omega^T I J_omega + m J_v^T J_v)`.
fn mass_matrix<T: RealField + Copy>(bodies: &[BodyPose<T>; BODY_COUNT]) -> Matrix3<T> {
    bodies.iter().fold(Matrix3::zeros(), |acc, b| {
        acc + b.j_omega.transpose() * b.inertia * b.j_omega + b.j_v.transpose() * b.j_v * b.mass
    })
}

impl NumericModel {
    /// The reference model of the robot `params`.
    pub fn new(params: ModelParams) -> Self {
        Self { params }
    }

    /// The robot's parameters.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// One pass in dual numbers at `x + ε·xdot`.
    fn evaluate(&self, x: &Vec3, xdot: &Vec3) -> Result<Evaluation, ModelError> {
        ensure_finite("x", x)?;
        ensure_finite("xdot", xdot)?;
        let xd = x.zip_map(xdot, Dual64::new);
        let pose = pose::<Dual64>(&self.params, &xd)?;
        let bodies = bodies::bodies(&self.params, &pose);
        let j_sigma = rows(&pose, |l| l.sigma);
        let j_sigma_t_inv =
            j_sigma
                .transpose()
                .try_inverse()
                .ok_or(ModelError::NonFiniteOutput {
                    output: "J_sigma^-T",
                })?;
        let h = j_sigma_t_inv * mass_matrix(&bodies);
        let re = |m: &Matrix3<Dual64>| m.map(|d| d.re);
        let eps = |m: &Matrix3<Dual64>| m.map(|d| d.eps);
        Ok(Evaluation {
            pose: pose_re(&pose),
            bodies: bodies.map(|b| BodyPose {
                rotation: re(&b.rotation),
                com: b.com.map(|d| d.re),
                j_omega: re(&b.j_omega),
                j_v: re(&b.j_v),
                inertia: re(&b.inertia),
                mass: b.mass.re,
            }),
            bodies_dot: bodies.map(|b| (eps(&b.j_omega), eps(&b.j_v))),
            j_sigma_t_inv: re(&j_sigma_t_inv),
            h: re(&h),
            hdot: eps(&h),
        })
    }

    /// `C(x, xdot)` and `G(x)` from an evaluation (Eq. 35).
    fn c_and_g(&self, ev: &Evaluation, xdot: &Vec3) -> (Mat3, Vec3) {
        let g = self.params.gravity;
        let (c_raw, g_raw) = ev.bodies.iter().zip(&ev.bodies_dot).fold(
            (Mat3::zeros(), Vec3::zeros()),
            |(c, gw), (b, (jw_dot, jv_dot))| {
                let omega = b.j_omega * xdot;
                let c_body = b.j_omega.transpose()
                    * (omega.cross_matrix() * b.inertia * b.j_omega + b.inertia * jw_dot)
                    + b.j_v.transpose() * jv_dot * b.mass;
                (c + c_body, gw + b.j_v.transpose() * g * b.mass)
            },
        );
        (ev.j_sigma_t_inv * c_raw, -(ev.j_sigma_t_inv * g_raw))
    }

    /// The stacked `J` and `Jdot` (Eq. 29) at `x`, `xdot`.
    pub fn jacobians(
        &self,
        x: &Vec3,
        xdot: &Vec3,
    ) -> Result<(StackedJacobian, StackedJacobian), ModelError> {
        let ev = self.evaluate(x, xdot)?;
        let mut j = StackedJacobian::zeros();
        let mut jdot = StackedJacobian::zeros();
        for (k, (b, (jw_dot, jv_dot))) in ev.bodies.iter().zip(&ev.bodies_dot).enumerate() {
            j.fixed_view_mut::<3, 3>(6 * k, 0).copy_from(&b.j_omega);
            j.fixed_view_mut::<3, 3>(6 * k + 3, 0).copy_from(&b.j_v);
            jdot.fixed_view_mut::<3, 3>(6 * k, 0).copy_from(jw_dot);
            jdot.fixed_view_mut::<3, 3>(6 * k + 3, 0).copy_from(jv_dot);
        }
        Ok((j, jdot))
    }

    /// Every body's pose and mass data at `x` (world frame).
    pub fn bodies(&self, x: &Vec3) -> Result<[BodyPose<f64>; BODY_COUNT], ModelError> {
        ensure_finite("x", x)?;
        Ok(bodies::bodies(&self.params, &pose(&self.params, x)?))
    }

    /// Kinetic and potential energy at `x`, `xdot`, computed body by body.
    pub fn energy(&self, x: &Vec3, xdot: &Vec3) -> Result<Energy, ModelError> {
        ensure_finite("xdot", xdot)?;
        let bodies = self.bodies(x)?;
        let g = self.params.gravity;
        Ok(bodies.iter().fold(
            Energy {
                kinetic: 0.0,
                potential: 0.0,
            },
            |e, b| {
                let omega = b.j_omega * xdot;
                let v = b.j_v * xdot;
                Energy {
                    kinetic: e.kinetic
                        + 0.5 * (omega.dot(&(b.inertia * omega)) + b.mass * v.norm_squared()),
                    potential: e.potential - b.mass * g.dot(&b.com),
                }
            },
        ))
    }
}

fn pose_re(p: &Pose<Dual64>) -> Pose<f64> {
    let v = |v: &Vector3<Dual64>| v.map(|d| d.re);
    Pose {
        q: p.q.map(|d| d.re),
        e: p.e.map(|d| d.re),
        limbs: p.limbs.map(|l| LimbPose {
            v: v(&l.v),
            w: v(&l.w),
            theta: l.theta.re,
            beta: l.beta.re,
            j_theta: l.j_theta.re,
            j_x: v(&l.j_x),
            sigma: v(&l.sigma),
            rho: v(&l.rho),
        }),
    }
}

/// `J_a = −J_theta⁻¹ J_x` with the diagonal `J_theta` inverted row by row.
fn j_a(pose: &Pose<f64>) -> Mat3 {
    rows(pose, |l| -l.j_x / l.j_theta)
}

impl Model for NumericModel {
    fn kinematics(&self, x: &Vec3) -> Result<Kinematics, ModelError> {
        ensure_finite("x", x)?;
        let p = pose(&self.params, x)?;
        let [l1, l2, l3] = &p.limbs;
        let k = Kinematics {
            theta: Vec3::new(l1.theta, l2.theta, l3.theta),
            beta: Vec3::new(l1.beta, l2.beta, l3.beta),
            j_sigma: rows(&p, |l| l.sigma),
            j_p: rows(&p, |l| l.rho),
            j_a: j_a(&p),
            e: p.e,
        };
        ensure_finite_output("j_sigma", &k.j_sigma)?;
        ensure_finite_output("j_p", &k.j_p)?;
        Ok(k)
    }

    fn dynamics(&self, x: &Vec3, xdot: &Vec3) -> Result<Dynamics, ModelError> {
        let ev = self.evaluate(x, xdot)?;
        let (c, g) = self.c_and_g(&ev, xdot);
        ensure_finite_output("h", &ev.h)?;
        ensure_finite_output("c", &c)?;
        ensure_finite_output("g", &g)?;
        ensure_finite_output("hdot", &ev.hdot)?;
        Ok(Dynamics {
            h: ev.h,
            c,
            g,
            hdot: ev.hdot,
        })
    }

    fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
        let ev = self.evaluate(x, xdot)?;
        let (c, g) = self.c_and_g(&ev, xdot);
        let t = Terms {
            h: ev.h,
            c_xdot: c * xdot,
            g,
            hdot_xdot: ev.hdot * xdot,
            j_sigma: rows(&ev.pose, |l| l.sigma),
            j_a: j_a(&ev.pose),
        };
        ensure_finite_output("h", &t.h)?;
        ensure_finite_output("c_xdot", &t.c_xdot)?;
        ensure_finite_output("g", &t.g)?;
        ensure_finite_output("hdot_xdot", &t.hdot_xdot)?;
        Ok(t)
    }

    /// The reference formulation with the model file's joint friction.
    fn forward_dynamics(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        tau: &Vec3,
        moment: &Vec3,
    ) -> Result<Acceleration, ModelError> {
        ThroughTerms::new(self, self.params.friction).forward_dynamics(x, xdot, tau, moment)
    }
}

/// The numeric reference's own regressor, from the dynamics' linearity in the standard
/// parameters: every body turns about O, so its share of the joint-space equation is
/// `J_omega^T (I_O·alpha + omega × I_O·omega − h × g)` with `I_O = R I R^T` and
/// `h = R (m r)` in world axes (its mass enters only through them), mapped to the
/// actuators by `J_sigma^-T`; column `k` is that sum with the body data set to parameter
/// `k`'s unit. The friction columns are `thetadot_j` and `tanh(thetadot_j / rate)` on row
/// `j`.
impl DynamicsRegressor for NumericModel {
    fn regressor(&self, x: &Vec3, xdot: &Vec3, xddot: &Vec3) -> Result<Regressor, ModelError> {
        ensure_finite("xddot", xddot)?;
        let ev = self.evaluate(x, xdot)?;
        let g = self.params.gravity;
        let theta_dot = rows(&ev.pose, |l| l.sigma) * xdot;
        let rate = self.params.friction.coulomb_rate;
        // The bodies of one kind, each with its angular velocity and acceleration.
        let of_kind = |part| {
            ev.bodies
                .iter()
                .zip(&ev.bodies_dot)
                .zip(BODY_PARTS)
                .filter(move |(_, p)| *p == part)
                .map(|((b, (jw_dot, _)), _)| {
                    (b, b.j_omega * xdot, b.j_omega * xddot + jw_dot * xdot)
                })
        };
        let unit = |j: usize| Vec3::from_fn(|i, _| if i == j { 1.0 } else { 0.0 });
        let mut y = Regressor::zeros();
        for (k, slot) in STANDARD_SLOTS.iter().enumerate() {
            let column = match *slot {
                StandardSlot::Mass(_) => Vec3::zeros(),
                StandardSlot::FirstMoment(part, c) => {
                    ev.j_sigma_t_inv
                        * of_kind(part).fold(Vec3::zeros(), |sum, (b, _, _)| {
                            sum + b.j_omega.transpose() * g.cross(&(b.rotation * unit(c)))
                        })
                }
                StandardSlot::InertiaO(part, r, c) => {
                    let basis = unit(r) * unit(c).transpose() + unit(c) * unit(r).transpose();
                    let basis = if r == c { basis * 0.5 } else { basis };
                    ev.j_sigma_t_inv
                        * of_kind(part).fold(Vec3::zeros(), |sum, (b, omega, alpha)| {
                            let i = b.rotation * basis * b.rotation.transpose();
                            sum + b.j_omega.transpose() * (i * alpha + omega.cross(&(i * omega)))
                        })
                }
                StandardSlot::Viscous(j) => unit(j) * theta_dot[j],
                StandardSlot::Coulomb(j) => unit(j) * (theta_dot[j] / rate).tanh(),
            };
            y.set_column(k, &column);
        }
        ensure_finite_output("y", &y)?;
        Ok(y)
    }
}
