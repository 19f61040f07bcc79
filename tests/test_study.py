"""Robustness studies: the same table wherever the runs go, Theorem 1 over
200 uncertain plants, failed runs kept as rows."""

from __future__ import annotations

import csv
import importlib
import json
import re
import threading
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import motionforce as mf
from motionforce.study import Param, Study, run_batch

# the module (motionforce.study, the attribute, is the function)
study_module = importlib.import_module("motionforce.study")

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
    spec = small_spec(runs=10, seed=5)
    spec["params"]["max_state"] = {"dist": "choice", "values": [1.2, 1e6, 1e6]}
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


# -- the table on disk -------------------------------------------------------


def mixed_result():
    """A table with every kind of column: floats, integers, strings, failed runs
    (whose errors hold commas), NaN metrics, and headers with commas."""
    spec = small_spec(runs=10, seed=5)
    spec["params"]["max_state"] = {"dist": "choice", "values": [1.2, 1e6, 1e6]}
    spec["params"]["controller.law"] = {"dist": "choice", "values": ["robust", "adaptive"]}
    spec["params"]["record_every"] = {"dist": "choice", "values": [50, 25.0]}
    result = mf.study(spec)
    cols = result.columns
    assert {"ok", "failed"} <= set(cols["status"])
    assert np.isfinite(cols["bound_held"]).any()
    assert any("," in name for name in result.columns)
    return result


def test_csv_reads_back_exactly_with_pandas_and_csv(tmp_path):
    pd = pytest.importorskip("pandas")
    result = mixed_result()
    cols = result.columns
    path = result.save(tmp_path / "s.csv")
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(cols)
    assert all(len(row) == len(cols) for row in rows)
    assert len(rows) == 1 + len(cols["run"])
    frame = pd.read_csv(path)
    assert list(frame.columns) == list(cols)
    for j, (name, values) in enumerate(cols.items()):
        cells = [row[j] for row in rows[1:]]
        if values.dtype.kind in "fi":
            assert np.array_equal(np.asarray(cells, dtype=float), values, equal_nan=True), name
            assert np.array_equal(frame[name].to_numpy(dtype=float), values, equal_nan=True), name
        else:
            assert cells == [str(v) for v in values], name
            assert list(frame[name].fillna("")) == [str(v) for v in values], name
    assert frame["bound_held"].notna().any()  # the column the shifted header lost
    assert frame["record_every"].dtype.kind == "i"


TRICKY = [
    "#leading hash",
    "a\u2028line separator",
    "para\u2029graph",
    "next\x85line",
    "carriage\rreturn",
    "line\nfeed",
    "crlf\r\nend",
    'a "quoted" word',
    "a, comma",
    " spaces ",
    "",
    "nan",
    "1e5",
    "tab\tand\x0bvertical\x0cfeed",
]


def test_csv_round_trips_any_string(tmp_path):
    pd = pytest.importorskip("pandas")
    n = len(TRICKY)
    cols = {
        "run": np.arange(n),
        "status": np.array(["failed"] * n, dtype="<U6"),
        "error": np.array(TRICKY, dtype=object),
        "max_tau": np.linspace(0.1, 1.0, n),
    }
    result = mf.StudyResult(columns=cols, t=np.zeros(2), e=np.zeros((n, 2)), tau=np.zeros((n, 2)))
    path = result.save(tmp_path / "tricky.csv")
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(cols)
    assert [row[2] for row in rows[1:]] == TRICKY
    assert [float(row[3]) for row in rows[1:]] == list(cols["max_tau"])
    for comment in (None, "#"):
        frame = pd.read_csv(path, keep_default_na=False, dtype={"error": str}, comment=comment)
        assert list(frame["error"]) == TRICKY, comment
        assert list(frame["run"]) == list(range(n))


def test_a_failed_runs_error_is_one_line_of_the_table():
    # an error whose text breaks lines (U+2028 too) is one line in the table, so one
    # row of the CSV is one line of the file for any reader
    table = mf.scenario("paper-holonomic")._for_core()
    grid = np.linspace(0.0, 1.0, 5)
    status, error, *_ = study_module._row(table, mf.ConfigError("a\nb\u2028c\r\nd"), [], grid)
    assert (status, error) == ("failed", "ConfigError: a b c d")


