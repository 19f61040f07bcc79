"""The URDF plant's speed: the Panda (fingers locked) holding its hand on a plane
under the adaptive law (15)-(16), one RK4 step per 0.1 ms control period, against
the same plant stepped in Python with Pinocchio and against MuJoCo's mj_step with
its RK4 integrator on the same robot; then the cost per step against the number of
joints, of robots of example-robot-data (arms, quadrupeds, humanoids, their root
link fixed) and of generated serial chains of as many joints.

    python benches/bench_robots.py [--steps 4000] [--repeat 5] [--sweep-steps 1000]
    python benches/bench_robots.py --sweep-only [--law computed-torque]   # the joints only
    python benches/bench_robots.py --tiago-wipe [--steps 4000]   # a mobile manipulator

- motionforce: ``motionforce.simulate`` of the closed loop (controller and plant),
  ``q`` and ``tau`` recorded at every step.
- Python + Pinocchio: what a researcher writes today, the plant only: per RK4
  stage the dependent joint by Newton on the plane from the last solution, ``L``,
  ``D`` (crba), ``C q' + G`` (rnea), the tip's ``J' q'``, and the constrained
  solve for ``(nu', lambda)``; the torques are motionforce's, replayed, and the
  trajectories are checked to agree (the controller, which this loop leaves out,
  would only add to its time).
- MuJoCo (``pip install mujoco``, in the ``bench`` extra): the same URDF without
  its meshes (no contacts), the joint torques applied as generalized forces,
  ``mj_step`` with ``integrator = RK4`` and the same step; no constraint is held
  (MuJoCo's equality constraints act through its solver's soft impedance, not as
  the exact ``h(q) = 0`` here), so it does less per step than the others.

- ``--tiago-wipe``: one RK4 step of the scenario tiago-wipe (``Simulator.step`` with
  one step per control period: the controller and the plant) against ``mj_step``
  with RK4 on ``motionforce.mujoco.model_for``'s model of it, which holds the wheels
  on the floor and the tool on the table by contacts.

- The sweep: each robot of :data:`ROBOT_SWEEP` holds its tip (a hand, a foot or a
  tool) on the horizontal plane through its start under the same law, from
  :func:`posture`, with ``K = k I`` of :func:`stable_gain`; each run is checked
  once, untimed, to keep the tip on the plane to rounding with finite torques
  and no ``StiffnessWarning``. A robot that does not load or whose check fails is
  listed with the reason, not timed. Each joint count's robots and chain are
  timed interleaved; the table printed last is Markdown.

Median of ``--repeat`` interleaved rounds; per step in microseconds.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import re
import statistics
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

import motionforce as mf
from motionforce import _core, robots
from motionforce.errors import MotionForceError

DT = 1e-4
PANDA_START = [0.1, -0.6, 0.05, -2.2, 0.05, 1.7, 0.8]
LOCKED = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}
TIP = "panda_hand_tcp"


def on_a_plane(
    urdf: str,
    tip: str,
    q0: list[float],
    locked: dict[str, float],
    steps: int,
    gain: float = 10.0,
    law: str = "adaptive",
):
    """The closed loop of (15)-(16) (or ``law``) holding ``tip`` on the plane z =
    its start, ``K = gain I`` (1/s)."""
    model = _core.RigidBodyModel(urdf, tip, locked=locked or None)
    z = float(model.tip_position(q0)[2])
    plant = mf.UrdfRobot(  # type: ignore[attr-defined]
        path=urdf,
        tip=tip,
        locked=locked,
        surface={"kind": "plane", "normal": [0.0, 0.0, 1.0], "offset": z},
        q0=q0,
        qdot0=[0.0] * len(q0),
    )
    tracked, dependent = _core.urdf_joints(mf.Config(plant=plant).to_json())
    r = len(tracked)
    ctrl = mf.Controller(
        law=law,
        K=(gain * np.eye(len(q0))).tolist(),
        rho=[5.0] * r,
        K_lambda=[0.1],
        K_I=[1.0],
        delta=mf.Schedule(floor=0.05),
        sigma=mf.Schedule(floor=0.05),
    )
    ref = mf.Reference(
        kind="sinusoid",
        amplitude=[0.05] * r,
        omega=[2.0] * r,
        phase=[np.pi / 2] * r,
        offset=[q0[k] - 0.05 for k in tracked],
        lambda_d=[5.0],
    )
    cfg = mf.Config(
        plant=plant,
        controller=ctrl,
        reference=ref,
        duration=steps * DT,
        dt=DT,
        mode="sampled",
        control_period=DT,
        integrator="rk4",
        record_every=1,
        signals=["q", "qdot", "tau"],
    )
    return cfg, tracked, dependent, z


class PinocchioPlant:
    """The UrdfPlant's reduced dynamics written in Python with Pinocchio."""

    def __init__(self, urdf, tip, locked, tracked, dependent, z, q0):
        import pinocchio as pin

        self.pin = pin
        full = pin.buildModelFromUrdf(urdf)
        if locked:
            q_ref = pin.neutral(full)
            for name, value in locked.items():
                q_ref[full.joints[full.getJointId(name)].idx_q] = value
            full = pin.buildReducedModel(full, [full.getJointId(n) for n in locked], q_ref)
        self.model, self.data = full, full.createData()
        self.frame = full.getFrameId(tip)
        self.tracked, self.dependent, self.z = tracked, dependent, z
        self.q = np.asarray(q0, dtype=float).copy()

    def complete(self, q1):
        """All joints for the tracked ones: Newton on z(q) = z0 from the last."""
        pin, m, d = self.pin, self.model, self.data
        q = self.q
        q[self.tracked] = q1
        for _ in range(50):
            pin.framesForwardKinematics(m, d, q)
            h = d.oMf[self.frame].translation[2] - self.z
            if abs(h) < 1e-14:
                break
            jac = pin.computeFrameJacobian(m, d, q, self.frame, pin.LOCAL_WORLD_ALIGNED)[2]
            q[self.dependent] -= h / jac[self.dependent]
        return q.copy()

    def rates(self, q1, nu, tau):
        pin, m, d = self.pin, self.model, self.data
        q = self.complete(q1)
        jac = pin.computeFrameJacobian(m, d, q, self.frame, pin.LOCAL_WORLD_ALIGNED)[2]
        n, k = len(q), self.dependent[0]
        w = np.zeros((n, len(self.tracked)))
        w[self.tracked, np.arange(len(self.tracked))] = 1.0
        w[k] = -jac[self.tracked] / jac[k]
        qdot = w @ nu
        pin.forwardKinematics(m, d, q, qdot, np.zeros(n))
        jdot_qdot = pin.getFrameClassicalAcceleration(m, d, self.frame, pin.LOCAL_WORLD_ALIGNED)
        wdot_nu = np.zeros(n)
        wdot_nu[k] = -jdot_qdot.linear[2] / jac[k]
        inertia = pin.crba(m, d, q)
        inertia = np.triu(inertia) + np.triu(inertia, 1).T
        bias = pin.rnea(m, d, q, qdot, np.zeros(n))
        a = np.hstack([inertia @ w, -jac[:, None]])
        x = np.linalg.solve(a, tau - inertia @ wdot_nu - bias)
        return nu, x[: len(nu)]

    def step(self, q1, nu, tau):
        k1 = self.rates(q1, nu, tau)
        k2 = self.rates(q1 + DT / 2 * k1[0], nu + DT / 2 * k1[1], tau)
        k3 = self.rates(q1 + DT / 2 * k2[0], nu + DT / 2 * k2[1], tau)
        k4 = self.rates(q1 + DT * k3[0], nu + DT * k3[1], tau)
        q1 = q1 + DT / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        nu = nu + DT / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        return q1, nu


