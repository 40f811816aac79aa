"""Wedge lock-up (``wedgerig.lockup``): the per-cycle stick shares of the column and sloped
faces against cases whose answer is known — synthetic mode series, a frictionless rig (no
face can stick: nothing locks), a rig driven far inside the contacts' elastic range (nothing
can slide: every wedge locks), the paper's baseline stroke (the wedges slide: none locks)."""

from __future__ import annotations

import numpy as np
import pytest

from wedgerig import load_scenario, simulate
from wedgerig.lockup import (
    crossing_edges,
    face_stick,
    locked,
    lockup_metrics,
    periodic_edges,
    slid_distance_m,
    stick_shares,
    stroke_weight,
)

SHORT = {"excitation.cycles": 4, "excitation.discard_cycles": 1}
WEDGES = ("wedge_fl", "wedge_fr", "wedge_rl", "wedge_rr")


def test_face_stick_counts_closed_points_only():
    # 4 points: (stick, stick, slip, open) -> 2 of 3 closed stick; all open -> NaN
    modes = np.array([[1, 0], [1, 0], [2, 0], [0, 0]])
    s = face_stick(modes)
    assert s[0] == pytest.approx(2 / 3)
    assert np.isnan(s[1])


def test_slid_distance_is_the_integral_of_the_slip_speed():
    # 2 mm/s over [0.25, 0.75] s -> 1 mm, with the window's ends between samples
    t = np.linspace(0.0, 1.0, 11)
    assert slid_distance_m(t, np.full_like(t, 2e-3), 0.25, 0.75) == pytest.approx(1e-3)
    # a linear speed 0 -> 4 mm/s over 1 s: the trapezoid is exact, 2 mm; over [0.5, 1], 1.5 mm
    v = 4e-3 * t
    assert slid_distance_m(t, v, 0.0, 1.0) == pytest.approx(2e-3)
    assert slid_distance_m(t, v, 0.5, 1.0) == pytest.approx(1.5e-3)
    # NaN samples count 0; a window outside the samples, or shapes that differ, raise
    assert slid_distance_m(t, np.full_like(t, np.nan), 0.0, 1.0) == 0.0
    with pytest.raises(ValueError, match="outside"):
        slid_distance_m(t, v, 0.5, 1.5)
    with pytest.raises(ValueError, match="same shape"):
        slid_distance_m(t, v[:-1], 0.0, 1.0)


def test_a_stroke_weighted_share_counts_only_while_the_suspension_moves():
    # a face that sticks over the first half of a 1 s cycle while the suspension stands
    # still, and slips over the second half while it moves: 0.5 of the time, 0 of the
    # stroke; a weight of 1 everywhere is the time share; no weight at all counts 0
    t = np.linspace(0.0, 1.0, 200_001)
    stick = (t < 0.5).astype(float)
    moving = (t >= 0.5).astype(float)
    assert stick_shares(t, stick, [0.0, 1.0])[0] == pytest.approx(0.5, abs=1e-4)
    assert stick_shares(t, stick, [0.0, 1.0], moving)[0] == pytest.approx(0.0, abs=1e-4)
    assert stick_shares(t, stick, [0.0, 1.0], np.ones_like(t))[0] == pytest.approx(0.5, abs=1e-4)
    assert stick_shares(t, stick, [0.0, 1.0], np.zeros_like(t))[0] == 0.0
    # the weight from a spring's force: |dF/dt| of a ramp 0 -> 1 kN over [0.5, 1] s
    w = stroke_weight(t, np.clip(2e3 * (t - 0.5), 0.0, None))
    assert w[t > 0.6].mean() == pytest.approx(2e3, rel=1e-6)
    assert w[t < 0.4].max() == 0.0
    with pytest.raises(ValueError, match="≥ 0"):
        stick_shares(t, stick, [0.0, 1.0], -moving)
    # lockup_metrics with weights: the stroke shares decide the lock
    sticks = {"a": {"column": np.ones_like(t), "slope": stick}}
    m = lockup_metrics(t, sticks, [0.0, 1.0], weights={"a": moving})
    assert m["a_slope_stick_share"] == pytest.approx(0.5, abs=1e-4)
    assert m["a_slope_stroke_stick_share"] == pytest.approx(0.0, abs=1e-4)
    assert m["a_column_stroke_stick_share"] == pytest.approx(1.0)
    assert m["wedges_locked"] == 0


