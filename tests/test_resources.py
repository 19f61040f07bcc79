"""Resources a valid run can exhaust: memory for its record, the stepped
duration, and the controller's finite output. Each failure is an error the
caller can handle, with what was done kept; none ends the process."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import motionforce as mf

# The reproduction: a 1000 s record of every signal at every step (about
# 2 GB) under a 1.5 GB address space. The record starts with room for 2^20 rows
# and doubles; a doubling that cannot be had must raise, not abort.
UNDER_A_MEMORY_LIMIT = textwrap.dedent(
    """
    import resource
    limit = 1_500_000 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    import motionforce as mf
    cfg = mf.scenario("paper-holonomic").replace(duration=1000.0, record_every=1)
    try:
        mf.simulate(cfg)
    except MemoryError as err:
        assert isinstance(err, mf.AllocationError), type(err)
        assert isinstance(err, mf.MotionForceError)
        print("bytes", err.bytes)
        print("rows", len(err.partial), float(err.partial.t[-1]))
        print("message", err)
    # nothing else is lost: the process runs on
    r = mf.simulate(cfg.replace(duration=1.0))
    print("after", len(r))
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS is Linux's")
def test_a_record_too_large_for_memory_raises_memory_error_with_its_rows():
    out = subprocess.run(
        [sys.executable, "-c", UNDER_A_MEMORY_LIMIT],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    lines = dict(line.split(" ", 1) for line in out.stdout.strip().splitlines())
    # it asked for more than the limit leaves, and said how much
    assert int(lines["bytes"]) > 100 << 20
    assert lines["message"].startswith(f"cannot allocate {lines['bytes']} bytes")
    # the rows recorded before the failed growth came back, at k * dt
    rows, last = lines["rows"].split()
    assert int(rows) >= 1 << 20
    assert float(last) == pytest.approx((int(rows) - 1) * 1e-4, abs=1e-9)
    assert int(lines["after"]) == 10001


def test_a_failed_update_leaves_the_controllers_states_as_they_were():
    ctrl = mf.StandaloneController(mf.scenario("paper-holonomic"))
    q, qd, lam = np.array([1.0, np.pi / 2]), np.zeros(2), np.array([8.0])
    ctrl.update(0.0, q, qd, lam)
    before = (ctrl.c_hat.copy(), ctrl.e_int.copy())
    with pytest.raises(mf.DivergenceError, match=r"tau\[0\] = NaN"):
        ctrl.update(1e-3, q, np.array([1e155, 0.0]), lam)
    with pytest.raises(mf.DivergenceError, match=r"the next e_int\[0\] = inf"):
        ctrl.update(1e-3, q, qd, np.array([1e300]), period=1e300)
    np.testing.assert_array_equal(ctrl.c_hat, before[0])
    np.testing.assert_array_equal(ctrl.e_int, before[1])
    # and it goes on as if the failed calls had not been made
    again = mf.StandaloneController(mf.scenario("paper-holonomic"))
    again.update(0.0, q, qd, lam)
    np.testing.assert_array_equal(ctrl.update(1e-3, q, qd, lam), again.update(1e-3, q, qd, lam))


def test_a_simulator_stops_at_its_duration_and_keeps_its_record():
    cfg = mf.scenario("paper-holonomic").replace(duration=0.05)
    sim = mf.Simulator(cfg)
    sim.step(50)
    with pytest.raises(mf.InputError, match="the configured duration has been stepped"):
        sim.step()
    assert sim.steps_taken == 50
    r = sim.result()
    assert float(r.t[-1]) == pytest.approx(0.05)
    # bit for bit what a run of the same configuration gives
    np.testing.assert_array_equal(r.q, mf.simulate(cfg.replace(mode="sampled")).q)
    sim.reset()
    sim.step(50)
    assert sim.steps_taken == 50


def test_a_zero_delta_is_the_sliding_mode_law_not_nan():
    # An exponential delta with no floor underflows to exactly 0 after about
    # 745 / rate seconds: a valid configuration that must run.
    cfg = mf.scenario("paper-holonomic").replace(duration=2.0)
    cfg.controller.delta = mf.Schedule(kind="exponential", rate=1000.0)
    r = mf.simulate(cfg)
    assert r.delta[-1] == 0.0
    assert np.all(np.isfinite(r.tau)) and np.all(np.isfinite(r.q))
    # s = 0 exactly at the start (at rest on a constant reference) with a
    # subnormal delta: the robust term is 0 there, not 0 * inf.
    for law in ("adaptive", "robust"):
        still = mf.scenario("paper-holonomic-robust").replace(duration=0.5)
        still.controller.law = law
        still.controller.delta = mf.Schedule(kind="constant", scale=5e-324)
        still.reference.kind = "constant"
        still.reference.offset = [1.0]
        r = mf.simulate(still)
        assert np.all(np.isfinite(r.tau)), law
        assert r.s[0, 0] == 0.0


def test_a_keyboard_interrupt_in_a_callback_propagates_as_itself():
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "examples"))
    try:
        import python_plants
    finally:
        sys.path.pop(0)
    import dataclasses

    calls = {"n": 0}
    good = python_plants.arm_plant()

    def interrupted_G(q):
        calls["n"] += 1
        if calls["n"] > 50:
            raise KeyboardInterrupt
        return good.G(q)

    plant = dataclasses.replace(good, G=interrupted_G)
    base = mf.scenario("paper-holonomic").replace(duration=0.1)
    with pytest.raises(KeyboardInterrupt):
        mf.simulate_many([base, base.replace(plant=plant)], errors="return")
