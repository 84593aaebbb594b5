//! The seven moving bodies at a pose (docs/model.md §5): frames, centres of mass, inertias and
//! the body Jacobians that make up the 42×3 `J` of Eq. (29).

use nalgebra::{Matrix3, RealField, Vector3};

use super::pose::{LimbPose, Pose};
use crate::params::{Body, ModelParams, Part};

/// The number of moving bodies.
pub const BODY_COUNT: usize = 7;

/// The kind of each body, in Eq. (23) order (as [`bodies`]).
pub(crate) const BODY_PARTS: [Part; BODY_COUNT] = [
    Part::Proximal,
    Part::Distal,
    Part::Platform,
    Part::Proximal,
    Part::Distal,
    Part::Proximal,
    Part::Distal,
];

/// One body at a pose: its block of `J` and its mass data in world axes.
#[derive(Debug, Clone, Copy)]
pub struct BodyPose<T: RealField + Copy> {
    /// Body frame (columns `e_x, e_y, e_z`) in world axes.
    pub rotation: Matrix3<T>,
    /// Centre of mass in the world frame [m].
    pub com: Vector3<T>,
    /// `omega_j = j_omega · xdot` [rad/s]: rows 1-3 of this body's block of `J`.
    pub j_omega: Matrix3<T>,
    /// `v_j = j_v · xdot` [m/s], `v_j = omega_j × r_j`: rows 4-6 of the block.
    pub j_v: Matrix3<T>,
    /// Inertia about the centre of mass in world axes, `R I R^T` [kg·m²].
    pub inertia: Matrix3<T>,
    /// Mass [kg].
    pub mass: T,
}

/// The frame whose `e_x` bisects the arc from `a` to `b`, with `e_y` normal to its plane.
fn arc_frame<T: RealField + Copy>(a: &Vector3<T>, b: &Vector3<T>) -> Matrix3<T> {
    let ex = (a + b).normalize();
    let ey = a.cross(b).normalize();
    Matrix3::from_columns(&[ex, ey, ex.cross(&ey)])
}

fn body<T: RealField + Copy>(
    data: &Body,
    rotation: Matrix3<T>,
    j_omega: Matrix3<T>,
) -> BodyPose<T> {
    let com = rotation * data.com.cast::<T>();
    BodyPose {
        rotation,
        com,
        j_omega,
        j_v: -com.cross_matrix() * j_omega,
        inertia: rotation * data.inertia.cast::<T>() * rotation.transpose(),
        mass: nalgebra::convert(data.mass),
    }
}

fn limb_bodies<T: RealField + Copy>(
    params: &ModelParams,
    u: &Vector3<f64>,
    limb: &LimbPose<T>,
) -> (BodyPose<T>, BodyPose<T>) {
    let u: Vector3<T> = u.cast();
    let proximal_omega = u * limb.sigma.transpose();
    // Eq. (27b): the distal link turns at u thetadot + w betadot.
    let distal_omega = proximal_omega + limb.w * limb.rho.transpose();
    (
        body(&params.proximal, arc_frame(&u, &limb.w), proximal_omega),
        body(&params.distal, arc_frame(&limb.w, &limb.v), distal_omega),
    )
}

/// The bodies in Eq. (23) order: proximal 1, distal 1, platform, proximal 2, distal 2,
/// proximal 3, distal 3.
pub fn bodies<T: RealField + Copy>(
    params: &ModelParams,
    pose: &Pose<T>,
) -> [BodyPose<T>; BODY_COUNT] {
    let [l1, l2, l3] = &params.limbs;
    let [p1, p2, p3] = &pose.limbs;
    let (prox1, dist1) = limb_bodies(params, &l1.u, p1);
    let (prox2, dist2) = limb_bodies(params, &l2.u, p2);
    let (prox3, dist3) = limb_bodies(params, &l3.u, p3);
    let platform = body(&params.platform, pose.q, pose.e);
    [prox1, dist1, platform, prox2, dist2, prox3, dist3]
}
