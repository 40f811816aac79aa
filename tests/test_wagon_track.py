"""The wagon over deterministic track inputs (a twist, a dip) and its track metrics: wheel
unloading against the hand value of the twist stiffness, lock-up stiffening the suspension,
Sperling's Wz against the hand formula, Nadal's limit, and the energy of the wagon rolling at
constant speed (the power that keeps the speed equals the dissipation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wedgerig import load_scenario, simulate
from wedgerig.ride import nadal_limit, sperling_weighting, sperling_wz, sperling_wz_sine
from wedgerig.scenario import ScenarioError
from wedgerig.wheelrail.irregularity import IrregularityError, dip, twist

# ---------------------------------------------------------------- the inputs


def test_twist_is_a_cross_level_ramp_and_hold():
    irr = twist(4.0, 5.0, 10.0, 20.0)
    q = irr.at([20.0, 22.5, 25.0, 30.0, 35.0, 37.5, 40.0])
    assert q["cross_level"] * 1e3 == pytest.approx([0.0, 2.0, 4.0, 4.0, 4.0, 2.0, 0.0])
    assert np.all(q["vertical"] == 0.0) and np.all(q["alignment"] == 0.0)
    # the left rail up by c/2, the right one down by c/2
    assert irr.left_vertical_m.max() == pytest.approx(2e-3)
    assert irr.right_vertical_m.min() == pytest.approx(-2e-3)


@pytest.mark.parametrize("rail", ["both", "left", "right"])
def test_a_dip_lowers_the_rail_it_names(rail):
    irr = dip(10.0, 4.0, 20.0, rail)
    mid = irr.at([22.0])
    zl = mid["vertical"][0] + 0.5 * mid["cross_level"][0]
    zr = mid["vertical"][0] - 0.5 * mid["cross_level"][0]
    assert zl == pytest.approx(-0.01 if rail in ("both", "left") else 0.0, abs=1e-12)
    assert zr == pytest.approx(-0.01 if rail in ("both", "right") else 0.0, abs=1e-12)


def test_bad_track_event_keys_are_refused_with_their_name():
    with pytest.raises(ScenarioError, match="track.twist_mm"):
        load_scenario("wagon-empty-twist").set("track.twist_mm", 80.0)
    with pytest.raises(ScenarioError, match="track.dip_rail"):
        load_scenario("wagon-empty-dip").set("track.dip_rail", "middle")
    with pytest.raises(IrregularityError, match="twist_length_m"):
        twist(2.0, 0.0, 1.0, 0.0)


# ---------------------------------------------------------------- the twist, quasi-static

FRICTIONLESS = {
    **{
        f"contact.{i}.{k}": 0.0
        for i in ("wedge_bolster", "wedge_side_frame")
        for k in ("mu_static", "mu_sliding")
    },
    **{
        f"wagon.{k}": 0.0
        for k in (
            "adapter_mu_static",
            "adapter_mu_sliding",
            "centre_bowl_mu_static",
            "centre_bowl_mu_sliding",
            "side_bearing_mu",
        )
    },
}
HIGH = {
    f"contact.{i}.{k}": v
    for i, v in (("wedge_bolster", 0.8), ("wedge_side_frame", 2.0))
    for k in ("mu_static", "mu_sliding")
}
#: 2 mm of cross-level ramped over 5 m, at 7.2 km/h (the ramp takes 2.5 s, five periods of
#: the carbody's roll on its springs: quasi-static)
TWIST_MM, SPEED_KMH, POS_M, RAMP_M = 2.0, 7.2, 10.0, 5.0


def _plateau_run(keys: dict):
    # run until the leading bogie's both wheelsets stand on the full cross-level while the
    # trailing bogie's are still before the ramp: s ∈ [s0 + L − a + b, s0 + a − b]
    sc = (
        load_scenario("wagon-empty-twist")
        .set("track.speed_kmh", SPEED_KMH)
        .set("track.twist_position_m", POS_M)
        .set("track.twist_length_m", RAMP_M)
    )
    for k, v in keys.items():
        sc = sc.set(k, v)
    a = 0.5 * sc.data["wagon"]["bogie_centre_distance_m"]
    b = 0.5 * sc.data["wagon"]["wheelbase_m"]
    v = SPEED_KMH / 3.6
    s_from, s_to = POS_M + RAMP_M - a + b + 1.0, POS_M + a - b
    r = simulate(sc.set("track.duration_s", s_to / v))
    assert r.error is None
    ch = r.channels
    t = ch["time_s"].to_numpy()
    sel = t >= s_from / v
    q0 = r.metrics["wheel_static_load_n"]
    # ΔQ/Q per wheel, averaged over the plateau (the roll's ringing averages out)
    du = {
        f"ws{i}_{s}": float(np.mean((q0 - ch[f"ws{i}_{s}_q_n"].to_numpy()[sel]) / q0))
        for i in range(1, 5)
        for s in "lr"
    }
    return r, du


@pytest.fixture(scope="module")
def plateau():
    return {
        k: _plateau_run(keys)
        for k, keys in (("free", FRICTIONLESS), ("default", {}), ("high", HIGH))
    }


def hand_twist_unloading(data: dict) -> float:
    """ΔQ/Q of the frictionless wagon with one bogie on a cross-level c and the other on 0:
    the bogies' relative roll c/(2e₀) (2e₀ = 1.5 m between the knife edges) splits half and
    half over the two secondary suspensions (equal, in series through the rigid carbody);
    each resists with its roll stiffness — the vertical springs of the two sides at ±y_s,
    2·(k_nest + 2·k_wedge)·y_s², plus the springs' own roll stiffness 2·k_θ,nest + 4·k_θ,wedge —
    in series with the centre bowl's ring of n points of stiffness K at radius r (K·r²·n/2)
    and, beside the ring, constant-contact side bearings k_sb at ±l (2·k_sb·l²; gap bearings
    do not touch); the bogie's two wheelsets take the moment as ±ΔQ at ±e₀."""
    e0 = 0.75
    c = TWIST_MM * 1e-3
    ys = data["side_frame"]["cg_lateral_m"]
    kz = (data["bolster_spring"]["kzz_kn_per_m"] + 2 * data["wedge_spring"]["kzz_kn_per_m"]) * 1e3
    k_roll = (
        2 * kz * ys**2
        + (
            2 * data["bolster_spring"]["ktheta_knm_per_rad"]
            + 4 * data["wedge_spring"]["ktheta_knm_per_rad"]
        )
        * 1e3
    )
    r = data["wagon"]["centre_bowl_radius_m"]
    k_bowl = 100e6 * r**2 * 8 / 2  # the carbody template's 8 points of 100 MN/m
    wg = data["wagon"]
    if wg["side_bearing_type"] == "constant-contact":
        k_sb = wg["side_bearing_stiffness_mn_per_m"] * 1e6
        k_bowl += 2 * k_sb * wg["side_bearing_lateral_m"] ** 2
    k = 1.0 / (1.0 / k_roll + 1.0 / k_bowl)
    moment = k * 0.5 * c / (2 * e0)
    dq = moment / (2 * 2 * e0)
    return dq