def test_parquet_reads_back_exactly(tmp_path):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    result = mixed_result()
    frame = pd.read_parquet(result.save(tmp_path / "s.parquet"))
    assert list(frame.columns) == list(result.columns)
    for name, values in result.columns.items():
        if values.dtype.kind in "fi":
            assert np.array_equal(frame[name].to_numpy(dtype=float), values, equal_nan=True)
        else:
            assert list(frame[name]) == list(values)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_failed_save_leaves_the_old_file(tmp_path, monkeypatch, suffix):
    if suffix == ".parquet":
        pd = pytest.importorskip("pandas")
        pytest.importorskip("pyarrow")
    result = mf.study(small_spec(runs=4))
    path = tmp_path / f"s{suffix}"
    path.write_text("old")

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    if suffix == ".csv":
        calls = iter(range(10**6))
        real = study_module._cell

        def cell(x):
            if next(calls) > 30:  # well into the rows
                broken()
            return real(x)

        monkeypatch.setattr(study_module, "_cell", cell)
    else:
        monkeypatch.setattr(pd.DataFrame, "to_parquet", broken)
    with pytest.raises(mf.FileError, match="No space left"):
        result.save(path)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_an_unknown_extension_is_refused_before_writing(tmp_path):
    result = mf.study(small_spec(runs=2))
    with pytest.raises(mf.FileError, match=r".*s\.txt: \.txt: the file name must end in"):
        result.save(tmp_path / "s.txt")
    assert list(tmp_path.iterdir()) == []


# -- draws, streamed ------------------------------------------------------------


def old_draws(spec):
    """The draws as the study made them when it built every configuration first:
    per run, per parameter, per list entry, one call on the generator, every value
    a float, each configuration rebuilt through Config.from_dict."""
    rng = np.random.default_rng(spec.seed)

    def draw(p):
        if p.dist == "uniform":
            return float(rng.uniform(p.low, p.high))
        if p.dist == "normal":
            return float(rng.normal(p.mean, p.std))
        return float(p.values[int(rng.integers(len(p.values)))])

    def split(key):
        path, _, index = key.partition("[")
        return path.split("."), int(index[:-1]) if index else None

    columns, jsons = {}, []
    for _ in range(spec.runs):
        data = spec.base.to_dict()
        for p in spec.params:
            path, index = split(p.key)
            node = data
            for part in path[:-1]:
                node = node[part]
            current = node[path[-1]] if index is None else node[path[-1]][index]
            if isinstance(current, list):
                drawn = [draw(p) for _ in current]
                for i, v in enumerate(drawn):
                    columns.setdefault(f"{p.key}[{i}]", []).append(v)
            else:
                drawn = draw(p)
                columns.setdefault(p.key, []).append(drawn)
            if index is None:
                node[path[-1]] = drawn
            else:
                node[path[-1]][index] = drawn
        jsons.append(mf.Config.from_dict(data).to_json())
    return jsons, {k: np.asarray(v) for k, v in columns.items()}


@pytest.mark.parametrize("batch", [1, 5, 4000])
def test_streamed_draws_equal_the_old_all_at_once_draws(batch):
    spec = Study.from_dict(small_spec(runs=300, batch=batch))
    spec.params.append(Param("controller.delta.scale", "normal", mean=10.0, std=2.0))
    spec.params.append(Param("controller.c_hat0", "uniform", low=0.0, high=1.0))  # 5 entries
    jsons, columns = old_draws(spec)
    streamed = list(spec.batches())
    assert [len(b[1]) for b in streamed][:1] == [min(batch, 300)]
    assert [json.dumps(t) for _, tables, _ in streamed for t in tables] == jsons
    for name, values in columns.items():
        assert np.array_equal(np.concatenate([b[2][name] for b in streamed]), values), name
    configs, drawn = spec.configs()
    assert [c.to_json() for c in configs] == jsons
    # the values small_spec's seed gave before the study streamed its draws
    _, drawn = Study.from_dict(small_spec(batch=batch)).configs()
    assert drawn["plant.m1"][:3].tolist() == [
        0.8342596668574498,
        1.032864814425747,
        0.9732507760945895,
    ]
    assert drawn["plant.q0[0]"][:2].tolist() == [0.4888669937371636, 0.9094701415779108]
    assert drawn["controller.K_I[0]"][:3].tolist() == [0.5, 2.0, 0.5]


