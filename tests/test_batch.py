"""Batch runs on all cores, determinism, threads, and Ctrl-C."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading

import numpy as np
import pytest

import motionforce as mf
from motionforce.result import SIGNALS


def configs(n=6):
    base = mf.scenario("paper-holonomic").replace(duration=2.0, record_every=20)
    out = []
    for i in range(n):
        cfg = base.with_value("controller.K_I", [0.5 + 0.25 * i])
        cfg.disturbance = mf.Disturbance(kind="random", amplitude=[0.5, 0.5], seed=i)
        out.append(cfg)
    out.append(mf.scenario("paper-nonholonomic").replace(duration=2.0, mode="sampled"))
    return out


def same(a, b):
    # delta_bar is NaN where no true bounds are known: NaN in both is the same.
    return all(
        getattr(a, k).shape == getattr(b, k).shape
        and np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True)
        for k in SIGNALS
    )


@pytest.mark.parametrize("threads", [1, 2, 3, None])
def test_simulate_many_equals_simulate_whatever_the_threads(threads):
    cfgs = configs()
    alone = [mf.simulate(c) for c in cfgs]
    many = mf.simulate_many(cfgs, threads=threads)
    assert len(many) == len(cfgs)
    for a, b in zip(alone, many, strict=True):
        assert same(a, b)
    assert not same(alone[0], alone[1])  # the runs do differ from each other


def test_same_config_same_bytes_every_time(tmp_path):
    cfg = configs(1)[0]
    first = mf.simulate(cfg)
    again = mf.simulate(cfg)
    p1, p2 = first.save(tmp_path / "a.npz"), again.save(tmp_path / "b.npz")
    with np.load(p1) as x, np.load(p2) as y:
        for k in SIGNALS:
            assert x[k].tobytes() == y[k].tobytes()


def test_a_failed_run_is_returned_in_place_or_raised():
    cfgs = configs(3)
    cfgs[1] = cfgs[1].replace(max_state=1.2)
    out = mf.simulate_many(cfgs, errors="return")
    assert isinstance(out[0], mf.Result) and isinstance(out[2], mf.Result)
    err = out[1]
    assert isinstance(err, mf.DivergenceError)
    assert isinstance(err.partial, mf.Result) and len(err.partial) > 1
    assert err.partial.config is cfgs[1]
    with pytest.raises(mf.DivergenceError):
        mf.simulate_many(cfgs)


def test_a_bad_config_names_its_index():
    cfgs = configs(3)
    cfgs[2] = cfgs[2].replace(dt=-1.0)
    with pytest.raises(mf.ConfigError) as info:
        mf.simulate_many(cfgs)
    assert info.value.field == "configs[2].dt"
    with pytest.raises(mf.ConfigError):
        mf.simulate_many(configs(1), threads=0)


def test_simulate_from_several_python_threads_matches_alone():
    cfgs = configs(4)
    alone = [mf.simulate(c) for c in cfgs]
    got = [None] * len(cfgs)

    def work(i):
        got[i] = mf.simulate(cfgs[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(cfgs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, got, strict=True):
        assert same(a, b)


INTERRUPT = textwrap.dedent(
    """
    import os, signal, threading, motionforce as mf
    # A shell starts a background job with SIGINT ignored, and Python then
    # keeps it ignored: the user's Ctrl-C is what is tested, whatever the parent.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    cfg = mf.scenario("paper-holonomic").replace(duration=100000.0, record_every=100000)
    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    try:
        mf.{call}
        print("finished")
    except KeyboardInterrupt:
        print("interrupted")
    r = mf.simulate(cfg.replace(duration=0.1))
    print("usable", len(r))
    """
)


@pytest.mark.parametrize("call", ["simulate(cfg)", "simulate_many([cfg, cfg])"])
def test_ctrl_c_stops_a_long_run_and_leaves_the_process_usable(call):
    code = INTERRUPT.replace("{call}", call)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["interrupted", "usable", "2"]
