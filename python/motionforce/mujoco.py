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

import math
import warnings
from collections.abc import Sequence
from typing import Any

try:
    import mujoco
except ImportError as e:  # pragma: no cover - the extra is missing
    raise ImportError("motionforce.mujoco needs MuJoCo: pip install 'motionforce[mujoco]'") from e
import numpy as np
import numpy.typing as npt

from ._constraint import terms_for
from ._mjcf import MAX_SUBSTEPS, model_for, substeps_for
from .batch import _check_config
from .config import SIGNALS, Config, initial_state
from .errors import (
    AllocationError,
    ConfigError,
    ConstraintDriftWarning,
    DivergenceError,
    InputError,
    MotionForceError,
    SingularMatrixError,
)
from .result import _WIDTH, ONE_D, Result
from .stepping import StandaloneController

__all__ = ["MAX_SUBSTEPS", "Bridge", "model_for", "simulate"]

Array = npt.NDArray[np.float64]

_ONE_DOF = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
# MuJoCo numbers its constraint rows' types with the contacts last: frictionless,
# pyramidal, elliptic.
_CONTACT = int(mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS)
_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
_JOINT_TRANSMISSIONS = (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT))

_W = mujoco.mjtWarning
# MuJoCo's warnings that make a run something other than the plant's: it reset the
# state (bad position, velocity, acceleration), zeroed the controls (bad ctrl), found
# its inertia matrix singular, or dropped constraints for want of room.
_RESETS = {
    int(_W.mjWARN_BADQPOS): ("qpos", "position"),
    int(_W.mjWARN_BADQVEL): ("qvel", "velocity"),
    int(_W.mjWARN_BADQACC): ("qacc", "acceleration"),
}
_BADCTRL = int(_W.mjWARN_BADCTRL)
_INERTIA = int(_W.mjWARN_INERTIA)
_FULL = {int(_W.mjWARN_CNSTRFULL): "constraint", int(_W.mjWARN_CONTACTFULL): "contact"}
_WATCHED = (*_RESETS, _BADCTRL, _INERTIA, *_FULL)

# The model's real numbers that only draw it (cameras, lights, materials, skins,
# colours), annotate it (user data, keyframes) or feed its sensors: the dynamics
# read every other float array of an MjModel.
_NOT_DYNAMICS = ("cam_", "light_", "mat_", "skin_", "tex", "key_", "sensor_", "numeric_")
_OPTION_REALS = (
    "timestep",
    "gravity",
    "wind",
    "magnetic",
    "density",
    "viscosity",
    "impratio",
    "tolerance",
    "ls_tolerance",
    "noslip_tolerance",
    "ccd_tolerance",
    "o_margin",
    "o_solref",
    "o_solimp",
    "o_friction",
)
# What one mj_forward computes that the next step integrates: a non-finite entry
# in any (MuJoCo zeroes qacc rather than warn of a NaN mass) is a run gone wrong.
# The inertia matrix is M in MuJoCo 4, qM before.
_DYNAMICS = (
    "M",
    "qM",
    "qfrc_bias",
    "qfrc_passive",
    "qfrc_actuator",
    "qfrc_constraint",
    "qacc_smooth",
    "qacc",
)


def _model_reals(model: Any) -> list[tuple[str, Array]]:
    """The real-valued arrays of ``model`` its dynamics read, each with its
    name as a key (``model.body_mass``, ``model.opt.gravity``)."""
    out = [
        (f"model.opt.{name}", np.asarray(getattr(model.opt, name), dtype=float))
        for name in _OPTION_REALS
    ]
    for name in dir(model):
        if name.startswith("_") or name.startswith(_NOT_DYNAMICS):
            continue
        if name.endswith(("_rgba", "_user", "_texcoord")):
            continue
        value = getattr(model, name, None)
        if isinstance(value, np.ndarray) and value.dtype.kind == "f":
            out.append((f"model.{name}", value))
    return out


