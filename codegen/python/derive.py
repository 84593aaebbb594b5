"""Symbolic derivations of the SPM model (docs/model.md §1-6) in CasADi SX.

Every function here takes the robot's parameters as a `Params` whose entries are either
Python floats (the "baked" form: constants folded in) or SX symbols (the "parametric"
form: one input vector `p`), so a single derivation serves both.

Two routes to the dynamics:

* `direct_*`: the paper's route (Eqs. 25-35) transcribed literally, the 42x3 J, M, W, G_w,
  the frames normalised with square roots, centre-of-mass inertias, H, C, G and Hdot.
  Clear and slow; the check of the compact route.
* `compact_terms`: the per-tick bundle derived for speed: no inverse trigonometry
  (cos/sin Theta from the closed form), one velocity coordinate (the platform's angular
  velocity; the joint rates and their velocity products by Cramer's rule on each limb's
  axes), constant norms taken out of the frames, inertias about O, each limb's links
  reduced to scalar moments about its axes, J_a = -diag(1/J_theta) J_x, Hdot.xdot
  analytically, M symmetric, and one division per limb.
"""

import dataclasses
from dataclasses import dataclass

import casadi as ca

import contract

# ---------------------------------------------------------------------------------------
# Parameters


def layout():
    """Names of the parameter vector p, in order (the parametric graphs' input `p`): those
    of codegen/contract.json."""
    return contract.parameter_names()


@dataclass
class Body:
    """A body as a model file gives it."""

    mass: object
    com: ca.SX  # 3x1, body frame [m]
    inertia: ca.SX  # 3x3, about the centre of mass, body frame [kg m^2]

    def about_origin(self):
        """Inertia about O in the body frame: I_c + m (|r|^2 1 - r r^T)."""
        r = self.com
        return self.inertia + self.mass * (dot(r, r) * ca.SX.eye(3) - ca.mtimes(r, r.T))

    def weighted_com(self):
        """(w, c) with w c the first moment m r: (mass, centre of mass)."""
        return self.mass, self.com


@dataclass
class Inertial:
    """A body as its ten standard inertial parameters (docs/model.md §11), in which the
    dynamics are linear: mass, first moment m r and inertia about O, in the body frame
    (every body's frame origin is O)."""

    mass: object
    first_moment: ca.SX  # 3x1 [kg m]
    inertia_o: ca.SX  # 3x3 [kg m^2]

    def about_origin(self):
        return self.inertia_o

    def weighted_com(self):
        return 1, self.first_moment


@dataclass
class Friction:
    """Each actuated joint's friction torque, opposing its rate thetadot_i:
    viscous_i thetadot_i + coulomb_i tanh(thetadot_i / coulomb_rate)."""

    viscous: ca.SX  # 3x1 [N m s/rad]
    coulomb: ca.SX  # 3x1 [N m]
    coulomb_rate: object  # [rad/s], > 0

    def torque(self, theta_dot):
        return ca.vertcat(*[
            self.viscous[i] * theta_dot[i] + self.coulomb[i] * coulomb_shape(self, theta_dot[i])
            for i in range(3)
        ])


def coulomb_shape(friction, theta_dot):
    """The Coulomb term's shape, tanh(thetadot / coulomb_rate): the sign of thetadot,
    smoothed within a few coulomb_rate of rest."""
    return ca.tanh(theta_dot / friction.coulomb_rate)


@dataclass
class Params:
    u: list  # 3 x (3x1)
    v0: list
    w0: list
    cos_alpha2: object
    mode_sign: object
    gravity: ca.SX
    proximal: Body
    distal: Body
    platform: Body
    friction: Friction


