"""The wheelset on track (``assembly = "wheelset"``, ``wheelset.py``): Klingel's wavelength for
coned wheels, S1002/UIC60 against the equivalent conicity, mirror symmetry, static wheel loads,
bad input."""

import math

import numpy as np
import pytest

from wedgerig import load_scenario, simulate
from wedgerig.scenario import ScenarioError


@pytest.fixture(scope="module")
def conical():
    return simulate("wheelset-conical")


def test_coned_wheelset_sways_at_klingels_wavelength(conical):
    # 1:20 cones on knife edges, 18 km/h, 2 mm off centre: 2π√(r0·e/λ) with the taper λ,
    # r0 and e the centred rolling radius and half contact distance of the table
    m = conical.metrics
    assert conical.ok, conical.error
    assert m["half_cycles"] >= 3
    klingel = 2 * math.pi * math.sqrt(m["r0_m"] * m["e0_m"] / 0.05)
    assert m["klingel_wavelength_m"] == pytest.approx(klingel, rel=1e-12)
    assert m["kinematic_wavelength_m"] == pytest.approx(klingel, rel=0.02)
    # the table's Δr conicity (the roll of the rigid wheelset raises it to λe/(e − λr0))
    # predicts a wavelength 1.6 % shorter: the roll rate's lateral creepage cancels it
    e, r0 = m["e0_m"], m["r0_m"]
    assert m["equivalent_conicity"] == pytest.approx(0.05 * e / (e - 0.05 * r0), rel=2e-3)


def test_coned_wheelset_carries_its_weight_equally_on_both_wheels(conical):
    ch = conical.channels
    late = ch[ch["time_s"] > 1.0]
    q = late["left_q_n"] + late["right_q_n"]
    w = 1500.0 * 9.81
    # the mean over whole sways: the lateral oscillation shifts load only by the roll
    assert q.mean() == pytest.approx(w, rel=1e-3)
    assert late["left_q_n"].mean() == pytest.approx(late["right_q_n"].mean(), rel=5e-3)
    # on knife edges every contact sits on the cone at the contact angle atan λ ± roll
    assert late["left_contact_angle_rad"].mean() == pytest.approx(math.atan(0.05), rel=1e-2)


def test_released_to_the_right_the_wheelset_mirrors_the_left_release():
    sc = load_scenario("wheelset-conical").set("track.duration_s", 1.5)
    left = simulate(sc).channels
    right = simulate(sc.set("wheelset.initial_lateral_mm", -2.0)).channels
    # to the integrator's tolerance (rtol 3e-4): the two runs take different steps
    yaw = left["wheelset_yaw_rad"].abs().max()
    assert (left["wheelset_y_m"] + right["wheelset_y_m"]).abs().max() < 1e-3 * 2e-3
    assert (left["wheelset_yaw_rad"] + right["wheelset_yaw_rad"]).abs().max() < 2e-3 * yaw
    # the wheel loads ring at the contact resonance after the release (lightly damped):
    # mirrored on average
    late = left["time_s"] > 1.0
    q_l, q_r = left["left_q_n"][late].mean(), right["right_q_n"][late].mean()
    assert q_l == pytest.approx(q_r, rel=1e-3)


def test_s1002_on_uic60_sways_near_the_equivalent_conicitys_wavelength():
    # the measured wavelength against 2π√(r0·e/γ_e(ŷ)) at the run's amplitude: measured
    # +1.6 % (docs/model.md gives the likely causes); this checks it stays within 5 %
    r = simulate("wheelset-s1002")
    m = r.metrics
    assert r.ok, r.error
    assert 0.002 < m["amplitude_m"] < 0.004
    assert m["equivalent_conicity"] == pytest.approx(0.185, abs=0.02)
    assert m["kinematic_wavelength_m"] == pytest.approx(m["conicity_wavelength_m"], rel=0.05)


