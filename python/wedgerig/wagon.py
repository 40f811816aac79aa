"""A three-piece-bogie freight wagon on track, assembled from the subsystem templates (issue
8): four wheelsets on the rails (``templates.wheelset``, the wheel–rail element),
two bogies — each a bolster, its secondary suspension and two side frames on its two
wheelsets' journals (``templates.bogie``) — and the carbody on the two centre bowls and four
side bearings (``templates.carbody``), in the track frame moving at the track speed.

Numbering from the leading end (BRIEF §7): bogie 1 leads at x = +bogie_half_distance,
wheelsets 1–2 under it (1 leading), 3–4 under bogie 2. Names: ``wheelset1`` … ``wheelset4``
with elements ``ws1`` … ``ws4``; ``bogie1.bolster``, ``bogie1.wedge_fl``,
``bogie1.side_frame_l``, …; ``carbody``. The ``[wheelset]``, ``[wheelrail]`` and ``[track]``
keys of a scenario give the wheelsets and the track, its suspension tables the suspensions,
the templates' parameter sets the rest (docs/model.md, "Templates for the wagon").

The experiments (``assembly = "wagon"`` scenarios: standing, critical speed, curving,
lock-up over a twist or dip, ride on FRA track) are read by ``compute_metrics`` and
``track_metrics`` (docs/model.md, "The wagon" and the sections after it).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from . import _engine
from .lockup import FACES, MODE_SLIP, face_stick
from .templates.bogie import Bogie, add_bogie, static_deflection_m
from .templates.carbody import Carbody, CarbodyParams, add_carbody
from .templates.side_frame import SideFrameParams
from .templates.wheelset import WheelsetPart, add_wheelset
from .wheelrail.irregularity import apply_irregularity, rails_offset_m
from .wheelrail.layout import apply_layout
from .wheelset import TRACK, engine_table, table_of

#: half the distance between the bogie centres (m): mbsim-wagons (lafer-unicamp), input2.in
BOGIE_HALF_DISTANCE_M = 7.311


@dataclass
class Wagon:
    """A built wagon: the engine builder and the parts the analysis needs."""

    builder: object
    wheelsets: list[WheelsetPart] = field(default_factory=list)
    bogies: list[Bogie] = field(default_factory=list)
    carbody: Carbody | None = None
    #: the wagon's weight (N) and its mass by part (kg)
    weight_n: float = 0.0
    masses_kg: dict[str, float] = field(default_factory=dict)
    #: what ``run`` reads of an assembly
    direction: str = "wagon"
    end_time_s: float = 0.0
    #: the scenario's ``[track]`` table (the speed ramp: the ``speed_kmh`` channel)
    track: dict = field(default_factory=dict)
    #: the carbody's parameters (its mass and inertia: the carbody accelerations)
    carbody_params: CarbodyParams | None = None
    #: every free body's name and mass (kg): the wagon's momentum along the track
    body_masses_kg: dict[str, float] = field(default_factory=dict)
    #: gravity (m/s², down)
    gravity_m_per_s2: float = 9.81
    #: the steepest contact angle of the wheel profile on the rail (rad): Nadal's δ
    flange_angle_rad: float = float("nan")


def build_wagon(
    data: dict,
    *,
    carbody: CarbodyParams | None = None,
    side_frame: SideFrameParams | None = None,
    bogie_half_distance_m: float = BOGIE_HALF_DISTANCE_M,
    friction: bool = True,
) -> Wagon:
    """Builds the wagon of a resolved scenario (``Scenario.data``) on ideal track at the
    ``[track]`` speed (straight where it starts; a curve ahead if ``track.curve`` says so),
    every part started at its frictionless static position."""
    car = carbody or CarbodyParams()
    sfp = side_frame or SideFrameParams.from_scenario(data)
    g = data["environment"]["gravity_m_per_s2"]
    tr = data["track"]
    b = _engine.ModelBuilder(gravity=[0.0, 0.0, -g])
    ramp_end = tr["ramp_start_s"] + tr["ramp_duration_s"]
    b.set_track_speed(
        tr["speed_kmh"] / 3.6, tr["acceleration_m_per_s2"], tr["ramp_start_s"], ramp_end
    )
    irr = apply_irregularity(b, data)
    apply_layout(b, data)
    table = table_of(data)
    etab = engine_table(table)
    rail = b.add_fixed_body(TRACK, 1.0, [1.0, 1.0, 1.0], [0.0, 0.0, 0.0])

    # masses, for the start positions and the weight
    wd, bol = data["wedge"], data["bolster"]
    bogie_sprung = bol["mass_kg"] + 4 * wd["mass_kg"]
    masses = {
        "carbody": car.total_mass_kg,
        "bolsters and wedges": 2 * bogie_sprung,
        "side frames": 4 * sfp.mass_kg,
        "wheelsets": 4 * data["wheelset"]["mass_kg"],
    }
    total = sum(masses.values())
    wagon = Wagon(builder=b, weight_n=total * g, masses_kg=masses, carbody_params=car)
    wagon.gravity_m_per_s2 = g
    # the steepest contact angle the wheels reach, first or second point (the flank is a
    # second point since the table's flange rule)
    ang = np.abs(
        np.nan_to_num(
            np.r_[
                table.columns["left_contact_angle_rad"], table.columns["left2_contact_angle_rad"]
            ],
            nan=0.0,
        )
    )
    wagon.flange_angle_rad = float(np.max(ang))
    # each wheelset carries a quarter of everything above it, and itself
    above = total - masses["wheelsets"]
    load_per_wheelset = (above / 4 + data["wheelset"]["mass_kg"]) * g
    half_wb = 0.5 * sfp.wheelbase_m
    drop = static_deflection_m(data, car.total_mass_kg / 2)
    n = 0
    for k, xb in enumerate((bogie_half_distance_m, -bogie_half_distance_m), start=1):
        pair = []
        for xw in (xb + half_wb, xb - half_wb):
            n += 1
            part = add_wheelset(
                b,
                data,
                table,
                rail,
                etab,
                x_m=xw,
                rails_offset_m=rails_offset_m(irr, xw),
                load_n=load_per_wheelset,
                name=f"wheelset{n}",
                element=f"ws{n}",
            )
            wagon.wheelsets.append(part)
            wagon.body_masses_kg[part.name] = data["wheelset"]["mass_kg"]
            pair.append((part.index, part.axle))
        bogie = add_bogie(
            b,
            data,
            pair,
            origin=(xb, 0.0, 0.0),
            prefix=f"bogie{k}.",
            side_frame_params=sfp,
            drop_m=drop,
            friction=friction,
        )
        wagon.bogies.append(bogie)
        wagon.body_masses_kg[f"bogie{k}.bolster"] = bol["mass_kg"]
        for w in bogie.suspension.contacts:
            wagon.body_masses_kg[w] = wd["mass_kg"]
        for sf in ("side_frame_l", "side_frame_r"):
            wagon.body_masses_kg[f"bogie{k}.{sf}"] = sfp.mass_kg
    wagon.carbody = add_carbody(
        b,
        car,
        [(bg.bolster, bg.bolster_cg) for bg in wagon.bogies],
        drop_m=drop,
        friction=friction,
    )
    wagon.body_masses_kg[wagon.carbody.name] = car.total_mass_kg
    add_drawgear(b, data, rail, wagon.carbody.index, wagon.carbody.cg)
    return wagon


#: the spring of the drawgear in the directions it does not hold (N/m, N·m/rad): the
#: engine's springs want a positive definite stiffness; 1 N/m against the suspension's MN/m
DRAWGEAR_SLACK = 1.0
#: the drawgear element's name (its channels: ``drawgear.fx`` …, the force on the carbody)
DRAWGEAR = "drawgear"


def add_drawgear(b, data: dict, rail: int, carbody: int, cg) -> int:
    """The train's hold on the wagon's speed: a longitudinal spring-damper from the track
    frame's origin body ``rail`` to the carbody's c.g. (``wagon.drawgear_stiffness_kn_per_m``,
    ``wagon.drawgear_damping_kn_s_per_m``; slack, ``DRAWGEAR_SLACK``, in every other
    direction). Without it nothing but the creep would slow the wagon: its wheelsets spin
    freely, so when the track frame decelerates (``track.acceleration_m_per_s2``) the wagon
    rolls on at its starting speed, ahead of the frame (what every decreasing-speed run did
    until 2026-12-18). With it the train sets the speed, as a locomotive does through the
    couplers: the wagon is pulled back (or along, against its running resistance), the
    wheelsets' spin follows through the longitudinal creep. Returns the element's index."""
    wg = data["wagon"]
    k = wg["drawgear_stiffness_kn_per_m"] * 1e3
    c = wg["drawgear_damping_kn_s_per_m"] * 1e3
    slack = DRAWGEAR_SLACK
    stiffness = np.diag([k, slack, slack, slack, slack, slack])
    damping = np.diag([c, 0.0, 0.0, 0.0, 0.0, 0.0])
    cg = [float(v) for v in cg]
    return b.add_spring(DRAWGEAR, rail, carbody, stiffness, cg, [0.0, 0.0, 0.0], damping=damping)


# ---------------------------------------------------------------- the wagon as an assembly
# (``assembly = "wagon"``): what ``run.simulate`` needs of it


def params_of(data: dict) -> tuple[CarbodyParams, SideFrameParams, float]:
    """The templates' parameter sets and the bogie half distance (m) of a scenario: the
    carbody and cargo masses from ``[load]``, the rest from ``[wagon]`` (scenario units); the
    contact stiffness and damping of the bowls and adapters stay the templates' defaults."""
    from dataclasses import replace

    ld, wg = data["load"], data["wagon"]
    car = CarbodyParams(
        mass_kg=ld["carbody_mass_kg"],
        inertia_kg_m2=tuple(wg["carbody_inertia_kg_m2"]),
        cg_height_m=wg["carbody_cg_height_m"],
        cargo_mass_kg=ld["cargo_mass_kg"],
        cargo_cg_height_m=wg["cargo_cg_height_m"],
        centre_bowl_height_m=wg["centre_bowl_height_m"],
        centre_bowl_radius_m=wg["centre_bowl_radius_m"],
        centre_bowl_law=replace(
            CarbodyParams().centre_bowl_law,
            mu_static=wg["centre_bowl_mu_static"],
            mu_sliding=wg["centre_bowl_mu_sliding"],
        ),
        side_bearing_lateral_m=wg["side_bearing_lateral_m"],
        side_bearing_type=wg["side_bearing_type"],
        side_bearing_clearance_mm=wg["side_bearing_clearance_mm"],
        side_bearing_preload_kn=wg["side_bearing_preload_kn"],
        side_bearing_stiffness_mn_per_m=wg["side_bearing_stiffness_mn_per_m"],
        side_bearing_travel_mm=wg["side_bearing_travel_mm"],
        side_bearing_mu=wg["side_bearing_mu"],
    )
    sfp = SideFrameParams.from_scenario(
        data,
        wheelbase_m=wg["wheelbase_m"],
        adapter_longitudinal_clearance_mm=wg["adapter_longitudinal_clearance_mm"],
        adapter_lateral_clearance_mm=wg["adapter_lateral_clearance_mm"],
        adapter_law=replace(
            SideFrameParams().adapter_law,
            mu_static=wg["adapter_mu_static"],
            mu_sliding=wg["adapter_mu_sliding"],
        ),
        adapter_model=wg["adapter_model"],
        adapter_pad_longitudinal_n_per_m=wg["adapter_pad_longitudinal_mn_per_m"] * 1e6,
        adapter_pad_lateral_n_per_m=wg["adapter_pad_lateral_mn_per_m"] * 1e6,
        adapter_pad_vertical_n_per_m=wg["adapter_pad_vertical_mn_per_m"] * 1e6,
    )
    return car, sfp, 0.5 * wg["bogie_centre_distance_m"]