def params_from(values):
    """`Params` from a sequence laid out as `layout()` (floats or SX elements), each
    entry taken by its name; a missing or unused name is an error."""
    names = layout()
    if len(values) != len(names):
        raise SystemExit(f"{len(values)} parameter values for {len(names)} names")
    by_name = dict(zip(names, values))
    used = set()

    def get(name):
        if name not in by_name:
            raise SystemExit(f"codegen/contract.json has no parameter `{name}`")
        used.add(name)
        return by_name[name]

    def vec(prefix):
        return ca.vertcat(*[get(f"{prefix}.{c}") for c in "xyz"])

    u = [vec(f"u{limb}") for limb in (1, 2, 3)]
    v0 = [vec(f"v0{limb}") for limb in (1, 2, 3)]
    w0 = [vec(f"w0{limb}") for limb in (1, 2, 3)]
    cos_alpha2, mode_sign = get("cos_alpha2"), get("mode_sign")
    gravity = vec("gravity")

    def body(name):
        mass = get(f"{name}.mass")
        com = vec(f"{name}.com")
        xx, yy, zz, xy, xz, yz = [get(f"{name}.inertia.{c}") for c in ("xx", "yy", "zz", "xy", "xz", "yz")]
        inertia = ca.vertcat(
            ca.horzcat(xx, xy, xz), ca.horzcat(xy, yy, yz), ca.horzcat(xz, yz, zz)
        )
        return Body(mass, com, inertia)

    proximal, distal, platform = body("proximal"), body("distal"), body("platform")
    friction = Friction(
        ca.vertcat(*[get(f"friction.viscous.{j}") for j in (1, 2, 3)]),
        ca.vertcat(*[get(f"friction.coulomb.{j}") for j in (1, 2, 3)]),
        get("friction.coulomb_rate"),
    )
    unused = [n for n in names if n not in used]
    if unused:
        raise SystemExit(f"parameters of codegen/contract.json the derivation does not use: {unused}")
    return Params(u, v0, w0, cos_alpha2, mode_sign, gravity, proximal, distal, platform, friction)


# ---------------------------------------------------------------------------------------
# Small algebra


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return ca.vertcat(
        a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]
    )


def skew(a):
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]), ca.horzcat(-a[1], a[0], 0)
    )


def rows(vectors):
    """3x3 matrix whose rows are the given 3x1 vectors."""
    return ca.horzcat(*vectors).T


def inverse3(m):
    """Inverse of a 3x3 matrix by its adjugate, with a single division."""
    r = [m[i, :].T for i in range(3)]
    adj_cols = [cross(r[1], r[2]), cross(r[2], r[0]), cross(r[0], r[1])]
    inv_det = 1 / dot(r[0], adj_cols[0])
    return ca.horzcat(*adj_cols) * inv_det


def frame(ex, ey):
    return ca.horzcat(ex, ey, cross(ex, ey))


# ---------------------------------------------------------------------------------------
# Kinematics (docs/model.md §1-4)


def frames(x):
    """Q(x) = Rx Ry Rz and E(x) = [e1, Rx e2, Rx Ry e3]."""
    q, e, _ = frames_and_theta(x)
    return q, e


def frames_and_theta(x):
    """`frames(x)` and (sin theta, cos theta), which E^-1 needs."""
    sp, cp = ca.sin(x[0]), ca.cos(x[0])
    st, ct = ca.sin(x[1]), ca.cos(x[1])
    ss, cs = ca.sin(x[2]), ca.cos(x[2])
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cp, -sp), ca.horzcat(0, sp, cp))
    ry = ca.vertcat(ca.horzcat(ct, 0, st), ca.horzcat(0, 1, 0), ca.horzcat(-st, 0, ct))
    rz = ca.vertcat(ca.horzcat(cs, -ss, 0), ca.horzcat(ss, cs, 0), ca.horzcat(0, 0, 1))
    rxy = ca.mtimes(rx, ry)
    q = ca.mtimes(rxy, rz)
    e = ca.horzcat(ca.DM([1, 0, 0]), rx[:, 1], rxy[:, 2])
    return q, e, (st, ct)


@dataclass
class Limb:
    u: ca.SX
    v: ca.SX
    w: ca.SX
    c1: object  # u . w = cos(alpha1), constant
    cos_theta: ca.SX
    sin_theta: ca.SX
    reach_excess: ca.SX  # |cos(alpha2) - D| - sqrt(A^2 + B^2), > 0 when unreachable
    j_theta: ca.SX
    u_dot_v: ca.SX
    j_x: ca.SX  # row i of J_x, as a 3x1 vector
    neg_inv_j_theta: ca.SX  # -1 / J_theta
    s: ca.SX  # thetadot_i = s . omega: row i of J_a, 3x1
    r: ca.SX  # betadot_i = r . omega, 3x1
    sigma: ca.SX = None  # row i of J_sigma = E^T s, 3x1 (set by `kinematics`)
    rho: ca.SX = None  # row i of J_p = E^T r, 3x1 (set by `kinematics`)


@dataclass
class Kinematics:
    q: ca.SX
    e: ca.SX
    limbs: list