def test_stick_share_of_a_known_duty_cycle():
    # a face that sticks over the first 30 % of each 0.2 s cycle: share 0.3 in every cycle,
    # independent of where the samples fall (trapezoids on a fine grid)
    t = np.linspace(0.0, 1.0, 100_001)
    stick = ((t % 0.2) < 0.06).astype(float)
    edges = periodic_edges(0.0, 5.0, 0, 5)
    shares = stick_shares(t, stick, edges)
    assert shares.shape == (5,)
    assert np.allclose(shares, 0.3, atol=1e-4)
    # an open face (NaN) counts as not sticking
    assert stick_shares(t, np.full_like(t, np.nan), edges) == pytest.approx(np.zeros(5))


def test_locked_needs_both_faces():
    assert list(locked([1.0, 1.0, 0.5], [1.0, 0.5, 1.0])) == [True, False, False]
    with pytest.raises(ValueError, match="threshold"):
        locked([1.0], [1.0], threshold=0.0)


def test_crossing_edges_of_a_sine_are_its_periods():
    t = np.linspace(0.0, 1.0, 10_001)
    e = crossing_edges(t, np.sin(2 * np.pi * 4.0 * t - 0.3))
    assert np.allclose(np.diff(e), 0.25, atol=1e-6)


def test_cycles_outside_the_samples_are_refused():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="outside the samples"):
        stick_shares(t, np.ones_like(t), [0.5, 1.5])


def _rig(**keys):
    sc = load_scenario("vertical-unloaded", overrides=SHORT)
    for k, v in keys.items():
        sc = sc.set(k, v)
    r = simulate(sc)
    assert r.error is None
    return r.metrics


def test_frictionless_wedges_never_lock():
    # μ = 0 on both faces: a closed contact has no friction limit to stick within, so every
    # closed point slips and no face sticks at all
    zero = {
        f"contact.{i}.{k}": 0.0
        for i in ("wedge_bolster", "wedge_side_frame")
        for k in ("mu_static", "mu_sliding")
    }
    m = _rig(**zero)
    assert m["lockup_cycles"] == 3
    assert m["wedges_locked"] == 0
    for w in WEDGES:
        assert m[f"{w}_column_stick_share"] == 0.0
        assert m[f"{w}_slope_stick_share"] == 0.0
        assert m[f"{w}_lockup_share"] == 0.0


def test_a_stroke_inside_the_contacts_elastic_range_locks_every_wedge():
    # a 1 µm stroke: the four column points' stick springs (4 × 58 MN/m) need 0.23 kN to
    # follow it, far below μ_s·N on the column (0.3 × ~1.7 kN): both faces stick throughout
    m = _rig(**{"excitation.amplitude_mm": 0.001})
    assert m["wedges_locked"] == 4
    for w in WEDGES:
        assert m[f"{w}_column_stick_share_min"] >= 0.99
        assert m[f"{w}_slope_stick_share_min"] >= 0.99
    # locked, the suspension is rigid: the contact force rises with the contacts' stiffness
    # (hundreds of MN/m), not the wedge springs' (4 × 0.52 MN/m)
    assert m["k_loading"] > 100 * 4 * 0.52e6


def test_the_paper_stroke_slides_the_column_faces():
    # the baseline ±5 mm stroke: the wedges slide on their columns most of each cycle
    m = _rig()
    assert m["wedges_locked"] == 0
    for w in WEDGES:
        assert m[f"{w}_column_stick_share"] < 0.2
        assert m[f"{w}_lockup_share"] == 0.0


def test_lockup_metrics_names_and_counts():
    t = np.linspace(0.0, 1.0, 1001)
    one, zero = np.ones_like(t), np.zeros_like(t)
    sticks = {"a": {"column": one, "slope": one}, "b": {"column": one, "slope": zero}}
    m = lockup_metrics(t, sticks, [0.0, 0.5, 1.0], prefix="bogie1_")
    assert m["bogie1_wedges_locked"] == 1
    assert m["bogie1_a_lockup_share"] == 1.0
    assert m["bogie1_b_lockup_share"] == 0.0
    assert m["bogie1_lockup_cycles"] == 2
