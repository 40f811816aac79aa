"""Design studies: expansion of study files, validation before any run, local and Dask runs
giving the same table, resuming a killed study, failed cases, the shipped studies."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import wedgerig.run
from wedgerig import load_scenario, study
from wedgerig.scenario import ScenarioError
from wedgerig.study import StudyError, list_studies, load_study, run_study

#: two cycles, the first discarded: a case in well under a second
SHORT = {"excitation.cycles": 2, "excitation.discard_cycles": 1}
SHORT_TOML = "[overrides]\nexcitation.cycles = 2\nexcitation.discard_cycles = 1\n"


def write(tmp_path: Path, text: str, name: str = "my-study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    # everything but the timing metrics
    return df.drop(columns=list(study.TIMING_METRICS)).reset_index(drop=True)


# --- expansion -----------------------------------------------------------

GRID = """
name = "grid"
bases = ["vertical-unloaded", "lateral-unloaded"]

[overrides]
excitation.cycles = 3
excitation.discard_cycles = 1

[[sweep]]
wedge.angle_deg = {start = 30, stop = 60, num = 3}

[[sweep]]
"contact.wedge_bolster.mu_static" = [0.12, 0.30]
contact.wedge_bolster.mu_sliding = [0.10, 0.25]
labels = ["low", "high"]
"""


def test_grid_of_a_range_and_a_zip_over_two_bases(tmp_path):
    st = load_study(write(tmp_path, GRID))
    assert st.name == "grid"
    assert st.keys == (
        "wedge.angle_deg",
        "contact.wedge_bolster.mu_static",
        "contact.wedge_bolster.mu_sliding",
    )
    # bases outermost, then the first block slowest, the zipped keys together
    assert len(st.cases) == 2 * 3 * 2
    got = [
        (c.base, c.values["wedge.angle_deg"], c.values["contact.wedge_bolster.mu_sliding"])
        for c in st.cases
    ]
    want = [
        (b, a, mu)
        for b in ("vertical-unloaded", "lateral-unloaded")
        for a in (30.0, 45.0, 60.0)
        for mu in (0.10, 0.25)
    ]
    assert got == want
    for c in st.cases:
        mu0 = c.values["contact.wedge_bolster.mu_static"]
        assert mu0 == {0.10: 0.12, 0.25: 0.30}[c.values["contact.wedge_bolster.mu_sliding"]]
        # the scenario is base + overrides + values
        assert c.scenario == load_scenario(c.base).replace({**st.overrides, **c.values})
        assert c.overrides == {**st.overrides, **c.values}
        assert c.scenario.get("excitation.cycles") == 3
        assert c.label.endswith("low" if mu0 == 0.12 else "high")
        assert c.label.startswith(f"angle_deg={c.values['wedge.angle_deg']:g}, ")
    assert [c.index for c in st.cases] == list(range(12))


def test_ids_are_unique_and_stable_and_follow_the_inputs(tmp_path):
    path = write(tmp_path, GRID)
    ids = [c.id for c in load_study(path).cases]
    assert len(set(ids)) == len(ids)
    assert ids == [c.id for c in load_study(path).cases]
    assert all(i.startswith(("vertical-unloaded__angle_deg=", "lateral-unloaded__")) for i in ids)
    # an override changes what every case computes, so every id
    longer = [c.id for c in load_study(path, overrides={"excitation.cycles": 4}).cases]
    assert not set(longer) & set(ids)
    # labels do not
    relabelled = write(tmp_path, GRID.replace('"low", "high"', '"A", "B"'), "other.toml")
    assert [c.id for c in load_study(relabelled).cases] == ids


def test_ranges_by_step_integers_and_a_base_file_next_to_the_study(tmp_path):
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub", 'name = "mine"\n[wedge]\nangle_deg = 50.0\n', "mine.toml")
    path = write(
        tmp_path / "sub",
        'base = "mine.toml"\n'
        "[[sweep]]\n"
        "excitation.cycles = {start = 3, stop = 7, step = 2}\n"
        "[[sweep]]\n"
        "wedge.toe_deg = {start = -0.5, stop = 0.5, step = 0.25}\n",
    )
    st = load_study(path)
    cycles = sorted({c.values["excitation.cycles"] for c in st.cases})
    assert cycles == [3, 5, 7] and all(isinstance(x, int) for x in cycles)
    assert [c.values["wedge.toe_deg"] for c in st.cases[:5]] == [-0.5, -0.25, 0.0, 0.25, 0.5]
    assert len(st.cases) == 15
    assert all(c.scenario.get("wedge.angle_deg") == 50.0 for c in st.cases)
    # no sweep at all: one case per base
    assert len(load_study(write(tmp_path, 'bases = ["vertical-unloaded"]\n')).cases) == 1


BAD = {
    "out of range": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.angle_deg = [30.0, 95.0]\n',
        ["case 2 of 2", "'wedge.angle_deg'", "95.0", "out of range"],
    ),
    "unknown swept key": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.angel_deg = [30.0]\n',
        ["case 1 of 1", "'wedge.angel_deg'", "unknown key"],
    ),
    "unknown override": (
        'base = "vertical-unloaded"\n[overrides]\nexcitation.cycle = 2\n',
        ["[overrides]", "'excitation.cycle'"],
    ),
    "cross-key rule": (
        'base = "vertical-unloaded"\n[overrides]\nexcitation.discard_cycles = 3\n'
        "[[sweep]]\nexcitation.cycles = [6, 3]\n",
        ["case 2 of 2", "discard_cycles"],
    ),
    "wrong type": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.toe_deg = ["one"]\n',
        ["case 1 of 1", "'wedge.toe_deg'", "wrong type"],
    ),
    "zip lengths differ": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.toe_deg = [0.0, 1.0]\n'
        "wedge.angle_deg = [45.0]\n",
        ["[[sweep]] block 1", "'wedge.toe_deg'", "same number of values"],
    ),
    "bad range": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.toe_deg = {start = 0, stop = 1, step = 0}\n',
        ["'wedge.toe_deg'", "step"],
    ),
    "not a list": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.toe_deg = 1.0\n',
        ["'wedge.toe_deg'", "list of values"],
    ),
    "swept twice": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.toe_deg = [0.0]\n'
        "[[sweep]]\nwedge.toe_deg = [1.0]\n",
        ["'wedge.toe_deg'", "blocks 1 and 2"],
    ),
    "labels": (
        'base = "vertical-unloaded"\n[[sweep]]\nwedge.toe_deg = [0.0, 1.0]\nlabels = ["A"]\n',
        ["labels", "2 strings"],
    ),
    "unknown top-level key": (
        'base = "vertical-unloaded"\n[[sweeps]]\nwedge.toe_deg = [0.0]\n',
        ["'sweeps'", "did you mean 'sweep'"],
    ),
    "no base": ("[[sweep]]\nwedge.toe_deg = [0.0]\n", ["no base scenario"]),
    "unknown base": ('base = "vertical-nonsense"\n', ["base 'vertical-nonsense'"]),
    "toml syntax": ('base = "vertical-unloaded\n', ["TOML syntax error"]),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_study_is_refused_before_any_case_runs(tmp_path, monkeypatch, name):
    text, expected = BAD[name]
    path = write(tmp_path, text, "bad.toml")

    def no_run(*args, **kwargs):
        raise AssertionError("a case ran")

    monkeypatch.setattr(study, "_run_case", no_run)
    out = tmp_path / "out"
    with pytest.raises(StudyError) as err:
        run_study(path, out, workers=1)
    message = str(err.value)
    assert message.startswith(f"study {str(path)!r}: "), message
    for part in expected:
        assert part in message, (part, message)
    assert isinstance(err.value, ScenarioError) and err.value.file == str(path)
    assert not out.exists()


def test_no_such_study():
    with pytest.raises(StudyError, match="no shipped study of that name.*wedge-angle"):
        load_study("no-such-study")


# --- running -------------------------------------------------------------

SMALL = (
    'name = "small"\nbases = ["vertical-unloaded", "lateral-unloaded"]\n'
    + SHORT_TOML
    + '[[sweep]]\nwedge.toe_deg = [-1.0, 1.0]\nlabels = ["A: toe-in", "C: toe-out"]\n'
)


def test_local_pool_and_dask_cluster_give_the_same_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    st = load_study(write(tmp_path, SMALL))
    local = run_study(st, tmp_path / "local", workers=2)
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        dask = run_study(st, tmp_path / "dask", scheduler=cluster.scheduler_address)
    pd.testing.assert_frame_equal(comparable(local), comparable(dask), check_exact=True)

    # the table: one row per case in study order, identity, swept values, metrics, status
    assert list(local["case"]) == [c.id for c in st.cases]
    assert list(local["label"]) == ["A: toe-in", "C: toe-out"] * 2
    assert list(local["base"]) == ["vertical-unloaded"] * 2 + ["lateral-unloaded"] * 2
    assert list(local["wedge.toe_deg"]) == [-1.0, 1.0, -1.0, 1.0]
    assert (local["status"] == "ok").all() and local["error"].isna().all()
    assert list(local.columns[:5]) == ["study", "case", "label", "base", "wedge.toe_deg"]
    assert list(local.columns[-2:]) == ["status", "error"]
    for out in ("local", "dask"):
        on_disk = pd.read_parquet(tmp_path / out / "metrics.parquet")
        pd.testing.assert_frame_equal(comparable(on_disk), comparable(local), check_exact=True)
        assert len(pd.read_csv(tmp_path / out / "metrics.csv")) == 4
        for base in ("vertical-unloaded", "lateral-unloaded"):
            assert (tmp_path / out / f"overlay_{base}.png").stat().st_size > 10_000
    for case, row in zip(st.cases, local.to_dict("records"), strict=True):
        folder = tmp_path / "local" / "cases" / case.id
        m = json.loads((folder / "metrics.json").read_text())
        assert row["energy_per_cycle"] == m["energy_per_cycle"]
        assert row["solver_steps"] == m["solver"]["steps"] > 0
        assert len(pd.read_parquet(folder / "timeseries.parquet")) > 100
        # the case's scenario.toml reruns the same case
        assert load_scenario(folder / "scenario.toml") == case.scenario
    assert not list((tmp_path / "local" / "cases").glob(".tmp-*"))


LONG = """
name = "long"
base = "vertical-unloaded"
[overrides]
excitation.cycles = 16
[[sweep]]
wedge.angle_deg = {start = 35, stop = 60, num = 6}
"""


def test_killed_study_resumes_without_recomputing_finished_cases(tmp_path, monkeypatch):
    path = write(tmp_path, LONG)
    st = load_study(path)
    out = tmp_path / "killed"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "wedgerig", "study", str(path), "--out", str(out)]
    proc = subprocess.Popen([*cmd, "--workers", "1", "--quiet"], env=env, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    try:
        # finished cases only: a case being written sits in a ".tmp-…" folder until renamed
        while not [p for p in out.glob("cases/*/metrics.json") if p.parent.name[0] != "."]:
            assert proc.poll() is None, "the study ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finished = {
        p.parent.name: p.stat().st_mtime_ns
        for p in out.glob("cases/*/metrics.json")
        if not p.parent.name.startswith(".")
    }
    assert 1 <= len(finished) < len(st.cases)
    assert not (out / "metrics.parquet").exists()

    # resume in this process, counting what runs
    ran = []
    real = study._run_case

    def counting(scenario):
        ran.append(next(c.id for c in st.cases if c.scenario == scenario))
        return real(scenario)

    monkeypatch.setattr(study, "_run_case", counting)
    resumed = run_study(path, out, workers=1)
    assert sorted(ran) == sorted(c.id for c in st.cases if c.id not in finished)
    for cid, mtime in finished.items():
        assert (out / "cases" / cid / "metrics.json").stat().st_mtime_ns == mtime
    assert not list((out / "cases").glob(".tmp-*"))

    # the same table as a run that was never interrupted
    monkeypatch.setattr(study, "_run_case", real)
    whole = run_study(path, tmp_path / "whole", workers=2)
    pd.testing.assert_frame_equal(comparable(resumed), comparable(whole), check_exact=True)
    assert (resumed["status"] == "ok").all() and len(resumed) == 6


def test_failed_cases_are_recorded_and_the_others_go_on(tmp_path, monkeypatch):
    # a case the engine cannot integrate (held at a fixed 1 ms step, min_step = max_step),
    # and one case that raises
    path = write(
        tmp_path,
        'base = "vertical-unloaded"\n'
        + SHORT_TOML
        + "[[sweep]]\nwedge.mass_kg = [21.6, 21.0, 20.0]\n",
    )
    st = load_study(path)
    ok, stopped, raising = st.cases
    real = wedgerig.run.simulate

    def flaky(scenario, **kwargs):
        if scenario == raising.scenario:
            raise ScenarioError("scenario '<code>': something went wrong at run time")
        if scenario == stopped.scenario:
            return real(scenario, solver={"min_step": 1e-3, "initial_step": 1e-3}, **kwargs)
        return real(scenario, **kwargs)

    monkeypatch.setattr(wedgerig.run, "simulate", flaky)
    out = tmp_path / "out"
    table = run_study(path, out, workers=1).set_index("case")
    assert list(table.index) == [c.id for c in st.cases]
    assert table.loc[ok.id, "status"] == "ok" and table.loc[ok.id, "k_loading"] > 1e6
    # the numerical failure is a result: its folder holds the samples up to the failure
    assert table.loc[stopped.id, "status"] == "failed"
    assert "simulation stopped" in table.loc[stopped.id, "error"]
    assert json.loads((out / "cases" / stopped.id / "metrics.json").read_text())["status"] == (
        "failed"
    )
    # the exception is recorded with its traceback, and has no folder
    assert table.loc[raising.id, "status"] == "failed"
    assert table.loc[raising.id, "error"].startswith("ScenarioError: ")
    assert "went wrong at run time" in table.loc[raising.id, "error"]
    assert "Traceback" in (out / "errors" / f"{raising.id}.txt").read_text()
    assert not (out / "cases" / raising.id).exists()
    assert len(pd.read_csv(out / "metrics.csv")) == 3

    # the next run tries the raising case again, and only that one
    monkeypatch.setattr(wedgerig.run, "simulate", real)
    before = (out / "cases" / stopped.id / "metrics.json").stat().st_mtime_ns
    again = run_study(path, out, workers=1).set_index("case")
    assert again.loc[raising.id, "status"] == "ok"
    assert not (out / "errors" / f"{raising.id}.txt").exists()
    assert (out / "cases" / stopped.id / "metrics.json").stat().st_mtime_ns == before


# --- the shipped studies -------------------------------------------------

SHIPPED = {
    "wedge-angle": {"wedge.angle_deg": [30.0, 45.0, 60.0]},
    "toe": {"wedge.toe_deg": [-1.0, 0.0, 1.0]},
    "mu-side-frame": {
        "contact.wedge_side_frame.mu_static": [0.225, 0.30, 0.375],
        "contact.wedge_side_frame.mu_sliding": [0.1875, 0.25, 0.3125],
    },
    "mu-bolster": {
        "contact.wedge_bolster.mu_sliding": [0.10, 0.25],
        "contact.wedge_bolster.mu_static": [0.12, 0.30],
    },
}


def test_shipped_studies_load_and_sweep_the_papers_values():
    shipped = [name for name, _ in list_studies()]
    assert set(SHIPPED) <= set(shipped)
    for name in shipped:
        # every shipped study validates, each case with a label and a distinct id
        st = load_study(name)
        assert st.cases and len({c.id for c in st.cases}) == len(st.cases)
        assert all(c.label for c in st.cases)
    base = load_scenario()
    for name, values in SHIPPED.items():
        st = load_study(name)
        assert st.bases == ("vertical-unloaded", "lateral-unloaded")
        assert st.keys == tuple(values)
        n = len(next(iter(values.values())))
        assert len(st.cases) == 2 * n
        for i, case in enumerate(st.cases):
            for key, vals in values.items():
                assert case.scenario.get(key) == pytest.approx(vals[i % n])
            assert case.label.startswith("ABC"[i % n] + ":")
    # the side-frame coefficients are Table 3's scaled by 0.75 / 1 / 1.25, both together
    for case, f in zip(load_study("mu-side-frame").cases, (0.75, 1.0, 1.25), strict=False):
        for key in ("mu_static", "mu_sliding"):
            k = f"contact.wedge_side_frame.{key}"
            assert case.scenario.get(k) == pytest.approx(f * base.get(k))
    # the bolster coefficients keep Table 3's static/sliding ratio
    for case in load_study("mu-bolster").cases:
        mu0 = case.scenario.get("contact.wedge_bolster.mu_static")
        assert mu0 == pytest.approx(1.2 * case.scenario.get("contact.wedge_bolster.mu_sliding"))


def test_a_shipped_study_runs_shortened_to_one_case(tmp_path):
    st = load_study("toe", overrides=SHORT)
    one = st.select([st.cases[0].id])
    table = run_study(one, tmp_path / "toe", workers=2)
    assert list(table["case"]) == [st.cases[0].id]
    assert table.loc[0, "status"] == "ok" and table.loc[0, "wedge.toe_deg"] == -1.0
    assert table.loc[0, "label"] == "A: 1° toe-in"
    assert (tmp_path / "toe" / "overlay_vertical-unloaded.png").is_file()
    assert not (tmp_path / "toe" / "overlay_lateral-unloaded.png").exists()


def test_cli_lists_checks_and_refuses(tmp_path):
    def wedgerig_cli(*args):
        return subprocess.run(
            [sys.executable, "-m", "wedgerig", "study", *args],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
        )

    p = wedgerig_cli()
    assert p.returncode == 0 and all(name in p.stdout for name in SHIPPED)
    p = wedgerig_cli("toe", "--dry-run")
    assert p.returncode == 0, p.stderr
    assert "6 cases, all valid" in p.stdout and "A: 1° toe-in" in p.stdout
    assert not (tmp_path / "results").exists()
    write(tmp_path, BAD["out of range"][0], "bad.toml")
    p = wedgerig_cli("bad.toml")
    assert p.returncode == 2
    assert p.stderr.startswith("wedgerig: study 'bad.toml': case 2 of 2")


def test_a_wagon_study_over_a_parameter_and_the_speed_draws_one_line_per_parameter_set(
    tmp_path, monkeypatch
):
    # the side-bearing preload study sweeps the preload and the speed: its hunting plot has
    # one line per preload, each with the bracket of its own cases (a single bracket over all
    # of them, as before, read the lowest onset of any set against the highest settling
    # speed below it). Fake finished cases: hunting from 60 / 65 / 70 km/h at 11 / 22 / 30 kN
    import wedgerig.plots

    s = load_study("wagon-empty-side-bearing-preload")
    onset = {"preload 11 kN": 60.0, "preload 22 kN": 65.0, "preload 30 kN": 70.0}
    assert {study._set_label(c) for c in s.cases} == set(onset)
    for c in s.cases:
        v = c.scenario.data["track"]["speed_kmh"]
        hunts = v >= onset[study._set_label(c)]
        folder = tmp_path / "cases" / c.id
        folder.mkdir(parents=True)
        m = {"hunting": int(hunts), "hunting_amplitude_m": 6e-3 if hunts else 5e-4}
        (folder / "metrics.json").write_text(json.dumps(m))
    drawn = {}

    def capture(groups, path, title):
        drawn.update(groups)
        return Path(path)

    monkeypatch.setattr(wedgerig.plots, "plot_hunting_groups", capture)
    ok = {c.id for c in s.cases}
    path = study._plot_hunting_base(s, tmp_path, "wagon-empty-critical-speed", ok)
    assert path.name == "hunting_wagon-empty-critical-speed.png"
    assert {k: g[3] for k, g in drawn.items()} == {
        "preload 11 kN": 57.5,
        "preload 22 kN": 62.5,
        "preload 30 kN": 67.5,
    }
    assert all(len(g[0]) == 11 and not any(g[2]) for g in drawn.values())


def test_a_wagon_study_over_an_event_amplitude_draws_its_lockup_map(tmp_path, monkeypatch):
    # the twist lock-up study sweeps three friction sets and the twist: its picture is the
    # lock-up map (lockup_<base>.png), one line per friction set with its four amplitudes in
    # order, not the hunting plot. Fake finished cases whose metrics say their amplitude
    import wedgerig.plots

    s = load_study("wagon-empty-twist-lockup")
    for c in s.cases:
        folder = tmp_path / "cases" / c.id
        folder.mkdir(parents=True)
        a = c.values["track.twist_mm"]
        m = {"wheel_unloading_max": 0.05 * a, "wedges_locked": 8 if a < 2 else 0}
        (folder / "metrics.json").write_text(json.dumps(m))
    drawn = {}

    def capture(groups, path, title, xlabel):
        drawn.update(groups)
        drawn["xlabel"] = xlabel
        return Path(path)

    monkeypatch.setattr(wedgerig.plots, "plot_lockup_vs_amplitude", capture)
    path = study._plot_overlay_base(s, tmp_path, {c.id for c in s.cases}, "wagon-empty-twist")
    assert path.name == "lockup_wagon-empty-twist.png"
    assert drawn.pop("xlabel") == "twist, mm"
    assert set(drawn) == {
        "Table 3 friction",
        "high friction (0.8 / 2.0)",
        "columns held (0.30 / 2.0)",
    }
    for rows in drawn.values():
        amps = sorted(r["amplitude_mm"] for r in rows)
        assert amps == [0.5, 1.0, 2.0, 4.0]
        assert all(
            r["wheel_unloading_max"] == pytest.approx(0.05 * r["amplitude_mm"]) for r in rows
        )