@pytest.mark.parametrize(
    "key, value, expected",
    [
        ("wheelset.wheel_profile", "no-such-wheel", "names no wheel profile"),
        ("track.rail_profile", "S1002", "names no rail profile"),
        ("wheelset.initial_lateral_mm", 20.0, "table_half_width_mm"),
        ("wheelrail.creep_law", "kalker", "one of 'polach', 'she', 'linear'"),
        ("track.speed_kmh", -5.0, "0 <= value <= 500 (km/h)"),
    ],
)
def test_bad_wheelset_input_is_refused_naming_the_key(key, value, expected):
    with pytest.raises(ScenarioError) as e:
        load_scenario("wheelset-conical").set(key, value)
    assert key in str(e.value) and expected in str(e.value), str(e.value)


def test_a_free_wheelset_has_no_critical_speed_and_a_stiff_one_a_higher():
    from wedgerig.closed_forms import wheelset_critical_speed as vc

    args = dict(mass=1500.0, yaw_inertia=800.0, f11=1.1e6, f22=1.3e6)
    geo = dict(conicity=0.05, e0=0.72, r0=0.46)
    # Klingel's free wheelset is unstable at any speed (Q = 0 in the formula)
    assert vc(**args, k_lateral=0.0, k_yaw=0.0, **geo) == 0.0
    soft = vc(**args, k_lateral=1e5, k_yaw=1e5, **geo)
    stiff = vc(**args, k_lateral=1e6, k_yaw=1e6, **geo)
    assert 0.0 < soft < stiff
    # a larger conicity lowers it
    assert vc(**args, k_lateral=1e5, k_yaw=1e5, conicity=0.1, e0=0.72, r0=0.46) < soft


@pytest.fixture(scope="module")
def sprung_cone():
    return load_scenario("wheelset-conical").replace(
        {
            "wheelset.lateral_stiffness_kn_per_m": 100.0,
            "wheelset.yaw_stiffness_knm_per_rad": 100.0,
            "wheelrail.creep_law": "linear",
            "track.duration_s": 6.0,
            "wheelset.initial_lateral_mm": 0.5,
        }
    )


def test_the_linear_critical_speed_does_not_depend_on_the_contact_tables_step(sprung_cone):
    # the rows are looked up at rail level (the centre's shift plus r0·(sin φ − sin φ0)), so
    # the linearisation's roll moves the lookup across the rows: the blend must be smooth
    # there, or the eigenvalues see the grid (with the linear row blend this lookup gave
    # 90.0 / 92.7 / 96.6 km/h at 0.05 / 0.1 / 0.2 mm; measured 96.31 at each, 2026-12-23)
    from wedgerig.linear import wheelset_critical_speed_kmh

    v = [
        wheelset_critical_speed_kmh(
            sprung_cone.set("wheelrail.table_step_mm", step), 85.0, 110.0, tol_kmh=0.02
        )
        for step in (0.05, 0.2)
    ]
    assert v[0] == pytest.approx(v[1], abs=0.1)


def test_linear_critical_speed_eigenvalues_time_domain_and_closed_form(sprung_cone):
    # coned wheels on knife edges, linear creep, springs 100 kN/m and 100 kN·m/rad: the
    # linearised engine (world-axis rotations: the wheelset spins), the growth of the sway
    # in time, and the two-DoF closed form with the engine's own f11, f22
    from wedgerig.closed_forms import wheelset_critical_speed
    from wedgerig.linear import wheelset_critical_speed_kmh
    from wedgerig.wheelset import creep_coefficients

    v_eig = wheelset_critical_speed_kmh(sprung_cone, 85.0, 110.0, tol_kmh=0.02)
    # time domain: the growth rate of the sway changes sign between 96 and 98 km/h
    rates = {}
    for v in (95.0, 98.0):
        r = simulate(sprung_cone.set("track.speed_kmh", v))
        assert r.ok, r.error
        rates[v] = r.metrics["growth_rate_per_s"]
    assert rates[95.0] < 0.0 < rates[98.0], rates
    v_time = 95.0 + 3.0 * (-rates[95.0]) / (rates[98.0] - rates[95.0])
    assert v_time == pytest.approx(v_eig, rel=0.005)
    # the closed form leaves out the rigid wheelset's roll (Δr conicity, roll-rate creepage),
    # gravitational stiffness, spin creep and load transfer: measured 5.2 % below
    cc = creep_coefficients(sprung_cone.data)
    v_closed = 3.6 * wheelset_critical_speed(
        1500.0, 800.0, 1e5, 1e5, cc["f11"], cc["f22"], 0.05, cc["e0"], cc["r0"]
    )
    assert v_closed == pytest.approx(v_eig, rel=0.06)
    assert v_closed < v_eig