def build_wagon_assembly(data: dict, *, friction: bool = True) -> Wagon:
    """The wagon of a scenario with ``assembly = "wagon"`` (its parameters: ``params_of``),
    run for ``track.duration_s``; ``friction=False`` zeroes the wedges', bowls', side
    bearings' and adapters' friction (not the wheel–rail creep)."""
    car, sfp, half = params_of(data)
    wagon = build_wagon(
        data, carbody=car, side_frame=sfp, bogie_half_distance_m=half, friction=friction
    )
    wagon.end_time_s = data["track"]["duration_s"]
    wagon.track = dict(data["track"])
    return wagon


#: the wheels, from the leading end: (element, side)
def _wheels(wagon: Wagon) -> list[tuple[str, str]]:
    return [(w.element, side) for w in wagon.wheelsets for side in ("l", "r")]


#: what each wedge face point contributes: its mode and slip speed (lock-up), normal force and
#: force vector
FACE_CHANNELS = ("mode", "slip", "fn", "fx", "fy", "fz")


def required_channels(wagon: Wagon) -> list[str]:
    """The raw engine channels ``derive_channels`` reads."""
    names = [f"{e}.{s}.{c}" for e, s in _wheels(wagon) for c in ("q", "y", "l_v")]
    names += [f"{w.element}.{c}" for w in wagon.wheelsets for c in ("y", "yaw")]
    for k in range(1, len(wagon.bogies) + 1):
        names += [f"bogie{k}.bolster.{c}" for c in ("z", "rz")]
        names += [f"bogie{k}.side_frame_{s}.x" for s in ("l", "r")]
        names += [f"bogie{k}.side_frame_{s}.nest.fz" for s in ("l", "r")]
    names += ["carbody.z", "carbody.rz"]
    # the wedges' faces (lock-up), the carbody's forces (its accelerations), every body's
    # fore-and-aft velocity (the wagon's momentum) and the energies
    for bogie in wagon.bogies:
        for faces in bogie.suspension.contacts.values():
            names += [f"{c}.{q}" for f in FACES for c in faces[f] for q in FACE_CHANNELS]
    names += [f"carbody.{c}" for c in ("fx", "fy", "fz", "mx", "my", "mz")]
    names += [f"{e}.{s}.l_v" for e, s in _wheels(wagon)]
    names += [f"{b}.vx" for b in wagon.body_masses_kg]
    names += [f"{DRAWGEAR}.fx"]
    from .run import GLOBAL_CHANNELS

    names += list(GLOBAL_CHANNELS)
    return names