def _check_model(model: Any) -> None:
    """Every real number the dynamics of ``model`` read is finite, else
    :class:`InputError` naming the first (``model.body_mass[1]``); and its
    dynamics at its ``qpos0`` at rest are finite and within MuJoCo's bounds, else
    :class:`InputError` on ``model``."""
    for key, value in _model_reals(model):
        bad = np.flatnonzero(~np.isfinite(value))
        if bad.size:
            index = np.unravel_index(int(bad[0]), value.shape)
            where = f"[{', '.join(str(int(i)) for i in index)}]" if value.ndim else ""
            raise InputError.at(
                f"{key}{where}",
                f"{float(value[index])!r}: MuJoCo's dynamics read it; every number of the "
                "model must be finite",
            )
    probe = mujoco.MjData(model)
    mujoco.mj_forward(model, probe)
    overflow = _bad_dynamics(probe, "at the model's qpos0, at rest")
    if overflow is not None:
        raise InputError.at("model", overflow[1])


def _bad_dynamics(data: Any, when: str) -> tuple[str, str] | None:
    """``(quantity, message)`` where what MuJoCo computed last (:data:`_DYNAMICS`)
    is not finite or beyond MuJoCo's bound (``mjMAXVAL``) on an acceleration: a
    model whose numbers overflow (a mass or gravity of 1e308), which MuJoCo itself
    may pass over in silence; else None."""
    for name in _DYNAMICS:
        value = getattr(data, name, None)
        if value is not None and not np.isfinite(value).all():
            i = int(np.flatnonzero(~np.isfinite(value))[0])
            return name, (
                f"MuJoCo's {name}[{i}] = {value.flat[i]} {when}: the model's numbers "
                "(masses, inertias, damping, gravity, gains) overflow there"
            )
    # MuJoCo's solver leaves qacc at 0 where the unconstrained one is this large.
    for name in ("qacc_smooth", "qacc"):
        value = getattr(data, name)
        big = np.abs(value) > mujoco.mjMAXVAL
        if big.any():
            i = int(np.flatnonzero(big)[0])
            return name, (
                f"MuJoCo's {name}[{i}] = {value[i]:g} {when}, beyond its bound "
                f"{mujoco.mjMAXVAL:g} on an acceleration (where it resets the state): the "
                "state or the model's numbers (masses, inertias, damping, gravity, gains) "
                "are out of scale"
            )
    return None


def _check_dynamics(data: Any, t: float, when: str) -> None:
    """Raises :class:`DivergenceError` at ``t`` (s) where :func:`_bad_dynamics`
    finds something."""
    bad = _bad_dynamics(data, when)
    if bad is not None:
        raise _diverged(t, *bad)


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

# What a bridge's Result says of the signals it cannot record, whatever the
# configuration's signals ask for.
_INTERNAL = {
    name: "it is the controller's internal, which the MuJoCo bridge does not see "
    "(it records motionforce.mujoco.RECORDED)"
    for name in SIGNALS[1:]
    if name not in RECORDED
}