def test_frictionless_twist_unloading_matches_the_twist_stiffness():
    # gap side bearings: the bowls' ring stays closed (W/16 = 7.6 kN a point, 76 µm, against
    # the twist's relative roll of 0.24 mrad × 0.178 m = 42 µm). With the default
    # constant-contact ones the preload leaves a point 2.1 kN (21 µm), the ring's one side
    # lifts, and the wagon is softer than the linear hand value: 0.0376 against 0.0415
    # (measured 2026-12-23)
    r, du = _plateau_run({**FRICTIONLESS, "wagon.side_bearing_type": "gap"})
    q0 = r.metrics["wheel_static_load_n"]
    hand = hand_twist_unloading(r.scenario.data) / q0  # 0.040
    # the leading bogie's left wheels (on the raised rail) load, its right ones unload, and
    # the trailing bogie the other way round
    for i in (1, 2):
        assert du[f"ws{i}_l"] < 0 < du[f"ws{i}_r"]
    for i in (3, 4):
        assert du[f"ws{i}_r"] < 0 < du[f"ws{i}_l"]
    mean = float(np.mean(np.abs(list(du.values()))))
    # within 10 %: the hand value leaves out the springs' shear coupling (eq. 5), the wagon's
    # lean and the adapters' and wheels' compliance (measured 0.042 against 0.040: the
    # leading bogie, on the cant, 0.039, the trailing one 0.045; 0.046 before the contact was
    # taken in the rails' frame turned by their cross-level, 2026-12-19, which read each
    # wheelset's shift θ·z0 wrong; 0.045 before the rails' slope left the creepages,
    # 2026-12-18: the frictionless wagon has no lateral restoring force on its cones, so
    # where its wheelsets stand on the plateau depends on the ramp)
    assert mean == pytest.approx(hand, rel=0.10)
    # the frictionless wedges never stick
    assert r.metrics["wedges_locked"] == 0