def closure(p, q, u, v0, w0):
    """One limb's inverse kinematics in closed form, without inverse trigonometry:
    Theta = atan2(B, A) + s acos(c / R) gives
    cos Theta = (A c - s B q) / R^2, sin Theta = (B c + s A q) / R^2, q = sqrt(R^2 - c^2).
    The rows of J_sigma and J_p are left to `kinematics`."""
    v = ca.mtimes(q, v0)
    c1 = dot(u, w0)
    uxw0 = cross(u, w0)
    uv = dot(u, v)
    a = dot(w0, v) - c1 * uv
    b = dot(uxw0, v)
    nc = c1 * uv - p.cos_alpha2  # -c
    r2 = a * a + b * b
    root = ca.sqrt(r2 - nc * nc)
    # CasADi rewrites x * (1 / y) as x / y; x * (-1 / y) keeps a single division.
    ninv_r2 = -1 / r2
    cos_t = (a * nc + p.mode_sign * b * root) * ninv_r2
    sin_t = (b * nc - p.mode_sign * a * root) * ninv_r2
    w = w0 * cos_t + uxw0 * sin_t + u * (c1 * (1 - cos_t))
    j_theta = dot(cross(w, u), v)
    j_x = cross(w, v)
    excess = ca.fabs(nc) - ca.sqrt(r2)
    # The axes u, w, v through O: omega = u thetadot + w betadot + v gammadot; Cramer's
    # rule with det [u w v] = u . (w x v) = -J_theta gives the rows s and r.
    # One division: CasADi would turn x * (1 / J_theta) into x / J_theta.
    ninv_jt = -1 / j_theta
    s = j_x * ninv_jt
    r = cross(v, u) * ninv_jt
    return Limb(u, v, w, c1, cos_t, sin_t, excess, j_theta, uv, j_x, ninv_jt, s, r)


def kinematics(p, x):
    """Inverse kinematics and the Jacobians of every limb."""
    q, e = frames(x)
    limbs = []
    for u, v0, w0 in zip(p.u, p.v0, p.w0):
        limb = closure(p, q, u, v0, w0)
        limb.sigma = ca.mtimes(e.T, limb.s)
        limb.rho = ca.mtimes(e.T, limb.r)
        limbs.append(limb)
    return Kinematics(q, e, limbs)


def diagnostics(k):
    """The outputs the Rust side checks before trusting the others."""
    return [
        ("reach_excess", ca.vertcat(*[l.reach_excess for l in k.limbs])),
        ("j_theta", ca.vertcat(*[l.j_theta for l in k.limbs])),
        ("j_x", rows([l.j_x for l in k.limbs])),
    ]


def j_a_of(k):
    """J_a = -diag(1 / J_theta,ii) J_x, without a general inverse."""
    return rows([l.s for l in k.limbs])


def signed_beta(limb):
    """docs/model.md §3: beta = atan2(w . (y1 x y2), y1 . y2), y1 = w x u, y2 = v x w."""
    y1 = cross(limb.w, limb.u)
    y2 = cross(limb.v, limb.w)
    return ca.atan2(dot(limb.w, cross(y1, y2)), dot(y1, y2))


def ik(p, x):
    """Inverse kinematics with the Jacobians (docs/model.md §3-4)."""
    k = kinematics(p, x)
    theta = ca.vertcat(*[ca.atan2(l.sin_theta, l.cos_theta) for l in k.limbs])
    beta = ca.vertcat(*[signed_beta(l) for l in k.limbs])
    return [
        ("theta", theta),
        ("beta", beta),
        ("e", k.e),
        ("j_a", j_a_of(k)),
        ("j_sigma", rows([l.sigma for l in k.limbs])),
        ("j_p", rows([l.rho for l in k.limbs])),
    ] + diagnostics(k)


# ---------------------------------------------------------------------------------------
# The direct route (Eqs. 23-35)


def normalize(a):
    return a / ca.sqrt(dot(a, a))


def direct_bodies(p, k):
    """(J_omega, rotation, body) per body, Eq. (23) order, frames normalised literally."""
    out = []
    for limb, u in zip(k.limbs, p.u):
        jw_prox = ca.mtimes(u, limb.sigma.T)
        jw_dist = jw_prox + ca.mtimes(limb.w, limb.rho.T)
        r_prox = frame(normalize(u + limb.w), normalize(cross(u, limb.w)))
        r_dist = frame(normalize(limb.w + limb.v), normalize(cross(limb.w, limb.v)))
        out.append((jw_prox, r_prox, p.proximal))
        out.append((jw_dist, r_dist, p.distal))
    out.insert(2, (k.e, k.q, p.platform))
    return out


