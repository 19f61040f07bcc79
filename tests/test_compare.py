"""The control laws compared on the same task and over the same draws
(motionforce.compare): the laws read from the core, the same draws for every
law, the same table on 1 and 2 workers, the metrics' definitions, the figure and
the table's file."""

from __future__ import annotations

import csv
import importlib
import math

import numpy as np
import pytest

import motionforce as mf
import motionforce._core as _core
from motionforce.study import Param, RunMetrics, Study

# the module (motionforce.compare, the attribute, is the function)
cmp = importlib.import_module("motionforce.compare")

# short runs: the paper's arm over 1.2 s, the study's runs 0.6 s
PAPER = mf.scenario("paper-holonomic").replace(duration=1.2, record_every=20)


def small(**kw):
    kw.setdefault("runs", 3)
    kw.setdefault("study_duration", 0.6)
    kw.setdefault("laws", "robust,computed-torque,pd")
    return cmp.compare(PAPER, **kw)


def same_columns(a, b):
    assert list(a) == list(b)
    for k in a:
        if a[k].dtype == object:
            assert list(a[k]) == list(b[k]), k
        else:
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_the_laws_are_the_cores():
    laws = cmp.laws()
    assert {"robust", "adaptive", "computed-torque", "pd"} <= set(laws)
    for law in laws:  # each is a name the core knows (one not built yet it refuses, saying so)
        try:
            PAPER.with_value("controller.law", law).validate()
        except mf.ConfigError as err:
            assert err.field == "controller.law" and "unknown variant" not in err.reason
    with pytest.raises(mf.ConfigError, match="unknown variant"):
        PAPER.with_value("controller.law", "nolaw").validate()


@pytest.mark.parametrize(
    ("reason", "names"),
    [
        ("unknown variant `x`, expected one of `a`, `b-c`, `d`", ("a", "b-c", "d")),
        ("unknown variant `x`, expected `a` or `b`", ("a", "b")),
        ("unknown variant `x`, expected `a`", ("a",)),
        ("something else", ()),
    ],
)
def test_the_laws_are_read_from_each_form_of_the_refusal(reason, names):
    assert cmp._variants(reason) == names


def test_the_same_seed_gives_the_same_table_on_1_and_2_workers():
    one = small(workers=1)
    two = small(workers=2)
    same_columns(one.columns, two.columns)
    here = small()  # threads here, one per core
    same_columns(one.columns, here.columns)
    assert one.text() == two.text()
    for law in one.studies:  # the runs' own rows too, drawn values and metrics
        same_columns(one.studies[law].columns, two.studies[law].columns)


def test_every_law_gets_the_same_draws():
    res = small()
    drawn = ["plant.m2", "disturbance.seed", "plant.r"]
    first = res.studies["robust"].columns
    assert 2.0 <= first["plant.m2"].min() and first["plant.m2"].max() <= 4.0
    r0 = mf.scenario("paper-holonomic").plant.r
    assert np.all(np.abs(first["plant.r"] - r0) <= cmp.OFFSET)
    assert len(set(first["disturbance.seed"])) > 1
    for law, s in res.studies.items():
        for key in drawn:
            np.testing.assert_array_equal(s.columns[key], first[key], err_msg=f"{law} {key}")
        assert list(s.columns["status"]) == ["ok"] * 3, s.columns["error"]
    other = small(seed=1)
    assert not np.array_equal(other.studies["pd"].columns["plant.m2"], first["plant.m2"])


def test_a_drawn_surface_moves_the_start_onto_it():
    """Without the start moved onto the drawn circle every run fails at its start."""
    base = PAPER.replace(duration=0.1)
    params = [Param(key="plant.r", dist="uniform", low=1.41, high=1.42)]
    placed = mf.study(Study(base=base, params=params, runs=3, prepare=cmp._place_elbow))
    assert list(placed.columns["status"]) == ["ok"] * 3
    with pytest.raises(mf.ConfigError, match="off the constraint"):
        mf.study(Study(base=base, params=params, runs=3))


