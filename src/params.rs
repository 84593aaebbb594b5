//! A robot's parameters, resolved from a model file into the form every computation uses.
//!
//! All quantities SI: lengths [m], masses [kg], inertias [kg·m²], angles [rad],
//! gravity [m/s²]. Vectors are in the world frame at home unless stated otherwise.

use nalgebra::{Matrix3, Vector3};
pub use rsp_runtime::Limits;
pub use rsp_runtime::friction::JointFriction;
use rsp_runtime::regressor::StandardParameters;

/// One rigid body (all three limbs use the same proximal and the same distal part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass in the body's own frame (docs/model.md §5) [m].
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the body's own frame [kg·m²].
    pub inertia: Matrix3<f64>,
}

impl Body {
    /// Its standard parameters: mass [kg], first moment `m·r` [kg·m] and inertia about O
    /// `I_c + m (|r|² 1 − r r^T)` [kg·m²], in its own frame (whose origin is O).
    pub fn standard(&self) -> Standard {
        let r = self.com;
        let about_o =
            self.inertia + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * self.mass;
        Standard {
            mass: self.mass,
            first_moment: r * self.mass,
            inertia_o: about_o,
        }
    }

    /// The same body with its mass and inertia tensor scaled by `factor` (its centre of
    /// mass unchanged): the inertial uncertainty of docs/model.md §8.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            mass: self.mass * factor,
            com: self.com,
            inertia: self.inertia * factor,
        }
    }
}

/// The three axes of one limb.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limb {
    /// Actuated (base) axis `u_i`, unit.
    pub u: Vector3<f64>,
    /// Platform axis at home `v_i0`, unit; `v_i = Q(x) · v_i0`.
    pub v0: Vector3<f64>,
    /// Intermediate axis at `Theta_i = 0`, unit; `w_i(Theta) = Rot(u_i, Theta) · w_i0`.
    pub w0: Vector3<f64>,
}

/// Which inverse-kinematics root the robot is assembled in:
/// `Theta_i = atan2(B_i, A_i) ± acos((cos(alpha2) − D_i) / sqrt(A_i² + B_i²))`.
///
/// `Plus` is the branch on which `J_theta,ii = (w_i × u_i) · v_i > 0`, `Minus` the one on
/// which it is negative; the sign of `J_theta,ii` therefore never changes in the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WorkingMode {
    /// The `+acos` root (the default robot's).
    Plus,
    /// The `−acos` root.
    Minus,
}

impl WorkingMode {
    /// `+1.0` or `−1.0`.
    pub fn sign(self) -> f64 {
        match self {
            WorkingMode::Plus => 1.0,
            WorkingMode::Minus => -1.0,
        }
    }
}

/// A spherical parallel manipulator, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelParams {
    /// Human-readable name (from the model file).
    pub name: String,
    /// The limbs, 1 to 3.
    pub limbs: [Limb; 3],
    /// Proximal arc, the angle between `u_i` and `w_i` [rad].
    pub alpha1: f64,
    /// Distal arc, the angle between `w_i` and `v_i` [rad].
    pub alpha2: f64,
    /// The inverse-kinematics root.
    pub working_mode: WorkingMode,
    /// Gravitational acceleration in the world frame [m/s²].
    pub gravity: Vector3<f64>,
    /// Proximal link (bodies 1, 4, 6).
    pub proximal: Body,
    /// Distal link (bodies 2, 5, 7).
    pub distal: Body,
    /// Moving platform (body 3).
    pub platform: Body,
    /// The actuated joints' friction.
    pub friction: JointFriction,
    /// Singularity thresholds.
    pub limits: Limits,
}

include!(concat!(env!("OUT_DIR"), "/parameters.rs"));

/// One of the three kinds of body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The proximal link (bodies 1, 4, 6).
    Proximal,
    /// The distal link (bodies 2, 5, 7).
    Distal,
    /// The platform (body 3).
    Platform,
}