def test_the_table_does_not_depend_on_the_batch_size():
    same_table(mf.study(small_spec(batch=4)), mf.study(small_spec(batch=5)))


def test_progress_starts_with_the_first_batch(monkeypatch):
    """Nothing is built ahead: when the first batch reports, only it was built."""
    built = []
    real = mf.Config.from_dict.__func__

    def counting(cls, data):
        built.append(1)
        return real(cls, data)

    class Stop(Exception):
        pass

    seen = []

    def progress(done, total):
        seen.append((done, total, len(built)))
        if done > 0:
            raise Stop

    spec = Study.from_dict(small_spec(runs=20_000, trace_points=2))
    monkeypatch.setattr(mf.Config, "from_dict", classmethod(counting))
    with pytest.raises(Stop):
        mf.study(spec, progress=progress)
    done, total, configs_built = seen[-1]
    assert done == spec.batch and configs_built < 100
    assert seen[0][:2] == (0, 20_000)


def test_an_executor_gets_a_bounded_number_of_batches_at_once():
    live, peak, lock = [0], [0], threading.Lock()

    class Counting(ThreadPoolExecutor):
        def submit(self, fn, *args, **kwargs):
            fut = super().submit(fn, *args, **kwargs)
            with lock:
                live[0] += 1
                peak[0] = max(peak[0], live[0])

            def finished(_):
                with lock:
                    live[0] -= 1

            fut.add_done_callback(finished)
            return fut

    spec = small_spec(runs=40, batch=2)
    with Counting(1) as pool:
        pooled = mf.study(spec, executor=pool)
    assert 1 <= peak[0] <= 2  # twice the pool's one worker
    with Counting(1) as pool:
        mf.study(spec, executor=pool, in_flight=1)
    same_table(mf.study(spec), pooled)


# -- memory ---------------------------------------------------------------------


def test_the_memory_limit_refuses_a_huge_study_before_anything_runs(monkeypatch):
    def must_not_run(*args, **kwargs):
        raise AssertionError("a run started")

    monkeypatch.setattr(study_module._core, "simulate_many", must_not_run)
    with pytest.raises(mf.ConfigError, match=r"runs: 10000000: the table and traces would take"):
        mf.study(small_spec(runs=10**7))
    with pytest.raises(mf.ConfigError, match=r"batch: 1000000: "):
        Study.from_dict(small_spec(runs=10**6, batch=10**6, trace_points=2))
    monkeypatch.setattr(study_module, "MEMORY_LIMIT", 10_000)
    with pytest.raises(mf.ConfigError, match=r"runs: 12: .* more than the 9.31323e-06 GiB limit"):
        Study.from_dict(small_spec())


def test_the_memory_estimate_covers_what_the_study_holds():
    spec = Study.from_dict(
        small_spec(params={"controller.law": {"dist": "choice", "values": ["robust", "pd"]}})
    )
    result = mf.study(spec)
    held = result.e.nbytes + result.tau.nbytes + sum(v.nbytes for v in result.columns.values())
    assert held <= spec.memory() <= 2 * held + 100_000
    assert spec.memory() <= study_module.MEMORY_LIMIT


# -- draws for every field type ---------------------------------------------------


def test_an_integer_choice_for_disturbance_seed_runs():
    spec = small_spec(
        runs=6,
        params={"disturbance.seed": {"dist": "choice", "values": [1, 2.0, 3]}},
        overrides={
            "duration": 1.0,
            "record_every": 50,
            "disturbance.kind": "random",
            "disturbance.amplitude": [0.5, 0.5],
        },
    )
    result = mf.study(spec)
    cols = result.columns
    assert np.all(cols["status"] == "ok"), cols["error"]
    assert cols["disturbance.seed"].dtype.kind == "i" and set(cols["disturbance.seed"]) <= {1, 2, 3}
    # the seed reached the runs: runs with the same seed agree, others do not
    seeds, tau = cols["disturbance.seed"], cols["max_tau"]
    for s in set(seeds):
        assert len(set(tau[seeds == s])) == 1
    assert len(set(tau)) == len(set(seeds)) > 1
    configs, _ = Study.from_dict(spec).configs()
    assert all(isinstance(c.disturbance.seed, int) for c in configs)


