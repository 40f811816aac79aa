"""The command line end to end, and bad input refused before any work."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import matplotlib.image as mpimg
import pandas as pd
import pytest

from wedgerig import load_scenario, simulate
from wedgerig.run import write_results


def wedgerig(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    return subprocess.run(
        [sys.executable, "-m", "wedgerig", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )


SHORT_TOML = """
name = "short"
[excitation]
cycles = 3
discard_cycles = 1
"""


def test_run_writes_the_results_folder(tmp_path):
    (tmp_path / "short.toml").write_text(SHORT_TOML)
    p = wedgerig("run", "short.toml", "--out", "res", "--csv", "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "k_loading" in p.stdout and "Xia" in p.stdout and "real time" in p.stdout
    res = tmp_path / "res"
    ts = pd.read_parquet(res / "timeseries.parquet")
    for col in ("time_s", "drive_disp_m", "contact_force_n", "actuator_fz_n", "dissipated_j"):
        assert col in ts.columns
    assert len(pd.read_csv(res / "timeseries.csv")) == len(ts)
    m = json.loads((res / "metrics.json").read_text())
    for key in (
        "k_loading",
        "k_unloading",
        "xia_k_loading",
        "xia_k_unloading",
        "energy_per_cycle",
        "energy_balance_error",
        "simulated_time",
        "wall_time",
        "real_time_factor",
        "solver",
    ):
        assert key in m, key
    assert m["status"] == "ok"
    assert m["solver"]["steps"] > 0
    # the resolved scenario reloads to the same parameters and records the version
    text = (res / "scenario.toml").read_text()
    assert "wedgerig_version" in text
    assert load_scenario(res / "scenario.toml").get("excitation.cycles") == 3
    for png in ("loops.png", "time_histories.png"):
        img = mpimg.imread(res / png)
        assert img.shape[0] > 100 and img.shape[1] > 100


def test_defaults_prints_the_full_default_scenario(tmp_path):
    p = wedgerig("defaults", cwd=tmp_path)
    assert p.returncode == 0
    d = tomllib.loads(p.stdout)
    assert d["wedge"]["angle_deg"] == 45.0
    assert d["contact"]["wedge_side_frame"]["mu_static"] == 0.30


def test_list_shows_the_shipped_scenarios(tmp_path):
    p = wedgerig("list", cwd=tmp_path)
    assert p.returncode == 0
    assert "vertical-unloaded" in p.stdout


BAD = [
    ("[wedge]\nangel_deg = 30.0\n", "wedge.angel_deg", "angle_deg"),
    ('[wedge]\nangle_deg = "steep"\n', "wedge.angle_deg", "steep"),
    ("[wedge]\nangle_deg = 95.0\n", "wedge.angle_deg", "90"),
    ("[wedge]\nangle_deg = 0.0\n", "wedge.angle_deg", "0"),
    ("[bolster]\nmass_kg = -596.0\n", "bolster.mass_kg", "-596"),
    ("[wedge_spring]\nkzz_kn_per_m = -520.0\n", "wedge_spring.kzz_kn_per_m", "-520"),
    ("[wedge_spring]\nkbeta_knm_per_rad = 5.0\n", "wedge_spring", "positive definite"),
    ("[excitation]\ncycles = 0\n", "excitation.cycles", "0"),
    # the three: ran for minutes (the first two) or printed a traceback (the third)
    ("[contact.wedge_bolster]\nstiffness_mn_per_m = 1e9\n", "stiffness_mn_per_m", "solid steel"),
    ("[wedge]\nangle_deg = 89.9\n", "wedge.angle_deg", "cannot fit a bogie"),
    ("[solver]\nmax_step_s = 1e-300\n", "solver.max_step_s", "1e-06 <= value"),
]


@pytest.mark.parametrize("body,key,needle", BAD)
def test_bad_input_is_refused_with_file_key_value_and_range(tmp_path, body, key, needle):
    (tmp_path / "bad.toml").write_text(body)
    p = wedgerig("run", "bad.toml", "--out", "res", "--quiet", cwd=tmp_path)
    assert p.returncode == 2
    assert "bad.toml" in p.stderr and key in p.stderr and needle in p.stderr, p.stderr
    assert p.stderr.startswith("wedgerig: ") and p.stderr.count("\n") == 1, p.stderr
    assert not (tmp_path / "res").exists()  # refused before any work


def test_engine_refusal_is_one_line_with_exit_2(tmp_path, monkeypatch, capsys):
    from wedgerig import _engine, cli

    def refuse(*args, **kwargs):
        raise ValueError("need 0 < min_step (1e-12) ≤ max_step (1e-300)")

    monkeypatch.setattr(_engine, "Simulator", refuse)
    code = cli.main(["run", "--out", str(tmp_path / "res"), "--quiet", "--no-plots"])
    err = capsys.readouterr().err
    assert code == 2
    assert err == (
        "wedgerig: scenario 'defaults': the engine refused the model: "
        "need 0 < min_step (1e-12) ≤ max_step (1e-300)\n"
    )


def test_unexpected_error_is_one_line_with_exit_1_and_a_traceback_on_request(
    tmp_path, monkeypatch, capsys
):
    from wedgerig import cli, run

    def broken(*args, **kwargs):
        raise RuntimeError("a bug\non two lines")

    monkeypatch.setattr(run, "simulate_model", broken)
    argv = ["run", "--out", str(tmp_path / "res"), "--quiet"]
    monkeypatch.delenv("WEDGERIG_DEBUG", raising=False)
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("wedgerig: failed: RuntimeError: a bug on two lines")
    assert err.count("\n") == 1 and "WEDGERIG_DEBUG=1" in err
    monkeypatch.setenv("WEDGERIG_DEBUG", "1")
    with pytest.raises(RuntimeError, match="a bug"):
        cli.main(argv)


def test_t_end_stops_the_run_early_and_counts_only_whole_cycles(tmp_path):
    # 0.4 s of settling and dwell, then 1 cycle of 1/5.47 s and a part of the next
    p = wedgerig("run", "--t-end", "0.7", "--out", "res", "--quiet", "--no-plots", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    m = json.loads((tmp_path / "res" / "metrics.json").read_text())
    assert m["simulated_time"] == pytest.approx(0.7)
    assert m["steady_cycles"] == 0 and "k_loading" not in m
    p = wedgerig("run", "--t-end", "nan", cwd=tmp_path)
    assert p.returncode == 2 and "'nan' is not a positive number of seconds" in p.stderr


def test_python_api_changes_a_parameter_and_simulates():
    sc = load_scenario().replace({"excitation.cycles": 3, "excitation.discard_cycles": 1})
    steep = sc.set("wedge.angle_deg", 60.0)
    assert steep.get("wedge.angle_deg") == 60.0 and sc.get("wedge.angle_deg") == 45.0
    r = simulate(steep)
    assert r.ok
    assert r.channels["contact_force_n"].to_numpy().max() > 0
    # Xia's eq. 11 for 60°: larger angle, less wedging
    assert r.metrics["xia_k_loading"] < 2.61e6


def test_a_failing_run_reports_when_and_keeps_its_output(tmp_path):
    # a minimum step of 1e-4 s forbids the small steps that the contact impacts need
    sc = load_scenario().replace({"excitation.cycles": 3, "excitation.discard_cycles": 1})
    r = simulate(sc, solver={"min_step": 1e-4, "initial_step": 1e-3})
    assert r.error is not None and "simulation stopped at t =" in r.error
    assert len(r.channels) > 1  # what was computed is kept
    write_results(r, tmp_path / "res", plots=False)
    m = json.loads((tmp_path / "res" / "metrics.json").read_text())
    assert m["status"] == "failed" and "stopped at" in m["error"]


def test_run_with_xia_2d_model_writes_the_same_folder(tmp_path):
    (tmp_path / "short.toml").write_text(SHORT_TOML)
    p = wedgerig("run", "short.toml", "--model", "xia2d", "--out", "res", "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "Xia 2-D model" in p.stdout
    m = json.loads((tmp_path / "res" / "metrics.json").read_text())
    assert m["model"] == "xia2d" and m["k_loading"] > m["k_unloading"] > 0
    ts = pd.read_parquet(tmp_path / "res" / "timeseries.parquet")
    assert {"time_s", "drive_disp_m", "contact_force_n", "xia_state"} <= set(ts.columns)


def test_xia_2d_model_refuses_a_lateral_scenario(tmp_path):
    p = wedgerig("run", "lateral-unloaded", "--model", "xia2d", "--quiet", cwd=tmp_path)
    assert p.returncode == 2
    assert "excitation.direction" in p.stderr and "vertical" in p.stderr


def test_metrics_json_is_strict_json_even_when_a_metric_is_undefined(tmp_path):
    # friction off: nothing is dissipated, so the energy-balance ratio is undefined (NaN)
    sc = load_scenario().replace({"excitation.cycles": 2, "excitation.discard_cycles": 1})
    r = simulate(sc, friction=False)
    r.metrics["energy_balance_error"] = float("nan")
    write_results(r, tmp_path / "res", plots=False)
    text = (tmp_path / "res" / "metrics.json").read_text()
    m = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert m["energy_balance_error"] is None


def test_a_wagon_run_summary_says_what_the_run_was_for():
    # a twist: the wheel unloading and the lock-up with its slid distances, no hunting line
    # (no kick) and no energy balance (a twist is not ideal track); the numbers are the
    # metrics' own
    from wedgerig.cli import _summary

    r = simulate("wagon-empty-twist-small-locked")
    text = _summary(r)
    m = r.metrics
    assert f"ΔQ/Q max {m['wheel_unloading_max']:.3f}" in text
    assert f"lock-up       {m['wedges_locked']} of 8 wedges locked" in text
    assert "hunting" not in text and "energy balance" not in text
    # a curve: no energy balance either (the turning frame works on the bodies), and no
    # lock-up line (no twist or dip)
    r = simulate(load_scenario("wagon-curving").set("track.duration_s", 3.0))
    text = _summary(r)
    assert "energy_balance_error" not in r.metrics
    assert "energy balance" not in text and "lock-up" not in text
    assert "unloading" in text and "curve" in text