def test_above_its_critical_speed_the_s1002_wheelset_hunts_in_a_limit_cycle_at_the_flanges():
    # S1002/UIC60 on springs at 70 km/h, above the linearised critical speed (about 39 km/h
    # at the centred position's conicity): the sway grows (σ > 0 over the run), the creep
    # forces saturate and the flanges (flange contact at 6.3 mm) bound it: the last second's
    # amplitude stays at the flange, between 6 and 7 mm, and no wheel climbs off
    r = simulate(load_scenario("wheelset-hunting").set("track.duration_s", 4.0))
    assert r.ok, r.error
    assert r.metrics["growth_rate_per_s"] > 0.1
    ch = r.channels
    late = ch["time_s"] > 3.0
    amp = ch["wheelset_y_m"][late].abs().max()
    assert 6e-3 < amp < 7e-3
    # flange contact: the 70° flank, a second point (the rigid pose stays on the treads)
    assert max(ch["left2_contact_angle_rad"].max(), ch["right2_contact_angle_rad"].max()) > 1.0


@pytest.mark.parametrize("y0", [0.0, 4.7, 6.2])
def test_a_frictionless_wheelset_keeps_its_energy_across_the_tables_contact_jumps(y0):
    # S1002/UIC60 without friction and without contact damping: kinetic + gravitational +
    # contact energy is conserved (the rails' moving material does no work without
    # friction); released at the centre, just below the jump to the flange root (4.9 mm) and
    # near the flank (6.3 mm), where the contact point jumps between neighbouring table rows.
    # Without the blend's own energy gradient (element.rs, BLEND_GRADIENT) it gained
    # 0.12-0.72 J over the second at this tolerance.
    sc = load_scenario("wheelset-s1002").replace(
        {
            "track.speed_kmh": 5.0,
            "track.duration_s": 0.5,
            "wheelrail.friction_coefficient": 0.0,
            "wheelrail.damping_s_per_m": 0.0,
            "wheelset.initial_lateral_mm": y0,
            "solver.rtol": 1e-7,
            "solver.atol_m": 1e-11,
        }
    )
    r = simulate(sc, keep_raw=True)
    assert r.ok, r.error
    raw = r.raw
    e = (raw["energy.kinetic"] + raw["energy.gravity"] + raw["energy.contact"]).to_numpy()
    assert abs(e - e[0]).max() < 2e-3  # J, of a contact energy of about 0.1 J per wheel


def _kinematic_response_to_alignment(y_rail, k2: float, s_end: float, h: float = 5e-3):
    # Klingel's kinematic wheelset steered by rails that move sideways: pure rolling,
    # y' = ψ, ψ' = −(λ/(e·r0))·(y − y_rail(s)), i.e. y'' + k²·y = k²·y_rail(s), from rest
    # (RK4 along s; the distance is the independent variable)
    xs = np.arange(0.0, s_end + h, h)
    u = np.zeros((len(xs), 2))

    def f(x, v):
        return np.array([v[1], -k2 * (v[0] - y_rail(x))])

    for i in range(len(xs) - 1):
        x, v = xs[i], u[i]
        a = f(x, v)
        b = f(x + 0.5 * h, v + 0.5 * h * a)
        c = f(x + 0.5 * h, v + 0.5 * h * b)
        d = f(x + h, v + h * c)
        u[i + 1] = v + h / 6.0 * (a + 2 * b + 2 * c + d)
    return xs, u[:, 0]


