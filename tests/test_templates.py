"""The secondary-suspension template: named, placed and repeated as a wagon will use it — two
suspensions under two free bolsters in one model, one at the origin and one 10 m ahead —
against the laws they must obey (translation invariance, independent copies, names)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wedgerig import _engine, load_scenario
from wedgerig.templates.suspension import (
    INTERFACES,
    SIDE_FRAMES,
    WEDGES,
    SuspensionPorts,
    add_secondary_suspension,
)


def two_bogies(data: dict, ahead_m: float = 10.0, friction: bool = True):
    """Two fixed side-frame pairs, each with a free bolster on the suspension template."""
    g = data["environment"]["gravity_m_per_s2"]
    b = _engine.ModelBuilder(gravity=[0.0, 0.0, -g])
    bol, sf = data["bolster"], data["side_frame"]
    parts = []
    for k, x in enumerate((0.0, ahead_m), start=1):
        prefix = f"bogie{k}."
        sides = {}
        for name, sy in SIDE_FRAMES.items():
            pos = (x, sy * sf["cg_lateral_m"], sf["cg_height_m"])
            i = b.add_fixed_body(prefix + name, sf["mass_kg"], list(sf["inertia_kg_m2"]), pos)
            sides[sy] = (i, pos)
        cg = (x, 0.0, bol["cg_height_m"])
        # a loaded bolster (its own mass plus a carbody share), released at the reference
        i_b = b.add_free_body(
            prefix + "bolster", bol["mass_kg"] + 6200.0, list(bol["inertia_kg_m2"]), list(cg)
        )
        parts.append(
            add_secondary_suspension(
                b,
                data,
                SuspensionPorts(bolster=i_b, side_frames=sides),
                origin=(x, 0.0, 0.0),
                prefix=prefix,
                friction=friction,
            )
        )
    return b, parts


def test_names_are_prefixed_and_every_wedge_has_its_contacts():
    data = load_scenario("free-unloaded").data
    b, (one, two) = two_bogies(data)
    names = b.body_names()
    for k in (1, 2):
        for w in WEDGES:
            assert f"bogie{k}.{w}" in names
    assert set(one.contacts) == {f"bogie1.{w}" for w in WEDGES}
    for w, by_interface in two.contacts.items():
        assert w.startswith("bogie2.")
        assert set(by_interface) == set(INTERFACES)
        assert all(
            len(c) == 4 and all(n.startswith(w + ".") for n in c) for c in by_interface.values()
        )
    # bodies, springs, contacts: two of everything the rig has (its 4 wedges, 4 wedge
    # springs + 2 nests, 16 contacts per wedge), plus the 2 × 3 bodies made here
    n_bodies, n_springs, n_contacts = b.counts()
    assert (n_bodies, n_springs, n_contacts) == (2 * (4 + 3), 2 * 6, 2 * 4 * 16)
    # the second copy is the first moved 10 m forward
    for w in WEDGES:
        r1 = np.array(one.reference[f"bogie1.{w}"])
        r2 = np.array(two.reference[f"bogie2.{w}"])
        np.testing.assert_allclose(r2 - r1, [10.0, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("friction, atol_m", [(False, 1e-9), (True, 1e-4)])
def test_a_suspension_settles_the_same_wherever_it_is_placed(friction, atol_m):
    data = load_scenario("free-unloaded").data
    b, _ = two_bogies(data, friction=friction)
    sim = _engine.Simulator(b, rtol=3e-4, atol=3e-8, max_step=1e-3, output_rate_hz=200.0)
    sim.advance_to(0.6)
    names = sim.channel_names()
    x = sim.samples()
    z1 = x[:, names.index("bogie1.bolster.z")]
    z2 = x[:, names.index("bogie2.bolster.z")]
    # they fall onto their springs: the same motion at x = 0 and x = 10 m — to round-off
    # without friction; with it, round-off is amplified by the stick–slip chatter (chaotic),
    # so only to a tenth of a millimetre
    assert z1[-1] < z1[0] - 1e-3
    np.testing.assert_allclose(z2, z1, atol=atol_m)
    # and stay where they were put, fore and aft
    x1 = x[:, names.index("bogie1.bolster.x")]
    x2 = x[:, names.index("bogie2.bolster.x")]
    np.testing.assert_allclose(x2 - x1, 10.0, atol=atol_m)


@pytest.mark.parametrize("layout", ["variable-damping", "constant-damping"])
def test_template_builds_both_layouts(layout):
    data = load_scenario("free-unloaded").set("layout", layout).data
    b, _ = two_bogies(data)
    assert b.counts()[1] == 12


# ---------------------------------------------------------------- carbody template
def carbody_on_two_bolsters(params, bolster_motion=None):
    """The carbody template on two bolsters 14.6 m apart (fixed, or the first driven)."""
    from wedgerig.templates.carbody import add_carbody

    b = _engine.ModelBuilder(gravity=[0.0, 0.0, -9.81])
    bolsters = []
    for k, x in enumerate((7.3, -7.3), start=1):
        cg = (x, 0.0, 0.701)
        if k == 1 and bolster_motion is not None:
            i = b.add_driven_body(f"bolster{k}", 596.0, [323.0, 7.25, 326.3], cg, **bolster_motion)
        else:
            i = b.add_fixed_body(f"bolster{k}", 596.0, [323.0, 7.25, 326.3], cg)
        bolsters.append((i, cg))
    return b, add_carbody(b, params, bolsters)


def run(b, t_end, rate=500.0):
    sim = _engine.Simulator(b, rtol=1e-4, atol=1e-9, max_step=1e-3, output_rate_hz=rate)
    sim.advance_to(t_end)
    names = sim.channel_names()
    x = sim.samples()
    return lambda ch: x[:, names.index(ch)]


def settled(ch, name: str) -> float:
    # the mean over the last 0.2 s: the bowls' small remaining ring-down averages out
    return float(np.mean(ch(name)[-100:]))


def test_the_simulator_reports_every_work_quadrature_as_its_channels_sample_it():
    # the carbody settling on two fixed bolsters: nothing is driven and no rails work, the
    # contacts' damping dissipates what the drop releases; the getters read the quadratures
    # the channels work.drive, work.dissipated, work.rails sample (at the last sample)
    from wedgerig.templates.carbody import CarbodyParams

    b, _ = carbody_on_two_bolsters(CarbodyParams())
    sim = _engine.Simulator(b, rtol=1e-4, atol=1e-9, max_step=1e-3, output_rate_hz=500.0)
    sim.advance_to(0.3)
    names, x = sim.channel_names(), sim.samples()
    drive, dissipated, rails, along_x = sim.quadratures
    assert (drive, dissipated) == sim.work
    assert drive == 0.0 and rails == 0.0 and along_x == 0.0 and dissipated > 0.0
    assert x[-1, names.index("work.dissipated")] == dissipated
    assert x[-1, names.index("work.rails")] == rails


def test_carbody_rests_on_its_centre_bowls_with_the_weight_shared_by_hand():
    from wedgerig.templates.carbody import CarbodyParams

    params = CarbodyParams(side_bearing_type="gap")  # gap bearings: the bowls carry all
    b, body = carbody_on_two_bolsters(params)
    ch = run(b, 0.6)
    weight = params.total_mass_kg * 9.81
    total = 0.0
    for k in (1, 2):
        bowl = sum(settled(ch, f"{c}.fn") for c in body.contacts[k]["centre_bowl"])
        # the c.g. midway: each bowl carries half, each of its 8 points an eighth of that
        assert bowl == pytest.approx(weight / 2, rel=1e-3)
        for c in body.contacts[k]["centre_bowl"]:
            assert settled(ch, f"{c}.fn") == pytest.approx(weight / 16, rel=1e-2)
        for c in body.contacts[k]["rim"] + body.contacts[k]["side_bearing"]:
            assert ch(f"{c}.fn")[-1] == 0.0
        # the gap side bearings start their clearance open and lose the bowl's deflection
        k_bowl = params.centre_bowl_points * params.centre_bowl_law.stiffness_n_per_m
        gap = params.side_bearing_clearance_mm * 1e-3
        for c in body.contacts[k]["side_bearing"]:
            assert ch(f"{c}.pen")[0] == pytest.approx(-gap, abs=1e-12)
            assert settled(ch, f"{c}.pen") == pytest.approx(-gap + weight / 2 / k_bowl, abs=2e-7)
        total += bowl
    assert total == pytest.approx(weight, rel=1e-4)


def test_constant_contact_side_bearings_push_with_their_preload():
    from wedgerig.templates.carbody import CarbodyParams

    params = CarbodyParams(side_bearing_type="constant-contact")
    b, body = carbody_on_two_bolsters(params)
    ch = run(b, 0.8)
    weight = params.total_mass_kg * 9.81
    p = params.side_bearing_preload_kn * 1e3
    k_sb = params.side_bearing_stiffness_mn_per_m * 1e6
    k_bowl = params.centre_bowl_points * params.centre_bowl_law.stiffness_n_per_m
    # the bowl sinks by δ under what the side bearings leave it, and the carbody presses the
    # bearings by as much more: K_b·δ + 2(P + k_sb·δ) = W/2
    delta = (weight / 2 - 2 * p) / (k_bowl + 2 * k_sb)
    for k in (1, 2):
        for c in body.contacts[k]["side_bearing"]:
            assert settled(ch, f"{c}.fn") == pytest.approx(p + k_sb * delta, rel=1e-4)
        bowl = sum(settled(ch, f"{c}.fn") for c in body.contacts[k]["centre_bowl"])
        assert bowl == pytest.approx(k_bowl * delta, rel=2e-3)
    every = sum(
        settled(ch, f"{c}.fn") for k in (1, 2) for group in body.contacts[k].values() for c in group
    )
    assert every == pytest.approx(weight, rel=1e-4)


def test_a_constant_contact_side_bearing_goes_solid_past_its_travel():
    # the default 15.9 mm of travel (AAR M-948's long travel) is far beyond the bowls' sink
    # under the weight (21 µm), so the solid stops stay open; with a travel of 10 µm they
    # close: K_b·δ + 2·(P + k_sb·δ) + 2·K_s·(δ − travel) = W/2, K_s the bowl's point stiffness
    # (the stop's law), δ the carbody's sink
    from wedgerig.templates.carbody import CarbodyParams

    default = CarbodyParams()
    assert default.side_bearing_type == "constant-contact"
    b, body = carbody_on_two_bolsters(default)
    ch = run(b, 0.6)
    for k in (1, 2):
        assert len(body.contacts[k]["side_bearing_stop"]) == 2
        for c in body.contacts[k]["side_bearing_stop"]:
            assert np.max(ch(f"{c}.fn")) == 0.0
    travel = 10e-6
    params = CarbodyParams(side_bearing_travel_mm=travel * 1e3)
    b, body = carbody_on_two_bolsters(params)
    ch = run(b, 0.8)
    weight = params.total_mass_kg * 9.81
    p = params.side_bearing_preload_kn * 1e3
    k_sb = params.side_bearing_stiffness_mn_per_m * 1e6
    k_s = params.centre_bowl_law.stiffness_n_per_m
    k_bowl = params.centre_bowl_points * k_s
    delta = (weight / 2 - 2 * p + 2 * k_s * travel) / (k_bowl + 2 * k_sb + 2 * k_s)
    assert delta > travel  # the stops carry
    for k in (1, 2):
        for c in body.contacts[k]["side_bearing_stop"]:
            assert settled(ch, f"{c}.fn") == pytest.approx(k_s * (delta - travel), rel=2e-3)
        for c in body.contacts[k]["side_bearing"]:
            assert settled(ch, f"{c}.fn") == pytest.approx(p + k_sb * delta, rel=1e-4)
    every = sum(
        settled(ch, f"{c}.fn") for k in (1, 2) for group in body.contacts[k].values() for c in group
    )
    assert every == pytest.approx(weight, rel=1e-4)


def test_centre_bowl_friction_moment_is_mu_n_r_while_the_bogie_turns():
    from wedgerig.templates.carbody import CarbodyParams

    params = CarbodyParams(side_bearing_type="gap")  # gap bearings: the bowls carry all
    # bogie 1 yaws ±0.02 rad at 0.5 Hz: the plate's points slide at up to 11 mm/s (≫ v_str)
    motion = dict(amplitude=[0, 0, 0, 0, 0, 0.02], frequency_hz=0.5, start_time=0.3)
    b, body = carbody_on_two_bolsters(params, bolster_motion=motion)
    ch = run(b, 1.3)
    t = np.arange(len(ch("bolster1.mz"))) / 500.0
    # the moment the bolster's driver needs is the bowl's friction moment; take it where the
    # yaw rate peaks (t = 0.3 + 1.0 s: fastest, sliding since the turn began)
    i = int(round(1.3 * 500.0)) - 1
    assert abs(t[i] - 1.298) < 1e-9
    weight = params.total_mass_kg * 9.81
    mu = params.centre_bowl_law.mu_sliding
    expected = mu * (weight / 2) * params.centre_bowl_radius_m
    assert abs(ch("bolster1.act_mz")[i]) == pytest.approx(expected, rel=0.02)
    # the other bowl holds the carbody: it hardly turns
    assert abs(ch("carbody.rz")[i]) < 1e-4


def test_constant_contact_bearings_add_their_friction_to_the_bowls_while_the_bogie_turns():
    # the same turn with the default constant-contact bearings: the driver's moment is the
    # bowl's μ∞·N_bowl·r on what the bearings leave it, N_bowl = K_b·δ, plus the two bearings'
    # μ_sb·N_sb·l, N_sb = P + k_sb·δ (δ the carbody's sink, as in the preload test): the
    # bearings' yaw friction that holds the empty bogies in the hunting cycle
    # (docs/model.md, "The critical speed of the wagon")
    from wedgerig.templates.carbody import CarbodyParams

    params = CarbodyParams()
    assert params.side_bearing_type == "constant-contact"
    motion = dict(amplitude=[0, 0, 0, 0, 0, 0.02], frequency_hz=0.5, start_time=0.3)
    b, body = carbody_on_two_bolsters(params, bolster_motion=motion)
    ch = run(b, 1.3)
    i = int(round(1.3 * 500.0)) - 1
    weight = params.total_mass_kg * 9.81
    p = params.side_bearing_preload_kn * 1e3
    k_sb = params.side_bearing_stiffness_mn_per_m * 1e6
    k_bowl = params.centre_bowl_points * params.centre_bowl_law.stiffness_n_per_m
    delta = (weight / 2 - 2 * p) / (k_bowl + 2 * k_sb)
    bowl = params.centre_bowl_law.mu_sliding * k_bowl * delta * params.centre_bowl_radius_m
    bearings = 2 * params.side_bearing_mu * (p + k_sb * delta) * params.side_bearing_lateral_m
    # 0.60 + 8.40 kN·m: the bearings' part is 14 times the bowl's
    assert bearings > 10 * bowl
    assert abs(ch("bolster1.act_mz")[i]) == pytest.approx(bowl + bearings, rel=0.02)
    assert abs(ch("carbody.rz")[i]) < 1e-4


# ---------------------------------------------------------------- side-frame template
def fixed_wheelsets(b, wheelbase_m: float, x_m: float = 0.0, prefix: str = ""):
    """Two wheelsets held fixed (stand-ins for the wheelset template), leading first."""
    out = []
    for k, x in enumerate((x_m + wheelbase_m / 2, x_m - wheelbase_m / 2), start=1):
        axle = (x, 0.0, 0.4572)
        i = b.add_fixed_body(f"{prefix}wheelset{k}", 1200.0, [700.0, 100.0, 700.0], axle)
        out.append((i, axle))
    return out


def bogie_on_fixed_wheelsets(data: dict, friction: bool = True):
    """A whole bogie from the templates, a carbody share lumped on its bolster, on two fixed
    wheelsets."""
    from wedgerig.templates.bogie import add_bogie, static_deflection_m
    from wedgerig.templates.side_frame import SideFrameParams

    p = SideFrameParams.from_scenario(data)
    b = _engine.ModelBuilder(gravity=[0.0, 0.0, -9.81])
    lumped = 6200.0
    bogie = add_bogie(
        b,
        data,
        fixed_wheelsets(b, p.wheelbase_m),
        bolster_extra_mass_kg=lumped,
        drop_m=static_deflection_m(data, lumped),
        friction=friction,
    )
    sprung = data["bolster"]["mass_kg"] + lumped + 4 * data["wedge"]["mass_kg"]
    return b, bogie.side_frames, sprung + 2 * p.mass_kg


def test_bogie_from_templates_stands_on_its_adapters_with_the_weight_by_hand():
    data = load_scenario("free-unloaded").data
    b, frames, mass = bogie_on_fixed_wheelsets(data)
    ch = run(b, 1.0)
    weight = mass * 9.81
    roofs = [c for names in frames.contacts.values() for c in names["roof"]]
    assert len(roofs) == 4
    loads = [settled(ch, f"{c}.fn") for c in roofs]
    assert sum(loads) == pytest.approx(weight, rel=1e-3)
    # symmetric fore–aft and left–right: a quarter each
    for q in loads:
        assert q == pytest.approx(weight / 4, rel=5e-3)
    # nothing pushes the adapters against their jaws or lugs
    for names in frames.contacts.values():
        for c in names["jaw"] + names["lug"]:
            assert settled(ch, f"{c}.fn") < 1e-6 * weight


def test_adapter_jaws_take_a_tilted_gravity_after_their_clearance():
    # the side frames alone on their adapters, gravity tilted by 10° fore–aft, frictionless
    # adapters: each side frame slides across the clearance and rests on two jaws, which carry
    # m·g·sin 10° between them, each pressed in by its share over its stiffness (the c.g. at
    # the journals' height, so that the side frames do not pitch; a well-damped law, so that
    # they come to rest in a fraction of a second). Sideways the lone side frame would roll
    # about its adapter crowns — on the bogie the springs above hold it — so the lugs are
    # checked by their clearance only.
    from wedgerig.templates.interface import InterfaceLaw
    from wedgerig.templates.side_frame import SideFrameParams, add_side_frames

    axis = "x"
    tilt = math.radians(10.0)
    g = [9.81 * math.sin(tilt), 0.0, -9.81 * math.cos(tilt)]
    law = InterfaceLaw(200e6, 300e3, 0.0, 0.0)
    p = SideFrameParams(cg_height_m=0.4572, adapter_law=law)
    b = _engine.ModelBuilder(gravity=g)
    wheelsets = []
    for k, x in enumerate((p.wheelbase_m / 2, -p.wheelbase_m / 2), start=1):
        axle = (x, 0.0, 0.4572)
        wheelsets.append(
            (b.add_fixed_body(f"wheelset{k}", 1200.0, [700.0, 100.0, 700.0], axle), axle)
        )
    frames = add_side_frames(b, p, wheelsets)
    ch = run(b, 0.6)
    push = p.mass_kg * 9.81 * math.sin(tilt)
    # gravity along +x pushes the side frames forward: the rear jaws stop the adapters
    kind, which = "jaw", "jaw_rear"
    clearance = p.adapter_longitudinal_clearance_mm * 1e-3
    k = law.stiffness_n_per_m
    for name in ("side_frame_l", "side_frame_r"):
        stops = [
            c
            for tag, names in frames.contacts.items()
            if tag.startswith(name)
            for c in names[kind]
            if c.endswith(which)
        ]
        assert len(stops) == 2
        assert sum(settled(ch, f"{c}.fn") for c in stops) == pytest.approx(push, rel=1e-3)
        for c in stops:
            assert settled(ch, f"{c}.pen") == pytest.approx(push / 2 / k, rel=1e-3)
        roofs = [c for tag, n in frames.contacts.items() if tag.startswith(name) for c in n["roof"]]
        weight_normal = p.mass_kg * 9.81 * math.cos(tilt)
        assert sum(settled(ch, f"{c}.fn") for c in roofs) == pytest.approx(weight_normal, rel=1e-3)
        # it moved across the clearance, and the stops' elastic give
        moved = settled(ch, f"{name}.{axis}") - ch(f"{name}.{axis}")[0]
        assert moved == pytest.approx(clearance + push / 2 / k, rel=1e-3)
        # the lugs: the lateral clearance open on either side
        for c in (c for t, n in frames.contacts.items() if t.startswith(name) for c in n["lug"]):
            assert ch(f"{c}.pen")[0] == pytest.approx(-p.adapter_lateral_clearance_mm * 1e-3)


def test_carbody_on_two_bogies_on_four_wheelsets_puts_its_weight_on_the_adapters():
    # the wagon's load path from the templates (wheelsets held fixed): carbody → centre bowls
    # → bolsters → wedges and nests → side frames → adapters; the adapter roofs carry the
    # weight of everything above them, each bogie half of it
    from wedgerig.templates.bogie import add_bogie, static_deflection_m
    from wedgerig.templates.carbody import CarbodyParams, add_carbody
    from wedgerig.templates.side_frame import SideFrameParams

    data = load_scenario("free-unloaded").data
    sfp = SideFrameParams.from_scenario(data)
    car = CarbodyParams(side_bearing_type="gap")  # gap bearings: the bowls carry all
    b = _engine.ModelBuilder(gravity=[0.0, 0.0, -9.81])
    bogies = []
    half = 7.311
    for k, x in enumerate((half, -half), start=1):
        prefix = f"bogie{k}."
        ws = fixed_wheelsets(b, sfp.wheelbase_m, x, prefix)
        drop = static_deflection_m(data, car.total_mass_kg / 2)
        bogies.append(add_bogie(b, data, ws, origin=(x, 0.0, 0.0), prefix=prefix, drop_m=drop))
    # the carbody starts on the bolsters as they will settle (frictionless estimate)
    body = add_carbody(b, car, [(g.bolster, g.bolster_cg) for g in bogies])
    ch = run(b, 1.5)
    bogie_mass = data["bolster"]["mass_kg"] + 4 * data["wedge"]["mass_kg"] + 2 * sfp.mass_kg
    weight = (car.total_mass_kg + 2 * bogie_mass) * 9.81
    per_bogie = []
    for g in bogies:
        roofs = [c for names in g.side_frames.contacts.values() for c in names["roof"]]
        per_bogie.append(sum(settled(ch, f"{c}.fn") for c in roofs))
    assert sum(per_bogie) == pytest.approx(weight, rel=1e-3)
    for load in per_bogie:
        assert load == pytest.approx(weight / 2, rel=2e-3)
    # the centre bowls carry the carbody
    bowls = sum(settled(ch, f"{c}.fn") for k in (1, 2) for c in body.contacts[k]["centre_bowl"])
    assert bowls == pytest.approx(car.total_mass_kg * 9.81, rel=1e-3)