def derive_channels(wagon: Wagon, raw):
    """Time histories in SI with units in the names: per wheel Q (``ws1_l_q_n`` …), their sum,
    Y (``ws1_l_y_n``: the wheel's lateral force on the rail towards the field side) and L/V
    (``ws1_l_l_v``), per wheelset its lateral shift and yaw (angle of attack) relative to its
    local track, per bogie the bolster's deflection below its reference, the warp angle
    (side frames' relative fore–aft displacement over their lateral distance, less the
    bolster's yaw: the lozenging of the bogie) and the bolster's yaw relative to the carbody
    (``bogie1_yaw_rel_carbody_rad``: the turn of the centre bowl), and the carbody's sink."""
    import pandas as pd

    out = {"time_s": raw["time"].to_numpy()}
    if wagon.track:
        from .critical import speed_kmh

        out["speed_kmh"] = speed_kmh({"track": wagon.track}, out["time_s"])
    total = 0.0
    for e, s in _wheels(wagon):
        q = raw[f"{e}.{s}.q"].to_numpy()
        out[f"{e}_{s}_q_n"] = q
        total = total + q
    out["wheel_load_sum_n"] = total
    for e, s in _wheels(wagon):
        out[f"{e}_{s}_y_n"] = raw[f"{e}.{s}.y"].to_numpy()
        out[f"{e}_{s}_l_v"] = raw[f"{e}.{s}.l_v"].to_numpy()
    for w in wagon.wheelsets:
        out[f"{w.element}_y_m"] = raw[f"{w.element}.y"].to_numpy()
        out[f"{w.element}_yaw_rad"] = raw[f"{w.element}.yaw"].to_numpy()
    for k, bogie in enumerate(wagon.bogies, start=1):
        out[f"bogie{k}_bolster_deflection_m"] = (
            bogie.bolster_cg[2] - raw[f"bogie{k}.bolster.z"].to_numpy()
        )
        xl = raw[f"bogie{k}.side_frame_l.x"].to_numpy()
        xr = raw[f"bogie{k}.side_frame_r.x"].to_numpy()
        yl = bogie.side_frames.side_frames[1.0][1][1]
        yr = bogie.side_frames.side_frames[-1.0][1][1]
        out[f"bogie{k}_warp_rad"] = ((xr - xr[0]) - (xl - xl[0])) / (yl - yr) - raw[
            f"bogie{k}.bolster.rz"
        ].to_numpy()
        out[f"bogie{k}_yaw_rel_carbody_rad"] = (
            raw[f"bogie{k}.bolster.rz"].to_numpy() - raw["carbody.rz"].to_numpy()
        )
    out["carbody_sink_m"] = wagon.carbody.cg[2] - raw["carbody.z"].to_numpy()
    # each side's spring nest (bolster on side frame): its vertical force, N
    for k in range(1, len(wagon.bogies) + 1):
        for s in ("l", "r"):
            out[f"bogie{k}_nest_{s}_fz_n"] = raw[f"bogie{k}.side_frame_{s}.nest.fz"].to_numpy()
    for e, s in _wheels(wagon):
        out[f"{e}_{s}_l_v"] = raw[f"{e}.{s}.l_v"].to_numpy()
    # the wedges' face stick (lockup.face_stick): bogie1_wedge_fl_column_stick, …; and each
    # face's normal force (the sum over its points) and friction force (the resultant's part
    # in the face: its points share one normal, so |ΣF|² = (Σ fn)² + |friction|²)
    for bogie in wagon.bogies:
        for w, faces in bogie.suspension.contacts.items():
            for f in FACES:
                name = f"{w.replace('.', '_')}_{f}"
                modes = [raw[f"{c}.mode"].to_numpy() for c in faces[f]]
                out[f"{name}_stick"] = face_stick(modes)
                # the face's slip speed: the mean over its points of their tangential speed
                # while they slip (a stuck point's is its stick spring's elastic motion, an
                # open point's 0)
                sliding = [
                    np.where(np.abs(mode - MODE_SLIP) < 0.5, raw[f"{c}.slip"].to_numpy(), 0.0)
                    for c, mode in zip(faces[f], modes, strict=True)
                ]
                out[f"{name}_slip_m_s"] = sum(sliding) / len(sliding)
                normal = sum(raw[f"{c}.fn"].to_numpy() for c in faces[f])
                resultant = [sum(raw[f"{c}.f{a}"].to_numpy() for c in faces[f]) for a in "xyz"]
                square = sum(r * r for r in resultant) - normal * normal
                out[f"{name}_normal_n"] = normal
                out[f"{name}_friction_n"] = np.sqrt(np.maximum(square, 0.0))
    # carbody accelerations (track frame, small angles): at the c.g. from the resultant
    # element force, a = F/m + g; over each bogie centre x_k adding the pitch and yaw
    # accelerations from the moments, a_z − (M_y/I_y)·x_k, a_y + (M_z/I_z)·x_k
    mass, inertia, _ = wagon.carbody_params.body_properties()
    g = wagon.gravity_m_per_s2
    az = raw["carbody.fz"].to_numpy() / mass - g
    ay = raw["carbody.fy"].to_numpy() / mass
    out["carbody_az_m_per_s2"] = az
    out["carbody_ay_m_per_s2"] = ay
    pitch = raw["carbody.my"].to_numpy() / inertia[1]
    yaw = raw["carbody.mz"].to_numpy() / inertia[2]
    for k, bogie in enumerate(wagon.bogies, start=1):
        xk = bogie.bolster_cg[0] - wagon.carbody.cg[0]
        out[f"carbody_az_bogie{k}_m_per_s2"] = az - pitch * xk
        out[f"carbody_ay_bogie{k}_m_per_s2"] = ay + yaw * xk
    # the wagon's momentum along the track (track frame) and the energies
    px = 0.0
    for b, m in wagon.body_masses_kg.items():
        px = px + m * raw[f"{b}.vx"].to_numpy()
    out["momentum_x_kg_m_per_s"] = px
    # the drawgear's pull on the carbody along the track (N): the train holding the speed
    out["drawgear_force_n"] = raw[f"{DRAWGEAR}.fx"].to_numpy()
    out["energy_stored_j"] = (
        raw["energy.kinetic"].to_numpy()
        + raw["energy.gravity"].to_numpy()
        + raw["energy.spring"].to_numpy()
        + raw["energy.contact"].to_numpy()
    )
    out["dissipated_j"] = raw["work.dissipated"].to_numpy()
    out["rail_work_j"] = raw["work.rails"].to_numpy()
    out["rail_work_along_x_j"] = raw["work.rails_along_x"].to_numpy()
    return pd.DataFrame(out)