impl Part {
    /// The three, in the model file's order.
    pub const EVERY: [Part; 3] = [Part::Proximal, Part::Distal, Part::Platform];

    /// Its place in [`Part::EVERY`].
    pub const fn index(self) -> usize {
        match self {
            Part::Proximal => 0,
            Part::Distal => 1,
            Part::Platform => 2,
        }
    }
}

/// One body's standard parameters: mass [kg], first moment `m·r` [kg·m] and inertia about
/// O [kg·m²], in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standard {
    /// Mass [kg].
    pub mass: f64,
    /// First moment `m·r` [kg·m].
    pub first_moment: Vector3<f64>,
    /// Inertia about O [kg·m²].
    pub inertia_o: Matrix3<f64>,
}

impl Standard {
    /// The body with these standard parameters, or `None` without a positive finite mass:
    /// centre of mass `h/m`, inertia about it `I_O − (|h|² 1 − h h^T)/m`.
    pub fn body(&self) -> Option<Body> {
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return None;
        }
        let h = self.first_moment;
        let shift = (Matrix3::identity() * h.norm_squared() - h * h.transpose()) / self.mass;
        Some(Body {
            mass: self.mass,
            com: h / self.mass,
            inertia: self.inertia_o - shift,
        })
    }
}

/// What a parameter name refers to; indices (limb, component, tensor entry) are 0..3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    U(usize, usize),
    V0(usize, usize),
    W0(usize, usize),
    CosAlpha2,
    ModeSign,
    Gravity(usize),
    Mass(Part),
    Com(Part, usize),
    Inertia(Part, usize, usize),
    Viscous(usize),
    Coulomb(usize),
    CoulombRate,
}

const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// `s` without `prefix`, if it starts with it.
const fn strip<'a>(s: &'a [u8], prefix: &[u8]) -> Option<&'a [u8]> {
    if s.len() < prefix.len() {
        return None;
    }
    let (head, tail) = s.split_at(prefix.len());
    if same(head, prefix) { Some(tail) } else { None }
}

/// `x`, `y`, `z` as 0, 1, 2.
const fn component(s: &[u8]) -> Option<usize> {
    match s {
        b"x" => Some(0),
        b"y" => Some(1),
        b"z" => Some(2),
        _ => None,
    }
}

/// `u1.x`, `v02.y`, `w03.z`: the axis's limb and component.
const fn limb_axis(s: &[u8], axis: &[u8]) -> Option<(usize, usize)> {
    let Some(rest) = strip(s, axis) else {
        return None;
    };
    let (limb, rest) = match rest {
        [b'1', b'.', rest @ ..] => (0, rest),
        [b'2', b'.', rest @ ..] => (1, rest),
        [b'3', b'.', rest @ ..] => (2, rest),
        _ => return None,
    };
    match component(rest) {
        Some(c) => Some((limb, c)),
        None => None,
    }
}

/// The body a name starts with (`proximal.`, `distal.`, `platform.`) and the rest.
const fn part_of(s: &[u8]) -> Option<(Part, &[u8])> {
    if let Some(r) = strip(s, b"proximal.") {
        Some((Part::Proximal, r))
    } else if let Some(r) = strip(s, b"distal.") {
        Some((Part::Distal, r))
    } else if let Some(r) = strip(s, b"platform.") {
        Some((Part::Platform, r))
    } else {
        None
    }
}

/// `xx`, `yy`, `zz`, `xy`, `xz`, `yz`: an upper-triangle entry of a tensor.
const fn tensor_entry(s: &[u8]) -> Option<(usize, usize)> {
    match s {
        b"xx" => Some((0, 0)),
        b"yy" => Some((1, 1)),
        b"zz" => Some((2, 2)),
        b"xy" => Some((0, 1)),
        b"xz" => Some((0, 2)),
        b"yz" => Some((1, 2)),
        _ => None,
    }
}

