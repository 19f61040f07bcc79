"""Robustness studies: the same table wherever the runs go, Theorem 1 over
200 uncertain plants, failed runs kept as rows."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce.study import Study

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def small_spec(**changes):
    spec = {
        "base": "paper-holonomic",
        "runs": 12,
        "seed": 3,
        "batch": 4,
        "overrides": {"duration": 1.0, "record_every": 50},
        "params": {
            "plant.m1": {"dist": "uniform", "low": 0.8, "high": 1.2},
            "plant.q0[0]": {"dist": "normal", "mean": 1.0, "std": 0.2},
            "controller.K_I": {"dist": "choice", "values": [0.5, 1.0, 2.0]},
        },
    }
    spec.update(changes)
    return spec


def same_table(a, b):
    assert list(a.columns) == list(b.columns)
    for k in a.columns:
        x, y = a.columns[k], b.columns[k]
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), k
        else:
            assert np.array_equal(x, y), k
    assert np.array_equal(a.e, b.e, equal_nan=True)


def test_draws_follow_the_seed_and_the_distributions():
    spec = Study.from_dict(small_spec(runs=400))
    configs, drawn = spec.configs()
    assert np.all((drawn["plant.m1"] >= 0.8) & (drawn["plant.m1"] <= 1.2))
    assert set(drawn["controller.K_I[0]"]) == {0.5, 1.0, 2.0}  # a list key: one draw per entry
    assert abs(np.mean(drawn["plant.q0[0]"]) - 1.0) < 0.05
    assert [c.plant.m1 for c in configs] == list(drawn["plant.m1"])
    again, drawn2 = Study.from_dict(small_spec(runs=400)).configs()
    assert np.array_equal(drawn["plant.m1"], drawn2["plant.m1"])
    other, drawn3 = Study.from_dict(small_spec(runs=400, seed=4)).configs()
    assert not np.array_equal(drawn["plant.m1"], drawn3["plant.m1"])


def test_same_seed_same_table_locally_and_in_a_process_pool():
    local = mf.study(small_spec())
    with ProcessPoolExecutor(2) as pool:
        pooled = mf.study(small_spec(), executor=pool)
    same_table(local, pooled)
    assert np.all(local.columns["status"] == "ok")


def test_same_seed_same_table_on_a_dask_cluster():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        on_dask = mf.study(small_spec(), executor=client.get_executor())
    same_table(mf.study(small_spec()), on_dask)


def test_theorem_1_holds_in_every_run_of_200_uncertain_arms():
    result = mf.study(EXAMPLES / "study-robust.toml")
    cols = result.columns
    assert len(cols["run"]) == 200
    assert np.all(cols["status"] == "ok")
    assert np.all(cols["bound_held"] == 1.0)
    # the draws did vary the plants and the disturbance
    assert np.ptp(cols["plant.m2"]) > 0.3 and np.ptp(cols["disturbance.amplitude[1]"]) > 0.5


def test_the_bound_check_fails_when_the_bounds_do_not_hold():
    spec = Study.load(EXAMPLES / "study-robust.toml")
    spec.runs = 10
    spec.base = spec.base.with_value("controller.bounds", [0.0] * 5)
    result = mf.study(spec)
    assert np.any(result.columns["bound_held"] == 0.0)


def test_a_failed_run_is_a_row_with_its_error(tmp_path):
    spec = small_spec(runs=10)
    spec["params"]["max_state"] = {"dist": "choice", "values": [1.2, 1e6]}
    result = mf.study(spec)
    cols = result.columns
    failed = cols["status"] == "failed"
    assert 0 < failed.sum() < 10
    assert all(e.startswith("DivergenceError: run diverged at t = ") for e in cols["error"][failed])
    assert np.all(np.isnan(cols["rms_e"][failed])) and np.all(np.isfinite(cols["rms_e"][~failed]))
    assert np.all(cols["max_state"][failed] == 1.2)
    csv = result.save(tmp_path / "s.csv")
    assert len(csv.read_text().splitlines()) == 11
    parquet = pytest.importorskip("pyarrow") and result.save(tmp_path / "s.parquet")
    frame = __import__("pandas").read_parquet(parquet)
    assert list(frame["status"]) == list(cols["status"])


def test_bad_study_specs_name_the_key():
    with pytest.raises(mf.ConfigError, match=r"params.plant.mass"):
        mf.study(small_spec(params={"plant.mass": {"dist": "uniform"}}))
    with pytest.raises(mf.ConfigError, match=r"params.plant.m1.dist"):
        mf.study(small_spec(params={"plant.m1": {"dist": "cauchy"}}))
    with pytest.raises(mf.ConfigError, match=r"runs"):
        mf.study(small_spec(runs=0))


def test_plot_study(tmp_path):
    from motionforce.study import plot_study

    path = tmp_path / "s.png"
    plot_study(mf.study(small_spec()), path)
    assert path.stat().st_size > 10_000


def test_bound_held_reports_theorem_3_for_adaptive_runs_with_the_true_bounds():
    spec = small_spec(runs=4, batch=2)
    assert np.all(np.isnan(mf.study(spec).columns["bound_held"]))  # bounds unknown
    spec["overrides"]["controller.bounds"] = [6.0, 0.0, 2.0, 37.35, 0.0]
    assert np.all(mf.study(spec).columns["bound_held"] == 1.0)
    # a steady push far above the claimed c5 = 0 breaks it
    spec["overrides"].update(
        {"duration": 10.0, "disturbance.kind": "constant", "disturbance.amplitude": [200.0, 0.0]}
    )
    assert np.all(mf.study(spec).columns["bound_held"] == 0.0)
