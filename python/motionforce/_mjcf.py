"""MuJoCo models made from a plant's own description: the two-link arm on its
circle as MJCF written from its parameters, a URDF robot as MuJoCo reads the same
file, with its tip held on the plane by a contact and its differential-drive base,
if it has one, on its wheels on a floor. Used by
:func:`motionforce.mujoco.model_for`."""

from __future__ import annotations

import json
import math
import numbers
import xml.etree.ElementTree as ET
from typing import Any

import mujoco
import numpy as np

import motionforce._core as _core

from ._constraint import direction
from ._files import read_urdf
from .config import Config, TwoLinkCircle, rolling_base
from .errors import ConfigError, FileError

TIP_RADIUS = 0.01
"""Radius (m) of the sphere around a URDF robot's tip point that touches the plane;
the plane lies this far below the surface, so the sphere's centre, the tip
point, is on the surface when the contact closes."""

POINT_INERTIA = 1e-9
"""Rotational inertia (kg m^2) of the two-link arm's point masses: MuJoCo wants a
positive one; this adds 1e-9 to D, which is 6 kg m^2 and more."""


MAX_SUBSTEPS = 1_000_000
"""The most MuJoCo steps a control period may hold (``control_period / timestep``)."""

SOLIMP_DEFAULTS = (0.9, 0.95, 0.001, 0.5, 2.0)
"""MuJoCo's own ``solimp`` (``dmin, dmax, width, midpoint, power``): the entries a
shorter ``solimp`` leaves out are these."""

HARD_IMPEDANCE = 0.9999
"""``model_for``'s default impedance (``solimp``'s ``dmin`` and ``dmax``): MuJoCo's
largest, the constraint near hard."""

ROLLING_IMPEDANCE = 0.99
"""``model_for``'s default impedance for a robot on a differential-drive base. A
contact's penetration at rest is about ``(1 - d)`` times the step's own scale (1e-11
m at 0.9999), and the tool's motion on the table crosses so shallow a rest:
tiago-wipe's tool, stepped every 1e-4 s, lets go of the table for one step in a few
hundred at 0.9999 (its force drops to 0 N, then overshoots to 15 N), and still once
in 3 s at 0.999. At 0.99 it stays on over the scenario's 10 s, its force within
0.009 N of the library's (the force loop meets the contact's give)."""

# MuJoCo's bounds on an impedance (mjMINIMP, mjMAXIMP): it clamps others to them.
_MIN_IMPEDANCE, _MAX_IMPEDANCE = 1e-4, 0.9999


def _number(x: float) -> str:
    return repr(float(x))


def _is_real(x: Any) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))


def substeps_for(timestep: Any, period: float, field: str, error: Any = ConfigError) -> int:
    """The MuJoCo steps of ``timestep`` (s) in a control ``period`` (s): a whole
    number from 1 to :data:`MAX_SUBSTEPS`, within rounding (1e-9 of it); else
    ``error`` (ConfigError or InputError) on ``field``."""
    if not (_is_real(timestep) and math.isfinite(timestep) and timestep > 0):
        raise error.at(field, f"{timestep!r}: a positive, finite number of seconds")
    ratio = period / float(timestep)
    if not ratio <= MAX_SUBSTEPS + 0.5:
        raise error.at(
            field,
            f"{float(timestep):g} s makes {ratio:.3g} MuJoCo steps of the control period "
            f"{period:g} s; at most {MAX_SUBSTEPS}",
        )
    steps = round(ratio)
    if steps < 1:
        # a step longer than the period: the timestep is what is off
        raise error.at(
            field,
            f"{float(timestep):g} s is longer than the control period {period:g} s; a "
            "control period holds a whole number of MuJoCo steps, at least one",
        )
    if abs(ratio - steps) > 1e-9 * ratio:
        raise ConfigError.at(
            "control_period",
            f"{period:g} s is no whole multiple of the MuJoCo timestep {float(timestep):g} s",
        )
    return steps