/// `proximal.mass`, `distal.com.y`, `platform.inertia.xz`.
const fn body(s: &[u8]) -> Option<Slot> {
    let Some((part, rest)) = part_of(s) else {
        return None;
    };
    if same(rest, b"mass") {
        return Some(Slot::Mass(part));
    }
    if let Some(c) = strip(rest, b"com.") {
        return match component(c) {
            Some(c) => Some(Slot::Com(part, c)),
            None => None,
        };
    }
    match strip(rest, b"inertia.") {
        Some(entry) => match tensor_entry(entry) {
            Some((r, c)) => Some(Slot::Inertia(part, r, c)),
            None => None,
        },
        None => None,
    }
}

/// What the parameter `name` refers to, if `ModelParams` has it.
const fn slot(name: &str) -> Option<Slot> {
    let s = name.as_bytes();
    if let Some((l, c)) = limb_axis(s, b"u") {
        return Some(Slot::U(l, c));
    }
    if let Some((l, c)) = limb_axis(s, b"v0") {
        return Some(Slot::V0(l, c));
    }
    if let Some((l, c)) = limb_axis(s, b"w0") {
        return Some(Slot::W0(l, c));
    }
    if same(s, b"cos_alpha2") {
        return Some(Slot::CosAlpha2);
    }
    if same(s, b"mode_sign") {
        return Some(Slot::ModeSign);
    }
    if let Some(c) = strip(s, b"gravity.") {
        return match component(c) {
            Some(c) => Some(Slot::Gravity(c)),
            None => None,
        };
    }
    if let Some(rest) = strip(s, b"friction.") {
        return friction(rest);
    }
    body(s)
}

/// `viscous.1`, `coulomb.3`, `coulomb_rate` (after `friction.`).
const fn friction(s: &[u8]) -> Option<Slot> {
    if same(s, b"coulomb_rate") {
        return Some(Slot::CoulombRate);
    }
    let (joint, kind) = if let Some(j) = strip(s, b"viscous.") {
        (j, 0)
    } else if let Some(j) = strip(s, b"coulomb.") {
        (j, 1)
    } else {
        return None;
    };
    let joint = match joint {
        b"1" => 0,
        b"2" => 1,
        b"3" => 2,
        _ => return None,
    };
    Some(if kind == 0 {
        Slot::Viscous(joint)
    } else {
        Slot::Coulomb(joint)
    })
}

/// The slot of each of [`PARAMETERS`], resolved when rspm compiles: a name of the
/// contract that `ModelParams` cannot fill, or a name listed twice, does not compile.
const SLOTS: [Slot; PARAMETER_COUNT] = {
    let mut slots = [Slot::ModeSign; PARAMETER_COUNT];
    let mut i = 0;
    while i < PARAMETER_COUNT {
        slots[i] = match slot(PARAMETERS[i]) {
            Some(s) => s,
            None => panic!("codegen/contract.json names a parameter that ModelParams lacks"),
        };
        let mut j = 0;
        while j < i {
            if same(PARAMETERS[i].as_bytes(), PARAMETERS[j].as_bytes()) {
                panic!("codegen/contract.json lists a parameter twice");
            }
            j += 1;
        }
        i += 1;
    }
    slots
};

/// What a standard parameter's name (`codegen/contract.json`'s `regressor.parameters`)
/// refers to; indices are 0..3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StandardSlot {
    /// A body's mass.
    Mass(Part),
    /// A component of a body's first moment `m·r`.
    FirstMoment(Part, usize),
    /// An entry of a body's inertia about O (upper triangle).
    InertiaO(Part, usize, usize),
    /// A joint's viscous coefficient.
    Viscous(usize),
    /// A joint's Coulomb torque.
    Coulomb(usize),
}