def test_constant_contact_twist_unloading_lies_between_a_closed_and_an_open_bowl(plateau):
    # the default constant-contact bearings, friction off: their preload leaves each bowl
    # point 2.1 kN (21 µm), less than the twist's relative roll lifts at the rim, so one side
    # of the ring opens and the wagon is softer than the closed ring beside the bearings
    # (hand: 0.0415), yet stiffer than the bearings alone with the ring carrying no roll
    # (hand: 0.0099). Measured 2026-12-23: 0.0376
    import copy

    r, du = plateau["free"]
    assert r.scenario.data["wagon"]["side_bearing_type"] == "constant-contact"
    q0 = r.metrics["wheel_static_load_n"]
    closed = hand_twist_unloading(r.scenario.data) / q0
    no_ring = copy.deepcopy(r.scenario.data)
    no_ring["wagon"]["centre_bowl_radius_m"] = 1e-9
    open_ring = hand_twist_unloading(no_ring) / q0
    mean = float(np.mean(np.abs(list(du.values()))))
    assert open_ring < mean < 0.97 * closed


def test_wedge_friction_stiffens_the_twist(plateau):
    # stuck wedges add their contacts' stiffness to the springs': the more they stick, the
    # larger the wheel unloading on the same twist
    mean = {k: float(np.mean(np.abs(list(du.values())))) for k, (_, du) in plateau.items()}
    assert mean["free"] < mean["default"] < mean["high"]
    shares = {
        k: np.mean([v for n, v in r.metrics.items() if n.endswith("_column_stick_share")])
        for k, (r, _) in plateau.items()
    }
    assert shares["free"] == 0.0
    assert shares["default"] > 0.5 and shares["high"] > 0.5


def test_each_wedge_is_weighted_by_the_spring_nest_on_its_own_side():
    # the stroke weight of wedge "…_fl" / "…_rl" is the left nest's, of "…_fr" / "…_rr" the
    # right one's (the name's last letter): the template's left wedges and left side frame
    # stand at +y
    from wedgerig.templates.suspension import SIDE_FRAMES, WEDGES

    for name, (_, sy) in WEDGES.items():
        assert SIDE_FRAMES[f"side_frame_{name[-1]}"] == sy
    # and the nest channels are the sides': the twist raises the left rail by c/2 and lowers
    # the right by c/2, so with bogie 1 on the full cross-level (4–5 s at 18 km/h: its
    # trailing axle past the ramp at 3.7 s, bogie 2 not yet on it until 5.3 s) the left nest
    # carries more than before the twist (0.5–2 s) and the right one less (friction off)
    r = simulate(load_scenario("wagon-empty-twist").set("track.duration_s", 5.0), friction=False)
    t = r.channels["time_s"].to_numpy()
    before, on = (t > 0.5) & (t < 2.0), (t > 4.0) & (t < 5.0)
    change = {
        side: float(np.mean(f[on]) - np.mean(f[before]))
        for side in "lr"
        for f in [r.channels[f"bogie1_nest_{side}_fz_n"].to_numpy()]
    }
    assert change["l"] > 10.0 and change["r"] < -10.0