def direct_route(p, x, xdot):
    """J (42x3), Jdot, and H, C, G, Hdot exactly as Eqs. (25)-(35) state them."""
    k = kinematics(p, x)
    blocks, masses, inertias, coms = [], [], [], []
    for jw, rot, body in direct_bodies(p, k):
        com = ca.mtimes(rot, body.com)
        blocks.append(ca.vertcat(jw, -ca.mtimes(skew(com), jw)))
        inertias.append(ca.mtimes([rot, body.inertia, rot.T]))
        masses.append(body.mass)
    j = ca.vertcat(*blocks)
    jdot = ca.reshape(ca.jtimes(ca.vec(j), x, xdot), 42, 3)
    twist = ca.mtimes(j, xdot)
    m = ca.diagcat(*[ca.diagcat(i, ca.SX.eye(3) * mass) for i, mass in zip(inertias, masses)])
    w = ca.diagcat(
        *[ca.diagcat(skew(twist[6 * b : 6 * b + 3]), ca.SX.zeros(3, 3)) for b in range(7)]
    )
    g_w = ca.vertcat(*[ca.vertcat(ca.SX.zeros(3, 1), p.gravity * mass) for mass in masses])
    a = ca.SX.zeros(42, 3)
    for limb, body in zip(range(3), (0, 3, 5)):
        a[6 * body : 6 * body + 3, limb] = p.u[limb]
    jta_inv = inverse3(ca.mtimes(j.T, a))
    jtm = ca.mtimes(j.T, m)
    h = ca.mtimes(jta_inv, ca.mtimes(jtm, j))
    c = ca.mtimes(jta_inv, ca.mtimes([j.T, w, m, j]) + ca.mtimes(jtm, jdot))
    g = -ca.mtimes(jta_inv, ca.mtimes(j.T, g_w))
    hdot = ca.reshape(ca.jtimes(ca.vec(h), x, xdot), 3, 3)
    return k, j, jdot, h, c, g, hdot


def direct_jacobians(p, x, xdot):
    k, j, jdot, *_ = direct_route(p, x, xdot)
    return [
        ("e", k.e),
        ("j_a", j_a_of(k)),
        ("j_sigma", rows([l.sigma for l in k.limbs])),
        ("j_p", rows([l.rho for l in k.limbs])),
        ("j", j),
        ("jdot", jdot),
    ] + diagnostics(k)


def direct_dynamics(p, x, xdot):
    k, _, _, h, c, g, hdot = direct_route(p, x, xdot)
    return [("h", h), ("c", c), ("g", g), ("hdot", hdot)] + diagnostics(k)


def direct_terms(p, x, xdot):
    k, _, _, h, c, g, hdot = direct_route(p, x, xdot)
    j_sigma = rows([l.sigma for l in k.limbs])
    return [
        ("h", h),
        ("c_xdot", ca.mtimes(c, xdot)),
        ("g", g),
        ("hdot_xdot", ca.mtimes(hdot, xdot)),
        ("j_sigma", j_sigma),
        ("j_a", j_a_of(k)),
    ] + diagnostics(k)


# ---------------------------------------------------------------------------------------
# The compact bundle


class Sym3:
    """A symmetric 3x3 matrix kept as its six distinct entries, so that no entry is
    computed twice."""

    PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))

    def __init__(self):
        self.entries = {pair: 0 for pair in self.PAIRS}

    def add_pair(self, a, b, c, d):
        """+= a b^T + c d^T, which the caller guarantees to be symmetric."""
        for i, j in self.PAIRS:
            self.entries[i, j] += a[i] * b[j] + c[i] * d[j]

    def add(self, m):
        for i, j in self.PAIRS:
            self.entries[i, j] += m[i, j]

    def matrix(self):
        e = self.entries
        return ca.vertcat(*[
            ca.horzcat(*[e[min(i, j), max(i, j)] for j in range(3)]) for i in range(3)
        ])


def congruence(a, b):
    """a b a^T for symmetric b, computing only the six distinct entries."""
    ab = ca.mtimes(a, b)
    out = Sym3()
    for i, j in Sym3.PAIRS:
        out.entries[i, j] = dot(ab[i, :].T, a[j, :].T)
    return out.matrix()


def platform_rates(e, xdot):
    """omega = E xdot and Edot xdot: E's columns e1, c2 = Rx e2, c3 = Rx Ry e3 turn with
    phidot e1 and phidot e1 + thetadot c2 respectively."""
    c2, c3 = e[:, 1], e[:, 2]
    turn = ca.vertcat(xdot[0], c2[1] * xdot[1], c2[2] * xdot[1])  # phidot e1 + thetadot c2
    c2_rate = ca.vertcat(0, -c2[2], c2[1])  # e1 x c2
    return turn + c3 * xdot[2], c2_rate * (xdot[0] * xdot[1]) + cross(turn, c3) * xdot[2]