def _solref(value: Any) -> tuple[float, float]:
    """``solref`` checked: MuJoCo's (time constant s, damping ratio), both positive, or
    (-stiffness, -damping), the first negative and the second not positive."""
    ref = _reals(value, "solref", 2, 2)
    if not ((ref[0] > 0 and ref[1] > 0) or (ref[0] < 0 and ref[1] <= 0)):
        raise ConfigError.at(
            "solref",
            f"{value!r}: (time constant > 0 s, damping ratio > 0), or (-stiffness < 0, "
            "-damping <= 0), as MuJoCo reads it",
        )
    return ref[0], ref[1]


def _solimp(value: Any) -> tuple[float, ...]:
    """``solimp`` checked and completed from :data:`SOLIMP_DEFAULTS`: impedances
    ``dmin``, ``dmax`` in MuJoCo's [0.0001, 0.9999], ``width`` >= 0 (m or rad),
    ``midpoint`` in [0, 1], ``power`` >= 1."""
    imp = _reals(value, "solimp", 2, 5)
    imp = imp + SOLIMP_DEFAULTS[len(imp) :]
    for i, name in enumerate(("dmin", "dmax")):
        if not _MIN_IMPEDANCE <= imp[i] <= _MAX_IMPEDANCE:
            raise ConfigError.at(
                f"solimp[{i}]",
                f"{imp[i]!r}: the impedance {name}, from {_MIN_IMPEDANCE} to {_MAX_IMPEDANCE}",
            )
    for i, what, ok in (
        (2, "the width, >= 0", imp[2] >= 0),
        (3, "the midpoint, from 0 to 1", 0 <= imp[3] <= 1),
        (4, "the power, >= 1", imp[4] >= 1),
    ):
        if not ok:
            raise ConfigError.at(f"solimp[{i}]", f"{imp[i]!r}: {what}")
    return imp


def _reals(value: Any, field: str, fewest: int, most: int) -> tuple[float, ...]:
    """``value`` as ``fewest`` to ``most`` finite real numbers; else ConfigError."""
    count = f"{fewest}" if fewest == most else f"{fewest} to {most}"
    try:
        items = list(value)
    except TypeError:
        items = None
    if (
        isinstance(value, (str, bytes))
        or items is None
        or not fewest <= len(items) <= most
        or not all(_is_real(x) and _finite(x) for x in items)
    ):
        raise ConfigError.at(field, f"{value!r}: {count} finite numbers")
    return tuple(float(x) for x in items)


def _finite(x: Any) -> bool:
    """Whether the real number ``x`` is a finite float (an int too large for one is not)."""
    try:
        return math.isfinite(float(x))
    except OverflowError:
        return False


def _two_link(plant: TwoLinkCircle, option: str, soft: str) -> str:
    """The arm in the x-y plane, gravity along -y, point masses at the link ends,
    joints ``q1`` (from the x axis) and ``q2`` (relative), a motor on each; the
    circle about the first joint fixes ``q2 = q2*``, a joint equality."""
    cos_q2 = (plant.r**2 - plant.l1**2 - plant.l2**2) / (2 * plant.l1 * plant.l2)
    if not abs(cos_q2) < 1:
        raise ConfigError.at("plant.r", "the circle is out of reach or at full stretch")
    q2_star = math.acos(cos_q2)
    l1, l2, m1, m2 = (_number(v) for v in (plant.l1, plant.l2, plant.m1, plant.m2))
    inertia = " ".join([_number(POINT_INERTIA)] * 3)
    return f"""<mujoco model="two-link-circle">
  <option {option} gravity="0 {_number(-plant.g)} 0"/>
  <worldbody>
    <body name="link1">
      <joint name="q1" type="hinge" axis="0 0 1"/>
      <inertial pos="{l1} 0 0" mass="{m1}" diaginertia="{inertia}"/>
      <body name="link2" pos="{l1} 0 0">
        <joint name="q2" type="hinge" axis="0 0 1"/>
        <inertial pos="{l2} 0 0" mass="{m2}" diaginertia="{inertia}"/>
        <site name="tip" pos="{l2} 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="circle" joint1="q2" polycoef="{_number(q2_star)} 0 0 0 0" {soft}/>
  </equality>
  <actuator>
    <motor name="tau1" joint="q1"/>
    <motor name="tau2" joint="q2"/>
  </actuator>
</mujoco>"""