def test_each_bogies_lockup_window_is_the_event_under_it():
    # hand numbers at constant speed V: bogie k's window opens when its leading axle (x_lead)
    # reaches the event's start s0, t = (s0 − x_lead)/V, and closes EVENT_TAIL_S after its
    # trailing axle has left the event's end s1, t = (s1 − x_trail)/V + EVENT_TAIL_S
    from types import SimpleNamespace

    from wedgerig.wagon import EVENT_TAIL_S, bogie_event_windows

    data = load_scenario("wagon-empty-dip").data
    axles = (8.2, 6.4, -6.4, -8.2)
    wagon = SimpleNamespace(
        wheelsets=[SimpleNamespace(axle=(x, 0.0, 0.0)) for x in axles], bogies=[0, 0]
    )
    tr = data["track"]
    v = tr["speed_kmh"] / 3.6
    s0, s1 = tr["dip_position_m"], tr["dip_position_m"] + tr["dip_length_m"]
    t = np.linspace(0.0, 10.0, 10_001)
    windows = bogie_event_windows(wagon, data, t)
    for (a, b), (lead, trail) in zip(windows, [axles[:2], axles[2:]], strict=True):
        assert a == pytest.approx((s0 - lead) / v, abs=1e-9)
        assert b == pytest.approx((s1 - trail) / v + EVENT_TAIL_S, abs=1e-9)
    # no event, no windows
    flat = {**data, "track": {**tr, "dip_mm": 0.0, "twist_mm": 0.0}}
    assert bogie_event_windows(wagon, flat, t) is None


def test_a_small_twist_locks_more_wedges_than_a_large_one_and_they_slide_less():
    # lock-up is the input against the friction: at the paper's friction over a 0.5 mm twist
    # the faces slide under 0.1 mm and some wedges stay stuck through their side's stroke
    # (≥ 95 % of it, both faces), over a 4 mm twist the columns slide over a millimetre and
    # none does (measured 2026-12-23: 3 locked, 0.068 mm; 0, 1.16 mm); the slid distance
    # grows with the twist, and the time shares stay high where the stroke shares fall
    small = simulate(load_scenario("wagon-empty-twist").set("track.twist_mm", 0.5)).metrics
    mid = simulate("wagon-empty-twist").metrics
    large = simulate(load_scenario("wagon-empty-twist").set("track.twist_mm", 4.0)).metrics
    assert small["wedges_locked"] > large["wedges_locked"] == 0
    slid = [m["wedge_column_slip_mm_max"] for m in (small, mid, large)]
    assert slid[0] < 0.1 < slid[1] < slid[2]
    assert small["wedge_slope_slip_mm_max"] < 0.1
    # over the 4 mm twist a column sticks most of the time (the plateau) but not through the
    # stroke: the two readings part
    w = "bogie1_wedge_fl_column"
    assert large[f"{w}_stroke_stick_share"] < large[f"{w}_stick_share"] - 0.2
    # the stiffer the stuck suspension the less a large twist costs against a small one:
    # ΔQ/Q grows with the twist, but less than in proportion
    du = [m["wheel_unloading_max"] for m in (small, mid, large)]
    assert du[0] < du[1] < du[2] < 8 * du[0]


def test_columns_held_by_friction_leave_the_sloped_faces_the_twists_stroke():
    # the column faces held (μ_s 2.0) with the sloped faces at 0.30 / 0.25, far from
    # cot α = 1 (the wedging kept): through the 2 mm twist the columns slide almost nothing
    # while at the paper's friction they slide a good part of a millimetre, the sloped faces
    # take the stroke instead, and the stiffer suspension unloads the wheels more (measured
    # 2026-12-23: columns 0.017 against 0.57 mm, sloped 0.37 against 0.14 mm, ΔQ/Q 0.127
    # against 0.089). Through the stroke the columns stick (≥ 0.97 against the paper
    # friction's 0.60–0.95), the sloped faces do not (0.84–0.93): none locked (docs)
    held = simulate("wagon-empty-twist-columns-held").metrics
    paper = simulate("wagon-empty-twist").metrics
    assert held["wedge_column_slip_mm_max"] < 0.1 * paper["wedge_column_slip_mm_max"]
    col = [v for k, v in held.items() if k.endswith("_column_stroke_stick_share")]
    assert len(col) == 8 and min(col) > 0.95
    assert held["wedges_locked"] == 0
    assert held["wedge_slope_slip_mm_max"] > paper["wedge_slope_slip_mm_max"]
    assert held["wheel_unloading_max"] > 1.2 * paper["wheel_unloading_max"]