#: the share of the run at its end over which the static metrics average
STATIC_WINDOW = 0.25


def is_decreasing_speed(data: dict) -> bool:
    """Whether a wagon scenario runs the decreasing-speed method (a deceleration ramp)."""
    tr = data["track"]
    return tr["acceleration_m_per_s2"] < 0.0 and tr["ramp_duration_s"] > 0.0


def compute_metrics(wagon: Wagon, data: dict, ch, error: str | None = None) -> dict:
    """Static metrics of a wagon run (docs/model.md, "The wagon"): each averaged over the last
    quarter of the run. ``wheel_load_sum_n`` against ``weight_n`` (their ratio − 1 in
    ``wheel_load_error``); per wheel its Q and the largest |Q − W/8|/(W/8)
    (``wheel_load_spread``); per bogie the bolster's deflection against the frictionless hand
    value and the rig's δ_initial; the warp angle. And the hunting metrics
    (``critical.decreasing_speed`` when the track decelerates, else
    ``critical.constant_speed``); ``error`` is the run's error, if it stopped."""
    import numpy as np

    from . import critical

    t = ch["time_s"].to_numpy()
    win = t >= t[-1] * (1.0 - STATIC_WINDOW)

    def mean(col: str) -> float:
        return float(np.mean(ch[col].to_numpy()[win]))

    m: dict = {"weight_n": wagon.weight_n, "wheel_load_sum_n": mean("wheel_load_sum_n")}
    m["wheel_load_error"] = m["wheel_load_sum_n"] / wagon.weight_n - 1.0
    share = wagon.weight_n / (2 * len(wagon.wheelsets))
    spread = 0.0
    for e, s in _wheels(wagon):
        q = mean(f"{e}_{s}_q_n")
        m[f"{e}_{s}_q_n"] = q
        spread = max(spread, abs(q - share) / share)
    m["wheel_load_spread"] = spread
    hand = static_deflection_m(data, wagon.masses_kg["carbody"] / 2)
    m["static_deflection_frictionless_m"] = hand
    m["rig_delta_initial_m"] = data["excitation"]["delta_initial_mm"] * 1e-3
    for k in range(1, len(wagon.bogies) + 1):
        d = mean(f"bogie{k}_bolster_deflection_m")
        m[f"bogie{k}_bolster_deflection_m"] = d
        m[f"bogie{k}_deflection_vs_rig"] = d / m["rig_delta_initial_m"] - 1.0
        m[f"bogie{k}_warp_rad"] = mean(f"bogie{k}_warp_rad")
    m.update(track_metrics(wagon, data, ch))
    left_table = error is not None and "contact table" in error
    m.update(derailment(data, ch, error))
    if is_decreasing_speed(data):
        m.update(critical.decreasing_speed(data, ch, completed=error is None, stopped=error))
    else:
        xs = [w.axle[0] for w in wagon.wheelsets]
        passed = critical.kick_passed_s(data, max(xs) - min(xs))
        m.update(
            critical.constant_speed(
                data, ch, left_table=left_table, kick_passed_s=passed, completed=error is None
            )
        )
    if data["track"]["curve"] != "none":
        m.update(curving_metrics(wagon, data, ch, mean))
    return m