/// `proximal.mass`, `distal.first_moment.y`, `platform.inertia_o.xz`, `friction.viscous.2`.
const fn standard_slot(name: &str) -> Option<StandardSlot> {
    let s = name.as_bytes();
    if let Some(rest) = strip(s, b"friction.") {
        return match friction(rest) {
            Some(Slot::Viscous(j)) => Some(StandardSlot::Viscous(j)),
            Some(Slot::Coulomb(j)) => Some(StandardSlot::Coulomb(j)),
            _ => None,
        };
    }
    let Some((part, rest)) = part_of(s) else {
        return None;
    };
    if same(rest, b"mass") {
        return Some(StandardSlot::Mass(part));
    }
    if let Some(c) = strip(rest, b"first_moment.") {
        return match component(c) {
            Some(c) => Some(StandardSlot::FirstMoment(part, c)),
            None => None,
        };
    }
    match strip(rest, b"inertia_o.") {
        Some(entry) => match tensor_entry(entry) {
            Some((r, c)) => Some(StandardSlot::InertiaO(part, r, c)),
            None => None,
        },
        None => None,
    }
}

/// The slot of each of [`STANDARD_PARAMETERS`], resolved when rspm compiles, as
/// [`SLOTS`]; their number is the runtime's [`rsp_runtime::regressor::STANDARD_PARAMETER_COUNT`].
pub(crate) const STANDARD_SLOTS: [StandardSlot; STANDARD_PARAMETER_COUNT] = {
    assert!(
        STANDARD_PARAMETER_COUNT == rsp_runtime::regressor::STANDARD_PARAMETER_COUNT,
        "codegen/contract.json's regressor has another number of columns than rsp_runtime's"
    );
    let mut slots = [StandardSlot::Viscous(0); STANDARD_PARAMETER_COUNT];
    let mut i = 0;
    while i < STANDARD_PARAMETER_COUNT {
        slots[i] = match standard_slot(STANDARD_PARAMETERS[i]) {
            Some(s) => s,
            None => panic!("codegen/contract.json names a standard parameter ModelParams lacks"),
        };
        let mut j = 0;
        while j < i {
            if same(
                STANDARD_PARAMETERS[i].as_bytes(),
                STANDARD_PARAMETERS[j].as_bytes(),
            ) {
                panic!("codegen/contract.json lists a standard parameter twice");
            }
            j += 1;
        }
        i += 1;
    }
    slots
};

/// The standard parameter vector of three bodies (in [`Part::EVERY`]'s order) and the
/// joints' friction, by name.
pub fn standard_vector(bodies: &[Standard; 3], friction: &JointFriction) -> StandardParameters {
    let part = |p: Part| &bodies[p.index()];
    StandardParameters::from_iterator(STANDARD_SLOTS.iter().map(|slot| match *slot {
        StandardSlot::Mass(p) => part(p).mass,
        StandardSlot::FirstMoment(p, c) => entry(&part(p).first_moment, c),
        StandardSlot::InertiaO(p, r, c) => part(p).inertia_o[(r, c)],
        StandardSlot::Viscous(j) => entry(&friction.viscous, j),
        StandardSlot::Coulomb(j) => entry(&friction.coulomb, j),
    }))
}

/// The three bodies' standard parameters (in [`Part::EVERY`]'s order) and the joints'
/// viscous and Coulomb coefficients of `pi`, by name ([`standard_vector`]'s inverse).
pub fn standard_parts(pi: &StandardParameters) -> ([Standard; 3], Vector3<f64>, Vector3<f64>) {
    let zero = Standard {
        mass: 0.0,
        first_moment: Vector3::zeros(),
        inertia_o: Matrix3::zeros(),
    };
    let mut bodies = [zero; 3];
    let (mut viscous, mut coulomb) = (Vector3::zeros(), Vector3::zeros());
    for (slot, value) in STANDARD_SLOTS.iter().zip(pi.iter()) {
        match *slot {
            StandardSlot::Mass(p) => bodies[p.index()].mass = *value,
            StandardSlot::FirstMoment(p, c) => bodies[p.index()].first_moment[c] = *value,
            StandardSlot::InertiaO(p, r, c) => {
                bodies[p.index()].inertia_o[(r, c)] = *value;
                bodies[p.index()].inertia_o[(c, r)] = *value;
            }
            StandardSlot::Viscous(j) => viscous[j] = *value,
            StandardSlot::Coulomb(j) => coulomb[j] = *value,
        }
    }
    (bodies, viscous, coulomb)
}

