//! Kinematics of a pose (docs/model.md §1-4), generic over the scalar so that the same code runs
//! on `f64` and on dual numbers.

use nalgebra::{Matrix3, RealField, Vector3};
use rsp_runtime::{ModelError, checks};

use crate::params::{Limb, ModelParams};

/// One limb at a pose.
#[derive(Debug, Clone, Copy)]
pub struct LimbPose<T: RealField + Copy> {
    /// Platform axis `v_i = Q(x) v_i0`.
    pub v: Vector3<T>,
    /// Intermediate axis `w_i = Rot(u_i, Theta_i) w_i0`.
    pub w: Vector3<T>,
    /// Actuated angle `Theta_i` [rad], in (−π, π].
    pub theta: T,
    /// Signed passive angle `beta_i` [rad] (docs/model.md §3).
    pub beta: T,
    /// `J_theta,ii = (w_i × u_i) · v_i`.
    pub j_theta: T,
    /// Row `i` of `J_x`: `(w_i × v_i)^T`.
    pub j_x: Vector3<T>,
    /// Row `i` of `J_sigma` (`Theta_i dot = sigma_i · xdot`).
    pub sigma: Vector3<T>,
    /// Row `i` of `J_p` (`beta_i dot = rho_i · xdot`).
    pub rho: Vector3<T>,
}

/// The mechanism at a pose `x` [rad].
#[derive(Debug, Clone, Copy)]
pub struct Pose<T: RealField + Copy> {
    /// Platform orientation `Q(x) = Rx(phi) Ry(theta) Rz(psi)`.
    pub q: Matrix3<T>,
    /// `omega = E(x) xdot`, columns `[e1, Rx(phi) e2, Rx(phi) Ry(theta) e3]`.
    pub e: Matrix3<T>,
    /// Limbs 1 to 3.
    pub limbs: [LimbPose<T>; 3],
}

/// `f64` value of a generic scalar (the real part of a dual number).
pub fn re<T: RealField + Copy>(t: T) -> f64 {
    t.to_subset().unwrap_or(f64::NAN)
}

fn c<T: RealField + Copy>(v: f64) -> T {
    nalgebra::convert(v)
}

/// Inverse kinematics with Jacobians at `x`, checked against the model's thresholds.
pub fn pose<T: RealField + Copy>(
    params: &ModelParams,
    x: &Vector3<T>,
) -> Result<Pose<T>, ModelError> {
    let (q, e) = frames(x);
    checks::euler_rate(&params.limits, re(x.y).cos())?;
    let [l1, l2, l3] = &params.limbs;
    let limbs = [
        limb(params, l1, 1, &q, &e)?,
        limb(params, l2, 2, &q, &e)?,
        limb(params, l3, 3, &q, &e)?,
    ];
    check_conditioning(params, &limbs)?;
    Ok(Pose { q, e, limbs })
}

/// `(Q(x), E(x))`: the platform's orientation and the map `omega = E(x) xdot` (docs/model.md §1).
pub fn frames<T: RealField + Copy>(x: &Vector3<T>) -> (Matrix3<T>, Matrix3<T>) {
    let (sp, cp) = x.x.sin_cos();
    let (st, ct) = x.y.sin_cos();
    let (ss, cs) = x.z.sin_cos();
    let (zero, one) = (T::zero(), T::one());
    let rx = Matrix3::new(one, zero, zero, zero, cp, -sp, zero, sp, cp);
    let ry = Matrix3::new(ct, zero, st, zero, one, zero, -st, zero, ct);
    let rz = Matrix3::new(cs, -ss, zero, ss, cs, zero, zero, zero, one);
    let e = Matrix3::from_columns(&[Vector3::x(), rx * Vector3::y(), rx * ry * Vector3::z()]);
    (rx * ry * rz, e)
}

/// Rotation of `w0` about the unit axis `u` by `theta` (Rodrigues), with
/// `cos_alpha1 = u · w0`.
pub fn rotate_w<T: RealField + Copy>(
    u: &Vector3<T>,
    w0: &Vector3<T>,
    cos_alpha1: T,
    theta: T,
) -> Vector3<T> {
    let (s, co) = theta.sin_cos();
    w0 * co + u.cross(w0) * s + u * (cos_alpha1 * (T::one() - co))
}

fn limb<T: RealField + Copy>(
    params: &ModelParams,
    limb: &Limb,
    number: usize,
    q: &Matrix3<T>,
    e: &Matrix3<T>,
) -> Result<LimbPose<T>, ModelError> {
    let u: Vector3<T> = limb.u.cast();
    let w0: Vector3<T> = limb.w0.cast();
    let v = q * limb.v0.cast::<T>();
    let cos_alpha1 = u.dot(&w0);
    let uv = u.dot(&v);
    // w_i(Theta) · v_i = A cos(Theta) + B sin(Theta) + D (docs/model.md §3).
    let a = w0.dot(&v) - cos_alpha1 * uv;
    let b = u.cross(&w0).dot(&v);
    let d = cos_alpha1 * uv;
    let radius = (a * a + b * b).sqrt();
    let offset = c::<T>(params.alpha2.cos()) - d;
    checks::reach(number, re(offset.abs() - radius))?;
    let sign: T = c(params.working_mode.sign());
    let theta = wrap(b.atan2(a) + sign * (offset / radius).acos());
    let w = rotate_w(&u, &w0, cos_alpha1, theta);
    let j_theta = w.cross(&u).dot(&v);
    let j_x = w.cross(&v);
    let y1 = w.cross(&u);
    let y2 = v.cross(&w);
    let beta = w.dot(&y1.cross(&y2)).atan2(y1.dot(&y2));
    // Eq. (8)-(12): thetadot_i = -(j_x · omega) / j_theta, omega = E xdot.
    let sigma = -(e.transpose() * j_x) / j_theta;
    // The platform's angular velocity is u thetadot + w betadot + v (spin about v); crossing
    // with v removes the spin: (omega - u thetadot) × v = betadot (w × v).
    let n2 = j_x.norm_squared();
    let rho = (e.transpose() * v.cross(&j_x) - sigma * u.cross(&v).dot(&j_x)) / n2;
    Ok(LimbPose {
        v,
        w,
        theta,
        beta,
        j_theta,
        j_x,
        sigma,
        rho,
    })
}

/// Wraps an angle from (−3π, 3π) into (−π, π].
fn wrap<T: RealField + Copy>(angle: T) -> T {
    if angle > T::pi() {
        angle - T::two_pi()
    } else if angle <= -T::pi() {
        angle + T::two_pi()
    } else {
        angle
    }
}

fn check_conditioning<T: RealField + Copy>(
    params: &ModelParams,
    limbs: &[LimbPose<T>; 3],
) -> Result<(), ModelError> {
    checks::conditioning(
        &params.limits,
        &limbs.map(|l| re(l.j_theta)),
        &limbs.map(|l| l.j_x.map(re)),
    )
}