def without_meshes(urdf: str) -> str:
    """The URDF's text with its visual and collision elements removed (MuJoCo's
    importer would load their meshes)."""
    text = Path(urdf).read_text()
    return re.sub(r"<(visual|collision)\b.*?</\1>", "", text, flags=re.S)


def mujoco_stepper(urdf: str, q0: list[float], locked: dict[str, float]):
    """mj_step with RK4 on the robot, its locked joints held by a zero range, or
    None where mujoco is not installed."""
    try:
        import mujoco
    except ImportError:
        return None
    text = without_meshes(urdf)
    for name in locked:
        # a locked joint becomes a fixed one, as the URDF plant welds it
        text = re.sub(rf'(<joint\s+name="{name}"\s+type=")prismatic(")', r"\1fixed\2", text)
    model = mujoco.MjModel.from_xml_string(text)
    model.opt.timestep = DT
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    data = mujoco.MjData(model)
    data.qpos[:] = q0
    tau = np.zeros(model.nv)

    def run(steps: int, torques: np.ndarray) -> None:
        data.qpos[:] = q0
        data.qvel[:] = 0.0
        for i in range(steps):
            tau[:] = torques[i]
            data.qfrc_applied[:] = tau
            mujoco.mj_step(model, data)

    return run, model.nv


