//! The robot as a MuJoCo model (MJCF): the seven bodies of docs/model.md §5 with their masses,
//! centres of mass and inertias, the revolute joints on docs/model.md's axes, the three loops
//! closed by equality constraints, motors on the three proximal joints, and the model
//! file's joint friction on them.
//!
//! The tree: each limb's proximal link hangs from the world on a hinge about `u_i`
//! (`theta<i>`, its angle is `Theta_i`), its distal link from the proximal on a hinge
//! about `w_i` (`beta<i>`, its angle is the signed `beta_i` of docs/model.md §3); the platform hangs
//! from the world on a ball joint at `O` (`platform`, its quaternion is `Q(x)`). Each loop
//! is closed by a `connect` constraint that pins the point [`ANCHOR_RADIUS`] along `v_i`
//! of distal `i` to the platform: both turn about `O`, so the pinned point makes `v_i` a
//! common axis, a revolute joint. Every body's frame at the model's reference
//! configuration is its docs/model.md §5 frame at home, so the model file's centres of mass and
//! inertias appear unchanged in the `<inertial>` elements, and the joint `ref`s are the
//! home angles: MuJoCo's `qpos` of the hinges are `Theta_i` and `beta_i` themselves.
//!
//! The solver settings ([`SolverSettings`]) were chosen by the measurement in
//! `docs/python.md` (forward-dynamics agreement and the passive drop against the numeric
//! reference).

use std::fmt::Write as _;

use nalgebra::{Matrix3, Vector3};
use rsp_runtime::{ModelError, Vec3};

use crate::numeric::{BodyPose, NumericModel, pose};
use crate::params::{Body, JointFriction, ModelParams};

/// How far along `v_i` the loop-closing point lies [m] (also the drawn arcs' radius).
pub const ANCHOR_RADIUS: f64 = 0.2;

/// MuJoCo's integration and constraint settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Time step [s].
    pub timestep: f64,
    /// MuJoCo's integrator name (`Euler`, `RK4`, `implicit`, `implicitfast`).
    pub integrator: &'static str,
    /// The loop constraints' `solref`: time constant [s] and damping ratio.
    pub solref: [f64; 2],
    /// The loop constraints' `solimp`: `dmin dmax width midpoint power`.
    pub solimp: [f64; 5],
}

impl Default for SolverSettings {
    /// The measured choice (`docs/python.md`): 0.25 ms RK4 steps (four per 1 kHz control
    /// tick, as the RK4 plant's substeps), the stiffest critically damped constraint MuJoCo
    /// allows at that step (time constant two steps), and an impedance of 0.9999, which
    /// bounds the constraints' softness to about 1e-4 of the accelerations.
    fn default() -> Self {
        Self {
            timestep: 2.5e-4,
            integrator: "RK4",
            solref: [5e-4, 1.0],
            solimp: [0.9999, 0.9999, 0.001, 0.5, 2.0],
        }
    }
}