/// Entry `c` (0..3) of `v`.
fn entry(v: &Vector3<f64>, c: usize) -> f64 {
    match c {
        0 => v.x,
        1 => v.y,
        _ => v.z,
    }
}

impl ModelParams {
    /// The parameter vector `p` of the parametric graphs, entry by entry by name in the
    /// order of [`PARAMETERS`] (`codegen/contract.json`): `u_1..3`, `v_10..30`, `w_10..30`
    /// (world frame), `cos(alpha2)`, the working mode's sign, gravity [m/s²], then per
    /// body (proximal, distal, platform) mass [kg], centre of mass (body frame) [m] and
    /// the inertia's `xx, yy, zz, xy, xz, yz` [kg·m²], then the joints' viscous
    /// [N·m·s/rad] and Coulomb [N·m] friction and the Coulomb smoothing rate [rad/s].
    /// `cos(alpha1)` is `u_i · w_i0`.
    pub fn to_vector(&self) -> [f64; PARAMETER_COUNT] {
        SLOTS.map(|s| self.parameter(s))
    }

    /// The standard parameter vector `pi` of the regressor (`rsp_runtime::regressor`), by
    /// name in the order of [`STANDARD_PARAMETERS`]: per body its mass [kg], first moment
    /// `m·r` [kg·m] and inertia about O, `I_c + m (|r|² 1 − r r^T)` [kg·m²] (body frame),
    /// then the joints' viscous [N·m·s/rad] and Coulomb [N·m] friction.
    pub fn standard_parameters(&self) -> StandardParameters {
        let bodies = [&self.proximal, &self.distal, &self.platform].map(Body::standard);
        standard_vector(&bodies, &self.friction)
    }

    /// This robot with the bodies and the joints' friction of the standard parameters
    /// `pi` (its geometry, gravity, Coulomb smoothing rate and thresholds kept), or `None`
    /// if a body's mass is not positive.
    pub fn with_standard_parameters(&self, pi: &StandardParameters) -> Option<Self> {
        let (bodies, viscous, coulomb) = standard_parts(pi);
        let [proximal, distal, platform] = bodies;
        Some(Self {
            proximal: proximal.body()?,
            distal: distal.body()?,
            platform: platform.body()?,
            friction: JointFriction {
                viscous,
                coulomb,
                ..self.friction
            },
            ..self.clone()
        })
    }

    fn parameter(&self, slot: Slot) -> f64 {
        let [l1, l2, l3] = &self.limbs;
        let limb = |l: usize| match l {
            0 => l1,
            1 => l2,
            _ => l3,
        };
        let part = |p: Part| match p {
            Part::Proximal => &self.proximal,
            Part::Distal => &self.distal,
            Part::Platform => &self.platform,
        };
        match slot {
            Slot::U(l, c) => entry(&limb(l).u, c),
            Slot::V0(l, c) => entry(&limb(l).v0, c),
            Slot::W0(l, c) => entry(&limb(l).w0, c),
            Slot::CosAlpha2 => self.alpha2.cos(),
            Slot::ModeSign => self.working_mode.sign(),
            Slot::Gravity(c) => entry(&self.gravity, c),
            Slot::Mass(p) => part(p).mass,
            Slot::Com(p, c) => entry(&part(p).com, c),
            Slot::Viscous(j) => entry(&self.friction.viscous, j),
            Slot::Coulomb(j) => entry(&self.friction.coulomb, j),
            Slot::CoulombRate => self.friction.coulomb_rate,
            Slot::Inertia(p, r, c) => {
                let i = &part(p).inertia;
                // The upper triangle (the names' `xy`, `xz`, `yz`).
                match (r, c) {
                    (0, 0) => i.m11,
                    (0, 1) => i.m12,
                    (0, 2) => i.m13,
                    (1, 1) => i.m22,
                    (1, 2) => i.m23,
                    _ => i.m33,
                }
            }
        }
    }
}