def test_the_paper_arms_surface_error_is_the_arc_on_its_circle():
    r = mf.simulate(PAPER.with_value("controller.law", "pd"))
    cfg = PAPER
    e, unit = cmp._surface_error(r, cfg)
    assert unit == "mm"
    p = cfg.plant
    q1, q2 = r.q[:, 0], r.q[:, 1]
    tip = np.stack([p.l1 * np.cos(q1) + p.l2 * np.cos(q1 + q2),
                    p.l1 * np.sin(q1) + p.l2 * np.sin(q1 + q2)], axis=1)  # fmt: skip
    qd = r.desired[:, 0]
    ref = np.stack([p.l1 * np.cos(qd) + p.l2 * np.cos(qd + q2),
                    p.l1 * np.sin(qd) + p.l2 * np.sin(qd + q2)], axis=1)  # fmt: skip
    cos = np.sum(tip * ref, axis=1) / (np.linalg.norm(tip, axis=1) * np.linalg.norm(ref, axis=1))
    arc = 1e3 * p.r * np.arccos(np.clip(cos, -1.0, 1.0))
    np.testing.assert_allclose(e, arc, rtol=1e-6, atol=1e-6)


def test_a_urdf_plants_surface_error_is_the_tools_distance_from_the_references():
    cfg = mf.scenario("ur5-table").replace(duration=0.3, record_every=500)
    r = mf.simulate(cfg.with_value("controller.law", "pd"))
    e, unit = cmp._surface_error(r, cfg)
    assert unit == "mm" and e[0] == pytest.approx(0.0, abs=1e-9) and e.max() > 1e-3
    robot = mf.RigidBodyModel("robot:ur5", "tool0")
    tracked, (dep,) = _core.urdf_joints(cfg._for_core())
    offset = cfg.plant.surface.offset
    for row in range(len(r)):
        qd = r.q[row].copy()
        qd[tracked] = r.desired[row]

        def height(x, qd=qd):
            qd[dep] = x
            return robot.tip_position(qd)[2] - offset

        # the reference's dependent joint, where the tip meets the plane: by bisection
        a, b = r.q[row, dep] - 0.1, r.q[row, dep] + 0.1
        assert height(a) * height(b) < 0
        for _ in range(60):
            m = 0.5 * (a + b)
            a, b = (m, b) if height(a) * height(m) > 0 else (a, m)
        height(0.5 * (a + b))
        expected = 1e3 * np.linalg.norm(robot.tip_position(r.q[row]) - robot.tip_position(qd))
        assert e[row] == pytest.approx(expected, abs=1e-6)


def test_the_metrics_of_a_run():
    r = mf.simulate(PAPER.with_value("controller.law", "pd"))
    m = cmp.run_metrics(r, PAPER)
    kept = r.t >= r.t[-1] / 3
    force = 2 * PAPER.plant.r * np.abs(r.e_lam[kept, 0])
    assert m["force_max"] == pytest.approx(force.max(), rel=1e-12)
    assert m["force_rms"] == pytest.approx(np.sqrt(np.mean(force**2)), rel=1e-12)
    tau = r.tau[kept]
    assert m["tau_rms"] == pytest.approx(np.sqrt(np.mean(np.sum(tau**2, axis=1))), rel=1e-12)
    t = r.t[kept]
    rate = np.abs(np.diff(tau, axis=0)).sum() / (t[-1] - t[0])
    assert m["chattering_rate"] == pytest.approx(rate, rel=1e-12)


def test_a_law_that_states_no_bound_says_so():
    res = small()
    cols = res.columns
    row = {law: i for i, law in enumerate(cols["law"])}
    assert math.isnan(cols["within_bounds"][row["pd"]])
    assert math.isnan(cols["within_bounds"][row["computed-torque"]])
    assert 0.0 <= cols["within_bounds"][row["robust"]] <= 1.0
    text = res.text()
    assert text.count("none stated") == 2
    assert list(cols["diverged"]) == [0.0, 0.0, 0.0]


def test_the_table_is_saved_and_the_figure_drawn(tmp_path):
    res = small(laws="pd,robust")
    out = res.save(tmp_path / "t.csv")
    rows = list(csv.reader(out.open()))
    assert rows[0] == list(cmp.COLUMNS)
    assert [r[0] for r in rows[1:]] == ["pd", "robust"]
    fig = res.plot(tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 10_000
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 2
    with pytest.raises(mf.FileError):
        res.save(tmp_path / "t.txt")
    assert not (tmp_path / "t.txt").exists()


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"laws": "robust,fuzzy"}, "laws"),
        ({"laws": ""}, "laws"),
        ({"laws": ["pd", "pd"]}, "laws"),
        ({"runs": 0}, "runs"),
        ({"workers": 0}, "workers"),
        ({"study_duration": 0.0}, "study_duration"),
        ({"payload": -1.0}, "payload"),
        ({"offset": math.inf}, "offset"),
    ],
)
def test_bad_arguments_are_refused_before_any_run(kwargs, field):
    with pytest.raises(mf.ConfigError) as info:
        cmp.compare(PAPER, **kwargs)
    assert info.value.field == field