def test_a_free_wheelset_steers_after_a_lateral_kick_of_the_rails_as_klingel_says():
    # cones on knife edges, 18 km/h, released on the centre line, the rails kicked sideways
    # by 3 mm over 8 m from s = 10 m: nothing happens before the kick; then the wheelset
    # steers after its rails only through the rolling-radius difference 2λ·(y − y_rail) (the
    # rails' material is at rest, it does not drag the wheel sideways), as the kinematic
    # wheelset y'' + k²·y = k²·y_rail(s), k² = λ/(e·r0): shorter than the kinematic
    # wavelength 16.5 m, the kick leaves it swaying by 3.9 mm after the rails are back
    sc = load_scenario("wheelset-conical").replace(
        {
            "wheelset.initial_lateral_mm": 0.0,
            "track.kick_amplitude_mm": 3.0,
            "track.kick_wavelength_m": 8.0,
            "track.kick_position_m": 10.0,
            "track.duration_s": 5.6,
        }
    )
    r = simulate(sc)
    assert r.ok, r.error
    s = r.channels["time_s"].to_numpy() * 5.0
    y = r.channels["wheelset_y_m"].to_numpy()
    assert np.abs(y[s < 9.5]).max() < 1e-6
    lam, r0, e = 0.05, 0.46, 0.75
    amp, length, s0 = 3e-3, 8.0, 10.0

    def y_rail(x: float) -> float:
        inside = s0 <= x <= s0 + length
        return 0.5 * amp * (1.0 - np.cos(2 * np.pi * (x - s0) / length)) if inside else 0.0

    xs, y_kin = _kinematic_response_to_alignment(y_rail, lam / (e * r0), 28.0)
    on = (s >= 10.0) & (s <= 28.0)
    kin = np.interp(s[on], xs, y_kin)
    peak = np.abs(kin).max()
    assert peak == pytest.approx(3.9e-3, rel=0.03)
    # within 8 % of the sway everywhere (measured 0.21 mm: the creep's lag behind pure
    # rolling, and the wheelset's inertia)
    assert np.abs(y[on] - kin).max() < 0.08 * peak
    # the sway after the kick has the kinematic amplitude
    assert np.abs(y[s > 20.0]).max() == pytest.approx(np.abs(kin[s[on] > 20.0]).max(), rel=0.05)


def test_a_loaded_wheelset_pushed_onto_its_flange_balances_the_push_without_chatter():
    # S1002/UIC60 at 5 km/h under a 100 kN axle load, held square by stiff yaw springs, a
    # lateral push ramped to 60 kN: it runs onto its flange (6.3 mm) and stands there. The
    # rails take the push, Y_l − Y_r = F less the pushing spring's own k·y (100 kN/m × y),
    # and the weight, Q_l + Q_r = m·g + axle load (less the load springs' 2·k·Δz); the wheel
    # load is steady (the first table, whose rigid pose climbed the flank, hopped here) to
    # 2.5 %: since the C1 row blend (2026-12-19) the wheelset standing at 6.26 mm, inside the
    # three rows that span S1002's flange-root jump, rings at 162 Hz by ±1 µm and ±0.7–2 % of
    # Q without growing over 8 s (0.1 % with the linear blend; docs, "open"); with the
    # rail-level lookup (2026-12-23) it stands at 6.275 mm and rings by 0.02 %, but a 0.05 mm
    # table puts it at 6.253 mm, where it rings by 1 %: where it stands among the rows decides,
    # and the integration (0.1 ms steps or ten times tighter tolerances take it away)
    sc = load_scenario("wheelset-s1002")
    for key, value in {
        "track.speed_kmh": 5.0,
        "track.duration_s": 2.5,
        "wheelset.initial_lateral_mm": 0.0,
        "wheelset.axle_load_kn": 100.0,
        "wheelset.yaw_stiffness_knm_per_rad": 20000.0,
        "wheelset.lateral_force_kn": 60.0,
        "wheelset.lateral_force_ramp_s": 1.5,
    }.items():
        sc = sc.set(key, value)
    r = simulate(sc)
    assert r.ok, r.error
    ch = r.channels
    late = ch[ch["time_s"] > 2.0]
    y = late["wheelset_y_m"].mean()
    assert 6.2e-3 < y < 6.4e-3
    assert late["left2_contact_angle_rad"].max() == pytest.approx(math.radians(70.0), abs=0.01)
    push = 60e3 - 100e3 * y
    assert (late["left_y_n"] - late["right_y_n"]).mean() == pytest.approx(push, rel=0.005)
    weight = 1500.0 * 9.81 + 100e3
    assert (late["left_q_n"] + late["right_q_n"]).mean() == pytest.approx(weight, rel=0.003)
    assert late["left_q_n"].std() < 2.5e-2 * late["left_q_n"].mean()


