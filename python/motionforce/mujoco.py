"""The controller driving a MuJoCo model (the optional ``mujoco`` extra:
``pip install 'motionforce[mujoco]'``).

>>> from motionforce import mujoco as mfm
>>> cfg = mf.scenario("paper-holonomic").replace(mode="sampled")  # doctest: +SKIP
>>> result = mfm.simulate(mfm.model_for(cfg), cfg)                 # doctest: +SKIP

:class:`Bridge` maps the model's joints to the plant's coordinates by name, reads
the constraint force and converts it to the paper's ``lambda`` with the plant's
``J``, and runs one control period per :meth:`Bridge.step`. docs/mujoco.md says
how, and what the conversion assumes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

try:
    import mujoco
except ImportError as e:  # pragma: no cover - the extra is missing
    raise ImportError("motionforce.mujoco needs MuJoCo: pip install 'motionforce[mujoco]'") from e
import numpy as np
import numpy.typing as npt

from ._constraint import terms_for
from ._mjcf import model_for
from .config import Config, initial_state
from .errors import ConfigError, InputError
from .result import Result
from .simulation import _check_config
from .simulator import StandaloneController

__all__ = ["Bridge", "model_for", "simulate"]

Array = npt.NDArray[np.float64]

_ONE_DOF = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
# MuJoCo numbers its constraint rows' types with the contacts last: frictionless,
# pyramidal, elliptic.
_CONTACT = int(mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS)
_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)

RECORDED = (
    "q",
    "qdot",
    "qddot",
    "tau",
    "lam",
    "lam_sensed",
    "e_lam",
    "e_lam_int",
    "c_hat",
    "residual",
)
"""The signals :func:`simulate` records (those the configuration asks for); the
others of :data:`motionforce.SIGNALS` are the controller's internals, which a host
does not see."""


class Bridge:
    """The controller of ``config`` driving the MuJoCo ``model``.

    - ``joints``: the model's joint names, one per coordinate of the plant, in the
      plant's order; default the plant's own names (``q1``, ``q2`` for the
      two-link arm, the URDF's moving joints). Each must be a hinge or a slide
      joint of the model; extra joints of the model are left alone.
    - ``constraint``: the rows of MuJoCo's constraint force that are the plant's
      constraint: the name of an equality constraint, or of a geom (its
      contacts); default every equality constraint and contact.
    - ``actuation``: ``"ctrl"`` (each joint's motor, a joint actuator with a fixed
      gain and no bias: ``data.ctrl = tau / (gain * gear)``), ``"qfrc_applied"``
      (the torque written to ``data.qfrc_applied`` of the joints' degrees of
      freedom, replacing what was there), or ``"auto"`` (default:
      ``ctrl`` when every joint has a motor).

    :meth:`step` runs one control period: ``mj_forward`` with the torque held
    over the last period (the force sensed is ``lambda(t_k-)``), the controller's
    ``update`` at ``data.time``, the new torque written, then ``substeps`` calls
    of ``mj_step``. The control period is the configuration's; MuJoCo's timestep
    must divide it. ``controller`` is the :class:`StandaloneController` (its
    ``drift_tol`` and ``on_drift`` apply: MuJoCo's constraints are soft, so the
    measured state lies off the plant's constraint by their softness).
    """

    def __init__(
        self,
        model: Any,
        config: Config,
        *,
        joints: Sequence[str] | None = None,
        constraint: str | None = None,
        actuation: str = "auto",
    ) -> None:
        _check_config(config, "config")
        if not isinstance(model, mujoco.MjModel):
            raise InputError.at("model", f"expected a mujoco.MjModel, got {type(model).__name__}")
        self.model = model
        self.config = config
        self.terms = terms_for(config)
        names = self.terms.names if joints is None else joints
        self.joints = self._map_joints(names)
        self._qadr = np.array([model.jnt_qposadr[j] for j in self.joints])
        self._dofadr = np.array([model.jnt_dofadr[j] for j in self.joints])
        self.period = config.control_period
        ratio = self.period / model.opt.timestep
        self.substeps = round(ratio)
        if self.substeps < 1 or abs(ratio - self.substeps) > 1e-9 * ratio:
            raise ConfigError.at(
                "control_period",
                f"{self.period:g} s is no whole multiple of the model's timestep "
                f"{model.opt.timestep:g} s",
            )
        self._rows = self._constraint_rows(constraint)
        self.actuation, self._gain, self._actuators = self._actuators_for(actuation)
        self.controller = StandaloneController(config)

    def _map_joints(self, names: Sequence[str]) -> list[int]:
        model, want = self.model, self.terms.names
        if (
            isinstance(names, str)
            or not isinstance(names, Sequence)
            or len(names) != len(want)
            or not all(isinstance(name, str) for name in names)
        ):
            raise InputError.at(
                "joints",
                f"{names!r}: the plant has {len(want)} coordinates ({', '.join(want)}); "
                "name one joint (a string) for each",
            )
        known = [model.joint(j).name for j in range(model.njnt)]
        ids: list[int] = []
        for i, name in enumerate(names):
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise InputError.at(
                    f"joints[{i}]",
                    f"{name!r}, for the plant's coordinate {want[i]!r}, is no joint of the "
                    f"MuJoCo model (its joints: {', '.join(known) or 'none'})",
                )
            if int(model.jnt_type[j]) not in _ONE_DOF:
                raise InputError.at(
                    f"joints[{i}]", f"{name!r} is no hinge or slide joint (one coordinate)"
                )
            if j in ids:
                raise InputError.at(f"joints[{i}]", f"{name!r} is named twice")
            ids.append(j)
        return ids

    def _constraint_rows(self, constraint: str | None) -> tuple[str, int]:
        """What selects the rows: ``("all", -1)``, ``("equality", id)`` or
        ``("geom", id)``."""
        if constraint is None:
            return ("all", -1)
        model = self.model
        if not isinstance(constraint, str):
            raise InputError.at("constraint", f"{constraint!r}: the name of a constraint")
        eq = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, constraint)
        if eq >= 0:
            return ("equality", eq)
        geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, constraint)
        if geom >= 0:
            return ("geom", geom)
        raise InputError.at(
            "constraint", f"{constraint!r} is no equality constraint or geom of the model"
        )

    def _actuators_for(self, actuation: str) -> tuple[str, Array, Array]:
        model = self.model
        motors = []
        for j in self.joints:
            found = [
                a
                for a in range(model.nu)
                if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                and model.actuator_trnid[a, 0] == j
                and model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
                and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE
                and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE
            ]
            motors.append(found[0] if found else -1)
        if actuation not in ("auto", "ctrl", "qfrc_applied"):
            raise InputError.at(
                "actuation", f"{actuation!r}: one of 'auto', 'ctrl', 'qfrc_applied'"
            )
        if actuation == "auto":
            actuation = "ctrl" if min(motors) >= 0 else "qfrc_applied"
        if actuation == "qfrc_applied":
            return actuation, np.ones(len(motors)), np.array([], dtype=int)
        missing = [model.joint(j).name for j, a in zip(self.joints, motors, strict=True) if a < 0]
        if missing:
            raise InputError.at(
                "actuation", f"'ctrl' needs a motor on each joint; none on {', '.join(missing)}"
            )
        ids = np.array(motors)
        gain = model.actuator_gainprm[ids, 0] * model.actuator_gear[ids, 0]
        return actuation, gain, ids

    def lam(self, data: Any) -> Array:
        """The paper's ``lambda`` from the constraint force MuJoCo computed last
        (``data.efc_force``; call after ``mj_forward``): the generalized force
        ``f = efc_J^T efc_force`` of the selected rows on the plant's joints,
        then the least-squares ``lambda`` of ``J(q)^T lambda = f``, ``(J J^T)^-1 J f`` (a
        part of ``f`` outside the range of ``J^T``, such as friction, is dropped)."""
        model = self.model
        kind, ident = self._rows
        types = data.efc_type
        if kind == "all":
            mask = (types == _EQUALITY) | (types >= _CONTACT)
        elif kind == "equality":
            mask = (types == _EQUALITY) & (data.efc_id == ident)
        else:
            mask = types >= _CONTACT
            contacts = data.efc_id[mask]
            geoms = data.contact.geom[contacts] if contacts.size else np.zeros((0, 2))
            mask[mask] = np.any(geoms == ident, axis=1)
        force = np.where(mask, data.efc_force, 0.0)
        f = np.zeros(model.nv)
        if force.size:
            mujoco.mj_mulJacTVec(model, data, f, force)
        q = data.qpos[self._qadr]
        jac = self.terms.jacobian(q)
        return np.asarray(np.linalg.solve(jac @ jac.T, jac @ f[self._dofadr]), dtype=float)

    def state(self, data: Any) -> tuple[Array, Array]:
        """The plant's ``q`` and ``q'`` read from ``data``."""
        return data.qpos[self._qadr].copy(), data.qvel[self._dofadr].copy()

    def apply(self, data: Any, tau: Array) -> None:
        """Writes the torque: ``data.ctrl`` of the motors, or ``qfrc_applied``."""
        if self.actuation == "ctrl":
            data.ctrl[self._actuators] = tau / self._gain
        else:
            data.qfrc_applied[self._dofadr] = tau

    def sense(self, data: Any) -> tuple[float, Array, Array, Array]:
        """``mj_forward`` under the torque held now, then ``(t, q, q', lambda)``
        with ``lambda`` = ``lambda(t_k-)``, what the controller reads."""
        mujoco.mj_forward(self.model, data)
        q, qdot = self.state(data)
        return float(data.time), q, qdot, self.lam(data)

    def step(self, data: Any) -> Array:
        """One control period; returns the torque held over it."""
        tau = self.controller.update(*self.sense(data))
        self.apply(data, tau)
        mujoco.mj_step(self.model, data, nstep=self.substeps)
        return tau


def simulate(
    model: Any,
    config: Config,
    *,
    joints: Sequence[str] | None = None,
    constraint: str | None = None,
    actuation: str = "auto",
) -> Result:
    """The closed loop of ``config``'s controller on the MuJoCo ``model``, from the
    plant's ``q0``, ``qdot0`` (other joints at the model's ``qpos0``), zero torque
    before the start, for the configured ``duration``, one :meth:`Bridge.step` per
    control period. Returns a :class:`Result` like :func:`motionforce.simulate`'s in
    sampled mode, rows every ``record_every`` periods and at the end: ``t = k *
    control_period``; ``q``, ``qdot`` MuJoCo's; ``tau`` decided at ``t``; ``qddot``
    and ``lam`` (``lambda(t_k+)``) from ``mj_forward`` under that torque;
    ``lam_sensed`` (``lambda(t_k-)``), ``e_lam = lam - lambda_d``, the controller's
    ``e_lam_int`` and ``c_hat`` at ``t``; ``residual = |h(q)| + |J q'|`` of the
    plant's constraint. The signals of :data:`RECORDED` that the configuration's
    ``signals`` ask for are recorded; the others are the controller's internals.

    The MuJoCo model is the plant: a configured ``disturbance`` raises
    :class:`ConfigError` (apply one in the model, such as ``qfrc_applied`` of the
    joints left to MuJoCo)."""
    if isinstance(config, Config) and config.disturbance.kind != "none":
        raise ConfigError.at(
            "disturbance.kind",
            f"{config.disturbance.kind!r}: the MuJoCo model is the plant; apply a "
            "disturbance in the model",
        )
    bridge = Bridge(model, config, joints=joints, constraint=constraint, actuation=actuation)
    data = mujoco.MjData(model)
    plant = config.plant
    q0, qdot0 = initial_state(plant)
    data.qpos[bridge._qadr], data.qvel[bridge._dofadr] = q0, qdot0
    steps = round(config.duration / bridge.period)
    every = max(1, int(config.record_every))
    wanted = [s for s in RECORDED if s in config.signals]
    rows: dict[str, list[Array]] = {s: [] for s in ("t", *wanted)}
    lambda_d = np.asarray(config.reference.lambda_d, dtype=float)
    ctrl = bridge.controller
    for k in range(steps + 1):
        data.time = k * bridge.period
        t, q, qdot, sensed = bridge.sense(data)
        record = k % every == 0 or k == steps
        if record:
            e_int, c_hat = ctrl.e_int.copy(), ctrl.c_hat.copy()
        tau = ctrl.update(t, q, qdot, sensed)
        bridge.apply(data, tau)
        if record:
            mujoco.mj_forward(model, data)
            lam = bridge.lam(data)
            jac = bridge.terms.jacobian(q)
            values = {
                "q": q,
                "qdot": qdot,
                "qddot": data.qacc[bridge._dofadr].copy(),
                "tau": tau,
                "lam": lam,
                "lam_sensed": sensed,
                "e_lam": lam - lambda_d,
                "e_lam_int": e_int,
                "c_hat": c_hat,
                "residual": np.array(
                    np.sum(np.abs(bridge.terms.h(q))) + np.sum(np.abs(jac @ qdot))
                ),
            }
            rows["t"].append(np.array(t))
            for s in wanted:
                rows[s].append(values[s])
        if k < steps:
            mujoco.mj_step(model, data, nstep=bridge.substeps)
    return Result.from_arrays({s: np.array(v) for s, v in rows.items()}, config)
