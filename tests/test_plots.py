"""Pictures are written, readable and of the documented size."""

import math

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest

from wedgerig import metrics, plots

F_HZ, A, DELTA = 5.47, 5e-3, 7e-3
T_START, CYCLES, DISCARD = 0.2, 4, 1


def run_frame(k=2.6e6, f_f=2e3):
    """A Coulomb + spring loop in the plots' column convention."""
    t = np.arange(0.0, T_START + CYCLES / F_HZ, 1 / 2000.0)
    w = 2 * math.pi * F_HZ
    on = t >= T_START
    tau = np.clip(t - T_START, 0.0, None)
    u = DELTA + A * np.sin(w * tau) * on
    v = A * w * np.cos(w * tau) * on
    return pd.DataFrame(
        {
            "time_s": t,
            "drive_disp_m": u,
            "drive_vel_m_s": v,
            "contact_force_n": k * (u - DELTA) + f_f * np.sign(v),
            "wedge_fl_normal_n": 1e4 + 1e3 * np.sin(w * t),
            "wedge_fr_normal_n": 1e4 - 1e3 * np.sin(w * t),
            "wedge_fl_z_m": -u / 2,
        }
    )


def read_png(path, width_in, height_in):
    assert path.is_file() and path.stat().st_size > 0
    img = mpimg.imread(path)
    assert img.shape[:2] == (round(height_in * plots.DPI), round(width_in * plots.DPI))
    return img


def has_colour(img, hex_colour, tol=0.02):
    rgb = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)]) / 255.0
    return bool(np.any(np.all(np.abs(img[..., :3] - rgb) < tol, axis=-1)))


def test_plot_loops_writes_png_with_steady_and_transient(tmp_path):
    df = run_frame()
    mask = metrics.steady_mask(df["time_s"].to_numpy(), T_START, F_HZ, CYCLES, DISCARD)
    out = plots.plot_loops(df, tmp_path / "sub" / "loops.png", "loops", mask, DELTA)
    assert out == tmp_path / "sub" / "loops.png"
    img = read_png(out, *plots.FIGSIZE["loops"])
    assert has_colour(img, "#1f77b4")  # steady, tab:blue
    assert has_colour(img, "#bfbfbf")  # transient, grey 0.75


def test_plot_loops_without_mask_and_bad_mask(tmp_path):
    df = run_frame()
    read_png(plots.plot_loops(df, tmp_path / "a.png", "all steady"), *plots.FIGSIZE["loops"])
    with pytest.raises(ValueError, match="steady_mask"):
        plots.plot_loops(df, tmp_path / "b.png", "x", steady_mask=np.ones(3, dtype=bool))
    with pytest.raises(KeyError, match="contact_force_n"):
        plots.plot_loops(df.drop(columns="contact_force_n"), tmp_path / "c.png", "x")


def test_plot_time_histories_grows_with_panels(tmp_path):
    df = run_frame()
    w, h = plots.FIGSIZE["time"]
    read_png(plots.plot_time_histories(df, tmp_path / "t2.png", "two"), w, 2 * h)
    extra = [["wedge_fl_normal_n", "wedge_fr_normal_n"], "wedge_fl_z_m"]
    read_png(plots.plot_time_histories(df, tmp_path / "t4.png", "four", extra), w, 4 * h)


def test_plot_overlay_three_runs(tmp_path):
    runs = {"A": run_frame(f_f=1e3), "B": run_frame(f_f=2e3), "C": run_frame(k=1.8e6)}
    masks = {
        k: metrics.steady_mask(df["time_s"].to_numpy(), T_START, F_HZ, CYCLES, DISCARD)
        for k, df in runs.items()
    }
    out = plots.plot_overlay(runs, tmp_path / "overlay.png", "A/B/C", masks, DELTA)
    img = read_png(out, *plots.FIGSIZE["overlay"])
    # default colour cycle: A blue, B orange, C green
    for colour in ("#1f77b4", "#ff7f0e", "#2ca02c"):
        assert has_colour(img, colour)
    with pytest.raises(ValueError):
        plots.plot_overlay({}, tmp_path / "none.png", "none")


def test_plot_ride_vs_speed_draws_each_group_and_marks_derailments(tmp_path):
    def row(v, derailed=0):
        return {
            "speed_kmh": v,
            "derailed": derailed,
            "sperling_wz_vertical_max": 2.0 + v / 50,
            "sperling_wz_lateral_max": 2.5,
            "wheel_lift_share_max": 0.01 * v / 10,
            "lv_2m_max": 0.5,
            "nadal_limit": 1.35,
        }

    groups = {"class 4": [row(40), row(20), row(60, 1)], "class 5": [row(20), row(40)]}
    out = plots.plot_ride_vs_speed(groups, tmp_path / "ride.png", "ride")
    img = read_png(out, *plots.FIGSIZE["loops"])
    # one colour per group (the default cycle's first two)
    assert has_colour(img, "#1f77b4") and has_colour(img, "#ff7f0e")


def test_plot_lockup_vs_amplitude_draws_each_friction_set(tmp_path):
    def row(a, locked):
        return {
            "amplitude_mm": a,
            "wheel_unloading_max": 0.05 * a,
            "wedges_locked": locked,
            "wedge_column_slip_mm_max": 0.3 * a,
            "wedge_slope_slip_mm_max": 0.1 * a,
        }

    groups = {"paper": [row(2.0, 1), row(0.5, 3)], "held": [row(0.5, 8), row(2.0, 0)]}
    out = plots.plot_lockup_vs_amplitude(groups, tmp_path / "lockup.png", "lock-up", "twist, mm")
    img = read_png(out, *plots.FIGSIZE["loops"])
    assert has_colour(img, "#1f77b4") and has_colour(img, "#ff7f0e")