def chain_urdf(joints: int) -> str:
    """A serial arm of ``joints`` revolute joints, axes alternating z and y, links
    0.3 m / joints long of 1 kg each (rotational inertia of a rod)."""
    length = 1.2 / joints
    parts = ['<robot name="chain"><link name="base"/>']
    for k in range(joints):
        axis = "0 0 1" if k % 2 == 0 else "0 1 0"
        offset = "0 0 0.1" if k == 0 else f"{length} 0 0"
        i = 1.0 * length**2 / 12
        parts.append(
            f'<link name="l{k}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="1"/>'
            f'<inertia ixx="1e-3" iyy="{i + 1e-3}" izz="{i + 1e-3}" ixy="0" ixz="0" iyz="0"/>'
            f"</inertial></link>"
        )
        parent = "base" if k == 0 else f"l{k - 1}"
        parts.append(
            f'<joint name="j{k}" type="revolute"><parent link="{parent}"/><child link="l{k}"/>'
            f'<origin xyz="{offset}"/><axis xyz="{axis}"/>'
            f'<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>'
        )
    parts.append(
        f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="l{joints - 1}"/>'
        f'<child link="tip"/><origin xyz="{length} 0 0"/></joint></robot>'
    )
    return "".join(parts)


@dataclasses.dataclass(frozen=True)
class SweepRobot:
    """A robot of example-robot-data in the sweep, its root link fixed (a URDF
    has no floating joint: the parser welds the root to the world)."""

    name: str
    file: str
    """The file, as :func:`motionforce.robots.path` takes it."""
    tip: str
    """The tip frame held on the plane: a hand, a foot or a tool."""
    locked: dict[str, float] = dataclasses.field(default_factory=dict)
    locked_prefix: str = ""
    """Joints whose names start with this are locked at 0 too (a gripper's)."""
    q0: tuple[float, ...] = ()
    """The start; default :func:`posture`."""
    note: str = ""


TALOS_GRIPPERS = "gripper_"
ROBOT_SWEEP = (
    SweepRobot("ur5", "ur5", "tool0"),
    SweepRobot("kinova", "kinova", "j2s6s200_end_effector"),
    SweepRobot("panda", "panda", TIP, LOCKED, q0=tuple(PANDA_START), note="fingers locked"),
    SweepRobot("xarm7", "xarm_description/urdf/xarm7.urdf", "link_eef"),
    SweepRobot("solo12", "solo_description/robots/solo12.urdf", "FL_FOOT"),
    SweepRobot("anymal", "anymal_b_simple_description/robots/anymal.urdf", "LF_FOOT"),
    SweepRobot("hyq", "hyq_description/robots/hyq_no_sensors.urdf", "lf_foot"),
    SweepRobot("tiago (no hand)", "tiago_description/robots/tiago_no_hand.urdf", "arm_tool_link"),
    SweepRobot(
        "anymal-kinova",
        "anymal_b_simple_description/robots/anymal-kinova.urdf",
        "j2s6s200_end_effector",
    ),
    SweepRobot("b1-z1", "b1_description/urdf/b1-z1.urdf", "gripperMover"),
    SweepRobot("alex", "alex_description/urdf/alex_nub_hands.urdf", "rightNub"),
    SweepRobot("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", "right_rubber_hand"),
    SweepRobot(
        "simple humanoid", "simple_humanoid_description/urdf/simple_humanoid.urdf", "r_wrist"
    ),
    SweepRobot(
        "talos",
        "talos_data/robots/talos_full_v2.urdf",
        "gripper_right_base_link",
        locked_prefix=TALOS_GRIPPERS,
        note="its 14 gripper joints locked (12 of them mimic joints)",
    ),
    SweepRobot("romeo (small)", "romeo_description/urdf/romeo_small.urdf", "r_gripper"),
    SweepRobot(
        "talos (reduced)", "talos_data/robots/talos_reduced.urdf", "gripper_right_base_link"
    ),
    SweepRobot(
        "icub",
        "icub_description/robots/icub.urdf",
        "r_gripper",
        note="its head, of zero rotational inertia, leaves lambda_min(D) near 3e-8 kg m^2, "
        "which 0.1 ms steps cannot hold",
    ),
    SweepRobot("human", "human_description/robots/human.urdf", "right_hand"),
    SweepRobot("centauro", "centauro_description/urdf/centauro.urdf", "arm1_8"),
)
"""The robots of the sweep: arms, quadrupeds, a quadruped with an arm and
humanoids, from 6 to 39 moving joints. A ``note`` on a robot that does not load
says why."""

