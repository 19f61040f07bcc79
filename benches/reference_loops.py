"""Two hand-written Python versions of the paper's holonomic closed loop, for benchmarking.

Both compute what

    motionforce.simulate(mf.scenario("paper-holonomic").replace(
        mode="sampled", control_period=1e-4, dt=1e-4, duration=T, record_every=1))

computes: the two-link arm (m1 = 1, m2 = 2, l1 = l2 = 1, g = 9.8) with its end effector on
the circle r = sqrt(2), under the adaptive robust law (15)-(16) with PI force feedback,
sampled every 1e-4 s with one RK4 plant step per period. Each returns ``(t, q, tau, lam)``
with shapes (k,), (k, 2), (k, 2), (k, 1), one row per control instant plus the final one,
like the library's ``Result``:

- :func:`numpy_loop`: what a student writes, numpy arrays and ``np.linalg.solve``, one
  Python iteration per control period;
- :func:`numba_loop`: scalar code under ``numba.njit``, the fastest thing a Python user
  can reasonably write (needs ``pip install numba``).

Run it to check the two against each other (and against the library when it is
installed), from the repository root:

    python benches/reference_loops.py [--duration 1.0]

``benches/bench_vs_python.py`` times them against ``motionforce.simulate``.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

try:
    import numba
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # numba is an optional extra; the numpy loop works without it
    numba = None
    HAVE_NUMBA = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        # Leaves the scalar kernels importable (and runnable, slowly) without numba.
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


# --- The scenario (SI units), as in the "paper-holonomic" scenario file --------------------

M1, M2, L1, L2, GRAV = 1.0, 2.0, 1.0, 1.0, 9.8
RADIUS = math.sqrt(2.0)
# The circle fixes the elbow; the library takes the + branch of the same arccos.
Q2_STAR = float(np.arccos((RADIUS**2 - L1**2 - L2**2) / (2.0 * L1 * L2)))
Q1_0 = 1.0

RHO = 5.0
K_GAIN = np.eye(2)
K_LAMBDA = 0.1
K_I = 1.0
GAMMA_I = 0.1  # the same adaptation gain for all five estimates
GAMMA = np.full(5, GAMMA_I)
LAMBDA_D = 10.0

PERIOD = 1e-4  # control period; the plant takes one RK4 step of the same size per period


def steps_for(duration: float, period: float = PERIOD) -> int:
    """Control periods in ``duration``; the library rejects durations that are not whole."""
    steps = round(duration / period)
    if steps < 1 or abs(duration / period - steps) > 1e-9 * steps:
        raise ValueError(f"duration {duration} is not a whole number of periods {period}")
    return steps


# --- NumPy: the loop as a student writes it ------------------------------------------------

# q' = L q1' on the circle; L is constant, so L' = 0.
L_MAT = np.array([[1.0], [0.0]])
L_DOT = np.zeros((2, 1))
B_MAT = np.eye(2)


def arm_terms(q: np.ndarray, qdot: np.ndarray):
    """D, C, G and the constraint Jacobian J (1 x 2) of the arm at (q, q')."""
    q1, q2 = q
    c2, s2 = np.cos(q2), np.sin(q2)
    d11 = (M1 + M2) * L1**2 + M2 * L2**2 + 2 * M2 * L1 * L2 * c2
    d12 = M2 * L2**2 + M2 * L1 * L2 * c2
    d22 = M2 * L2**2
    D = np.array([[d11, d12], [d12, d22]])
    h = M2 * L1 * L2 * s2
    C = np.array([[-h * qdot[1], -h * (qdot[0] + qdot[1])], [h * qdot[0], 0.0]])
    G = np.array(
        [
            (M1 + M2) * L1 * GRAV * np.cos(q1) + M2 * L2 * GRAV * np.cos(q1 + q2),
            M2 * L2 * GRAV * np.cos(q1 + q2),
        ]
    )
    J = np.array([[0.0, -2 * L1 * L2 * s2]])
    return D, C, G, J


def full_state(q1: float, q1dot: float):
    return np.array([q1, Q2_STAR]), L_MAT @ np.array([q1dot])


def accelerations(q1: float, q1dot: float, tau: np.ndarray):
    """(q1'', lambda) from (1) on the constraint under the torque ``tau``.

    Substituting q'' = L q1'' (L' = 0) into D q'' + C q' + G = B tau + J^T lambda leaves
    two equations in the two unknowns [q1''; lambda].
    """
    q, qdot = full_state(q1, q1dot)
    D, C, G, J = arm_terms(q, qdot)
    A = np.hstack([D @ L_MAT, -J.T])
    x = np.linalg.solve(A, B_MAT @ tau - C @ qdot - G)
    return x[0], x[1:]


def controller(t: float, q1: float, q1dot: float, e_int, c_hat, lam_meas):
    """tau, d(e_int)/dt and d(c_hat)/dt of (15)-(16) with PI force feedback."""
    yd, yd_dot, yd_ddot = np.sin(t), np.cos(t), -np.sin(t)
    e = np.array([q1 - yd])
    e_dot = np.array([q1dot - yd_dot])
    s = e_dot + RHO * e
    nu_r = yd_dot - RHO * e
    nu_r_dot = yd_ddot - RHO * e_dot

    _, qdot = full_state(q1, q1dot)
    norm_l = np.linalg.norm(L_MAT, 2)  # spectral norm
    v_r = L_MAT @ nu_r
    a_r = L_DOT @ nu_r + L_MAT @ nu_r_dot
    nv = np.linalg.norm(v_r)
    phi = np.array(
        [
            norm_l * np.linalg.norm(a_r),
            norm_l * nv,
            norm_l * np.linalg.norm(qdot) * nv,
            norm_l,
            norm_l,
        ]
    )
    delta = sigma = 1.0 / (1.0 + t) ** 2
    ns = np.linalg.norm(s)
    # delta > 0 keeps every denominator positive, and a term with Phi_i = 0 is 0 by itself.
    den = ns * phi + delta
    rr = s * np.sum(c_hat * phi**2 / den)
    c_hat_rate = -sigma * c_hat + GAMMA * phi**2 * ns**2 / den
    u = -K_GAIN @ (L_MAT @ s) - L_MAT @ np.linalg.solve(L_MAT.T @ L_MAT, rr)

    _, _, _, J = arm_terms(*full_state(q1, q1dot))
    lam_c = LAMBDA_D - K_LAMBDA * (lam_meas - LAMBDA_D) - K_I * e_int
    tau = np.linalg.solve(B_MAT, u - J.T @ lam_c)
    return tau, lam_meas - LAMBDA_D, c_hat_rate


def rk4_step(f, x: np.ndarray, h: float) -> np.ndarray:
    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def numpy_loop(duration: float, period: float = PERIOD):
    """The sampled closed loop in plain numpy; returns t, q, tau, lam (one row per period)."""
    steps = steps_for(duration, period)
    q1, q1dot = Q1_0, 0.0
    e_int = np.zeros(1)
    c_hat = np.zeros(5)
    # The force sensor's first reading is taken before any torque is applied.
    _, lam_meas = accelerations(q1, q1dot, np.zeros(2))
    t_rows, q_rows, tau_rows, lam_rows = [], [], [], []
    for k in range(steps + 1):
        # k * period, not a running sum, so the instants are the library's exactly.
        t = k * period
        tau, e_int_rate, c_hat_rate = controller(t, q1, q1dot, e_int, c_hat, lam_meas)
        _, lam = accelerations(q1, q1dot, tau)
        t_rows.append(t)
        q_rows.append([q1, Q2_STAR])
        tau_rows.append(tau)
        lam_rows.append(lam)
        if k == steps:
            break  # the last row is recorded, not stepped from

        def plant_rate(x, tau=tau):
            q1ddot, _ = accelerations(x[0], x[1], tau)
            return np.array([x[1], q1ddot])

        q1, q1dot = rk4_step(plant_rate, np.array([q1, q1dot]), period)
        # The controller's states move by forward Euler with the rates from the sample.
        e_int = e_int + period * e_int_rate
        c_hat = c_hat + period * c_hat_rate
        # What the sensor reads at the next instant: the force under the torque still held.
        _, lam_meas = accelerations(q1, q1dot, tau)
    return np.array(t_rows), np.array(q_rows), np.array(tau_rows), np.array(lam_rows)


# --- Numba: the same loop in scalar code ---------------------------------------------------

# Constant for the whole run (q2 = q2* is fixed), so hoisted out of the loop as a user would.
_S2 = math.sin(Q2_STAR)
_C2 = math.cos(Q2_STAR)
_D11 = (M1 + M2) * L1 * L1 + M2 * L2 * L2 + 2.0 * M2 * L1 * L2 * _C2
_D12 = M2 * L2 * L2 + M2 * L1 * L2 * _C2
_D22 = M2 * L2 * L2
_H = M2 * L1 * L2 * _S2
_J1 = -2.0 * L1 * L2 * _S2  # J = [0, _J1]


# No fastmath anywhere: reassociation would break the bit-for-bit-ish agreement checked here.
@njit(cache=False)
def _accel(q1, q1dot, tau0, tau1):
    """(q1'', lambda) under (tau0, tau1): the 2 x 2 system [D L, -J^T] [q1''; lambda]."""
    # C q' = (-h q2' q1' - h (q1' + q2') q2', h q1'^2), and q2' = 0 on the circle.
    cq0 = 0.0
    cq1 = _H * q1dot * q1dot
    c12 = math.cos(q1 + Q2_STAR)
    g0 = (M1 + M2) * L1 * GRAV * math.cos(q1) + M2 * L2 * GRAV * c12
    g1 = M2 * L2 * GRAV * c12
    # A = [[D11 * 1 + D12 * 0, -J0], [D12 * 1 + D22 * 0, -J1]] with J0 = 0.
    a00, a01, a10, a11 = _D11, 0.0, _D12, -_J1
    b0 = tau0 - cq0 - g0
    b1 = tau1 - cq1 - g1
    det = a00 * a11 - a01 * a10
    return (b0 * a11 - a01 * b1) / det, (a00 * b1 - a10 * b0) / det


@njit(cache=False)
def _control(t, q1, q1dot, e_int, c_hat, lam_meas, c_hat_rate):
    """(tau0, tau1, d(e_int)/dt); writes d(c_hat)/dt into ``c_hat_rate``."""
    yd, yd_dot, yd_ddot = math.sin(t), math.cos(t), -math.sin(t)
    e = q1 - yd
    e_dot = q1dot - yd_dot
    s = e_dot + RHO * e
    nu_r = yd_dot - RHO * e
    nu_r_dot = yd_ddot - RHO * e_dot
    # With L = (1, 0): |L| = 1, v_r = (nu_r, 0), a_r = (nu_r', 0), |q'| = |q1'|.
    nv = abs(nu_r)
    phi0 = abs(nu_r_dot)
    phi1 = nv
    phi2 = abs(q1dot) * nv
    a = 1.0 + t
    delta = 1.0 / (a * a)
    sigma = delta
    ns = abs(s)
    rr = 0.0
    for i in range(5):
        if i == 0:
            phi = phi0
        elif i == 1:
            phi = phi1
        elif i == 2:
            phi = phi2
        else:
            phi = 1.0
        den = ns * phi + delta
        if phi != 0.0:
            rr += s * (phi * phi / den) * c_hat[i]
        c_hat_rate[i] = -sigma * c_hat[i] + GAMMA_I * phi * phi * ns * ns / den
    # u = -K L s - L (L^T L)^{-1} rr with K = I: only the first joint gets a motion command.
    u0 = -s - rr
    u1 = 0.0
    lam_c = LAMBDA_D - K_LAMBDA * (lam_meas - LAMBDA_D) - K_I * e_int
    # B = I: tau = u - J^T lam_c, J = (0, _J1).
    return u0, u1 - _J1 * lam_c, lam_meas - LAMBDA_D


@njit(cache=False)
def _numba_run(steps, period, out_t, out_q, out_tau, out_lam):
    q1 = Q1_0
    q1dot = 0.0
    e_int = 0.0
    c_hat = np.zeros(5)
    c_hat_rate = np.zeros(5)
    lam_meas = _accel(q1, q1dot, 0.0, 0.0)[1]
    h = period
    half = 0.5 * h
    for k in range(steps + 1):
        t = k * period
        tau0, tau1, e_int_rate = _control(t, q1, q1dot, e_int, c_hat, lam_meas, c_hat_rate)
        # The first RK4 stage is the acceleration solve at this state: it gives lam too.
        a1, lam = _accel(q1, q1dot, tau0, tau1)
        out_t[k] = t
        out_q[k, 0] = q1
        out_q[k, 1] = Q2_STAR
        out_tau[k, 0] = tau0
        out_tau[k, 1] = tau1
        out_lam[k, 0] = lam
        if k == steps:
            break
        v1 = q1dot
        v2 = q1dot + half * a1
        a2 = _accel(q1 + half * v1, v2, tau0, tau1)[0]
        v3 = q1dot + half * a2
        a3 = _accel(q1 + half * v2, v3, tau0, tau1)[0]
        v4 = q1dot + h * a3
        a4 = _accel(q1 + h * v3, v4, tau0, tau1)[0]
        # Accumulated in the library's order (x + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4).
        sixth = h / 6.0
        q1 = q1 + sixth * v1 + 2.0 * sixth * v2 + 2.0 * sixth * v3 + sixth * v4
        q1dot = q1dot + sixth * a1 + 2.0 * sixth * a2 + 2.0 * sixth * a3 + sixth * a4
        e_int = e_int + e_int_rate * period
        for i in range(5):
            c_hat[i] = c_hat[i] + c_hat_rate[i] * period
        lam_meas = _accel(q1, q1dot, tau0, tau1)[1]


def numba_loop(duration: float, period: float = PERIOD):
    """The sampled closed loop in numba-compiled scalar code; returns t, q, tau, lam.

    The first call compiles (a few seconds); time the calls after it.
    """
    if not HAVE_NUMBA:
        raise ImportError("numba_loop needs numba: pip install numba")
    steps = steps_for(duration, period)
    t = np.empty(steps + 1)
    q = np.empty((steps + 1, 2))
    tau = np.empty((steps + 1, 2))
    lam = np.empty((steps + 1, 1))
    _numba_run(steps, period, t, q, tau, lam)
    return t, q, tau, lam


def max_differences(a, b) -> dict[str, float]:
    """max |a - b| of t, q, tau, lam over the rows the two runs share."""
    rows = min(len(a[0]), len(b[0]))
    return {
        name: float(np.max(np.abs(x[:rows] - y[:rows])))
        for name, x, y in zip(("t", "q", "tau", "lam"), a, b, strict=True)
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time (s)")
    args = parser.parse_args()
    runs = {"numpy": numpy_loop(args.duration)}
    if HAVE_NUMBA:
        runs["numba"] = numba_loop(args.duration)
    else:
        print("numba is not installed (pip install numba): skipping the numba loop")
    try:
        import motionforce as mf
    except ImportError:
        print("motionforce is not installed: comparing the Python loops only")
    else:
        cfg = mf.scenario("paper-holonomic").replace(
            duration=args.duration, mode="sampled", control_period=PERIOD, dt=PERIOD, record_every=1
        )
        r = mf.simulate(cfg)
        runs["motionforce"] = (r.t, r.q, r.tau, r.lam)
    names = list(runs)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            diffs = max_differences(runs[a], runs[b])
            text = ", ".join(f"{k} {v:.2e}" for k, v in diffs.items())
            print(f"{a} vs {b}: max |difference| {text}")


if __name__ == "__main__":
    main()