def test_friction_locks_every_wedge_over_the_small_twist_beside_the_papers_friction():
    # the shipped lock-up pair: the same 0.5 mm twist with the paper's friction and with the
    # columns held (μ_s 2.0) and the sloped faces at 0.45 / 0.40 (below cot α = 1, the
    # wedging kept). The locked wagon's wedges stick on both faces through their side's
    # stroke and slide nothing, the paper friction's columns slide, and the locked
    # suspension, carried by the stuck contacts' elasticity instead of the springs, unloads
    # the wheels more (measured 2026-12-23: 8 against 3 locked, 0.000 against 0.068 mm,
    # ΔQ/Q 0.076 against 0.049)
    locked = simulate("wagon-empty-twist-small-locked").metrics
    paper = simulate("wagon-empty-twist-small").metrics
    assert locked["wedges_locked"] == 8
    assert paper["wedges_locked"] < 8
    for m, lo, hi in ((locked, 0.0, 0.005), (paper, 0.03, 0.2)):
        assert lo <= m["wedge_column_slip_mm_max"] < hi
    assert locked["wedge_slope_slip_mm_max"] < 0.005
    assert locked["wheel_unloading_max"] > 1.3 * paper["wheel_unloading_max"]


# ---------------------------------------------------------------- ride and safety


@pytest.mark.parametrize("f_hz", [1.0, 2.0, 4.0, 8.0, 15.0])
@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_wz_of_a_sine_is_the_hand_formula(f_hz, direction):
    # 0.5 m/s² peak at f, 20 s at 200 Hz: Wz = (a·B(f))^0.3, a in cm/s²
    t = np.arange(0.0, 20.0, 1 / 200.0)
    a = 0.5 * np.sin(2 * np.pi * f_hz * t)
    hand = (50.0 * sperling_weighting(f_hz, direction)) ** 0.3
    assert sperling_wz(t, a, direction) == pytest.approx(hand, rel=1e-6)
    assert sperling_wz_sine(0.5, f_hz, direction) == pytest.approx(hand, rel=1e-12)


@pytest.mark.parametrize("f_hz", [1.0, 3.0, 5.0, 8.0, 12.0])
def test_wz_weighting_agrees_with_sperlings_table(f_hz):
    # the tabulated form 0.896·(a³·F(f)/f)^0.1, vertical F = 0.325 f² (< 5.9 Hz), 400/f²
    a = 50.0
    big_f = 0.325 * f_hz**2 if f_hz < 5.9 else 400.0 / f_hz**2
    table = 0.896 * (a**3 * big_f / f_hz) ** 0.1
    assert sperling_wz_sine(0.5, f_hz) == pytest.approx(table, rel=0.03)


def test_nadal_limit_by_hand():
    # δ = 70°, μ = 0.3: (2.7475 − 0.3)/(1 + 0.3 × 2.7475) = 2.4475/1.8243 = 1.3416
    assert nadal_limit(math.radians(70.0), 0.3) == pytest.approx(1.3416, abs=1e-4)
    assert nadal_limit(math.radians(60.0), 0.0) == pytest.approx(math.sqrt(3))


def test_sliding_means_over_two_metres_by_hand():
    from wedgerig.ride import sliding_mean, sliding_y_over_q

    # x = s on an uneven grid: the mean over [s − 2, s] is s − 1 (over [0, s] at the start);
    # the window's back end falls between samples, where the running integral is read
    # linearly: off by at most Δs²/8 per 2 m (Δs ≤ 0.05 m)
    s = np.cumsum(np.r_[0.0, np.linspace(0.01, 0.05, 200)])
    m = sliding_mean(s, s, 2.0)
    full = s >= 2.0
    np.testing.assert_allclose(m[full], s[full] - 1.0, atol=0.05**2 / 8 / 2)
    np.testing.assert_allclose(m[1:][~full[1:]], 0.5 * s[1:][~full[1:]], atol=1e-12)
    # a 1 m burst of Y = 30 kN on Q = 50 kN: the 2 m ratio peaks at 0.5·0.6 = 0.3 while the
    # sampled Y/Q reaches 0.6; a wheel lifted (Q = 0, Y = 0) for 1 m halves Q's mean only
    s = np.linspace(0.0, 10.0, 10001)
    y = np.where((s > 4.0) & (s <= 5.0), 30e3, 0.0)
    q = np.full_like(s, 50e3)
    assert sliding_y_over_q(s, y, q).max() == pytest.approx(0.3, rel=2e-3)
    q_lift = np.where((s > 4.0) & (s <= 5.0), 0.0, 50e3)
    y_lift = np.where((s > 5.0) & (s <= 5.5), 10e3, 0.0)
    r = sliding_y_over_q(s, y_lift, q_lift)
    # at s = 5.5 the window [3.5, 5.5] holds 1 m of load: Y's mean 10e3·0.5/2, Q's 50e3·1/2
    assert r[np.searchsorted(s, 5.5)] == pytest.approx(0.1, rel=2e-3)
    assert np.all(np.isfinite(r))
    # a mean load at or below the floor counts as no reading (0)
    assert sliding_y_over_q(s, y_lift, q_lift, min_load_n=30e3)[np.searchsorted(s, 5.5)] == 0.0
    with pytest.raises(ValueError, match="increase"):
        sliding_mean(s[::-1], q)


