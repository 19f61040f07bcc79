"""MuJoCo models made from a plant's own description: the two-link arm on its
circle as MJCF written from its parameters, a URDF robot as MuJoCo reads the same
file, with its tip held on the plane by a contact. Used by
:func:`motionforce.mujoco.model_for`."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from typing import Any

import mujoco
import numpy as np

from . import _core
from ._files import read_urdf
from .config import Config, TwoLinkCircle
from .errors import ConfigError, FileError

TIP_RADIUS = 0.01
"""Radius (m) of the sphere around a URDF robot's tip point that touches the plane;
the plane lies this far below the surface, so the sphere's centre, the tip
point, is on the surface when the contact closes."""

POINT_INERTIA = 1e-9
"""Rotational inertia (kg m^2) of the two-link arm's point masses: MuJoCo wants a
positive one; this adds 1e-9 to D, which is 6 kg m^2 and more."""


def _number(x: float) -> str:
    return repr(float(x))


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


def _urdf(
    plant: dict[str, Any], timestep: float, integrator: str, solref: Any, solimp: Any
) -> mujoco.MjModel:
    """The robot as MuJoCo reads its URDF (meshes left out: the plant has no
    collisions but the tip's; fixed links kept as bodies, so the tip's frame is
    there), no joint damping, friction or armature (the plant has none), gravity
    the plant's, a motor on each moving joint, and the plane as a frictionless
    contact with a sphere of :data:`TIP_RADIUS` about the tip point."""
    surface = plant["surface"]
    if surface.get("kind", "plane") != "plane":
        raise ConfigError.at(
            "plant.surface.kind",
            f"{surface.get('kind')!r}: model_for makes a plane; for another surface build "
            "the MuJoCo model yourself and name its constraint to the Bridge",
        )
    if plant.get("locked"):
        raise ConfigError.at(
            "plant.locked", "model_for keeps every joint of the URDF moving; lock none"
        )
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
        {"fusestatic": "false", "balanceinertia": "false", "inertiafromgeom": "false"},
    )
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    spec.option.timestep = timestep
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator}")
    spec.option.gravity = plant["gravity"]
    tip = spec.body(plant["tip"])
    if tip is None:
        raise ConfigError.at("plant.tip", f"{plant['tip']!r} is no link of the URDF")
    for joint in spec.joints:
        joint.damping = np.zeros_like(np.asarray(joint.damping))
        joint.frictionloss = 0.0
        joint.armature = 0.0
        motor = spec.add_actuator(name=joint.name, target=joint.name)
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
    unit = _core.direction(list(surface.get("normal", [0.0, 0.0, 1.0])))
    if unit is None:
        raise ConfigError.at("plant.surface.normal", "must not be zero")
    normal = np.asarray(unit)
    offset = float(surface.get("offset", 0.0))
    contact = {"condim": 1, "solref": solref, "solimp": solimp}
    tip.add_geom(
        name="tip",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[TIP_RADIUS, 0, 0],
        pos=plant["point"],
        **contact,
    )
    plane = spec.worldbody.add_geom(
        name="surface",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        pos=(offset - TIP_RADIUS) * normal,
        **contact,
    )
    plane.alt.zaxis = normal
    return spec.compile()


def model_for(
    config: Config,
    *,
    timestep: float | None = None,
    integrator: str = "RK4",
    solref: tuple[float, float] | None = None,
    solimp: tuple[float, ...] = (0.9999, 0.9999, 0.001, 0.5, 2.0),
) -> mujoco.MjModel:
    """A MuJoCo model of ``config``'s plant, made from the same description: the
    two-link arm on its circle (kind ``two-link-circle``: joints ``q1``, ``q2``,
    the circle a joint equality named ``circle``) or a URDF robot (kind ``urdf``:
    its joints by their URDF names, the plane a contact of the geom ``tip`` with
    the geom ``surface``). Each moving joint has a motor of gear 1 named after
    it, so ``data.ctrl`` is the plant's torque.

    ``timestep`` (s) is MuJoCo's step; default the configuration's ``dt``; it must
    divide the control period. ``integrator``: ``RK4`` (default), ``Euler``,
    ``implicit`` or ``implicitfast``. ``solref`` and ``solimp`` set the
    constraint's softness (MuJoCo's own meaning); the defaults make it near
    hard: a time constant of twice the step (the stiffest MuJoCo allows), critical
    damping, and an impedance of 0.9999."""
    if not isinstance(config, Config):
        raise ConfigError.at("config", f"expected a Config, got {type(config).__name__}")
    step = config.dt if timestep is None else timestep
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise ConfigError.at("timestep", f"{step!r}: a positive number of seconds")
    if integrator not in ("RK4", "Euler", "implicit", "implicitfast"):
        raise ConfigError.at(
            "integrator", f"{integrator!r}: one of RK4, Euler, implicit, implicitfast"
        )
    ref = (2 * step, 1.0) if solref is None else tuple(solref)
    plant = config.plant
    if isinstance(plant, TwoLinkCircle):
        option = f'timestep="{_number(step)}" integrator="{integrator}"'
        soft = f'solref="{" ".join(map(_number, ref))}" solimp="{" ".join(map(_number, solimp))}"'
        return mujoco.MjModel.from_xml_string(_two_link(plant, option, soft))
    if getattr(plant, "kind", None) == "urdf":
        core = json.loads(config.validate().to_json())["plant"]
        return _urdf(core, step, integrator, list(ref), list(solimp))
    kind = getattr(plant, "kind", "python")
    raise ConfigError.at(
        "plant.kind", f"{kind!r}: model_for makes models of two-link-circle and urdf plants"
    )