def _urdf_spec(plant: dict[str, Any]) -> Any:
    """The robot's URDF as MuJoCo reads it, meshes and collisions left out (the plant
    has none), fixed links fused into the moving body they are welded to (MuJoCo's
    ``fusestatic``: the geoms and sites added to them go along). A welded link whose
    inertia is no physical one (a negative principal moment, as TIAGo's antennas of
    1e-6 kg have, or moments against the triangle inequality), which MuJoCo refuses
    and the core has judged negligible against the moving body it is welded to, gets
    the isotropic inertia of the mean of its principal moments' sizes; a moving link
    with such an inertia is a :class:`ConfigError` of ``plant.path`` naming it."""
    try:
        root = ET.fromstring(read_urdf(plant["path"]))
    except ET.ParseError as e:
        raise FileError.at(plant["path"], f"cannot read the URDF: {e}") from e
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(
        ext,
        "compiler",
        {"fusestatic": "true", "balanceinertia": "false", "inertiafromgeom": "false"},
    )
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    base = spec.bodies[1] if len(spec.bodies) > 1 else None  # the URDF's root link
    locked = set(plant.get("locked") or {})
    for body in spec.bodies:
        full = np.asarray(body.fullinertia, dtype=float)
        if not np.isfinite(full).all():
            continue
        i = np.array(
            [[full[0], full[3], full[4]], [full[3], full[1], full[5]], [full[4], full[5], full[2]]]
        )
        moments = np.linalg.eigvalsh(i)
        # MuJoCo refuses a negative moment and moments against the triangle inequality
        if moments[0] > 0.0 and moments[0] + moments[1] >= moments[2]:
            continue
        moves = any(j.name not in locked for j in body.joints)  # locked ones are welded
        if moves or (body is base and rolling_base(plant)):
            raise ConfigError.at(
                "plant.path",
                f"link {body.name!r} moves and its inertia has principal moments "
                f"{', '.join(f'{m:.3g}' for m in moments)} kg m^2, which no rigid body has "
                "(MuJoCo refuses them)",
            )
        mean = float(np.mean(np.abs(moments)))
        body.fullinertia = [mean, mean, mean, 0.0, 0.0, 0.0]
    return spec


def _lock(spec: Any, locked: dict[str, float]) -> None:
    """The ``locked`` joints (name: rad or m) welded where the plant holds them: each
    joint removed and its body moved to the joint's value, so its link is part of its
    parent as in the plant."""
    for name, value in locked.items():
        joint = spec.joint(name)
        if joint is None:
            raise ConfigError.at(f"plant.locked.{name}", "is no joint of the URDF")
        body = joint.parent
        quat = np.asarray(body.quat, dtype=float)
        axis = np.asarray(joint.axis, dtype=float)
        axis = axis / np.linalg.norm(axis)
        shift = np.zeros(3)
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            turn = np.zeros(4)
            mujoco.mju_axisAngle2Quat(turn, axis, float(value))
            # about the joint's point p: the body's origin goes to p - R p
            pivot = np.asarray(joint.pos, dtype=float)
            turned = np.zeros(3)
            mujoco.mju_rotVecQuat(turned, pivot, turn)
            mujoco.mju_rotVecQuat(shift, pivot - turned, quat)
            new = np.zeros(4)
            mujoco.mju_mulQuat(new, quat, turn)
            body.quat = new
        else:
            mujoco.mju_rotVecQuat(shift, axis * float(value), quat)
        body.pos = np.asarray(body.pos, dtype=float) + shift
        spec.delete(joint)