def test_despike_replaces_one_sample_spikes_only():
    from wedgerig.ride import despike

    x = np.full(20, 30e3)
    x[5] = 1e8  # one sample
    x[12:14] = 90e3  # two samples: a real change, kept
    out, n = despike(x, 150e3)
    assert n == 1 and out[5] == 30e3
    np.testing.assert_array_equal(out[12:14], 90e3)
    np.testing.assert_array_equal(np.delete(out, 5), np.delete(x, 5))


def test_derailment_reads_the_engines_left_table_message():
    import pandas as pd

    from wedgerig.wagon import derailment

    d = load_scenario("wagon-empty-ride").data
    ch = pd.DataFrame({"time_s": [0.0, 1.0, 4.285788]})
    # the message as the engine writes it (mechanism.rs)
    err = (
        "simulation stopped at t = 4.285788 s: wheel-rail element 'ws3': the wheelset's lateral "
        "shift from its rails -12.0108 mm (at -8.4077 mm, the rails' alignment 3.6031 mm there) "
        "left its contact table's range [-12.0000, 12.0000] mm (derailed, or a table too narrow "
        "for the motion)"
    )
    m = derailment(d, ch, err)
    assert m["derailed"] == 1 and m["derailed_wheelset"] == "ws3"
    assert m["derailment_time_s"] == 4.285788
    assert m["derailment_distance_m"] == pytest.approx(60 / 3.6 * 4.285788)
    assert derailment(d, ch, None) == {"derailed": 0}
    assert derailment(d, ch, "simulation stopped at t = 1 s: step size underflow")["derailed"] == 0


# ---------------------------------------------------------------- energy at constant speed


def test_the_train_decelerates_the_wagon_through_its_drawgear():
    # the empty wagon on ideal track, no kick, the frame decelerating at 0.5 m/s² from 3 s:
    # the drawgear pulls the wagon back by its mass times a, plus the four wheelsets' spin
    # inertia I_y·a/r0² (their spin slows through the creep), the carbody stays with the
    # frame (lagging by F/k), the wheels roll at the frame's speed. Without the drawgear the
    # wagon rolled on at 90 km/h ahead of the frame (the decreasing-speed runs until
    # 2026-12-18)
    sc = load_scenario("wagon-empty-critical-speed").replace(
        {
            "track.speed_kmh": 90.0,
            "track.acceleration_m_per_s2": -0.5,
            "track.ramp_start_s": 3.0,
            "track.ramp_duration_s": 10.0,
            "track.duration_s": 6.0,
            "track.kick_amplitude_mm": 0.0,
        }
    )
    r = simulate(sc, keep_raw=True)
    assert r.error is None
    ch, raw, d = r.channels, r.raw, sc.data
    t = ch["time_s"].to_numpy()
    late = t > 5.0
    ws = d["wheelset"]
    mass = sum(r.rig.masses_kg.values())
    spin = 4 * ws["inertia_kg_m2"][1] / ws["nominal_radius_m"] ** 2
    a = d["track"]["acceleration_m_per_s2"]
    pull = ch["drawgear_force_n"].to_numpy()[late]
    assert pull.mean() == pytest.approx((mass + spin) * a, rel=0.01)
    # 21 870 kg and 4 × 120/0.46² = 2268 kg: 12.07 kN
    assert pull.mean() == pytest.approx(-12070.0, rel=0.01)
    lag = pull.mean() / (d["wagon"]["drawgear_stiffness_kn_per_m"] * 1e3)
    assert raw["carbody.x"].to_numpy()[late].mean() == pytest.approx(-lag, rel=0.02)
    v = ch["speed_kmh"].to_numpy()[late] / 3.6
    rolling = raw["wheelset1.wy"].to_numpy()[late] * ws["nominal_radius_m"]
    assert np.max(np.abs(rolling - v)) < 1e-3 * v.max()