CHAIN_JOINTS = (6, 10, 15, 20, 25, 30)


def joint_limits(urdf: str) -> dict[str, tuple[float, float]]:
    """The ``<limit lower upper>`` of each revolute or prismatic joint."""
    out = {}
    for joint in ElementTree.parse(urdf).getroot().iter("joint"):
        limit = joint.find("limit")
        if joint.get("type") in ("revolute", "prismatic") and limit is not None:
            out[joint.get("name", "")] = (
                float(limit.get("lower", "0")),
                float(limit.get("upper", "0")),
            )
    return out


def posture(urdf: str, joints: list[str]) -> list[float]:
    """A bent posture, away from the straight singular ones: 0.3, -0.4, 0.5 rad
    in turn, each brought into the middle half of its joint's range."""
    limits = joint_limits(urdf)
    q0 = []
    for k, name in enumerate(joints):
        value = (0.3, -0.4, 0.5)[k % 3]
        lower, upper = limits.get(name, (0.0, 0.0))
        if upper > lower:
            quarter = (upper - lower) / 4
            value = min(max(value, lower + quarter), upper - quarter)
        q0.append(value)
    return q0


def stable_gain(model: _core.RigidBodyModel, q0: list[float]) -> float:
    """``k`` of ``K = k I``: 10 1/s, or less so that ``k T / lambda_min(D(q0))``
    is at most 0.5. The held torque's linear part damps ``nu`` at the rate ``k /
    lambda_min(D_W)`` per control period ``T``, stable below 2 (docs/theory.md),
    and ``lambda_min(D_W) >= lambda_min(D)`` since ``W^T W >= I``; the light feet
    and wrists of the smaller robots (``lambda_min`` some 1e-4 kg m^2) diverge at
    10."""
    smallest = float(np.linalg.eigvalsh(model.inertia(q0)).min())
    return min(10.0, 0.5 * smallest / DT)


class NotRun(Exception):
    """A run of the sweep that left the plane or warned of its step."""


@dataclasses.dataclass
class SweepCase:
    """One robot or chain of the sweep, ready to time."""

    joints: int
    name: str
    tip: str
    cfg: mf.Config
    detail: str


def prepare(urdf: str, name: str, tip: str, locked: dict[str, float], q0, steps: int, law: str):
    """The closed loop on a plane, checked once (untimed): the tip on the plane to
    rounding, every torque finite, no StiffnessWarning. Raises MotionForceError
    where the robot does not load or its run fails, NotRun where the check does."""
    model = _core.RigidBodyModel(urdf, tip, locked=locked or None)
    q0 = list(q0) or posture(urdf, model.joint_names)
    gain = stable_gain(model, q0)
    cfg, _, dependent, _ = on_a_plane(urdf, tip, q0, locked, steps, gain, law)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", mf.StiffnessWarning)
        check = mf.simulate(cfg.replace(signals=["tau", "residual"]))
    residual = float(np.max(check.residual))
    if caught or not residual < 1e-12 or not np.all(np.isfinite(check.tau)):
        why = caught[0].message if caught else f"constraint residual {residual:.1e}"
        raise NotRun(f"{name}: {why}")
    detail = (
        f"{name}: {model.nq} joints, tip {tip}, dependent {model.joint_names[dependent[0]]}, "
        f"K = {gain:.3g} I, max residual {residual:.1e}"
    )
    return SweepCase(model.nq, name, tip, cfg, detail)