FLOOR, TABLE = 1, 2
"""The contact bits (``contype``, ``conaffinity``): the wheels touch the floor only,
the tip the table only (a plane is a half-space: the table's would hold every body
beneath it)."""

WHEEL_HALF_WIDTH = 0.02
"""Half the width (m) of a wheel's ellipsoid, along its axle: it only draws the wheel
(one point of its mid-plane touches the floor)."""


def _rolling_base(
    spec: Any, data: dict[str, Any], contact: dict[str, Any]
) -> tuple[list[str], dict[str, Any]]:
    """The differential-drive base: the root link on slides along the floor's ``x``,
    ``y`` and ``z`` and a hinge ``theta`` about ``z`` (the plant's ``x, y, theta``;
    ``z`` is MuJoCo's alone: the wheels' contacts hold the base up, and with no hinge
    about the floor's ``x``, ``y`` axes nothing tips it, as in the plant's planar root,
    so the casters need no contact); each wheel an ellipsoid of the base's radius in
    the plane normal to its joint's axis, touching the floor plane at one point below
    its centre as the plant's wheel does, with friction (``condim = 3``), so that
    rolling without slipping comes from the contact. Returns the wheels' joint names
    (left, right) and the core's description of the base (``urdf_base``)."""
    info = json.loads(_core.urdf_base(data))
    names = _core.urdf_joint_names(data)
    root = spec.worldbody.first_body()
    for name, kind, along in (
        (names[0], mujoco.mjtJoint.mjJNT_SLIDE, [1.0, 0.0, 0.0]),
        (names[1], mujoco.mjtJoint.mjJNT_SLIDE, [0.0, 1.0, 0.0]),
        ("z", mujoco.mjtJoint.mjJNT_SLIDE, [0.0, 0.0, 1.0]),
        (names[2], mujoco.mjtJoint.mjJNT_HINGE, [0.0, 0.0, 1.0]),
    ):
        root.add_joint(name=name, type=kind, axis=along)
    radius = float(info["radius"])
    friction = {**contact, "condim": 3, "friction": [1.0, 0.005, 0.0001]}
    wheels = [names[k] for k in info["wheels"]]
    for wheel in wheels:
        joint = spec.joint(wheel)
        quat = np.zeros(4)
        axis = np.asarray(joint.axis, dtype=float)
        mujoco.mju_quatZ2Vec(quat, axis / np.linalg.norm(axis))
        joint.parent.add_geom(
            name=wheel,
            type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
            size=[radius, radius, WHEEL_HALF_WIDTH],
            pos=joint.pos,
            quat=quat,
            contype=FLOOR,
            conaffinity=0,
            **friction,
        )
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        contype=0,
        conaffinity=FLOOR,
        **friction,
    )
    return wheels, info


def _tip_contact(spec: Any, plant: dict[str, Any], contact: dict[str, Any]) -> None:
    """The plane as a frictionless contact (``condim = 1``) of a sphere of
    :data:`TIP_RADIUS` about the tip point with the plane geom ``surface``, laid
    :data:`TIP_RADIUS` below the surface."""
    surface = plant["surface"]
    if surface.get("kind", "plane") != "plane":
        raise ConfigError.at(
            "plant.surface.kind",
            f"{surface.get('kind')!r}: model_for makes a plane; for another surface build "
            "the MuJoCo model yourself and name its constraint to the Bridge",
        )
    tip = spec.body(plant["tip"])
    if tip is None:
        raise ConfigError.at("plant.tip", f"{plant['tip']!r} is no link of the URDF")
    normal = direction(surface.get("normal", [0.0, 0.0, 1.0]))
    offset = float(surface.get("offset", 0.0))
    frictionless = {**contact, "condim": 1}
    tip.add_geom(
        name="tip",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[TIP_RADIUS, 0, 0],
        pos=plant["point"],
        contype=TABLE,
        conaffinity=0,
        **frictionless,
    )
    # A plane geom faces along its local z axis: the rotation taking z to the normal.
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, normal)
    spec.worldbody.add_geom(
        name="surface",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        pos=(offset - TIP_RADIUS) * normal,
        quat=quat,
        contype=0,
        conaffinity=TABLE,
        **frictionless,
    )