@dataclass
class ArcFrame:
    """The frame of a link between unit axes a and b with a . b = c:
    x = (a + b) kx, y = (a x b) ky, z = x x y = (a - b) kz, in which a has the constant
    coordinates ((1 + c) kx, 0, (1 - c) kz)."""

    kx: object
    ky: object
    kz: object
    a: ca.SX


def arc_frame(c):
    kx = 1 / ca.sqrt(2 + 2 * c)
    ky = 1 / ca.sqrt(1 - c * c)
    kz = (1 + c) * kx * ky
    return ArcFrame(kx, ky, kz, ca.vertcat((1 + c) * kx, 0, (1 - c) * kz))


@dataclass
class LimbRates:
    """A limb's joint rates in omega coordinates, the velocity products of its joint
    accelerations (omegadot = 0), and the rates of its rows s and r."""

    u_x_w: ca.SX
    theta_dot: ca.SX
    beta_dot: ca.SX
    theta_acc: ca.SX
    beta_acc: ca.SX
    s_dot: ca.SX
    r_dot: ca.SX


def limb_rates(limb, omega):
    """Cramer's rule on [u w v] (det = -J_theta) at the velocity level and, for
    q = wdot betadot + vdot gammadot, at the acceleration level."""
    u, v, w, s, r = limb.u, limb.v, limb.w, limb.s, limb.r
    ninv_jt = limb.neg_inv_j_theta
    uxw = cross(u, w)
    theta_dot = dot(s, omega)
    beta_dot = dot(r, omega)
    gamma_dot = dot(uxw, omega) * ninv_jt
    w_dot = uxw * theta_dot
    v_dot = cross(omega, v)
    q = w_dot * beta_dot + v_dot * gamma_dot
    # Rates of s and r: J_theta = -u . J_x.
    jx_dot = cross(w_dot, v) + cross(w, v_dot)
    jt_dot = -dot(u, jx_dot)
    return LimbRates(
        u_x_w=uxw,
        theta_dot=theta_dot,
        beta_dot=beta_dot,
        theta_acc=-dot(s, q),
        beta_acc=-dot(r, q),
        s_dot=(jx_dot + s * jt_dot) * ninv_jt,
        r_dot=(cross(v_dot, u) + r * jt_dot) * ninv_jt,
    )


def limb_gravity(p, limb, uxw, prox, dist):
    """The gravity moments (u . sum r_j x m_j g, w . r_dist x m_dist g) of a limb's two
    links, from u . (r x m g) = m r . (g x u) with the centres of mass on the frames' axes."""
    u, w, g, c1 = limb.u, limb.w, p.gravity, limb.c1
    g_u, g_w, g_v, g_jx = dot(g, u), dot(g, w), dot(g, limb.v), dot(g, limb.j_x)
    g_uxw, g_vxu = dot(g, uxw), -limb.j_theta * dot(g, limb.r)  # v x u = -J_theta r
    (prox_m, pr), (dist_m, dr) = p.proximal.weighted_com(), p.distal.weighted_com()
    # r_dist = (w + v) d_x + (w x v) d_y + (w - v) d_z.
    d_x, d_y, d_z = dr[0] * dist.kx, dr[1] * dist.ky, dr[2] * dist.kz
    prox_u = prox_m * (
        (pr[0] * prox.kx - pr[2] * prox.kz) * g_uxw + pr[1] * prox.ky * (c1 * g_u - g_w)
    )
    dist_u = dist_m * (
        (d_x + d_z) * g_uxw - (d_x - d_z) * g_vxu + d_y * (limb.u_dot_v * g_w - c1 * g_v)
    )
    dist_w = dist_m * ((d_x - d_z) * g_jx + d_y * (p.cos_alpha2 * g_w - g_v))
    return prox_u + dist_u, dist_w


@dataclass
class Compact:
    """What the compact derivation builds before mapping to joint torques: the rotation,
    E and (sin theta, cos theta), Edot xdot, M, the bias and gravity sums (in omega
    coordinates), the limbs, and the per-limb terms of Hdot xdot."""

    q_rot: ca.SX
    e: ca.SX
    trig: tuple
    e_rate: ca.SX
    m: ca.SX
    bias: ca.SX
    grav: ca.SX  # sum A_j^T (r_j x m_j g) = -G_omega
    limbs: list
    rates: list
    theta_dot: ca.SX  # the actuated joints' rates