def sweep(steps: int, repeat: int, law: str = "adaptive") -> None:
    """Cost per step against the number of joints: the robots of
    :data:`ROBOT_SWEEP` and generated serial chains of as many joints (and of
    :data:`CHAIN_JOINTS`), each count's robots and chain interleaved. Prints a
    table to paste as it is. ``law``: the controller's law (``computed-torque``
    shows what the plant costs with a controller that adds little)."""
    cases: list[SweepCase] = []
    print(f"\nThe robots of the sweep ({steps} steps, the {law} law):")
    for robot in ROBOT_SWEEP:
        urdf = robot.file
        try:
            urdf = str(robots.path(robot.file))
            locked = dict(robot.locked)
            if robot.locked_prefix:
                every = _core.RigidBodyModel(urdf, robot.tip).joint_names
                locked |= {j: 0.0 for j in every if j.startswith(robot.locked_prefix)}
            case = prepare(urdf, robot.name, robot.tip, locked, robot.q0, steps, law)
        except (MotionForceError, NotRun) as e:
            note = f" ({robot.note})" if robot.note else ""
            print(f"  {robot.name}: not run{note}: {str(e).replace(urdf, robot.file)}")
            continue
        note = f"; {robot.note}" if robot.note else ""
        print(f"  {case.detail}{note}")
        cases.append(case)
    counts = sorted({c.joints for c in cases} | set(CHAIN_JOINTS))
    chains: dict[int, SweepCase] = {}
    with tempfile.TemporaryDirectory() as folder:
        for joints in counts:
            path = Path(folder) / f"chain{joints}.urdf"
            path.write_text(chain_urdf(joints))
            q0 = [0.3 if k % 2 else 0.2 for k in range(joints)]
            chains[joints] = prepare(str(path), f"chain {joints}", "tip", {}, q0, steps, law)
        per_step: dict[str, float] = {}
        for joints in counts:
            group = [c for c in cases if c.joints == joints] + [chains[joints]]
            runs: dict[str, Callable[[], object]] = {
                c.name: functools.partial(mf.simulate, c.cfg) for c in group
            }
            for name, seconds in interleaved(runs, repeat).items():
                per_step[name] = 1e6 * seconds / steps
    print("\n| joints | robot (tip) | us per step | serial chain, us per step |")
    print("|---|---|---|---|")
    for joints in counts:
        chain = f"{per_step[chains[joints].name]:.1f}"
        group = [c for c in cases if c.joints == joints]
        for c in group:
            print(f"| {joints} | {c.name} (`{c.tip}`) | {per_step[c.name]:.1f} | {chain} |")
        if not group:
            print(f"| {joints} | | | {chain} |")


def interleaved(runs: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """The median seconds of each run over ``repeat`` rounds, each round running
    each once (a change in the shared machine's load falls on all alike)."""
    for run in runs.values():
        run()
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(t) for name, t in times.items()}