#: the engine's message when a wheelset leaves its contact table (mechanism.rs)
_LEFT_TABLE = re.compile(
    r"wheel-rail element '([^']+)': the wheelset's lateral shift from its rails"
)


def derailment(data: dict, ch, error: str | None) -> dict:
    """``derailed`` 1 when a wheelset left its contact table (past its flange: the run stops
    there), else 0; then ``derailment_time_s`` (the last sample), ``derailment_distance_m``
    (the track frame's travel then) and ``derailed_wheelset`` (its element)."""
    hit = _LEFT_TABLE.search(error) if error else None
    if hit is None:
        return {"derailed": 0}
    t = float(ch["time_s"].to_numpy()[-1])
    return {
        "derailed": 1,
        "derailment_time_s": t,
        "derailment_distance_m": float(_travel_m(data, np.array([t]))[0]),
        "derailed_wheelset": hit.group(1),
    }


def curving_metrics(wagon: Wagon, data: dict, ch, mean) -> dict:
    """Quasi-static curving of a wagon run that ends in the circular curve (docs/model.md,
    "Steady curving"), each a mean over the last quarter of the run: per wheel Y and L/V
    (``ws1_l_y_n``, ``ws1_l_l_v``), per wheelset its shift and angle of attack (``ws1_y_m``,
    ``ws1_yaw_rad``), per bogie its yaw relative to the carbody against the chord's hand value
    ±a/R (a the half bogie distance: the carbody lies along the chord between the bogie
    centres, each bogie along the curve's tangent there; ``bogie1_yaw_rel_carbody_hand_rad``),
    per wedge face its normal and friction force (``bogie1_wedge_fl_column_normal_n``,
    ``…_slope_friction_n``), the largest L/V, and the track's cant deficiency and
    uncompensated acceleration."""
    from .wheelrail.layout import cant_deficiency_mm, uncompensated_acceleration_m_per_s2

    tr = data["track"]
    r, h, v = tr["curve_radius_m"], tr["cant_mm"], tr["speed_kmh"] / 3.6
    g = data["environment"]["gravity_m_per_s2"]
    sign = 1.0 if tr["curve"] == "left" else -1.0
    m: dict = {
        "curve_radius_m": r,
        "curve_direction": tr["curve"],
        "cant_mm": h,
        "cant_deficiency_mm": cant_deficiency_mm(r, h, v, g),
        "uncompensated_acceleration_m_per_s2": uncompensated_acceleration_m_per_s2(r, h, v, g),
    }
    worst = 0.0
    for e, s in _wheels(wagon):
        m[f"{e}_{s}_y_n"] = mean(f"{e}_{s}_y_n")
        m[f"{e}_{s}_l_v"] = mean(f"{e}_{s}_l_v")
        worst = max(worst, m[f"{e}_{s}_l_v"])
    m["max_l_v"] = worst
    for w in wagon.wheelsets:
        m[f"{w.element}_y_m"] = mean(f"{w.element}_y_m")
        m[f"{w.element}_yaw_rad"] = mean(f"{w.element}_yaw_rad")
    a = 0.5 * data["wagon"]["bogie_centre_distance_m"]
    for k, side in ((1, 1.0), (2, -1.0)):
        if k > len(wagon.bogies):
            break
        m[f"bogie{k}_yaw_rel_carbody_rad"] = mean(f"bogie{k}_yaw_rel_carbody_rad")
        m[f"bogie{k}_yaw_rel_carbody_hand_rad"] = side * sign * a / r
    # the wedges' face forces in the curve
    for bogie in wagon.bogies:
        for w in bogie.suspension.contacts:
            for f in FACES:
                for q in ("normal", "friction"):
                    name = f"{w.replace('.', '_')}_{f}_{q}_n"
                    m[name] = mean(name)
    return m