/// `v` as MJCF's space-separated numbers.
fn list(v: &[f64]) -> String {
    v.iter()
        .map(|c| format!("{c:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn vector(v: &Vector3<f64>) -> String {
    list(v.as_slice())
}

/// A frame's orientation relative to its parent as MJCF's `xyaxes` (its x and y axes).
fn xyaxes(relative: &Matrix3<f64>) -> String {
    let (x, y) = (relative.column(0), relative.column(1));
    list(&[x[0], x[1], x[2], y[0], y[1], y[2]])
}

/// Joint `i`'s friction as MuJoCo's `damping` (viscous) and `frictionloss` (dry friction
/// as a constraint, where the model smooths its sign with `tanh`), if it has any.
fn joint_friction(f: &JointFriction, i: usize) -> String {
    let (viscous, coulomb) = (f.viscous[i], f.coulomb[i]);
    let mut s = String::new();
    if viscous != 0.0 {
        s.push_str(&format!(r#" damping="{viscous}""#));
    }
    if coulomb != 0.0 {
        s.push_str(&format!(r#" frictionloss="{coulomb}""#));
    }
    s
}

/// `<inertial>` of a body in its own frame: the model file's numbers.
fn inertial(body: &Body) -> String {
    let i = &body.inertia;
    format!(
        r#"<inertial pos="{}" mass="{}" fullinertia="{}"/>"#,
        vector(&body.com),
        body.mass,
        list(&[i.m11, i.m22, i.m33, i.m12, i.m13, i.m23])
    )
}

/// A drawn arc from `a` to `b` (world directions at home), in the frame `rotation`.
fn capsule(rotation: &Matrix3<f64>, a: &Vector3<f64>, b: &Vector3<f64>, rgba: &str) -> String {
    let (a, b) = (
        rotation.transpose() * a * ANCHOR_RADIUS,
        rotation.transpose() * b * ANCHOR_RADIUS,
    );
    format!(
        r#"<geom type="capsule" size="0.008" fromto="{} {}" rgba="{rgba}"/>"#,
        vector(&a),
        vector(&b)
    )
}

/// The MJCF of the robot `params`, with MuJoCo's settings `solver`.
pub fn mjcf(params: &ModelParams, solver: &SolverSettings) -> Result<String, ModelError> {
    let home = Vec3::zeros();
    let bodies: [BodyPose<f64>; 7] = NumericModel::new(params.clone()).bodies(&home)?;
    let limbs = pose(params, &home)?.limbs;
    let g = &params.gravity;
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        r#"<mujoco model="{name}">
  <!-- Generated by `rspm export-mjcf` from the model file of `{name}`: docs/model.md §5's bodies,
       their frames at home, SI units. Joints theta<i> (Theta_i), beta<i> (beta_i) and
       platform (Q(x)); motors tau<i> on theta<i> [N·m]. Solver settings: docs/python.md. -->
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{dt}" integrator="{integrator}" gravity="{gravity}">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
    <equality solref="{solref}" solimp="{solimp}"/>
  </default>
  <worldbody>
    <geom type="sphere" size="0.015" rgba="0.3 0.3 0.3 1"/>"#,
        name = params.name,
        dt = solver.timestep,
        integrator = solver.integrator,
        gravity = vector(g),
        solref = list(&solver.solref),
        solimp = list(&solver.solimp),
    );
    // Eq. (23) order: proximal 1, distal 1, platform, proximal 2, distal 2, proximal 3, distal 3.
    let [p1, d1, platform, p2, d2, p3, d3] = bodies;
    for (i, (proximal, distal)) in [(p1, d1), (p2, d2), (p3, d3)].into_iter().enumerate() {
        let n = i + 1;
        let (u, limb) = (params.limbs[i].u, &limbs[i]);
        let (rp, rd) = (proximal.rotation, distal.rotation);
        let _ = writeln!(
            s,
            r#"    <body name="proximal{n}" xyaxes="{frame}">
      <joint name="theta{n}" type="hinge" axis="{axis}" ref="{theta}"{friction}/>
      {inertial}
      {arc}
      <body name="distal{n}" xyaxes="{distal_frame}">
        <joint name="beta{n}" type="hinge" axis="{w}" ref="{beta}"/>
        {distal_inertial}
        {distal_arc}
      </body>
    </body>"#,
            frame = xyaxes(&rp),
            axis = vector(&(rp.transpose() * u)),
            theta = limb.theta,
            friction = joint_friction(&params.friction, i),
            inertial = inertial(&params.proximal),
            arc = capsule(&rp, &u, &limb.w, "0.2 0.4 0.8 1"),
            distal_frame = xyaxes(&(rp.transpose() * rd)),
            w = vector(&(rd.transpose() * limb.w)),
            beta = limb.beta,
            distal_inertial = inertial(&params.distal),
            distal_arc = capsule(&rd, &limb.w, &limb.v, "0.8 0.5 0.2 1"),
        );
    }
    let [v1, v2, v3] = limbs.map(|l| l.v);
    let _ = writeln!(
        s,
        r#"    <body name="platform" xyaxes="{frame}">
      <joint name="platform" type="ball"/>
      {inertial}
      {a}
      {b}
      {c}
    </body>
  </worldbody>
  <equality>"#,
        frame = xyaxes(&platform.rotation),
        inertial = inertial(&params.platform),
        a = capsule(&platform.rotation, &v1, &v2, "0.3 0.7 0.3 1"),
        b = capsule(&platform.rotation, &v2, &v3, "0.3 0.7 0.3 1"),
        c = capsule(&platform.rotation, &v3, &v1, "0.3 0.7 0.3 1"),
    );
    for (i, (distal, limb)) in [d1, d2, d3].iter().zip(&limbs).enumerate() {
        let anchor = distal.rotation.transpose() * limb.v * ANCHOR_RADIUS;
        let _ = writeln!(
            s,
            r#"    <connect name="loop{n}" body1="distal{n}" body2="platform" anchor="{a}"/>"#,
            n = i + 1,
            a = vector(&anchor)
        );
    }
    s.push_str("  </equality>\n  <actuator>\n");
    for n in 1..=3 {
        let _ = writeln!(s, r#"    <motor name="tau{n}" joint="theta{n}" gear="1"/>"#);
    }
    s.push_str("  </actuator>\n</mujoco>\n");
    Ok(s)
}