def test_the_energy_balance_holds_in_the_flange_cycle_on_the_lumped_track():
    # the empty wagon on S1002/UIC60 at a constant 50 km/h, kicked into its flange-to-flange
    # hunting cycle, on the lumped track (a track mass under each wheelset): flange impacts,
    # moving rail bodies, the drawgear holding the speed. The traction work −V·(ΔP_x − J)
    # must equal the dissipation plus the stored energy's change (measured 2026-12-18:
    # 0.04 %; without the drawgear the wagon drifted off its track masses and the balance
    # missed by 4–12 %)
    sc = load_scenario("wagon-empty-critical-speed").replace(
        {
            "track.acceleration_m_per_s2": 0.0,
            "track.ramp_duration_s": 0.0,
            "track.duration_s": 6.0,
            "track.speed_kmh": 50.0,
            "track.rail_model": "lumped",
            # gap bearings: with the default constant-contact ones the wagon does not hunt
            # at 50 km/h (at 75 km/h, where it does, the balance misses: the next test)
            "wagon.side_bearing_type": "gap",
        }
    )
    r = simulate(sc)
    assert r.error is None
    m = r.metrics
    assert m["hunting_amplitude_m"] > 5e-3  # in the flange cycle
    assert m["dissipated_window_j"] > 1000.0
    assert m["energy_balance_error"] < 0.01


def test_on_the_lumped_track_the_rails_work_closes_the_balance_in_the_faster_flange_cycle():
    # the default wagon (constant-contact side bearings) at 75 km/h in its flange-to-flange
    # cycle on the lumped track. The engine's own account of the rails' work (the quadrature
    # of the rails' power, their material moving along the track masses' axes) closes the
    # balance the tighter the tolerances (measured 2026-12-23: 1.04 %, and 0.02 % at 100×
    # tighter); the locomotive's work −V·(ΔP_x − J) misses it by 1.5–1.9 % at every tolerance
    # (rigid rails: 0.02–0.3 %). Why, confirmed by the engine's second quadrature, −V·ΣF_x
    # along the track frame's x: the momentum form is that work (to 0.4 % at 10× tighter
    # tolerances and 200 Hz samples, 0.07 % at 1 kHz), and what it leaves out is the rails'
    # material's streaming across the track where a mass yaws or pitches, −V·ΣF·(R·x̂ − x̂):
    # 62 J of 3645 J dissipated at 10× tighter (measured 2026-12-23). So on the lumped track the
    # locomotive's work is not the balance's test; its miss is asserted so that a change to
    # the moving track shows
    def run(tighter: float):
        sc = load_scenario("wagon-empty-critical-speed").replace(
            {
                "track.acceleration_m_per_s2": 0.0,
                "track.ramp_duration_s": 0.0,
                "track.duration_s": 6.0,
                "track.speed_kmh": 75.0,
                "track.rail_model": "lumped",
                "solver.rtol": 3e-4 / tighter,
                "solver.atol_m": 3e-8 / tighter,
            }
        )
        r = simulate(sc)
        assert r.error is None
        m = r.metrics
        assert m["hunting_amplitude_m"] > 5e-3  # in the flange cycle
        balance = m["dissipated_window_j"] + m["stored_energy_change_j"]
        quadrature = abs(m["traction_work_quadrature_j"] - balance) / m["dissipated_window_j"]
        assert m["energy_balance_error_quadrature"] == pytest.approx(quadrature, rel=1e-12)
        return quadrature, m["energy_balance_error"], m

    q1, sampled1, _ = run(1.0)
    q10, sampled10, m = run(10.0)
    assert q1 < 0.02
    assert q10 < 0.3 * q1
    assert sampled1 > 0.01 and sampled10 > 0.01
    # the momentum form is −V·ΣF_x; the material's cross-track streaming is the rest
    along_x = m["traction_work_along_x_quadrature_j"]
    assert m["traction_work_j"] == pytest.approx(along_x, rel=0.01)
    across = m["traction_work_quadrature_j"] - along_x
    assert across > 0.01 * m["dissipated_window_j"]
    balance = m["dissipated_window_j"] + m["stored_energy_change_j"]
    assert abs(m["traction_work_j"] - balance) == pytest.approx(across, rel=0.15)