#: how long after a twist or dip has left the last wheelset its window runs on (s)
EVENT_TAIL_S = 1.0
#: L/V counts only while a wheel carries at least this share of its static load
LV_MIN_LOAD_SHARE = 0.1
#: a one-sample jump of Y or Q larger than this many static wheel loads is a spike (despiked)
SPIKE_LOADS = 5.0
#: on ideal track the assessment skips the release (the first share of the run)
RELEASE_SHARE = 0.25


def _axle_span_m(wagon: Wagon) -> tuple[float, float]:
    xs = [w.axle[0] for w in wagon.wheelsets]
    return max(xs), min(xs)


def assessment_window(wagon: Wagon, data: dict, t) -> tuple[float, float, str]:
    """The window (s) over which the track metrics are taken, and what it is:

    - "event": a twist or dip (``track.twist_mm``, ``track.dip_mm``): from when the leading
      wheelset reaches the first event's start to ``EVENT_TAIL_S`` after the trailing one has
      left the last event's end;
    - "irregular": FRA or measured geometry: from when the trailing wheelset has passed the
      fade-in (``FADE_START_M + FADE_LENGTH_M``) to the end of the run;
    - "ideal": otherwise the run after its first quarter (the release) and after a lateral
      kick (``track.kick_amplitude_mm``) has passed under the trailing wheelset.

    Distances from the track frame's travel (``critical.distance_m``)."""
    from .wheelrail.irregularity import FADE_LENGTH_M, FADE_START_M

    tr = data["track"]
    lead, trail = _axle_span_m(wagon)
    t = np.asarray(t, dtype=float)
    travel = _travel_m(data, t)
    span = _event_span_m(data)
    if span is not None:
        t0, t1 = _event_window_s(t, travel, span, lead, trail)
        return t0, t1, "event"
    if tr["irregularity"] != "none":
        a = FADE_START_M + FADE_LENGTH_M - trail
        return float(np.interp(a, travel, t, left=t[0], right=t[-1])), float(t[-1]), "irregular"
    start = float(t[0] + RELEASE_SHARE * (t[-1] - t[0]))
    if tr["kick_amplitude_mm"] != 0.0:
        # ideal track once the kick has passed under the trailing wheelset
        a = tr["kick_position_m"] + tr["kick_wavelength_m"] - trail
        start = max(start, float(np.interp(a, travel, t, left=t[0], right=t[-1])))
    return start, float(t[-1]), "ideal"


def _event_span_m(data: dict) -> tuple[float, float] | None:
    # the track's twist and dip together: from the first one's start to the last one's end
    # (m along the track), None without either
    tr = data["track"]
    spans = []
    if tr["twist_mm"] != 0.0:
        s0 = tr["twist_position_m"]
        spans.append((s0, s0 + 2 * tr["twist_length_m"] + tr["twist_hold_m"]))
    if tr["dip_mm"] != 0.0:
        s0 = tr["dip_position_m"]
        spans.append((s0, s0 + tr["dip_length_m"]))
    if not spans:
        return None
    return min(x for x, _ in spans), max(y for _, y in spans)


def _event_window_s(t, travel, span, lead_m: float, trail_m: float) -> tuple[float, float]:
    # from when the axle at lead_m reaches the event's start to EVENT_TAIL_S after the axle
    # at trail_m has left its end, inside the run
    a = float(np.interp(span[0] - lead_m, travel, t, left=t[0], right=t[-1]))
    b = float(np.interp(span[1] - trail_m, travel, t, left=t[0], right=t[-1])) + EVENT_TAIL_S
    return a, min(b, float(t[-1]))


def bogie_event_windows(wagon: Wagon, data: dict, t) -> list[tuple[float, float]] | None:
    """Per bogie (leading first) the window (s) of a twist's or dip's passage under it: from
    when its leading wheelset reaches the event's start to ``EVENT_TAIL_S`` after its
    trailing wheelset has left the event's end; None without an event. The lock-up of a
    bogie's wedges is read over its own window (docs/model.md, "Lock-up, ride and safety on
    the wagon"): over the whole wagon's window a bogie stands still on level track for part
    of the time and its wedges stick there whatever their friction."""
    span = _event_span_m(data)
    if span is None:
        return None
    t = np.asarray(t, dtype=float)
    travel = _travel_m(data, t)
    out = []
    for k in range(len(wagon.bogies)):
        xs = [w.axle[0] for w in wagon.wheelsets[2 * k : 2 * k + 2]]
        out.append(_event_window_s(t, travel, span, max(xs), min(xs)))
    return out


def _travel_m(data: dict, t) -> np.ndarray:
    # the track frame's distance run since t = 0 (m), exact for the piecewise-linear speed
    tr = data["track"]
    v0 = tr["speed_kmh"] / 3.6
    acc, t_a = tr["acceleration_m_per_s2"], tr["ramp_start_s"]
    t_b = t_a + tr["ramp_duration_s"]
    t = np.asarray(t, dtype=float)
    t1 = np.minimum(t, t_a)
    t2 = np.clip(t, t_a, t_b) - t_a
    t3 = np.maximum(t - t_b, 0.0)
    return v0 * t1 + v0 * t2 + 0.5 * acc * t2 * t2 + (v0 + acc * (t_b - t_a)) * t3