def compact(p, x, xdot):
    """The bundle, derived for speed, in the platform's angular velocity omega = E xdot.

    Each limb is the chain of revolute axes u (proximal), w (distal), v (platform) through
    O: omega = u thetadot + w betadot + v gammadot. Cramer's rule on [u w v] gives, with
    D = u . (w x v) = -J_theta, thetadot = s . omega, betadot = r . omega for
    s = -(w x v) / J_theta (the row of J_a) and r = (u x v) / J_theta, and the velocity
    products of the joint accelerations (omegadot = 0): thetaddot = -s . q,
    betaddot = -r . q, q = wdot betadot + vdot gammadot. With every body's J_omega = A_j
    in omega coordinates and inertias about O,

        f = M omegadot + bias + G_omega,  M = sum A_j^T I_j A_j,
        bias = sum A_j^T (I_j Adot_j omega + omega_j x I_j omega_j),
        tau = Phi f, Phi = J_a^-T = -diag(J_theta) J_x^-T,

    so H = Phi M E, C xdot = Phi (M Edot xdot + bias), G = Phi G_omega, and since
    Mdot omega = bias + sum Adot_j^T I_j omega_j and Phidot = -Phi J_adot^T Phi,
    Hdot xdot = C xdot + Phi (sum Adot_j^T I_j omega_j - J_adot^T H xdot).

    A limb's links act on f only through u (A_prox = u s^T) and, for the distal link,
    through u and w (A_dist = u s^T + w r^T), so each limb reduces to scalars: the proximal
    link's constant axial moment, the distal link's moments u.Iu, u.Iw, w.Iw and the
    moments of u x w, all taken in the distal frame (w + v, w x v, w - v), where w is
    constant and u follows from u . v and J_theta alone; and the gravity moments about u
    and w, from the centres of mass written in the same frames."""
    q_rot, e, trig = frames_and_theta(x)
    omega, e_rate = platform_rates(e, xdot)
    m = Sym3()
    bias = ca.SX.zeros(3, 1)
    grav = ca.SX.zeros(3, 1)  # sum A_j^T (r_j x m_j g) = -G_omega
    dist = arc_frame(p.cos_alpha2)  # the distal link's frame: a = w, b = v
    i_dist = p.distal.about_origin()
    w_b = dist.a
    iw = ca.mtimes(i_dist, w_b)
    m_ww = dot(w_b, iw)
    w_x_iw = cross(w_b, iw)
    limbs, rates, theta_dots = [], [], []  # rates: the terms of Hdot xdot, per limb
    for u, v0, w0 in zip(p.u, p.v0, p.w0):
        limb = closure(p, q_rot, u, v0, w0)
        limbs.append(limb)
        s, r = limb.s, limb.r
        lr = limb_rates(limb, omega)
        theta_dot, beta_dot, theta_acc, beta_acc = (
            lr.theta_dot, lr.beta_dot, lr.theta_acc, lr.beta_acc
        )
        # Proximal link: turns about u only; its axial moment about O is constant.
        prox = arc_frame(limb.c1)  # the proximal link's frame: a = u, b = w
        i_uu = dot(prox.a, ca.mtimes(p.proximal.about_origin(), prox.a))
        # Distal link: u in its frame, and the moments of u, w and u x w.
        uv = limb.u_dot_v
        c1 = limb.c1
        u_b = ca.vertcat((c1 + uv) * dist.kx, -limb.j_theta * dist.ky, (c1 - uv) * dist.kz)
        iu = ca.mtimes(i_dist, u_b)
        m_uu = dot(u_b, iu)
        m_uw = dot(u_b, iw)
        a_u = dot(cross(u_b, w_b), iu)  # (u x w) . I u
        a_w = dot(u_b, w_x_iw)  # (u x w) . I w
        chi = a_u * theta_dot + a_w * beta_dot  # (u x w) . I omega_dist
        spin = theta_dot * beta_dot
        torque_u = m_uu * theta_acc + a_u * spin + m_uw * beta_acc + beta_dot * chi
        torque_w = m_uw * theta_acc + a_w * spin + m_ww * beta_acc - theta_dot * chi
        moment_u = (i_uu + m_uu) * theta_dot + m_uw * beta_dot  # u . sum I omega
        moment_w = m_uw * theta_dot + m_ww * beta_dot
        # M += (i_uu + m_uu) s s^T + m_uw (s r^T + r s^T) + m_ww r r^T.
        m.add_pair(s, (i_uu + m_uu) * s + m_uw * r, r, m_uw * s + m_ww * r)
        bias += s * (i_uu * theta_acc + torque_u) + r * torque_w
        rates.append((lr.s_dot, moment_u, r * (theta_dot * chi) + lr.r_dot * moment_w))
        theta_dots.append(theta_dot)
        about_u, about_w = limb_gravity(p, limb, lr.u_x_w, prox, dist)
        grav += s * about_u + r * about_w
    # Platform: A = 1, no velocity-product acceleration in omega coordinates.
    i_plat = congruence(q_rot, p.platform.about_origin())
    m.add(i_plat)
    bias += cross(omega, ca.mtimes(i_plat, omega))
    plat_m, plat_r = p.platform.weighted_com()
    grav += cross(ca.mtimes(q_rot, plat_r), p.gravity * plat_m)
    return Compact(
        q_rot, e, trig, e_rate, m.matrix(), bias, grav, limbs, rates, ca.vertcat(*theta_dots)
    )