def _urdf(
    data: dict[str, Any], timestep: float, integrator: str, solref: Any, solimp: Any
) -> mujoco.MjModel:
    """The robot as MuJoCo reads its URDF (:func:`_urdf_spec`), its locked joints
    welded (:func:`_lock`), no joint damping, friction, armature or limits (the plant
    has none), gravity the plant's, a motor on each moving joint; a tip on a plane
    (:func:`_tip_contact`); a differential-drive base on its wheels
    (:func:`_rolling_base`), the floor laid where the wheels touch it at ``qpos0``."""
    plant = data["plant"]
    spec = _urdf_spec(plant)
    spec.option.timestep = timestep
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator}")
    spec.option.gravity = plant["gravity"]
    _lock(spec, plant.get("locked") or {})
    for joint in spec.joints:
        joint.damping = np.zeros_like(np.asarray(joint.damping))
        joint.frictionloss = 0.0
        joint.armature = 0.0
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        motor = spec.add_actuator(name=joint.name, target=joint.name)
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
    contact = {"solref": solref, "solimp": solimp}
    rolling = rolling_base(plant)
    floor = _rolling_base(spec, data, contact) if rolling else None
    if plant.get("tip"):
        _tip_contact(spec, plant, contact)
    model = spec.compile()
    if floor is not None:
        # the wheels' placement reads the compiled kinematics; MuJoCo fixes a geom's
        # frame when it compiles (a geom in its body's frame follows the body), so the
        # places go into the spec and it compiles again
        _place_wheels(spec, model, *floor)
        model = spec.compile()
    return model


def _place_wheels(spec: Any, model: Any, wheels: list[str], info: dict[str, Any]) -> None:
    """The wheels where the plant's rolling rows have them, at ``qpos0`` of ``model``
    (the root link on the floor's origin): each centred on its axle at ``track / 2``
    from the axle's midpoint (the joints' origins, unless ``plant.base.track`` is
    given), and the floor at their centres' height less the radius; set in ``spec``."""
    probe = mujoco.MjData(model)
    mujoco.mj_kinematics(model, probe)
    mid, axle = np.asarray(info["mid"], dtype=float), np.asarray(info["axle"], dtype=float)
    half = 0.5 * float(info["track"])
    heights = []
    for wheel, side in zip(wheels, (1.0, -1.0), strict=True):
        anchor = probe.xanchor[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, wheel)]
        centre = np.append(mid + side * half * axle, anchor[2])
        # along the axle, which the wheel turns about: its body's frame carries it
        geom = spec.geom(wheel)
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, geom.parent.name)
        rotation = probe.xmat[body].reshape(3, 3)
        geom.pos = np.asarray(geom.pos, dtype=float) + rotation.T @ (centre - anchor)
        heights.append(anchor[2])
    spec.geom("floor").pos = [0.0, 0.0, float(np.mean(heights)) - float(info["radius"])]