def test_released_on_two_points_the_wheelset_starts_at_its_static_load():
    # S1002/UIC60 centred touches each rail at two points (tread and a second one 8 µm off);
    # the release height shares the load between them by Hertz, so the wheel loads start at
    # half the weight and the contact resonance is not rung
    sc = load_scenario("wheelset-s1002").set("wheelset.initial_lateral_mm", 0.0)
    r = simulate(sc.set("wheelset.axle_load_kn", 100.0).set("track.duration_s", 0.05))
    assert r.ok, r.error
    ch = r.channels
    half = 0.5 * (1500.0 * 9.81 + 100e3)
    for side in ("left", "right"):
        assert ch[f"{side}_q_n"].iloc[0] == pytest.approx(half, rel=0.003)
        assert ch[f"{side}2_normal_n"].iloc[0] > 0.2 * ch[f"{side}_normal_n"].iloc[0]
        assert ch[f"{side}_q_n"].std() < 0.003 * half


@pytest.mark.parametrize("mu", [0.3, 0.5])
def test_the_flange_climbs_where_the_wheels_l_v_reaches_nadals_limit(mu):
    # wheelset-flange-climb: a 1° angle of attack leads the flange contact r·tan δ·ψ ahead of
    # the axle, where the rolling flange slides down past the rail and the friction, saturated
    # (Shen–Hedrick–Elkins), pushes the wheel up; the push grows until the tread unloads and
    # the wheel rides its 70° flank: L/V there is Nadal's (tan δ − μ)/(1 + μ tan δ), 1.34 at
    # μ = 0.3 and 0.95 at 0.5 (the higher friction climbs earlier, at less push)
    r = simulate(load_scenario("wheelset-flange-climb").set("wheelrail.friction_coefficient", mu))
    m = r.metrics
    assert m["climbed"] == 1, m.get("climb_error")
    assert m["flange_angle_rad"] == pytest.approx(math.radians(70.0), abs=0.01)
    tan = math.tan(m["flange_angle_rad"])
    assert m["nadal_l_v"] == pytest.approx((tan - mu) / (1 + mu * tan), rel=1e-12)
    assert m["climb_l_v"] == pytest.approx(m["nadal_l_v"], rel=0.03)
    # it climbs while the push still grows (the 4 s ramp), not by creeping on after it
    assert m["climb_time_s"] < 4.0


def test_a_wheelset_on_the_lumped_track_bounces_on_the_track_spring():
    # S1002/UIC60 with a 100 kN axle load on the lumped track (500 kg under the wheelset on
    # 2 × 100 MN/m and 2 × 100 kN·s/m): it starts at rest at the design level (the support is
    # preloaded by the load), carries the weight, and linearised it bounces with its track
    # mass on the track's springs, the far stiffer Hertz contacts in series taking about 1 %:
    # f = √(2k_z/(m_w + m_t))/2π = 50.3 Hz, ζ = 2c_z/(2√(2k_z(m_w + m_t))) = 0.158
    import math

    from wedgerig.linear import linearize

    sc = (
        load_scenario("wheelset-s1002")
        .set("wheelset.initial_lateral_mm", 0.0)
        .set("wheelset.axle_load_kn", 100.0)
        .set("track.rail_model", "lumped")
    )
    r = simulate(sc.set("track.duration_s", 0.2), keep_raw=True)
    assert r.ok, r.error
    assert r.raw["wheelset_track.z"].abs().max() < 1e-6
    weight = 1500.0 * 9.81 + 100e3
    q = r.channels["left_q_n"] + r.channels["right_q_n"]
    assert q.mean() == pytest.approx(weight, rel=1e-3)
    bounce = [
        m
        for m in linearize(sc, settle_s=0.1).modes(min_frequency_hz=5.0)
        if m.dominant == "wheelset.z"
    ][0]
    m_total, kz, cz = 1500.0 + 500.0, 100e6, 100e3
    f = math.sqrt(2 * kz / m_total) / (2 * math.pi)
    assert bounce.natural_frequency_hz == pytest.approx(f, rel=0.03)
    assert bounce.natural_frequency_hz < f  # the contacts in series only soften it
    zeta = 2 * cz / (2 * math.sqrt(2 * kz * m_total))
    assert bounce.damping_ratio == pytest.approx(zeta, rel=0.08)