class Bridge:
    """The controller of ``config`` driving the MuJoCo ``model``.

    - ``joints``: the model's joint names, one per coordinate of the plant, in the
      plant's order; default the plant's own names (``q1``, ``q2`` for the
      two-link arm, the URDF's moving joints, behind ``x``, ``y``, ``theta`` on a
      differential-drive base). Each must be a hinge or a slide joint of the model;
      extra joints of the model (such as :func:`model_for`'s vertical slide ``z``
      of a wheeled base) are left alone. The torque drives the joints that take one:
      every joint, or all but a wheeled base's ``x``, ``y``, ``theta``.
    - ``constraint``: the rows of MuJoCo's constraint force that are the plant's
      constraint: the name of an equality constraint, or of a geom (its
      contacts); default every equality constraint and contact.
    - ``actuation``: ``"ctrl"`` (each joint's motor, a joint actuator with a fixed
      gain and no bias: ``data.ctrl = tau / (gain * gear)``), ``"qfrc_applied"``
      (the torque written to ``data.qfrc_applied`` of the joints' degrees of
      freedom, replacing what was there), or ``"auto"`` (default:
      ``ctrl`` when every joint has a motor). The map is checked here: a motor
      whose ``gain * gear`` is zero or not finite, or whose control or force range
      is empty, and an actuator that adds a force of its own to a mapped joint (a
      servo's bias), raise :class:`InputError` on ``actuation``.

    :meth:`step` runs one control period: ``mj_forward`` with the torque held
    over the last period (the force sensed is ``lambda(t_k-)``), the controller's
    ``update`` at ``data.time``, the new torque written, then ``substeps`` calls
    of ``mj_step``. The control period is the configuration's; MuJoCo's timestep
    (``model.opt.timestep``, positive and finite) must divide it into a whole
    number of steps, at most :data:`MAX_SUBSTEPS`. ``controller`` is the
    :class:`StandaloneController` (its ``drift_tol`` and ``on_drift`` apply:
    MuJoCo's constraints are soft, so the measured state lies off the plant's
    constraint by their softness). A warning MuJoCo raises while stepping (it reset
    the state, zeroed a non-finite control, or ran out of room for constraints)
    raises :class:`DivergenceError` (:class:`AllocationError` for room), and so do
    dynamics MuJoCo computed that are not finite or beyond its bound ``mjMAXVAL`` on
    an acceleration (which it may pass over in silence).

    The model is checked here: a real number its dynamics read that is not finite
    raises :class:`InputError` naming it (``model.body_mass[1]``), and dynamics that
    overflow at its ``qpos0``, at rest (a mass or gravity of 1e308), InputError on
    ``model``.

    ``drift_events`` lists ``(t, drift)`` for each period whose measured state was
    off the constraint by more than ``controller.drift_tol``; :meth:`step` warns
    (:class:`ConstraintDriftWarning`) at the first of them only.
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
        _check_model(model)
        self.model = model
        self.config = config
        self.terms = terms_for(config)
        names = self.terms.names if joints is None else joints
        self.joints = self._map_joints(names)
        self._qadr = np.array([model.jnt_qposadr[j] for j in self.joints])
        self._dofadr = np.array([model.jnt_dofadr[j] for j in self.joints])
        # the coordinates that take a torque: all, or all but a rolling base's x, y, theta
        self._inputs = np.array(self.terms.inputs, dtype=int)
        self.period = config.control_period
        self.substeps = substeps_for(
            float(model.opt.timestep), self.period, "model.opt.timestep", InputError
        )
        self._rows = self._constraint_rows(constraint)
        self.actuation, self._gain, self._actuators = self._actuators_for(actuation)
        self.controller = StandaloneController(config)
        self.drift_events: list[tuple[float, float]] = []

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

    def _describe(self, a: int) -> str:
        """An actuator for a message: its name (or number) and what it drives."""
        model = self.model
        name = model.actuator(a).name or f"#{a}"
        if int(model.actuator_trntype[a]) in _JOINT_TRANSMISSIONS:
            return f"{name!r} (on joint {model.joint(int(model.actuator_trnid[a, 0])).name!r})"
        return f"{name!r} (no joint transmission)"

    def _actuators_for(self, actuation: str) -> tuple[str, Array, Array]:
        if not isinstance(actuation, str) or actuation not in ("auto", "ctrl", "qfrc_applied"):
            raise InputError.at(
                "actuation", f"{actuation!r}: one of 'auto', 'ctrl', 'qfrc_applied'"
            )
        model = self.model
        driven = [self.joints[i] for i in self._inputs]
        motors = [-1] * len(driven)
        for a in range(model.nu):
            if int(model.actuator_trntype[a]) not in _JOINT_TRANSMISSIONS:
                continue
            j = int(model.actuator_trnid[a, 0])
            if j not in self.joints:
                continue  # it drives a joint the bridge leaves to MuJoCo
            if j not in driven:
                # a rolling base's x, y, theta: the plant pushes nothing along them
                raise InputError.at(
                    "actuation",
                    f"actuator {self._describe(a)} drives a coordinate the plant's torque "
                    "does not (a rolling base's x, y, theta move by the wheels' contacts); "
                    "remove it from the model",
                )
            i = driven.index(j)
            bias = int(model.actuator_biastype[a])
            if bias != int(mujoco.mjtBias.mjBIAS_NONE) and (
                bias != int(mujoco.mjtBias.mjBIAS_AFFINE)
                or np.any(model.actuator_biasprm[a, :3] != 0)
            ):
                raise InputError.at(
                    "actuation",
                    f"actuator {self._describe(a)} adds a force of its own (its bias, as a "
                    "position or velocity servo's), which the plant's torque does not "
                    "include; remove it from the model, or zero its biasprm",
                )
            plain = (
                model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
                and model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
                and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE
            )
            if plain and motors[i] < 0:
                motors[i] = a
        if actuation == "auto":
            actuation = "ctrl" if min(motors) >= 0 else "qfrc_applied"
        if actuation == "qfrc_applied":
            return actuation, np.ones(len(motors)), np.array([], dtype=int)
        missing = [model.joint(j).name for j, a in zip(driven, motors, strict=True) if a < 0]
        if missing:
            others = [self._describe(a) for a in range(model.nu) if a not in motors]
            raise InputError.at(
                "actuation",
                f"'ctrl' needs a motor (a joint actuator with a fixed gain, no bias, no "
                f"dynamics) on each mapped joint; none on {', '.join(missing)} (the model's "
                f"other actuators: {', '.join(others) or 'none'}); use 'qfrc_applied'",
            )
        ids = np.array(motors)
        gain = model.actuator_gainprm[ids, 0] * model.actuator_gear[ids, 0]
        for a, g in zip(motors, gain, strict=True):
            if not (math.isfinite(g) and g != 0.0):
                raise InputError.at(
                    "actuation",
                    f"motor {self._describe(a)} has gear {model.actuator_gear[a, 0]:g} and "
                    f"gain {model.actuator_gainprm[a, 0]:g}: ctrl = tau / (gain * gear) needs "
                    "a finite, non-zero product",
                )
            for kind in ("ctrl", "force"):
                lo, hi = getattr(model, f"actuator_{kind}range")[a]
                if getattr(model, f"actuator_{kind}limited")[a] and not lo < hi:
                    raise InputError.at(
                        "actuation",
                        f"motor {self._describe(a)} has the {kind}range [{lo:g}, {hi:g}], "
                        "which holds no torque but one",
                    )
        return actuation, gain, ids

    def _check_data(self, data: Any) -> None:
        model = self.model
        if not isinstance(data, mujoco.MjData):
            raise InputError.at("data", f"expected a mujoco.MjData, got {type(data).__name__}")
        if (data.qpos.size, data.qvel.size, data.ctrl.size) != (model.nq, model.nv, model.nu):
            raise InputError.at(
                "data",
                f"an MjData of another model ({data.qpos.size} positions, {data.qvel.size} "
                f"velocities, {data.ctrl.size} controls; the bridge's model has {model.nq}, "
                f"{model.nv}, {model.nu}): make it with mujoco.MjData(bridge.model)",
            )

    def lam(self, data: Any) -> Array:
        """The paper's ``lambda`` from the constraint force MuJoCo computed last
        (``data.efc_force``; call after ``mj_forward``): the generalized force
        ``f = efc_J^T efc_force`` of the selected rows on the plant's joints,
        then the least-squares ``lambda`` of ``J(q)^T lambda = f``, ``(J J^T)^-1 J f`` (a
        part of ``f`` outside the range of ``J^T``, such as friction, is dropped).
        Where ``J`` has not full row rank at the mapped joints' ``q`` (a state off the
        plant's constraint, such as a fresh MjData's ``qpos0``),
        :class:`SingularMatrixError`."""
        self._check_data(data)
        return self._lam(data)

    def _lam(self, data: Any) -> Array:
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
        q, t = data.qpos[self._qadr], float(data.time)
        if not np.isfinite(q).all():
            raise _diverged(t, "q", f"MuJoCo's joint positions {q} are not finite")
        jac = self.terms.jacobian(q)
        jjt = jac @ jac.T
        # J of full row rank: one row not zero, or the smallest singular value of
        # several above rounding of the largest.
        if len(jjt) == 1:
            full = bool(jjt[0, 0] > 0.0) and math.isfinite(jjt[0, 0])
        else:
            sv = np.linalg.svd(jac, compute_uv=False)
            full = bool(np.isfinite(sv).all() and sv[-1] > 1e-12 * sv[0])
        if not full:
            err = SingularMatrixError(
                f"J J^T is singular at t = {t:g} s, q = {np.array2string(q, precision=6)}: "
                "the plant's constraint Jacobian J(q) has no full row rank there, so no "
                "lambda gives MuJoCo's constraint force; set data.qpos of the mapped joints "
                "to a state on the plant's constraint (its q0) before stepping"
            )
            err.matrix, err.t = "J J^T", t
            raise err
        lam = np.linalg.solve(jjt, jac @ f[self._dofadr])
        if not np.isfinite(lam).all():
            raise _diverged(t, "lam", f"MuJoCo's constraint force gives lambda = {lam}")
        return np.asarray(lam, dtype=float)

    def state(self, data: Any) -> tuple[Array, Array]:
        """The plant's ``q`` and ``q'`` read from ``data``."""
        self._check_data(data)
        return data.qpos[self._qadr].copy(), data.qvel[self._dofadr].copy()

    def _state(self, data: Any) -> tuple[Array, Array]:
        return data.qpos[self._qadr].copy(), data.qvel[self._dofadr].copy()

    def apply(self, data: Any, tau: Any) -> None:
        """Writes the torque (one finite value per mapped joint that takes one, N m or
        N: every joint, or all but a rolling base's ``x, y, theta``): ``data.ctrl`` of
        the motors, or ``qfrc_applied``."""
        self._check_data(data)
        try:
            value = np.asarray(tau, dtype=float)
        except (TypeError, ValueError):
            value = None
        m = len(self._inputs)
        if value is None or value.shape != (m,) or not np.isfinite(value).all():
            raise InputError.at(
                "tau", f"{tau!r}: {m} finite numbers, one per mapped joint that takes a torque"
            )
        self._apply(data, value)

    def _apply(self, data: Any, value: Array) -> None:
        if self.actuation == "ctrl":
            data.ctrl[self._actuators] = value / self._gain
        else:
            data.qfrc_applied[self._dofadr[self._inputs]] = value

    def sense(self, data: Any) -> tuple[float, Array, Array, Array]:
        """``mj_forward`` under the torque held now, then ``(t, q, q', lambda)``
        with ``lambda`` = ``lambda(t_k-)``, what the controller reads."""
        self._check_data(data)
        return self._sense(data)

    def _sense(self, data: Any) -> tuple[float, Array, Array, Array]:
        t = float(data.time)
        self._mujoco(data, t)
        q, qdot = self._state(data)
        if not (np.isfinite(q).all() and np.isfinite(qdot).all()):
            raise _diverged(t, "q", f"MuJoCo's state is not finite: q = {q}, q' = {qdot}")
        return t, q, qdot, self._lam(data)

    def step(self, data: Any) -> Array:
        """One control period; returns the torque held over it."""
        self._check_data(data)
        t, q, qdot, lam = self._sense(data)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConstraintDriftWarning)
            tau = self._update(t, q, qdot, lam)
        for w in caught:
            if issubclass(w.category, ConstraintDriftWarning):
                # the controller's one drift warning, pointed at the caller
                warnings.warn(
                    ConstraintDriftWarning.of(
                        f"{w.message}; the periods off it are listed in Bridge.drift_events",
                        float(getattr(w.message, "t", t)),
                        float(getattr(w.message, "drift", math.nan)),
                        self.config.controller.drift_tol,
                    ),
                    stacklevel=2,
                )
            else:
                _reissue([w])
        self._apply(data, tau)
        self._mujoco(data, t, self.substeps)
        return tau

    def _update(self, t: float, q: Array, qdot: Array, lam: Array) -> Array:
        """The controller's ``update``; a period whose state its drift record
        counts (off the constraint by more than ``controller.drift_tol``) goes to
        :attr:`drift_events`."""
        ctrl = self.controller
        count = ctrl.drift_record[0]
        tau = ctrl.update(t, q, qdot, lam)
        record = ctrl.drift_record
        if record[0] != count:
            self.drift_events.append((t, float(record[6])))
        return tau

    def _mujoco(self, data: Any, t: float, steps: int = 0) -> None:
        """``mj_forward`` (``steps = 0``) or ``steps`` calls of ``mj_step`` from ``t``
        (s), then raises where MuJoCo warned meanwhile: it reset the state or zeroed
        the controls (:class:`DivergenceError`), found its inertia matrix singular
        (:class:`SingularMatrixError`), or ran out of room for constraints
        (:class:`AllocationError`)."""
        counts = data.warning.number  # a view of MuJoCo's counters, one per warning
        # MuJoCo's reset (mj_resetData) zeroes the counters and then counts its
        # own warning as 1: counted from zero here, a reset every step still shows.
        before = counts.copy()
        counts[:] = 0
        try:
            if steps:
                mujoco.mj_step(self.model, data, nstep=steps)
            else:
                mujoco.mj_forward(self.model, data)
        finally:
            raised = counts.copy()
            counts[:] = before + raised
        if steps:
            end = t + steps * float(self.model.opt.timestep)
            when = f"between t = {t:g} s and {end:g} s"
        else:
            when = f"at t = {t:g} s"
        stats = data.warning
        for i in _WATCHED:
            if raised[i] == 0:
                continue
            info, name = stats[i].lastinfo, mujoco.mjtWarning(i).name
            if i in _RESETS:
                what, word = _RESETS[i]
                raise _diverged(
                    t,
                    what,
                    f"MuJoCo reset its state {when}: a non-finite or huge {word} of its "
                    f"degree of freedom {info} ({name})",
                )
            if i == _BADCTRL:
                raise _diverged(
                    t,
                    "ctrl",
                    f"MuJoCo zeroed the controls {when}: data.ctrl of its actuator {info} "
                    f"was not finite or huge ({name})",
                )
            if i == _INERTIA:
                err = SingularMatrixError(
                    f"MuJoCo's inertia matrix is singular or nearly so {when}, at its degree "
                    f"of freedom {info} ({name}): check the model's masses, inertias and "
                    "armatures"
                )
                err.matrix, err.t = "MuJoCo's inertia matrix", t
                raise err
            raise AllocationError(
                f"MuJoCo ran out of room for {_FULL[i]}s {when} ({name}) and left some "
                "out: enlarge the model's memory (<size memory=.../>)"
            )
        _check_dynamics(data, t, when)


def _diverged(t: float, quantity: str, message: str) -> DivergenceError:
    """A :class:`DivergenceError` at ``t`` (s) naming ``quantity``."""
    err = DivergenceError(f"run diverged at t = {t:g} s: {message}")
    err.t, err.quantity = t, quantity
    return err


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
    ``signals`` ask for are recorded; the others are the controller's internals, and
    asking the result for one raises :class:`NotRecordedError` saying so.

    The periods whose measured state was off the constraint by more than
    ``controller.drift_tol`` are the result's ``drift_events`` (``(t, drift)`` rows);
    where there are any, one :class:`ConstraintDriftWarning` per run gives the first
    time, the worst drift and the count (its attributes ``t``, ``drift``, ``t_worst``,
    ``count``, ``tol``).

    A run MuJoCo reset (a non-finite or huge state or control: its warnings
    ``mjWARN_BADQPOS``, ``BADQVEL``, ``BADQACC``, ``BADCTRL``, counted afresh each
    call, so that a reset on every step shows) or whose computed dynamics are not
    finite or out of MuJoCo's bounds raises :class:`DivergenceError`, one that ran
    out of room for constraints
    :class:`AllocationError`; every error of a run that started carries the rows
    recorded before it as ``partial``.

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

    def result() -> Result:
        # A run that failed before its first row still hands back its (empty) signals.
        arrays = {
            s: np.array(v) if v or s in ONE_D else np.empty((0, _WIDTH.get(s, 0)))
            for s, v in rows.items()
        }
        out = Result.from_arrays(arrays, config)
        out._unrecorded = _INTERNAL
        out.drift_events = np.array(bridge.drift_events, dtype=float).reshape(-1, 2)
        return out

    # One catch of the controller's warnings for the run: its drift record gives
    # drift_events and one warning at the end, in place of its own.
    failure: MotionForceError | None = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConstraintDriftWarning)
        try:
            _run(bridge, data, steps, every, rows)
        except MotionForceError as err:
            failure = err
    _reissue([w for w in caught if not issubclass(w.category, ConstraintDriftWarning)])
    _warn_drift(bridge, steps + 1)
    if failure is not None:
        if failure.partial is None:
            failure.partial = result()
        raise failure
    return result()


def _run(
    bridge: Bridge,
    data: Any,
    steps: int,
    every: int,
    rows: dict[str, list[Array]],
) -> None:
    """The loop of :func:`simulate`: ``steps`` control periods from ``data``, a row
    into ``rows`` every ``every`` periods and at the end."""
    config, ctrl = bridge.config, bridge.controller
    wanted = [s for s in rows if s != "t"]
    lambda_d = np.asarray(config.reference.lambda_d, dtype=float)
    if not config.holonomic:
        # a plant that holds no force (a robot rolling with its tip on nothing): the
        # library reads no lambda_d there and records e_lam = lambda, as the rolling rows below
        lambda_d = np.zeros(0)
    for k in range(steps + 1):
        data.time = k * bridge.period
        t, q, qdot, sensed = bridge._sense(data)
        record = k % every == 0 or k == steps
        if record:
            e_int, c_hat = ctrl.e_int.copy(), ctrl.c_hat.copy()
        tau = bridge._update(t, q, qdot, sensed)
        bridge._apply(data, tau)
        if record:
            bridge._mujoco(data, t)
            lam = bridge._lam(data)
            if len(lambda_d) < len(lam):
                # a mixed plant's rolling rows have no desired force: e_lam is lambda_n there
                lambda_d = np.concatenate([lambda_d, np.zeros(len(lam) - len(lambda_d))])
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
            bridge._mujoco(data, t, bridge.substeps)


def _reissue(caught: list[warnings.WarningMessage]) -> None:
    """Issues warnings caught before as they were first issued."""
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)


def _warn_drift(bridge: Bridge, periods: int) -> None:
    """One :class:`ConstraintDriftWarning` for a run's periods off the constraint,
    from its controller's drift record."""
    record = bridge.controller.drift_record
    if record[0] == 0:
        return
    w = ConstraintDriftWarning.summary(
        record,
        bridge.config.controller.drift_tol,
        f" of {periods} control periods",
        "the result's drift_events lists them",
    )
    warnings.warn(w, stacklevel=3)