def test_a_string_choice_for_controller_law_runs():
    result = mf.study(
        small_spec(params={"controller.law": {"dist": "choice", "values": ["robust", "adaptive"]}})
    )
    cols = result.columns
    assert np.all(cols["status"] == "ok"), cols["error"]
    law = cols["controller.law"]
    assert set(law) == {"robust", "adaptive"}
    assert np.all(np.isfinite(cols["bound_held"][law == "robust"]))
    assert np.all(np.isnan(cols["bound_held"][law == "adaptive"]))


def test_one_entry_of_a_matrix_can_be_drawn():
    cols = mf.study(
        small_spec(runs=4, params={"controller.K[1][1]": {"dist": "uniform", "low": 1, "high": 2}})
    ).columns
    assert np.all(cols["status"] == "ok")
    assert np.all((cols["controller.K[1][1]"] >= 1) & (cols["controller.K[1][1]"] <= 2))


def test_a_drawn_configuration_the_core_refuses_is_a_failed_row():
    spec = small_spec(runs=12, params={"plant.m1": {"dist": "uniform", "low": -1.0, "high": 1.0}})
    cols = mf.study(spec).columns
    bad = cols["plant.m1"] <= 0
    assert 0 < bad.sum() < 12
    assert np.all(cols["status"][bad] == "failed") and np.all(cols["status"][~bad] == "ok")
    assert all(
        re.match(r"ConfigError: plant\.m1: -[\d.e-]+: must be finite and > 0$", e)
        for e in cols["error"][bad]
    )


def test_params_may_nest_as_tables(tmp_path):
    quoted = tmp_path / "quoted.toml"
    nested = tmp_path / "nested.toml"
    head = "runs = 5\nseed = 1\n[overrides]\nduration = 1.0\nrecord_every = 50\n"
    quoted.write_text(head + '[params."plant.m1"]\ndist = "uniform"\nlow = 0.9\nhigh = 1.1\n')
    nested.write_text(head + '[params.plant.m1]\ndist = "uniform"\nlow = 0.9\nhigh = 1.1\n')
    same_table(mf.study(quoted), mf.study(nested))


def test_a_relative_base_is_found_beside_the_study_file(tmp_path, monkeypatch):
    (tmp_path / "arm.toml").write_text(
        mf.scenario("paper-holonomic").replace(duration=1.0).to_toml()
    )
    (tmp_path / "s.toml").write_text(
        'base = "arm.toml"\nruns = 2\n[overrides]\nrecord_every = 50\n'
    )
    monkeypatch.chdir(tmp_path.parent)
    spec = Study.load(tmp_path / "s.toml")
    assert spec.base.duration == 1.0


# -- interrupts -----------------------------------------------------------------


def test_run_batch_lets_a_keyboard_interrupt_through_and_keeps_errors_as_rows(monkeypatch):
    table = mf.scenario("paper-holonomic").replace(duration=0.01)._for_core()
    monkeypatch.setattr(
        study_module._core, "simulate_many", lambda tables, threads: [ValueError("x, y")]
    )
    (row,) = run_batch([table], [(0.0, 0.01)], [0.0, 0.01])
    assert row[:2] == ("failed", "ValueError: x, y")
    monkeypatch.setattr(
        study_module._core, "simulate_many", lambda tables, threads: [KeyboardInterrupt()]
    )
    with pytest.raises(KeyboardInterrupt):
        run_batch([table], [(0.0, 0.01)], [0.0, 0.01])


@pytest.mark.parametrize("where", ["locally", "in a thread pool"])
def test_a_keyboard_interrupt_stops_the_study(monkeypatch, where):
    calls = []

    def interrupted(jsons, threads):
        calls.append(len(jsons))
        raise KeyboardInterrupt

    monkeypatch.setattr(study_module._core, "simulate_many", interrupted)
    with pytest.raises(KeyboardInterrupt):
        if where == "locally":
            mf.study(small_spec(runs=40, batch=2))
        else:
            with ThreadPoolExecutor(1) as pool:
                mf.study(small_spec(runs=40, batch=2), executor=pool)
    assert len(calls) <= 3  # it stopped, the rest cancelled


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