def track_metrics(wagon: Wagon, data: dict, ch) -> dict:
    """The metrics of a wagon on track over the ``assessment_window`` (docs/model.md,
    "Lock-up, ride and safety on the wagon"): wheel unloading ΔQ/Q, L/V and the derailment
    quotient against Nadal's limit, carbody accelerations and Sperling's Wz, the wedges'
    lock-up, and on ideal track at constant speed the energy balance of the wagon."""
    from . import ride
    from .lockup import (
        LOCK_THRESHOLD,
        crossing_edges,
        lockup_metrics,
        slid_distance_m,
        stroke_weight,
    )

    t = ch["time_s"].to_numpy()
    t0, t1, kind = assessment_window(wagon, data, t)
    sel = (t >= t0) & (t <= t1)
    m: dict = {"assessment_window_start_s": t0, "assessment_window_end_s": t1}
    if np.count_nonzero(sel) < 2:
        return m
    # wheel unloading against the static share of the weight (the wheels' static loads are
    # equal, W/8: tests/test_wagon.py)
    q0 = wagon.weight_n / (2 * len(wagon.wheelsets))
    m["wheel_static_load_n"] = q0
    worst, lv, q_min, lifted, spikes = -np.inf, -np.inf, np.inf, 0.0, 0
    forces = {}
    for e, side in _wheels(wagon):
        # isolated one-sample spikes of Y and Q (flange-root impacts shorter than a sample on
        # rigid rails, and a few blend-gradient pushes where a wheel is mm off its rigid
        # pose; before the rails'-frame fix of 2026-12-19, MN spikes of a misread shift:
        # docs): each wheel's Q and Y with those replaced by their 3-sample median, counted
        q, nq = ride.despike(ch[f"{e}_{side}_q_n"].to_numpy()[sel], SPIKE_LOADS * q0)
        y, ny = ride.despike(ch[f"{e}_{side}_y_n"].to_numpy()[sel], SPIKE_LOADS * q0)
        spikes += nq + ny
        forces[(e, side)] = (q, y)
        du = float(np.max(ride.wheel_unloading(q, q0)))
        m[f"{e}_{side}_unloading_max"] = du
        worst = max(worst, du)
        # the share of the window this wheel is off its rail (below a tenth of Q0)
        lifted = max(lifted, float(np.mean(q < LV_MIN_LOAD_SHARE * q0)))
        q_min = min(q_min, float(np.min(q)))
        # Y/Q only while the wheel carries at least a tenth of its static load (a lifted
        # wheel's Y/Q is 0/0)
        loaded = q >= LV_MIN_LOAD_SHARE * q0
        if np.any(loaded):
            lv = max(lv, float(np.max(y[loaded] / q[loaded])))
    m["force_spike_samples"] = spikes
    m["wheel_unloading_max"] = worst
    m["wheel_lift_share_max"] = lifted
    m["wheel_load_min_n"] = q_min
    m["lv_max"] = lv
    m["derailment_quotient_max"] = lv
    # Y/Q over a sliding 2 m of track (EN 14363's window), as the ratio of the means of Y and Q
    travel = _travel_m(data, t)[sel]
    lv_2m = -np.inf
    if np.all(np.diff(travel) > 0.0):
        for q, y in forces.values():
            r = ride.sliding_y_over_q(travel, y, q, min_load_n=LV_MIN_LOAD_SHARE * q0)
            lv_2m = max(lv_2m, float(np.max(r)))
    m["lv_2m_max"] = lv_2m if np.isfinite(lv_2m) else np.nan
    mu = data["wheelrail"]["friction_coefficient"]
    delta = wagon.flange_angle_rad
    # Nadal's limit only for a flanged profile (contact angles past wheelset.flange_angle_deg)
    if np.radians(data["wheelset"]["flange_angle_deg"]) <= delta < 0.5 * np.pi:
        m["flange_angle_rad"] = delta
        m["nadal_limit"] = ride.nadal_limit(delta, mu)
        m["derailment_quotient_ratio"] = lv / m["nadal_limit"]
        m["lv_2m_ratio"] = m["lv_2m_max"] / m["nadal_limit"]
    # carbody accelerations and ride
    tt = t[sel]
    for where in ("", "_bogie1", "_bogie2"):
        for axis, direction in (("z", "vertical"), ("y", "lateral")):
            a = ch[f"carbody_a{axis}{where}_m_per_s2"].to_numpy()[sel]
            a = a - np.mean(a)
            tag = where or "_cg"
            m[f"carbody_a{axis}{tag}_rms_m_per_s2"] = float(np.sqrt(np.mean(a * a)))
            m[f"carbody_a{axis}{tag}_max_m_per_s2"] = float(np.max(np.abs(a)))
            m[f"sperling_wz_{direction}{tag}"] = ride.sperling_wz(tt, a, direction)
    for direction in ("vertical", "lateral"):
        m[f"sperling_wz_{direction}_max"] = max(
            m[f"sperling_wz_{direction}{tag}"] for tag in ("_cg", "_bogie1", "_bogie2")
        )
    # lock-up: one cycle over a twist or dip, else the bounce cycles of bogie 1's bolster; a
    # wedge locks when both its faces stick through the stroke of its side's suspension,
    # weighted by how fast the side's spring nest moves
    sticks, weights = {}, {}
    for k, bogie in enumerate(wagon.bogies, start=1):
        stroke = {s: stroke_weight(t, ch[f"bogie{k}_nest_{s}_fz_n"].to_numpy()) for s in ("l", "r")}
        for w in bogie.suspension.contacts:
            name = w.replace(".", "_")
            sticks[name] = {f: ch[f"{name}_{f}_stick"].to_numpy() for f in ("column", "slope")}
            weights[name] = stroke[name[-1]]
    if kind == "event":
        # each bogie's wedges over the passage under that bogie (one cycle)
        locked_count = 0
        for k, (a, b) in enumerate(bogie_event_windows(wagon, data, t), start=1):
            if not b > a:
                # the run ended before the event reached this bogie
                continue
            m[f"bogie{k}_lockup_window_start_s"] = a
            m[f"bogie{k}_lockup_window_end_s"] = b
            mine = {w: s for w, s in sticks.items() if w.startswith(f"bogie{k}_")}
            mk = lockup_metrics(t, mine, np.array([a, b]), weights=weights)
            # how far each face slid over the window (mm, the mean over its points)
            for w in mine:
                for f in FACES:
                    v = ch[f"{w}_{f}_slip_m_s"].to_numpy()
                    m[f"{w}_{f}_slip_mm"] = 1e3 * slid_distance_m(t, v, a, b)
            locked_count += mk.pop("wedges_locked")
            m.update(mk)
        m["wedges_locked"] = locked_count
        m.setdefault("lockup_cycles", 0)
        m.setdefault("lockup_threshold", LOCK_THRESHOLD)
        for f in FACES:
            slid = [
                v for k, v in m.items() if k.startswith("bogie") and k.endswith(f"_{f}_slip_mm")
            ]
            m[f"wedge_{f}_slip_mm_max"] = max(slid, default=np.nan)
    else:
        edges = crossing_edges(tt, ch["bogie1_bolster_deflection_m"].to_numpy()[sel])
        m.update(lockup_metrics(t, sticks, edges, weights=weights))
    m.update(energy_metrics(data, ch, t0, t1, kind))
    return m


