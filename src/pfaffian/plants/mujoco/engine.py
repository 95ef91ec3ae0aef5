"""One vehicle in MuJoCo: build it, set its state, read it back, drive it.

:class:`MujocoVehicle` speaks the planar model's full coordinates q̂ (``x_b``, ``theta``,
``psi_1``, …): it places the body and joints from a q̂ and its rate, and reads q̂ and q̂̇ back
from MuJoCo's state (the pose of the body frame, the heading continuous across ±π, the joint
angles and rates). Each step it applies the input torques τ to the motors, drives the
payload servo along its time laws and applies the resistance of the description.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np

from pfaffian.errors import ValidationError
from pfaffian.models.multibody import MultibodyDescription
from pfaffian.plants.mujoco.mjcf import ContactSettings, mjcf
from pfaffian.sim.simulate import SimulationDivergedError


def _mujoco():
    import mujoco

    return mujoco


def _warn(message: str) -> None:
    """MuJoCo's warnings as Python warnings (the command line prints them on one line).

    Called from MuJoCo's C code, so it must not raise (warnings turned into errors would end
    the process): the step checks MuJoCo's warning counters and raises itself.
    """
    try:
        warnings.warn(message.strip(), RuntimeWarning, stacklevel=2)
    except Exception:
        pass


def _contiguous(indices: Sequence[int] | np.ndarray) -> slice | np.ndarray:
    """A slice for consecutive indices (a view, no fancy indexing), else the index array."""
    ids = np.asarray(indices, dtype=np.int64)
    if ids.size and np.array_equal(ids, np.arange(ids[0], ids[0] + ids.size)):
        return slice(int(ids[0]), int(ids[0]) + ids.size)
    return ids


def _bad_state_warnings() -> tuple:
    warning = _mujoco().mjtWarning
    return (
        warning.mjWARN_BADQPOS, warning.mjWARN_BADQVEL, warning.mjWARN_BADQACC,
        warning.mjWARN_BADCTRL,
    )  # fmt: skip


#: MuJoCo's warnings after which its state is no longer the run's (it resets or zeroes it).
_BAD_STATE = _bad_state_warnings()


class MujocoVehicle:
    """A vehicle description compiled into a MuJoCo model, addressed by full coordinates.

    Parameters
    ----------
    description : MultibodyDescription
        The vehicle's bodies.
    contact : ContactSettings
        Friction, gravity, time step.
    full_coordinates : sequence of str
        The planar model's q̂ names, in its order; the pose names and every wheel joint must
        be among them.
    name : str, optional
        Model name.
    """

    def __init__(
        self,
        description: MultibodyDescription,
        contact: ContactSettings,
        full_coordinates: Sequence[str],
        name: str = "vehicle",
    ) -> None:
        mujoco = _mujoco()
        mujoco.set_mju_user_warning(_warn)
        self.description = description
        self.contact = contact
        self.xml = mjcf(description, contact, name)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.names = list(full_coordinates)
        pose = description.pose
        missing = [p for p in pose if p not in self.names]
        if missing:
            raise ValidationError("multibody.pose", f"{missing} are not full coordinates")
        self._pose = [self.names.index(p) for p in pose]
        joints = [n for n in self.names if n not in pose]
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joints]
        if min(ids, default=0) < 0:
            unknown = [n for n, i in zip(joints, ids, strict=True) if i < 0]
            raise ValidationError("multibody", f"has no joint for the coordinates {unknown}")
        self._joints = [self.names.index(n) for n in joints]
        self._qpos = np.array([self.model.jnt_qposadr[i] for i in ids])
        self._qvel = np.array([self.model.jnt_dofadr[i] for i in ids])
        self._body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "body")
        self._motors = np.array(
            [
                mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
                for n in description.input_names
            ]
        )
        self._servo = [
            mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"payload_{a}_{kind}")
            for a in "xy"
            for kind in ("position", "velocity")
        ]
        slides = [
            mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, j)
            for j in ("payload_x", "payload_y")
        ]
        slides = [i for i in slides if i >= 0]
        self._payload_qpos = [int(self.model.jnt_qposadr[i]) for i in slides]
        self._payload_qvel = [int(self.model.jnt_dofadr[i]) for i in slides]
        self._heading = 0.0
        self._bind_views()

    def _bind_views(self) -> None:
        """Views of MjData's arrays (MuJoCo's own memory: they follow its state) and the
        buffers of :meth:`read`, made once so that a step creates no arrays."""
        data = self.data
        self._qpos_view, self._qvel_view, self._ctrl = data.qpos, data.qvel, data.ctrl
        self._xmat = data.xmat[self._body]  # the body frame's rotation, row-major
        self._warnings = data.warning.number
        self._mj_step, self._fullM = _mujoco().mj_step, _mujoco().mj_fullM
        self._full_mass = np.zeros((self.model.nv, self.model.nv))
        self._columns: dict[int, np.ndarray] = {}
        self.q_full = np.zeros(len(self.names))
        self.q_full_dot = np.zeros(len(self.names))
        self._joint_at = _contiguous(self._joints)
        self._qpos_at, self._qvel_at = _contiguous(self._qpos), _contiguous(self._qvel)
        self._motors_at = _contiguous(self._motors)
        self._servo_at = tuple(int(i) for i in self._servo)

    @property
    def time_s(self) -> float:
        """MuJoCo's simulated time, s."""
        return float(self.data.time)

    def set_state(self, q_full: np.ndarray, q_full_dot: np.ndarray) -> None:
        """Place the vehicle at full coordinates q̂ with rates q̂̇ (wheels on the ground).

        Parameters
        ----------
        q_full : numpy.ndarray
            q̂ in the order of ``full_coordinates``.
        q_full_dot : numpy.ndarray
            q̂̇.
        """
        mujoco = _mujoco()
        mujoco.mj_resetData(self.model, self.data)
        x, y, theta = (float(q_full[i]) for i in self._pose)
        vx, vy, omega = (float(q_full_dot[i]) for i in self._pose)
        radius = max(w.radius for w in self.description.wheels)
        self.data.qpos[:7] = [x, y, radius, math.cos(theta / 2), 0, 0, math.sin(theta / 2)]
        self.data.qvel[:6] = [vx, vy, 0, 0, 0, omega]  # angular part in the body frame
        self.data.qpos[self._qpos] = q_full[self._joints]
        self.data.qvel[self._qvel] = q_full_dot[self._joints]
        payload = self.description.payload
        if self._payload_qpos and payload is not None:
            self.data.qpos[self._payload_qpos] = payload.position(0.0)
            self.data.qvel[self._payload_qvel] = payload.velocity(0.0)
        self._heading = theta
        mujoco.mj_forward(self.model, self.data)

    def measure(self) -> tuple[np.ndarray, np.ndarray]:
        """Full coordinates and rates of the current state (new arrays).

        Returns
        -------
        q_full : numpy.ndarray
            q̂: the body frame's position and heading (continuous across ±π), the joints.
        q_full_dot : numpy.ndarray
            q̂̇: the body frame's velocity and yaw rate, the joint rates.
        """
        self.read()
        return self.q_full.copy(), self.q_full_dot.copy()

    def read(self) -> None:
        """:meth:`measure` into the buffers :attr:`q_full` and :attr:`q_full_dot`.

        The heading is continued from the previous reading, so read every step.
        """
        qpos, qvel, xmat = self._qpos_view, self._qvel_view, self._xmat
        x, y, _, w, a, b, c = qpos[:7].tolist()
        yaw = math.atan2(2 * (w * c + a * b), 1 - 2 * (b * b + c * c))
        self._heading += (yaw - self._heading + math.pi) % (2 * math.pi) - math.pi
        vx, vy, _, p, r, s = qvel[:6].tolist()
        r20, r21, r22 = xmat[6:9].tolist()
        q, q_dot = self.q_full, self.q_full_dot
        ix, iy, itheta = self._pose
        q[ix], q[iy], q[itheta] = x, y, self._heading
        q_dot[ix], q_dot[iy], q_dot[itheta] = vx, vy, r20 * p + r21 * r + r22 * s  # ω_z, world
        q[self._joint_at] = qpos[self._qpos_at]
        q_dot[self._joint_at] = qvel[self._qvel_at]

    def step(self, tau: np.ndarray) -> None:
        """Advance one time step with the input torques τ held.

        Parameters
        ----------
        tau : numpy.ndarray
            One torque per input, in the order of ``description.input_names``, N·m.
        """
        data = self.data
        t = float(data.time)
        if not all(map(math.isfinite, np.asarray(tau).tolist())):
            raise SimulationDivergedError(t, f"non-finite torques {np.asarray(tau).tolist()}")
        ctrl = self._ctrl
        ctrl[self._motors_at] = tau
        payload = self.description.payload
        if self._payload_qpos and payload is not None:
            (x, y), (vx, vy) = payload.position(t), payload.velocity(t)
            px, pvx, py, pvy = self._servo_at
            ctrl[px], ctrl[pvx], ctrl[py], ctrl[pvy] = x, vx, y, vy
        if self.description.resistance is not None:
            coulomb, viscous = self.description.resistance
            heading = self._xmat[0:7:3]  # the body's x axis in the world (a column)
            speed = float(heading[:2] @ self._qvel_view[:2])
            force = -(coulomb * math.copysign(1.0, speed) if speed else 0.0) - viscous * speed
            data.xfrc_applied[self._body, :3] = force * heading
        self._mj_step(self.model, data)
        if any(self._warnings.tolist()):
            for warning in _BAD_STATE:
                if data.warning[warning].number:
                    # MuJoCo has reset or zeroed part of its state: the run is lost, say so
                    raise SimulationDivergedError(t, f"MuJoCo reported {warning.name}")

    def reduced_mass_matrix(self, columns: np.ndarray) -> np.ndarray:
        """MuJoCo's mass matrix seen through velocity columns: Gᵀ M G.

        Parameters
        ----------
        columns : numpy.ndarray
            q̂̇ per unit of each quasi-velocity, shape (n̂, b) (the model's J N).

        Returns
        -------
        numpy.ndarray
            (b, b) mass matrix of the engine's bodies along the columns (payload, unbalance
            and every body included), in the model's units.
        """
        full, G = self._full_mass, self._columns.get(columns.shape[1])
        if G is None:  # rows of G that no column reaches stay zero
            G = self._columns[columns.shape[1]] = np.zeros((self.model.nv, columns.shape[1]))
        self._fullM(self.model, self.data, full)
        G[0] = columns[self._pose[0]]
        G[1] = columns[self._pose[1]]
        np.outer(self._xmat[6:9], columns[self._pose[2]], out=G[3:6])  # ω in the body frame
        G[self._qvel_at] = columns[self._joint_at]
        return G.T @ full @ G
