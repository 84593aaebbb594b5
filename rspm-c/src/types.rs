//! The plain structs that cross the boundary. Vectors are `double[3]` in the order of
//! `x = [phi, theta, psi]` or of the limbs; matrices are `double[3][3]`, row-major
//! (`m[i][j]` is row `i`, column `j`; a row of `J_sigma`, `J_p` or `J_a` is a limb).

use rsp_runtime::control::{Measurement, Reference};
use rsp_runtime::{Acceleration, Dynamics, Kinematics, Mat3, ModelError, Terms, Vec3};

use crate::error::Failure;

/// A 3×3 matrix, row-major.
pub type RspmMat3 = [[f64; 3]; 3];

/// `m` row-major.
#[inline]
pub fn rows(m: &Mat3) -> RspmMat3 {
    // nalgebra stores columns.
    let [[a, b, c], [d, e, f], [g, h, i]] = m.data.0;
    [[a, d, g], [b, e, h], [c, f, i]]
}

/// The matrix whose rows are `m`.
pub fn matrix(m: &RspmMat3) -> Mat3 {
    let [[a, b, c], [d, e, f], [g, h, i]] = *m;
    Mat3::from_data(rsp_runtime::nalgebra::ArrayStorage([
        [a, d, g],
        [b, e, h],
        [c, f, i],
    ]))
}

/// What a controller measures at a tick.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmMeasurement {
    /// Time [s].
    pub t: f64,
    /// Pose `x` [rad], intrinsic XYZ Euler angles of the platform.
    pub x: [f64; 3],
    /// Rate `xdot` [rad/s].
    pub xdot: [f64; 3],
}

impl From<&RspmMeasurement> for Measurement {
    fn from(m: &RspmMeasurement) -> Self {
        Self {
            t: m.t,
            x: Vec3::from(m.x),
            xdot: Vec3::from(m.xdot),
        }
    }
}

/// The desired motion at one instant.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmReference {
    /// `x_d` [rad].
    pub x: [f64; 3],
    /// `xdot_d` [rad/s].
    pub xdot: [f64; 3],
    /// `xddot_d` [rad/s²].
    pub xddot: [f64; 3],
}

impl From<&RspmReference> for Reference {
    fn from(r: &RspmReference) -> Self {
        Self {
            x: Vec3::from(r.x),
            xdot: Vec3::from(r.xdot),
            xddot: Vec3::from(r.xddot),
        }
    }
}

impl From<&Reference> for RspmReference {
    fn from(r: &Reference) -> Self {
        Self {
            x: r.x.into(),
            xdot: r.xdot.into(),
            xddot: r.xddot.into(),
        }
    }
}

/// Inverse kinematics and the Jacobians at a pose.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmKinematics {
    /// Actuated joint angles `Theta_i` [rad], right-handed about `u_i`.
    pub theta: [f64; 3],
    /// Signed passive joint angles `beta_i` [rad].
    pub beta: [f64; 3],
    /// `thetadot = J_sigma · xdot`.
    pub j_sigma: RspmMat3,
    /// `betadot = J_p · xdot`.
    pub j_p: RspmMat3,
    /// `thetadot = J_a · omega`, `omega` the platform's angular velocity [rad/s].
    pub j_a: RspmMat3,
    /// `omega = E(x) · xdot`.
    pub e: RspmMat3,
}

impl From<&Kinematics> for RspmKinematics {
    fn from(k: &Kinematics) -> Self {
        Self {
            theta: k.theta.into(),
            beta: k.beta.into(),
            j_sigma: rows(&k.j_sigma),
            j_p: rows(&k.j_p),
            j_a: rows(&k.j_a),
            e: rows(&k.e),
        }
    }
}

/// The task-space dynamics `H·xddot + C·xdot + G = tau`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmDynamics {
    /// Inertia matrix `H(x)` [N·m·s²/rad].
    pub h: RspmMat3,
    /// Velocity matrix `C(x, xdot)` [N·m·s/rad].
    pub c: RspmMat3,
    /// Gravity torques `G(x)` [N·m].
    pub g: [f64; 3],
    /// `Hdot(x, xdot)` [N·m·s/rad].
    pub hdot: RspmMat3,
}

impl From<&Dynamics> for RspmDynamics {
    fn from(d: &Dynamics) -> Self {
        Self {
            h: rows(&d.h),
            c: rows(&d.c),
            g: d.g.into(),
            hdot: rows(&d.hdot),
        }
    }
}

/// What a controller and the observer need at one tick, from one evaluation.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmTerms {
    /// `H(x)` [N·m·s²/rad].
    pub h: RspmMat3,
    /// `C(x, xdot)·xdot` [N·m].
    pub c_xdot: [f64; 3],
    /// `G(x)` [N·m].
    pub g: [f64; 3],
    /// `Hdot(x, xdot)·xdot` [N·m/s].
    pub hdot_xdot: [f64; 3],
    /// `J_sigma(x)`.
    pub j_sigma: RspmMat3,
    /// `J_a(x)`.
    pub j_a: RspmMat3,
}

impl From<&Terms> for RspmTerms {
    fn from(t: &Terms) -> Self {
        let mut out = Self::default();
        out.set(t);
        out
    }
}

impl RspmTerms {
    /// Writes `t` in place (no temporary: the per-tick copy out).
    #[inline]
    pub fn set(&mut self, t: &Terms) {
        self.h = rows(&t.h);
        self.c_xdot = t.c_xdot.into();
        self.g = t.g.into();
        self.hdot_xdot = t.hdot_xdot.into();
        self.j_sigma = rows(&t.j_sigma);
        self.j_a = rows(&t.j_a);
    }
}

impl RspmTerms {
    /// The runtime's terms, if every entry is finite; else the field holding a NaN or an
    /// infinity.
    pub fn checked(&self) -> Result<Terms, Failure> {
        let finite = |input: &'static str, v: &[f64]| match v.iter().position(|c| !c.is_finite()) {
            None => Ok(()),
            Some(index) => {
                let e = ModelError::NonFiniteInput { input, index };
                Err(Failure::Model("an input", None, e))
            }
        };
        finite("terms.h", self.h.as_flattened())?;
        finite("terms.c_xdot", &self.c_xdot)?;
        finite("terms.g", &self.g)?;
        finite("terms.hdot_xdot", &self.hdot_xdot)?;
        finite("terms.j_sigma", self.j_sigma.as_flattened())?;
        finite("terms.j_a", self.j_a.as_flattened())?;
        Ok(Terms {
            h: matrix(&self.h),
            c_xdot: Vec3::from(self.c_xdot),
            g: Vec3::from(self.g),
            hdot_xdot: Vec3::from(self.hdot_xdot),
            j_sigma: matrix(&self.j_sigma),
            j_a: matrix(&self.j_a),
        })
    }
}

/// The plant's response at one state.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmAcceleration {
    /// `xddot` [rad/s²].
    pub xddot: [f64; 3],
    /// `J_a(x)`, through which the external moment acted.
    pub j_a: RspmMat3,
}

impl From<&Acceleration> for RspmAcceleration {
    fn from(a: &Acceleration) -> Self {
        Self {
            xddot: a.xddot.into(),
            j_a: rows(&a.j_a),
        }
    }
}