# -- a spec no draw can make run, and a study with no run that succeeds -------------


def test_an_override_that_breaks_a_urdf_plant_is_refused_before_any_run(monkeypatch):
    runs = []
    monkeypatch.setattr(study_module, "run_batch", lambda *a: runs.append(a) or [])
    spec = {
        "base": "ur5-table",
        "runs": 5,
        "overrides": {"duration": 0.01, "plant.surface.kind": "sphere"},
        "params": {"plant.payload": {"dist": "uniform", "low": 0.0, "high": 2.0}},
    }
    with pytest.raises(mf.ConfigError) as info:
        mf.study(spec)
    # a sphere starts from its own keys, of which the overrides give none
    assert info.value.field == "overrides.plant.surface.kind"
    assert "plant.surface.center: missing field `center`" in info.value.reason
    assert runs == []
    # without it the same spec is a study that runs
    del spec["overrides"]["plant.surface.kind"]
    Study.from_dict(spec).check()


@pytest.mark.parametrize(
    ("params", "field"),
    [
        # every drawn key at any of its values leaves the base broken where no draw reaches
        ({"plant.m1": {"dist": "uniform", "low": 0.8, "high": 1.2}}, "overrides.dt"),
        ({"plant.q0[0]": {"dist": "normal", "mean": 1.0, "std": 0.1}}, "overrides.dt"),
        ({"controller.law": {"dist": "choice", "values": ["robust", "adaptive"]}}, "overrides.dt"),
        ({}, "overrides.dt"),
    ],
)
def test_an_override_no_draw_cures_is_refused_whatever_is_drawn(params, field):
    spec = small_spec(params=params, overrides={"duration": 1.0, "dt": -1.0})
    with pytest.raises(mf.ConfigError) as info:
        Study.from_dict(spec)
    assert info.value.field == field


def test_a_base_a_draw_cures_is_not_refused():
    # the base's m1 is refused, but every draw replaces it
    spec = small_spec(runs=2, overrides={"duration": 0.1, "record_every": 50, "plant.m1": -1.0})
    assert np.all(mf.study(spec).columns["status"] == "ok")


def test_a_range_whose_middle_is_refused_is_tried_at_its_ends():
    spec = small_spec(runs=12, params={"plant.m1": {"dist": "uniform", "low": -1.0, "high": 1.0}})
    Study.from_dict(spec).check()  # its middle, 0, is refused; its upper end is not


def test_a_study_whose_every_run_fails_raises_with_its_table():
    spec = small_spec(runs=3, overrides={"duration": 0.5, "record_every": 50, "max_state": 1.0})
    with pytest.raises(mf.DivergenceError) as info:
        mf.study(spec)
    err = info.value
    assert str(err).startswith("no run of the study succeeded (3 of 3 failed); run 0: Divergence")
    table = err.partial
    assert isinstance(table, mf.StudyResult)
    assert list(table.columns["status"]) == ["failed"] * 3
    assert table.columns["error"][0] in str(err)
    # one run that succeeds is a table, returned
    ok = small_spec(runs=3, overrides={"duration": 0.5, "record_every": 50})
    assert np.sum(mf.study(ok).columns["status"] == "ok") == 3


def test_a_study_whose_runs_fail_with_no_class_of_the_library_raises_the_base_class(monkeypatch):
    def failing(jsons, windows, grid):
        return [("failed", "ValueError: x", {}, np.full(len(grid), np.nan),
                 np.full(len(grid), np.nan), None) for _ in jsons]  # fmt: skip

    monkeypatch.setattr(study_module, "run_batch", failing)
    with pytest.raises(mf.MotionForceError) as info:
        mf.study(small_spec(runs=2))
    assert type(info.value) is mf.MotionForceError
    assert str(info.value).endswith("run 0: ValueError: x")


def test_the_command_line_writes_the_table_and_exits_2_when_no_run_succeeds(tmp_path, capsys):
    from motionforce.cli import main

    path = tmp_path / "s.toml"
    path.write_text("runs = 2\n[overrides]\nduration = 0.5\nrecord_every = 50\nmax_state = 1.0\n")
    out = tmp_path / "s.csv"
    assert main(["study", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no run of the study succeeded (2 of 2 failed)" in err[0]
    with out.open() as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["failed", "failed"]