def compact_terms(p, x, xdot):
    """The per-tick bundle from `compact`: tau = Phi f with Phi = J_a^-T."""
    return bundle(compact(p, x, xdot), xdot)


def bundle(b, xdot):
    """The per-tick bundle of a `compact` derivation."""
    limbs, e = b.limbs, b.e
    # Phi = -diag(J_theta) J_x^-T: row i is -J_theta,i (J_x^-1 column i) / det J_x.
    jx = [l.j_x for l in limbs]
    cof = [cross(jx[1], jx[2]), cross(jx[2], jx[0]), cross(jx[0], jx[1])]
    ninv_det = -1 / dot(jx[0], cof[0])
    phi = rows([c * (l.j_theta * ninv_det) for c, l in zip(cof, limbs)])
    h = ca.mtimes(phi, ca.mtimes(b.m, e))
    h_xdot = ca.mtimes(h, xdot)
    c_xdot = ca.mtimes(phi, ca.mtimes(b.m, b.e_rate) + b.bias)
    extra = ca.SX.zeros(3, 1)  # sum Adot_j^T I_j omega_j - J_adot^T H xdot
    for i, (s_dot, moment_u, rest) in enumerate(b.rates):
        extra += s_dot * (moment_u - h_xdot[i]) + rest
    k = Kinematics(b.q_rot, e, limbs)
    j_a = j_a_of(k)
    return [
        ("h", h),
        ("c_xdot", c_xdot),
        ("g", -ca.mtimes(phi, b.grav)),
        ("hdot_xdot", c_xdot + ca.mtimes(phi, extra)),
        ("j_sigma", ca.mtimes(j_a, e)),
        ("j_a", j_a),
    ] + diagnostics(k)


# ---------------------------------------------------------------------------------------
# Forward dynamics


def ldlt_solve(m, b):
    """Solves m y = b for a symmetric positive definite 3x3 m by m = L D L^T without
    pivoting (backward stable for SPD m, no determinant to cancel) and without square
    roots: 3 divisions and 26 multiplications and additions, against the adjugate's 1
    division and 41. The factors are carried negated (n_i = -1/d_i, a_ij = -l_ij) so that
    CasADi keeps one division per pivot instead of rewriting every x * (1/d) as x / d;
    the result is negated too: it returns -m^-1 b."""
    n0 = -1 / m[0, 0]
    a10, a20 = m[1, 0] * n0, m[2, 0] * n0
    n1 = -1 / (m[1, 1] + a10 * m[1, 0])
    t = m[2, 1] + a20 * m[1, 0]  # d1 l21
    a21 = t * n1
    n2 = -1 / (m[2, 2] + a20 * m[2, 0] + a21 * t)
    # L z = b, then (negated) D w = z and L^T y = w.
    z1 = b[1] + a10 * b[0]
    z2 = b[2] + a20 * b[0] + a21 * z1
    y2 = z2 * n2
    y1 = z1 * n1 + a21 * y2
    y0 = b[0] * n0 + a10 * y1 + a20 * y2
    return ca.vertcat(y0, y1, y2)


def euler_rates(e, trig, b):
    """xddot with E xddot = b, E = [e1, (0, cos phi, sin phi), (sin theta, ...)], in closed
    form: one division by cos theta (the Euler-rate singularity the runtime checks)."""
    st, ct = trig
    cp, sp = e[1, 1], e[2, 1]
    y2 = (cp * b[2] - sp * b[1]) / ct
    return ca.vertcat(b[0] - st * y2, cp * b[1] + sp * b[2], y2)


