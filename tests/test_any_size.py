"""Plants of any size: n-link arms of 8, 12 and 32 links (the dynamic-size path)
under computed torque and the adaptive law (15)-(16), and a Python plant with
n = 8 against the built-in arm of the same size."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import motionforce as mf


def wall(n: int) -> float:
    """The wall x = 0.2 n m: 1.6 m for eight links, as in the n-link-wall scenario,
    and links about a third of a metre long whatever their number."""
    return 0.2 * n


def wall_arm(n: int) -> tuple[list[float], list[float], list[float]]:
    """Masses, lengths and a q0 on the wall for an arm of ``n`` links: the links'
    absolute angles fall evenly from 0.9 to -0.6 rad, the last link meets the wall
    at -1 rad, and the links' common length makes it reach (well away from the
    tangent where the reduction breaks down)."""
    phis = [0.9 - 1.5 * j / (n - 2) for j in range(n - 1)] + [-1.0]
    length = wall(n) / sum(math.cos(p) for p in phis)
    q = [phis[0]] + [b - a for a, b in zip(phis[:-1], phis[1:], strict=True)]
    return [1.0] * n, [length] * n, q


def config(n: int, law: str, duration: float = 0.5) -> mf.Config:
    masses, lengths, q0 = wall_arm(n)
    cfg = mf.scenario("n-link-wall").replace(duration=duration)
    plant = mf.NLinkArm(
        masses=masses,
        lengths=lengths,
        g=9.8,
        curve="line",
        normal_angle=0.0,
        offset=wall(n),
        q0=q0,
        qdot0=[0.0] * n,
    )
    r = n - 1
    # K in proportion to the arm's inertia at the start: the loop's rates stay
    # near 20/s whatever the size (a K = 20 I on an arm of many light, short links
    # makes modes far faster than a 1e-4 s step can follow).
    inertia = python_arm(n, masses, lengths)["D"](np.asarray(q0))
    # The estimates start at zero and adapt at the paper's rate: the scenario's
    # c_hat(0), chosen for a 4-link arm of 1 kg links, would make the robust term's
    # gain far too stiff for this step on arms of many light links.
    ctrl = dataclasses.replace(
        cfg.controller,
        law=law,
        K=(20.0 * inertia).tolist(),
        rho=[5.0] * r,
        gamma=[0.1] * 5,
        c_hat0=[0.0] * 5,
    )
    # y_d = q1(0) -+ 0.05 (1 - cos t): it starts at the initial state, at rest, and
    # its alternating signs keep the links' absolute angles within 0.1 rad of the
    # start (the last link stays well away from the wall's tangent).
    amplitude = [0.05 * (-1) ** i for i in range(r)]
    ref = dataclasses.replace(
        cfg.reference,
        amplitude=amplitude,
        omega=[1.0] * r,
        phase=[math.pi / 2] * r,
        offset=[q - a for q, a in zip(q0[:r], amplitude, strict=True)],
    )
    return cfg.replace(plant=plant, controller=ctrl, reference=ref)


@pytest.mark.parametrize("n", [8, 12, 32])
@pytest.mark.parametrize("law", ["computed-torque", "adaptive"])
def test_large_arms_run_on_the_wall(n, law):
    r = mf.simulate(config(n, law))
    assert r.q.shape[1] == n and r.tau.shape[1] == n and r.e.shape[1] == n - 1
    # The end effector stays on the wall to rounding.
    assert np.max(r.residual) < 1e-9
    assert np.all(np.isfinite(r.tau))
    if law == "computed-torque":
        # The exact model cancels the dynamics: the error stays at the start's zero
        # while the reference moves (the contact force acts along J^T, which the
        # motion does not see), and the force settles at lambda_d.
        assert np.max(np.abs(r.e)) < 1e-6
        assert abs(r.lam[-1, 0] - (-5.0)) < 0.5
    else:
        # (15)-(16) from zero estimates: the arm sags under gravity at first while
        # the estimates grow; the error stays within a tenth of a radian.
        assert np.max(np.abs(r.e)) < 0.1


def python_arm(n: int, masses, lengths, g=9.8):
    """The n-link arm on the wall x = wall(n) written in numpy, from its geometry."""
    m = np.asarray(masses)
    ln = np.asarray(lengths)

    def chain(q):
        phi = np.cumsum(q)
        return np.sin(phi), np.cos(phi)

    def jacobians(q, qd=None):
        s, c = chain(q)
        t = np.zeros((n, n, 2))
        u = np.zeros((n, n, 2))
        phid = np.cumsum(qd) if qd is not None else np.zeros(n)
        for i in range(n):
            for k in range(i + 1):
                js = range(k, i + 1)
                t[i, k] = [sum(-ln[j] * s[j] for j in js), sum(ln[j] * c[j] for j in js)]
                u[i, k] = [
                    sum(-ln[j] * phid[j] * c[j] for j in js),
                    sum(-ln[j] * phid[j] * s[j] for j in js),
                ]
        return t, u

    def D(q):
        t, _ = jacobians(q)
        return sum(m[i] * t[i] @ t[i].T for i in range(n))

    def C(q, qd):
        t, u = jacobians(q, qd)
        return sum(m[i] * t[i] @ u[i].T for i in range(n))

    def G(q):
        t, _ = jacobians(q)
        return sum(m[i] * g * t[i][:, 1] for i in range(n))

    def J(q):
        t, _ = jacobians(q)
        return t[n - 1][:, 0][None, :]

    def L(q1):
        # L depends on the whole q: complete q2 from q1 first
        q = np.append(q1, complete(q1))
        j = J(q)[0]
        return np.vstack([np.eye(n - 1), -j[: n - 1] / j[n - 1]])

    def complete(q1):
        phi = np.cumsum(q1)
        x = float(np.sum(ln[: n - 1] * np.cos(phi)))
        return np.array([-math.acos((wall(n) - x) / ln[-1]) - phi[-1]])

    return dict(
        D=D,
        C=C,
        G=G,
        B=lambda q: np.eye(n),
        J=J,
        L=L,
        v=complete,
        h=lambda q: np.array([float(np.sum(ln * np.cos(np.cumsum(q)))) - wall(n)]),
    )


def test_a_python_plant_of_eight_coordinates_matches_the_built_in_arm():
    n = 8
    builtin = config(n, "adaptive", duration=0.05).replace(record_every=50)
    masses, lengths, q0 = wall_arm(n)
    plant = mf.PythonPlant(
        n=n, l=1, holonomic=True, q0=q0, qdot0=[0.0] * n, **python_arm(n, masses, lengths)
    )
    a = mf.simulate(builtin)
    b = mf.simulate(builtin.replace(plant=plant))
    assert b.q.shape == a.q.shape == (len(a), n)
    # The Python plant's L' is a finite difference of L (step 1e-6): the runs agree
    # to what that difference carries.
    assert np.max(np.abs(a.q - b.q)) < 1e-6
    assert np.max(np.abs(a.lam - b.lam)) < 1e-4 * (1 + np.max(np.abs(a.lam)))


@pytest.mark.parametrize("links", [1, 101])
def test_an_arm_outside_two_to_a_hundred_links_is_refused(links):
    cfg = config(8, "adaptive")
    plant = dataclasses.replace(
        cfg.plant, masses=[1.0] * links, lengths=[0.3] * links, q0=[0.0] * links
    )
    with pytest.raises(mf.ConfigError, match=r"plant\.masses.*2 to 100 links"):
        mf.simulate(cfg.replace(plant=plant))


def test_a_python_plant_beyond_a_thousand_coordinates_is_refused():
    n = 1001
    plant = mf.PythonPlant(
        n=n,
        l=1,
        holonomic=True,
        q0=[0.0] * n,
        qdot0=[0.0] * n,
        **python_arm(3, [1.0] * 3, [1.0] * 3),
    )
    with pytest.raises(mf.ConfigError, match=r"plant\.n.*1000"):
        mf.simulate(config(8, "adaptive").replace(plant=plant))