def test_a_nonholonomic_plant_is_refused():
    with pytest.raises(mf.ConfigError, match="nonholonomic"):
        cmp.compare("paper-nonholonomic")
    with pytest.raises(mf.ConfigError, match="no such|unknown scenario"):
        cmp.compare("no-such-scenario")


def test_a_studys_further_metrics_need_columns_of_their_own():
    spec = Study(base=PAPER, runs=1, metrics=RunMetrics(("rms_e",), cmp.run_metrics))
    with pytest.raises(mf.ConfigError, match="rms_e"):
        spec.check()


def test_the_sampled_runs_at_each_control_period():
    res = small(laws="pd,computed-torque", runs=1, periods=[1e-3, 2e-3])
    assert res.periods == (1e-3, 2e-3)
    assert list(res.sampled["law"]) == ["pd", "computed-torque"]
    for i, law in enumerate(["pd", "computed-torque"]):
        for p in res.periods:
            cfg = PAPER.with_value("controller.law", law).replace(
                mode="sampled", control_period=p, duration=0.6, signals=res.runs[law].config.signals
            )
            run = mf.simulate(cfg)
            assert res.sampled[f"status@{p:g}"][i] == "ok"
            assert res.sampled[f"max_e@{p:g}"][i] == cmp.run_metrics(run, cfg)["surface_max"]
    assert "sampled mode" in res.text() and "0.002" in res.text()
    with pytest.raises(mf.ConfigError) as info:
        small(periods=[1e-3, -1.0])
    assert info.value.field == "periods"


def test_the_pages_tables_come_from_the_commands_printed_above_them():
    """docs/comparison.md: each table follows the command that printed it, a command
    the command line takes, whose figure is the page's; its rows are laws of the core."""
    import shlex
    import sys
    from pathlib import Path

    from motionforce.cli import _parser

    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "tools"))
    try:
        make = importlib.import_module("make_comparison")
    finally:
        sys.path.pop(0)
    page = (root / "docs" / "comparison.md").read_text(encoding="utf-8")
    blocks = make.commands(page)
    assert {shlex.split(c)[2] for c, _ in blocks} == {"ur5-table", "paper-holonomic-robust"}
    for command, printed in blocks:
        args = _parser().parse_args(shlex.split(command)[1:])
        assert args.command == "compare"
        if args.plot:
            assert (root / args.plot).is_file() and f"]({Path(args.plot).name})" in page
        lines = printed.splitlines()
        assert lines[0].startswith(f"{args.scenario}: ") and "task run" in lines[1]
        rows = [line.split()[0] for line in lines[3:] if not line.startswith(" ")]
        rows = rows[: rows.index("sampled")] if "sampled" in rows else rows
        assert rows and set(rows) <= set(cmp.laws()), rows


def test_a_robot_on_a_wheeled_base_is_compared_in_its_joints():
    """A mixed plant's tool moves with its base, which the tracked joints do not give:
    its error is the joints', and its start (the base's) stays where it is."""
    cfg = mf.scenario("tiago-wipe")
    assert cfg.holonomic and cmp._rolls(cfg) and not cmp._on_a_path(cfg)
    unc = cmp._uncertainty(cfg)
    assert unc.payload == "plant.payload" and unc.offset is None
    fixed = mf.scenario("ur5-table")
    assert not cmp._rolls(fixed) and cmp._on_a_path(fixed)
    assert cmp._uncertainty(fixed).offset == "plant.surface.offset"


def test_a_law_the_core_lists_but_refuses_for_the_plant_is_left_out_with_a_note(monkeypatch):
    monkeypatch.setattr(cmp, "laws", lambda: ("pd", "not-built"))
    res = cmp.compare(PAPER, runs=1, study_duration=0.3)
    assert list(res.columns["law"]) == ["pd"]
    assert any(n.startswith("not compared, refused for this plant: not-built (") for n in res.notes)
    with pytest.raises(mf.ConfigError) as info:  # named, it is an error
        cmp.compare(PAPER, laws="not-built", runs=1)
    assert info.value.field == "controller.law"
    monkeypatch.setattr(cmp, "laws", lambda: ("not-built",))
    with pytest.raises(mf.ConfigError, match="no law of the core runs on this plant"):
        cmp.compare(PAPER, runs=1)