def test_power_to_keep_the_speed_equals_the_dissipation():
    # the empty wagon at a constant 54 km/h, its cones (1:20) on knife edges kicked by a 3 mm
    # alignment bump; the window starts once the bump has passed the trailing wheelset:
    # ideal straight track from then on, the wheelsets' sway decaying through creep. In the
    # track frame the rails' material runs past at −V, so the work the rails do on the wagon
    # is −V·(ΔP_x − J) (P_x its momentum along the track, J the drawgear's impulse): the work
    # a locomotive spends to hold the speed. It must equal the dissipation (creep, contact
    # damping, friction) plus the change of the stored energy. What is left is the
    # integrator's energy error, and it shrinks with the tolerances (measured 2026-12-23 with
    # 1 kHz samples: 0.40 % of the dissipation at the defaults, 0.008–0.014 % at tolerances
    # ten times tighter, 0.010 % at a hundred; with 200 Hz samples the drawgear impulse's
    # trapezoid adds up to 1.2 %, and the 0.003 % quoted before 2026-12-23 was where the
    # window's ends fell). The engine's quadrature of the rails' power gives the same work
    # without sampling, but with its integrand at the Newton iterate (the momentum's states
    # take the stage equation's derivative): 0.77 %, 0.115 %, 0.0097 % at the three
    def run(tighter: float):
        sc = load_scenario("wagon-empty-static").set("track.speed_kmh", 54.0)
        # gap side bearings, the trajectory the numbers above are for (with the default
        # constant-contact ones, stick-slipping at the sway's fraction of a mm, the quadrature
        # form closes to 0.57 % of 11.6 J at the tighter tolerances: not separated further)
        sc = sc.set("wagon.side_bearing_type", "gap")
        sc = sc.set("solver.output_rate_hz", 1000.0).set("track.duration_s", 4.0)
        sc = sc.set("track.kick_amplitude_mm", 3.0).set("track.kick_position_m", 5.0)
        sc = sc.set("solver.rtol", 3e-4 / tighter).set("solver.atol_m", 3e-8 / tighter)
        r = simulate(sc)
        assert r.error is None
        return r.metrics

    m = run(1.0)
    quadrature = m["traction_work_quadrature_j"]
    balance = m["dissipated_window_j"] + m["stored_energy_change_j"]
    assert quadrature == pytest.approx(balance, rel=0.01)
    assert quadrature == pytest.approx(m["traction_work_j"], rel=0.01)
    # after the kick: (5 + 10 + 8.17) m at 15 m/s
    assert m["assessment_window_start_s"] == pytest.approx(23.17 / 15.0, abs=0.01)
    assert m["dissipated_window_j"] > 10.0
    assert m["traction_power_w"] > 0.0
    assert m["energy_balance_error"] < 0.01
    # the drawgear holds the speed: its mean pull forward on the carbody is the running
    # resistance, and with the wagon's momentum nearly steady over the window the rails push
    # back by as much, so V × that pull is the traction power but for the momentum's change
    # over the window (measured 2026-12-23: 0.375 N against 6.22 W / 15 m/s = 0.415 N)
    assert m["running_resistance_n"] > 0.0
    assert m["running_resistance_n"] == pytest.approx(m["traction_power_w"] / 15.0, rel=0.15)
    # ten times tighter tolerances: the balance closes more than ten times better, and the
    # stored energy's change matters (left out, the balance misses by more than ten times
    # what is left with it; measured 0.080 J against 0.0013 J)
    tight = run(10.0)
    assert tight["energy_balance_error"] < 0.1 * m["energy_balance_error"]
    w = tight["traction_work_j"]
    d, e = tight["dissipated_window_j"], tight["stored_energy_change_j"]
    assert abs(w - d) > 10.0 * abs(w - d - e)
    assert w == pytest.approx(d + e, rel=1e-3)
    assert tight["traction_work_quadrature_j"] == pytest.approx(d + e, rel=3e-3)
    # on rigid tangent track the rails' material streams along x: the engine's two
    # quadratures of the rails' work, the material's and −V·ΣF_x, are one integrand
    for run_m in (m, tight):
        assert run_m["traction_work_along_x_quadrature_j"] == pytest.approx(
            run_m["traction_work_quadrature_j"], rel=1e-12
        )