def tiago_wipe(steps: int, repeat: int) -> None:
    """One RK4 step of tiago-wipe (base, torso, 7-joint arm; the table's constraint
    and the three rolling ones) in the library, through the stepping API with one
    step per control period (``control_period = dt``, the controller and one RK4
    step of the plant, the scenario's recording), against ``mj_step`` with RK4 at the
    same step on the model :func:`motionforce.mujoco.model_for` makes of it (the
    wheels on the floor and the tool on the table by contact), the library's torques
    replayed as its controls. Building either is left out of the time."""
    import mujoco

    from motionforce import mujoco as mfm
    from motionforce.config import initial_state

    cfg = mf.scenario("tiago-wipe")
    cfg = cfg.replace(mode="sampled", control_period=cfg.dt, duration=steps * cfg.dt)
    sim = mf.Simulator(cfg)
    torques = mf.simulate(cfg.replace(record_every=1, signals=["q", "tau"])).tau[:steps]
    model = mfm.model_for(cfg)  # RK4 at the configuration's dt
    bridge = mfm.Bridge(model, cfg)
    data = mujoco.MjData(model)
    controls = []
    for tau in torques:
        bridge.apply(data, tau)
        controls.append(data.ctrl.copy())
    q0, _ = initial_state(cfg.plant)
    start = data.qpos.copy()
    start[bridge._qadr] = q0

    def library_run() -> None:
        sim.reset()
        sim.step(steps)

    def mujoco_run() -> None:
        mujoco.mj_resetData(model, data)
        data.qpos[:] = start
        for ctrl in controls:
            data.ctrl[:] = ctrl
            mujoco.mj_step(model, data)

    seconds = interleaved({"motionforce": library_run, "mujoco": mujoco_run}, repeat)
    per = {name: 1e6 * t / steps for name, t in seconds.items()}
    print(
        f"\ntiago-wipe, one RK4 step of {cfg.dt:g} s ({model.nv} MuJoCo degrees of freedom, "
        f"{model.nbody} bodies), us per step over {steps} steps:"
    )
    for name, us in per.items():
        print(f"  {name:12s} {us:9.2f}   x{us / per['motionforce']:.2f} of motionforce")
    print(f"  mujoco / motionforce = {per['mujoco'] / per['motionforce']:.2f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--python-steps", type=int, default=400)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sweep-steps", type=int, default=1000)
    parser.add_argument(
        "--sweep-only", action="store_true", help="only the cost against the number of joints"
    )
    parser.add_argument(
        "--law",
        default="adaptive",
        choices=["adaptive", "computed-torque"],
        help="the law of the sweep (default adaptive, (15)-(16))",
    )
    parser.add_argument(
        "--tiago-wipe",
        action="store_true",
        help="only tiago-wipe's RK4 step against MuJoCo's mj_step on model_for's model",
    )
    args = parser.parse_args(argv)
    if args.tiago_wipe:
        tiago_wipe(args.steps, args.repeat)
        return 0
    if args.sweep_only:
        sweep(args.sweep_steps, args.repeat, args.law)
        return 0
    urdf = str(robots.path("panda"))
    cfg, tracked, dependent, z = on_a_plane(urdf, TIP, PANDA_START, LOCKED, args.steps)
    result = mf.simulate(cfg)
    # the Python plant, fed motionforce's torques, follows its trajectory
    py = PinocchioPlant(urdf, TIP, LOCKED, tracked, dependent, z, PANDA_START)
    q1, nu = np.asarray(PANDA_START)[tracked], np.zeros(len(tracked))
    worst = 0.0
    for i in range(args.python_steps):
        q1, nu = py.step(q1, nu, result.tau[i])
        worst = max(worst, float(np.max(np.abs(q1 - result.q[i + 1, tracked]))))
    n = args.python_steps
    print(f"Python + Pinocchio vs motionforce over {n} steps: max |q1 diff| {worst:.2e}")
    if not worst < 1e-9:
        print("the Python plant does not follow motionforce's trajectory", file=sys.stderr)
        return 1

    def python_run() -> None:
        q, v = np.asarray(PANDA_START)[tracked], np.zeros(len(tracked))
        py.q = np.asarray(PANDA_START, dtype=float).copy()
        for i in range(args.python_steps):
            q, v = py.step(q, v, result.tau[i])

    runs: dict[str, Callable[[], object]] = {
        "motionforce": lambda: mf.simulate(cfg),
        "python": python_run,
    }
    steps = {"motionforce": args.steps, "python": args.python_steps}
    mj = mujoco_stepper(urdf, PANDA_START, LOCKED)
    if mj is not None:
        stepper, _ = mj
        runs["mujoco"] = lambda: stepper(args.steps, result.tau)
        steps["mujoco"] = args.steps
    seconds = interleaved(runs, args.repeat)
    per = {name: 1e6 * seconds[name] / steps[name] for name in runs}
    print("\nPanda on a plane, (15)-(16), one RK4 step per 0.1 ms period (us per step):")
    for name, us in per.items():
        print(f"  {name:12s} {us:9.2f}   x{us / per['motionforce']:.2f} of motionforce")

    sweep(args.sweep_steps, args.repeat, args.law)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