def energy_metrics(data: dict, ch, t0: float, t1: float, kind: str) -> dict:
    """The energy of a wagon rolling at constant speed V on ideal track over [t0, t1]
    (docs/model.md): in the track frame the rails' material runs past at −V, so the work
    they do on the wagon is −V times their push along the track, −V·(ΔP_x − J) (P_x the
    wagon's momentum along the track in the frame, J the drawgear's impulse on it, a
    trapezoid over the samples, whose anchor is at rest in the frame and does no work there;
    J/Δt is the running resistance the train holds, ``running_resistance_n``): the work a
    locomotive would do to keep the speed, ``traction_work_j``; it must equal the energy
    dissipated (creep, contact damping, friction; ``dissipated_window_j``) plus the change of
    the stored energy (``stored_energy_change_j``), ``energy_balance_error`` the mismatch
    over the dissipated energy. ``traction_work_quadrature_j`` is the same work from the
    engine's quadrature of the rails' power (channel ``rail_work_j``): no sampling in it,
    but its integrand is taken at the Newton iterate, so it closes the balance less well at
    the default tolerances (docs); ``energy_balance_error_quadrature`` is the balance with
    it, the one that holds on the lumped track too. NaN-free only for constant speed on ideal
    tangent track (otherwise the rails move under the wheels, and the frame's acceleration
    or, in a curve, its turn works); a lateral kick is allowed, the window starting after it
    (``assessment_window``)."""
    tr = data["track"]
    # tangent track only: in a curve the turning frame does work on the bodies (docs)
    ideal = (
        kind == "ideal"
        and tr["curve"] == "none"
        and tr["twist_mm"] == 0.0
        and tr["dip_mm"] == 0.0
        and (tr["acceleration_m_per_s2"] == 0.0 or tr["ramp_duration_s"] == 0.0)
    )
    if not ideal:
        return {}
    t = ch["time_s"].to_numpy()
    v = tr["speed_kmh"] / 3.6

    def at(col: str, x: float) -> float:
        return float(np.interp(x, t, ch[col].to_numpy()))

    # the rails' push along the track: the momentum's change less the drawgear's impulse
    w = (t >= t0) & (t <= t1)
    pull = np.r_[at("drawgear_force_n", t0), ch["drawgear_force_n"].to_numpy()[w]]
    tp = np.r_[t0, t[w]]
    pull, tp = np.r_[pull, at("drawgear_force_n", t1)], np.r_[tp, t1]
    impulse = float(np.sum(0.5 * (pull[1:] + pull[:-1]) * np.diff(tp)))
    work = -v * (at("momentum_x_kg_m_per_s", t1) - at("momentum_x_kg_m_per_s", t0) - impulse)
    diss = at("dissipated_j", t1) - at("dissipated_j", t0)
    stored = at("energy_stored_j", t1) - at("energy_stored_j", t0)
    dt = t1 - t0
    m = {
        "traction_work_j": work,
        "traction_work_quadrature_j": at("rail_work_j", t1) - at("rail_work_j", t0),
        "traction_work_along_x_quadrature_j": at("rail_work_along_x_j", t1)
        - at("rail_work_along_x_j", t0),
        "dissipated_window_j": diss,
        "stored_energy_change_j": stored,
        "traction_power_w": work / dt,
        "running_resistance_n": impulse / dt,
        "dissipated_power_w": diss / dt,
    }
    m["energy_balance_error"] = abs(work - stored - diss) / diss if diss > 0 else float("nan")
    # the same balance with the engine's own account of the rails' work: the one to read on
    # the lumped track, where the rails' material runs along the track masses' turned axes
    # and −V·(ΔP_x − J) leaves that part out (docs/model.md)
    quad = m["traction_work_quadrature_j"]
    m["energy_balance_error_quadrature"] = (
        abs(quad - stored - diss) / diss if diss > 0 else float("nan")
    )
    return m


def plot_jobs(result, out) -> list[tuple[str, dict]]:
    """The picture of a wagon run (``plots.plot_wagon``), as in ``run.plot_jobs``."""
    from pathlib import Path

    ch = result.channels
    name = result.scenario.data.get("name", "run")
    return [
        (
            "plot_wagon",
            {
                "df": {c: ch[c].to_numpy() for c in ch.columns},
                "path_png": Path(out) / "time_histories.png",
                "title": f"{name}: wagon on track",
            },
        )
    ]
