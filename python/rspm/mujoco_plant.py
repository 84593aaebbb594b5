"""MuJoCo as the robot's plant: the MJCF of ``rspm export-mjcf`` loaded into MuJoCo, its
state set from and read as the task-space ``x`` [rad], ``xdot`` [rad/s].

The MJCF's joints are ``theta<i>`` (the actuated angles ``Theta_i``), ``beta<i>`` (the
passive angles ``beta_i``) and ``platform`` (a ball joint, quaternion ``Q(x)``); its motors
``tau<i>`` drive ``theta<i>`` [N·m]. :meth:`MujocoPlant.state` reads the pose from the
platform *body*'s orientation and its angular velocity, as a sensor on the platform would.

Requires the ``mujoco`` package (``python/requirements.txt`` pins it).
"""

from __future__ import annotations

import mujoco
import numpy as np

from rspm._rspm import Model, export_mjcf


def rotation(x: np.ndarray) -> np.ndarray:
    """``Q(x) = Rx(phi) Ry(theta) Rz(psi)``, shape (3, 3)."""
    (sp, cp), (st, ct), (ss, cs) = ((np.sin(a), np.cos(a)) for a in x)
    rx = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    rz = np.array([[cs, -ss, 0], [ss, cs, 0], [0, 0, 1]])
    return rx @ ry @ rz


def euler(q: np.ndarray) -> np.ndarray:
    """The intrinsic XYZ angles ``x`` [rad] of a rotation ``Q`` (|theta| < 90°)."""
    return np.array(
        [
            np.arctan2(-q[1, 2], q[2, 2]),
            np.arcsin(np.clip(q[0, 2], -1.0, 1.0)),
            np.arctan2(-q[0, 1], q[0, 0]),
        ]
    )


def euler_rate_map(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``E(x)``'s columns ``e1``, ``Rx(phi) e2``, ``Rx(phi) Ry(theta) e3``."""
    phi, theta = x[0], x[1]
    c1 = np.array([1.0, 0.0, 0.0])
    c2 = np.array([0.0, np.cos(phi), np.sin(phi)])
    c3 = np.array([np.sin(theta), -np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta)])
    return c1, c2, c3


def omega_dot_to_xddot(x: np.ndarray, xdot: np.ndarray, omega_dot: np.ndarray) -> np.ndarray:
    """``xddot`` [rad/s²] from the platform's angular acceleration [rad/s²] (world axes):
    ``omegadot = E xddot + Edot xdot``."""
    c1, c2, c3 = euler_rate_map(x)
    phid, thetad, psid = xdot
    edot_xdot = thetad * phid * np.cross(c1, c2) + psid * (
        phid * np.cross(c1, c3) + thetad * np.cross(c2, c3)
    )
    return np.linalg.solve(np.column_stack([c1, c2, c3]), omega_dot - edot_xdot)


class MujocoPlant:
    """The robot of ``model_file`` (default: the built-in robot) in MuJoCo.

    ``mjcf`` replaces the exported model text (e.g. ``Scenario.plant_mjcf()``, or
    ``export_mjcf`` with other solver settings); ``model`` (an :class:`rspm.Model`) is used
    for the inverse kinematics that sets a state, the numeric reference by default.
    """

    def __init__(self, model_file=None, mjcf: str | None = None, model: Model | None = None):
        self.mj = mujoco.MjModel.from_xml_string(mjcf if mjcf is not None else export_mjcf(model_file))
        self.data = mujoco.MjData(self.mj)
        self.model = model if model is not None else Model(model_file, implementation="numeric")
        joint = lambda name: self.mj.joint(name)  # noqa: E731
        self._theta_q = [self.mj.jnt_qposadr[joint(f"theta{i}").id] for i in (1, 2, 3)]
        self._beta_q = [self.mj.jnt_qposadr[joint(f"beta{i}").id] for i in (1, 2, 3)]
        self._theta_v = [self.mj.jnt_dofadr[joint(f"theta{i}").id] for i in (1, 2, 3)]
        self._beta_v = [self.mj.jnt_dofadr[joint(f"beta{i}").id] for i in (1, 2, 3)]
        ball = joint("platform").id
        self._ball_q = self.mj.jnt_qposadr[ball]
        self._ball_v = self.mj.jnt_dofadr[ball]
        self._platform = self.mj.body("platform").id
        self._velocity = np.zeros(6)

    @property
    def timestep(self) -> float:
        """MuJoCo's step [s]."""
        return float(self.mj.opt.timestep)

    @property
    def time(self) -> float:
        """MuJoCo's time [s]."""
        return float(self.data.time)

    def set_state(self, x, xdot) -> None:
        """Assembles the mechanism at pose ``x`` [rad] moving at ``xdot`` [rad/s]: the joint
        angles from the inverse kinematics, their rates from its Jacobians, zero torques."""
        x, xdot = np.asarray(x, float), np.asarray(xdot, float)
        k = self.model.ik(x)
        q = rotation(x)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, q.flatten())
        d = self.data
        d.qpos[self._theta_q] = k["theta"]
        d.qpos[self._beta_q] = k["beta"]
        d.qpos[self._ball_q : self._ball_q + 4] = quat
        d.qvel[self._theta_v] = k["j_sigma"] @ xdot
        d.qvel[self._beta_v] = k["j_p"] @ xdot
        # The ball joint's velocity is the platform's angular velocity in its own axes.
        d.qvel[self._ball_v : self._ball_v + 3] = q.T @ (k["e"] @ xdot)
        d.ctrl[:] = 0.0
        d.time = 0.0
        mujoco.mj_forward(self.mj, d)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(x [rad], xdot [rad/s])`` of the platform body: its orientation and its angular
        velocity (world axes), mapped through ``E(x)``."""
        q = self.data.xmat[self._platform].reshape(3, 3)
        x = euler(q)
        mujoco.mj_objectVelocity(self.mj, self.data, mujoco.mjtObj.mjOBJ_BODY, self._platform, self._velocity, 0)
        omega = self._velocity[:3]
        return x, np.linalg.solve(np.column_stack(euler_rate_map(x)), omega)

    def xddot(self) -> np.ndarray:
        """Forward dynamics at the current state and torques: MuJoCo's acceleration of the
        platform's ball joint mapped to ``xddot`` [rad/s²] (call after ``set_state`` and
        setting ``data.ctrl``; runs ``mj_forward``)."""
        mujoco.mj_forward(self.mj, self.data)
        x, xdot = self.state()
        q = self.data.xmat[self._platform].reshape(3, 3)
        omega_dot = q @ self.data.qacc[self._ball_v : self._ball_v + 3]
        return omega_dot_to_xddot(x, xdot, omega_dot)

    def step(self, tau, steps: int = 1) -> None:
        """``steps`` MuJoCo steps with the actuator torques ``tau`` [N·m] held."""
        self.data.ctrl[:] = tau
        mujoco.mj_step(self.mj, self.data, nstep=steps)

    def constraint_violation(self) -> float:
        """The largest loop-closure violation [m] (MuJoCo's equality residuals)."""
        n = self.data.nefc
        return float(np.max(np.abs(self.data.efc_pos[:n]))) if n else 0.0