def forward_dynamics(p, x, xdot, tau, moment):
    """The plant's acceleration: xddot of H xddot + C xdot + G = tau - F(thetadot) +
    J_a^-T moment for actuator torques tau, the joints' friction F (`Friction`) and an
    external moment on the platform (world frame).

    In omega coordinates (see `compact`) the same law reads M omegadot = f - bias - G_omega
    with f = J_a^T tau + moment, since tau = Phi f and Phi = J_a^-T: no inverse of J_x and
    no H, only the SPD 3x3 M to solve (`ldlt_solve`); then
    xddot = E^-1 (omegadot - Edot xdot). J_a comes out too: its rows are on the way."""
    b = compact(p, x, xdot)
    k = Kinematics(b.q_rot, b.e, b.limbs)
    j_a = j_a_of(k)
    # -M omegadot = bias + G_omega - f, so ldlt_solve returns omegadot itself.
    # Without friction (every baked robot so far) CasADi folds the term away.
    net = tau - p.friction.torque(b.theta_dot)
    rhs = b.bias - b.grav - ca.mtimes(j_a.T, net) - moment
    omega_acc = ldlt_solve(b.m, rhs)
    return [
        ("xddot", euler_rates(b.e, b.trig, omega_acc - b.e_rate)),
        ("j_a", j_a),
    ] + diagnostics(k)


# ---------------------------------------------------------------------------------------
# The regressor


def inertial_names():
    """Names of the standard parameter vector pi, in order (docs/model.md §11): those of
    codegen/contract.json's `regressor.parameters`."""
    return contract.regressor_parameter_names()


def regressor(p, x, xdot, xddot):
    """Y(x, xdot, xddot) with tau = Y pi: tau = H xddot + C xdot + G + F(thetadot), where
    pi is each body's ten standard parameters (`Inertial`) and each joint's viscous and
    Coulomb coefficients.

    The inertial columns are the Jacobian of the compact route's tau in pi, with every
    body written in its standard parameters: tau is linear in them, so the Jacobian holds
    no pi (checked). The friction columns are thetadot_i and tanh(thetadot_i /
    coulomb_rate) on row i."""
    names = inertial_names()
    pi = ca.SX.sym("pi", len(names))
    by_name = dict(zip(names, [pi[k] for k in range(len(names))]))

    def vec(prefix):
        return ca.vertcat(*[by_name[f"{prefix}.{c}"] for c in "xyz"])

    def inertial(body):
        xx, yy, zz, xy, xz, yz = [by_name[f"{body}.inertia_o.{c}"] for c in ("xx", "yy", "zz", "xy", "xz", "yz")]
        inertia = ca.vertcat(
            ca.horzcat(xx, xy, xz), ca.horzcat(xy, yy, yz), ca.horzcat(xz, yz, zz)
        )
        return Inertial(by_name[f"{body}.mass"], vec(f"{body}.first_moment"), inertia)

    standard = dataclasses.replace(
        p,
        proximal=inertial("proximal"),
        distal=inertial("distal"),
        platform=inertial("platform"),
        friction=Friction(
            ca.vertcat(*[by_name[f"friction.viscous.{j}"] for j in (1, 2, 3)]),
            ca.vertcat(*[by_name[f"friction.coulomb.{j}"] for j in (1, 2, 3)]),
            p.friction.coulomb_rate,
        ),
    )
    b = compact(standard, x, xdot)
    terms = dict(bundle(b, xdot))
    tau = (
        ca.mtimes(terms["h"], xddot)
        + terms["c_xdot"]
        + terms["g"]
        + standard.friction.torque(b.theta_dot)
    )
    y = ca.jacobian(tau, pi)
    if ca.depends_on(y, pi):
        raise SystemExit("the regressor depends on the parameters it multiplies: tau is not linear in pi")
    k = Kinematics(b.q_rot, b.e, b.limbs)
    return [("y", y)] + diagnostics(k)


def base_regressor(p, x, xdot, xddot, columns):
    """The base regressor: Y's columns `columns` (indices of the standard parameters, the
    base parameters' leads in pivot order), which rspm chose for the model file by QR with
    column pivoting of the numeric reference's regressor (docs/model.md §11). Only these
    columns' expressions are kept, so it costs less than Y."""
    (_, y), *diagnostics_ = regressor(p, x, xdot, xddot)
    return [("y_base", y[:, columns])] + diagnostics_