def model_for(
    config: Config,
    *,
    timestep: float | None = None,
    integrator: str = "RK4",
    solref: tuple[float, float] | None = None,
    solimp: tuple[float, ...] | None = None,
) -> mujoco.MjModel:
    """A MuJoCo model of ``config``'s plant, made from the same description: the
    two-link arm on its circle (kind ``two-link-circle``: joints ``q1``, ``q2``,
    the circle a joint equality named ``circle``) or a URDF robot (kind ``urdf``:
    its joints by their URDF names, the plane a contact of the geom ``tip`` with
    the geom ``surface``). Each moving joint has a motor of gear 1 named after
    it, so ``data.ctrl`` is the plant's torque; locked joints are welded where the
    plant holds them.

    A URDF robot on a differential-drive base (``[plant.base]``) stands on the floor
    plane ``floor`` on its two wheels, each an ellipsoid of the base's radius in the
    wheel's plane (one point below its centre touches the floor: a lying cylinder
    touches it at both rims, which scrub against each other when the base turns; with
    the file's 4 cm cylinders tiago-base ends 0.45 m off the library's path in 10 s)
    with friction (``condim = 3``, coefficient 1), so the wheels roll without
    slipping by their contact, not by an equality. The root link moves on slides
    ``x``, ``y``, ``z`` and a hinge ``theta`` about the vertical: ``x, y, theta`` are
    the plant's planar root, ``z`` MuJoCo's alone (the wheels hold the base up), and
    with no hinge about a horizontal axis the base cannot tip, so the casters need no
    contact, as in the plant, whose planar root carries the weight. A tip on a plane
    (``[plant.surface]``) touches it as for a fixed base; the table touches the tip
    only, the floor the wheels only.

    ``timestep`` (s) is MuJoCo's step; default the configuration's ``dt``; it must
    divide the control period into at most :data:`MAX_SUBSTEPS` steps.
    ``integrator``: ``RK4`` (default), ``Euler``, ``implicit`` or ``implicitfast``.
    ``solref`` and ``solimp`` set the constraint's softness, in MuJoCo's own meaning:
    ``solref`` two numbers, (time constant > 0 s, damping ratio > 0) or (-stiffness,
    -damping); ``solimp`` 2 to 5 numbers (``dmin``, ``dmax`` from 0.0001 to 0.9999,
    ``width`` >= 0, ``midpoint`` from 0 to 1, ``power`` >= 1), the rest MuJoCo's
    defaults (:data:`SOLIMP_DEFAULTS`). The defaults make the constraint near hard: a
    time constant of twice the step (the stiffest MuJoCo allows), critical damping,
    and an impedance of 0.9999 (0.99 on a rolling base, :data:`ROLLING_IMPEDANCE`).
    A bad keyword raises :class:`ConfigError` naming it."""
    if not isinstance(config, Config):
        raise ConfigError.at("config", f"expected a Config, got {type(config).__name__}")
    config.validate()
    step = config.dt if timestep is None else timestep
    substeps_for(step, config.control_period, "timestep")
    step = float(step)
    if not isinstance(integrator, str) or integrator not in (
        "RK4",
        "Euler",
        "implicit",
        "implicitfast",
    ):
        raise ConfigError.at(
            "integrator", f"{integrator!r}: one of RK4, Euler, implicit, implicitfast"
        )
    ref = (2 * step, 1.0) if solref is None else _solref(solref)
    plant = config.plant
    if solimp is None:
        rolling = rolling_base(plant)
        d = ROLLING_IMPEDANCE if rolling else HARD_IMPEDANCE
        solimp = (d, d, 0.001, 0.5, 2.0)
    imp = _solimp(solimp)
    try:
        if isinstance(plant, TwoLinkCircle):
            option = f'timestep="{_number(step)}" integrator="{integrator}"'
            soft = f'solref="{" ".join(map(_number, ref))}" solimp="{" ".join(map(_number, imp))}"'
            return mujoco.MjModel.from_xml_string(_two_link(plant, option, soft))
        if getattr(plant, "kind", None) == "urdf":
            data = config._for_core()
            _core.validate(data)  # the core names a key it refuses
            return _urdf(data, step, integrator, list(ref), list(imp))
    except ValueError as e:
        if isinstance(e, ConfigError):
            raise
        # MuJoCo's compiler refused what the plant's description gave it
        raise ConfigError.at("plant", f"MuJoCo cannot compile the model: {e}") from e
    kind = getattr(plant, "kind", "python")
    raise ConfigError.at(
        "plant.kind", f"{kind!r}: model_for makes models of two-link-circle and urdf plants"
    )
