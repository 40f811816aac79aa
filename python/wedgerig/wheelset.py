"""A wheelset on track (``assembly = "wheelset"``): one free wheelset rolling on rigid rails in
the track frame, through the engine's wheel–rail element. Built beside the rig (``rig.py``),
from the ``[track]``, ``[wheelset]`` and ``[wheelrail]`` keys of a scenario.

- the contact table: ``wheelrail.geometry.contact_table`` of the wheel and rail profiles
  (computed once per profile pair and set-up, cached), handed to the engine as plain arrays;
- bodies: ``wheelset`` (free, c.g. at the axle centre, released at the table's rigid pose at
  ``initial_lateral_mm``, spinning at V/r0 with r0 the centred rolling radius) and ``track``
  (the rails, fixed at the origin of the track frame, their material moving at −V);
- channels (``derive_channels``): the wheelset's lateral shift, yaw and roll, per wheel Q, Y,
  L/V, per contact point N, creepages, creep forces, contact angle and positions;
- metrics (``compute_metrics``): the kinematic wavelength from the zero crossings of y and
  Klingel's wavelength for the run's amplitude.

Frames, signs and the formulas: docs/model.md, "Wheelset on track".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import _engine
from .templates.wheelset import add_wheelset, hertz_patch, static_drop_m
from .wheelrail import ContactSetup, contact_table, klingel_wavelength_m
from .wheelrail.irregularity import apply_irregularity, rails_offset_m
from .wheelrail.layout import apply_layout, pure_rolling_shift_m
from .wheelrail.profiles import ProfileError, conical_wheel, flat_rail, knife_edge_rail

if TYPE_CHECKING:
    import pandas as pd

    from .wheelrail.geometry import ContactTable

#: generated profiles a scenario can name (besides the shipped files and the user's own)
GENERATED = {"wheel": ("cone", "cone-flanged"), "rail": ("knife-edge", "flat")}
#: engine names
WHEELSET, TRACK, ELEMENT = "wheelset", "track", "ws"
#: vertical stiffness of each of the two springs that put the axle load on (N/m)
AXLE_LOAD_STIFFNESS = 2e5
#: stiffness of the spring that pushes a wheelset sideways (``wheelset.lateral_force_kn``, N/m)
PUSH_STIFFNESS = 1e5
#: contact points of the engine element, and the wheels
POINTS = ("l1", "r1", "l2", "r2")
WHEELS = ("l", "r")


def _profile(spec: str, kind: str, taper: float = 0.05):
    from .wheelrail import load_profile

    if kind == "wheel" and spec == "cone":
        return conical_wheel(taper)
    if kind == "wheel" and spec == "cone-flanged":
        # the cone up to its flange root 35 mm inside the tape circle, a 70° flank 28 mm high
        return conical_wheel(taper, flange=True)
    if kind == "rail" and spec == "knife-edge":
        return knife_edge_rail()
    if kind == "rail" and spec == "flat":
        return flat_rail()
    return load_profile(spec, kind)


def profile_problem(spec: str, kind: str) -> str | None:
    """Why ``spec`` names no wheel/rail profile (a generated one, a shipped one or a readable
    file of that kind), or None."""
    if spec in GENERATED[kind]:
        return None
    try:
        _profile(spec, kind)
    except ProfileError as e:
        allowed = ", ".join(repr(g) for g in GENERATED[kind])
        shipped = "S1002" if kind == "wheel" else "UIC60"
        return f"names no {kind} profile: allowed {allowed}, {shipped!r} or a profile file ({e})"
    return None


@dataclass
class WheelsetAssembly:
    """A built wheelset-on-track model: the engine builder and what the analysis needs."""

    builder: object
    table: ContactTable
    direction: str = "wheelset"
    end_time_s: float = 0.0
    speed_m_s: float = 0.0
    #: rolling radius of the centred wheelset (m) and half the distance between its contact
    #: points (m): Klingel's r0 and e
    r0_m: float = 0.0
    e0_m: float = 0.0
    #: taper of a generated cone (None for a profile file)
    taper: float | None = None
    weight_n: float = 0.0
    #: the peak lateral push (N, + to the left) and the creep law's μ, for the climb metrics
    lateral_force_n: float = 0.0
    friction_coefficient: float = 0.0
    #: the contact table's flange rule (rad): second points this steep are on the flank
    flange_angle_rad: float = math.radians(45.0)
    extra: dict = field(default_factory=dict)


def setup_of(data: dict) -> ContactSetup:
    """The contact set-up of a scenario's track and wheelset keys."""
    tr, ws = data["track"], data["wheelset"]
    return ContactSetup(
        gauge_mm=tr["gauge_mm"],
        gauge_depth_mm=tr["gauge_depth_mm"],
        rail_inclination=tr["rail_inclination"],
        flange_back_distance_mm=ws["flange_back_distance_mm"],
        flange_back_y_mm=ws["flange_back_y_mm"],
        nominal_radius_m=ws["nominal_radius_m"],
        flange_angle_deg=ws["flange_angle_deg"],
    )


def table_of(data: dict) -> ContactTable:
    """The (cached) rigid contact table of a scenario's profiles and set-up, over
    ±``wheelrail.table_half_width_mm`` or, nearer, to where the profiles stop touching (a
    flangeless 1:20 cone on a knife edge: ±17.8 mm)."""
    ws, tr, wr = data["wheelset"], data["track"], data["wheelrail"]
    wheel = _profile(ws["wheel_profile"], "wheel", ws["cone_taper"])
    rail = _profile(tr["rail_profile"], "rail")
    return contact_table(
        wheel,
        rail,
        setup_of(data),
        y_max_mm=wr["table_half_width_mm"],
        step_mm=wr["table_step_mm"],
        clip=True,
    )


def engine_table(table: ContactTable) -> dict:
    """The table's columns as the engine's ``add_wheelrail`` takes them (SI, per point)."""
    c = table.columns
    d_mm = float(c["_D_mm"][0])

    def finite(v: np.ndarray) -> list[float]:
        # a polyline corner's infinite curvature becomes a large finite one (the engine clamps
        # the relative curvature to its max_curvature anyway); NaN (no point) stays NaN
        return np.nan_to_num(np.asarray(v, float), nan=np.nan, posinf=1e9, neginf=-1e9).tolist()

    points = []
    for side, k in (("left", ""), ("right", ""), ("left", "2"), ("right", "2")):
        p = f"{side}{k}_"
        points.append(
            {
                "radius": finite(c[p + "r_m"]),
                "lateral": finite((d_mm + c[p + "wheel_y_mm"]) * 1e-3),
                "angle": finite(c[p + "contact_angle_rad"]),
                "wheel_curvature": finite(c[p + "wheel_curvature_per_m"]),
                "rail_curvature": finite(c[p + "rail_curvature_per_m"]),
                "gap": finite(c[p + "gap_mm"] * 1e-3),
                "wheel_y": finite(c[p + "wheel_y_mm"] * 1e-3),
                "rail_y": finite(c[p + "rail_y_mm"] * 1e-3),
            }
        )
    y = c["y_mm"] * 1e-3
    return {
        "y_start": float(y[0]),
        "y_step": float(y[1] - y[0]),
        "roll": c["roll_rad"].tolist(),
        "axle_height": (c["axle_height_mm"] * 1e-3).tolist(),
        "points": points,
    }


def build_wheelset(data: dict) -> WheelsetAssembly:
    """Builds the wheelset-on-track model of a resolved scenario (``Scenario.data``)."""
    tr, ws = data["track"], data["wheelset"]
    g = data["environment"]["gravity_m_per_s2"]
    table = table_of(data)
    b = _engine.ModelBuilder(gravity=[0.0, 0.0, -g])
    v0 = tr["speed_kmh"] / 3.6
    ramp_end = tr["ramp_start_s"] + tr["ramp_duration_s"]
    b.set_track_speed(v0, tr["acceleration_m_per_s2"], tr["ramp_start_s"], ramp_end)
    irr = apply_irregularity(b, data)
    apply_layout(b, data)
    c = table.columns
    y = c["y_mm"]
    y0 = ws["initial_lateral_mm"]
    yaw0 = math.radians(ws["initial_yaw_deg"])
    mass = ws["mass_kg"]
    axle_load = ws["axle_load_kn"] * 1e3
    it = b.add_fixed_body(TRACK, 1.0, [1.0, 1.0, 1.0], [0.0, 0.0, 0.0])
    # released relative to its rails, where they lie at its start
    part = add_wheelset(
        b,
        data,
        table,
        it,
        engine_table(table),
        lateral_mm=y0,
        rails_offset_m=rails_offset_m(irr, 0.0),
        yaw_deg=ws["initial_yaw_deg"],
        load_n=mass * g + axle_load,
        name=WHEELSET,
        element=ELEMENT,
    )
    iw, r0, z0 = part.index, part.r0_m, part.start[2]
    # the suspension: two axle boxes on the axle (0, ±b, 0), springs to a frame body fixed
    # in the track frame at the centred wheelset's rigid pose; the points lie on the spin
    # axis, so the spin does not move them, and the springs have no rotational stiffness
    # (a tiny one: the matrix must be positive definite) so the spin is not resisted
    ky = ws["lateral_stiffness_kn_per_m"] * 1e3
    kpsi = ws["yaw_stiffness_knm_per_rad"] * 1e3
    if ky > 0 or kpsi > 0:
        half = ws["axlebox_half_spacing_m"]
        z_c = float(np.interp(0.0, y, c["axle_height_mm"])) * 1e-3
        # the frame holds the initial yaw (an angle of attack held by the yaw springs)
        ifr = b.add_fixed_body(
            "frame", 1.0, [1.0, 1.0, 1.0], [0.0, 0.0, z_c], rotation_vector=[0.0, 0.0, yaw0]
        )
        k = np.diag([max(kpsi / (2 * half**2), 1.0), max(ky / 2, 1.0), 1.0, 1e-6, 1e-6, 1e-6])
        for side, sign in (("left", 1.0), ("right", -1.0)):
            b.add_spring(
                f"axlebox_{side}",
                ifr,
                iw,
                k,
                [0.0, sign * half, 0.0],
                [0.0, sign * half, 0.0],
            )
    # the axle load: a dead load, half on each axle box (0, ±b, 0), through soft vertical
    # springs (AXLE_LOAD_STIFFNESS) from seats W/(2k) below the boxes' start, so that it is on
    # from t = 0 and changes by k·Δz only (0.2 kN per mm of the wheelset's own motion)
    if axle_load > 0.0:
        half = ws["axlebox_half_spacing_m"]
        k = np.diag([1.0, 1.0, AXLE_LOAD_STIFFNESS, 1e-6, 1e-6, 1e-6])
        sink = 0.5 * axle_load / AXLE_LOAD_STIFFNESS
        roll0 = float(np.interp(y0, y, c["roll_rad"]))
        axle = np.array(
            [-math.sin(yaw0) * math.cos(roll0), math.cos(yaw0) * math.cos(roll0), math.sin(roll0)]
        )
        for side, sign in (("left", 1.0), ("right", -1.0)):
            seat = np.asarray(part.start) + sign * half * axle - [0.0, 0.0, sink]
            b.add_spring(
                f"axle_load_{side}",
                it,
                iw,
                k,
                seat.tolist(),
                [0.0, sign * half, 0.0],
            )
    # a lateral force ramped on: a soft lateral spring (PUSH_STIFFNESS) to a driven body
    # whose offset F/k rises by a half-cosine ramp, so the force follows F(t) to within
    # k·y (1 kN per 10 mm of the wheelset's own motion at 100 kN/m)
    force = ws["lateral_force_kn"] * 1e3
    if force != 0.0:
        ip = b.add_driven_body(
            "pusher",
            1.0,
            [1.0, 1.0, 1.0],
            [0.0, 0.0, z0],
            offset=[0.0, force / PUSH_STIFFNESS, 0.0, 0.0, 0.0, 0.0],
            ramp_time=ws["lateral_force_ramp_s"],
        )
        k = np.diag([1.0, PUSH_STIFFNESS, 1.0, 1e-6, 1e-6, 1e-6])
        b.add_spring("pusher.spring", ip, iw, k, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    asm = WheelsetAssembly(builder=b, table=table)
    asm.end_time_s = tr["duration_s"]
    asm.speed_m_s = v0
    asm.r0_m = r0
    asm.e0_m = table.contact_distance_mm() * 0.5e-3
    asm.taper = ws["cone_taper"] if ws["wheel_profile"].startswith("cone") else None
    asm.weight_n = mass * g + axle_load
    asm.lateral_force_n = force
    asm.friction_coefficient = data["wheelrail"]["friction_coefficient"]
    asm.flange_angle_rad = math.radians(ws["flange_angle_deg"])
    asm.extra["data"] = data
    return asm


def _patch(data: dict, table: ContactTable, y_mm: float) -> tuple[dict, float, float]:
    # the engine's Hertz patch and Kalker's coefficients of the left wheel's first point at
    # shift y_mm under the wheelset's weight: (patch, contact angle, rolling radius)
    weight = data["wheelset"]["mass_kg"] * data["environment"]["gravity_m_per_s2"]
    return hertz_patch(data, table, y_mm, weight)


def static_drop(data: dict, table: ContactTable, y_mm: float) -> float:
    """How far (m) the wheelset at shift y_mm sinks below the rigid table height under its
    weight (``templates.wheelset.static_drop_m``)."""
    weight = data["wheelset"]["mass_kg"] * data["environment"]["gravity_m_per_s2"]
    return static_drop_m(data, table, y_mm, weight)


def creep_coefficients(data: dict) -> dict[str, float]:
    """Kalker's linear creep coefficients f11 = G·c²·C11 and f22 = G·c²·C22 (N) of one wheel
    of the centred wheelset carrying half the weight, from the engine's own Hertz patch
    (relative curvatures ½·cos δ/r0 along, ½·(κ_w + κ_r) clamped to [1, 200] /m across, as in
    the element) and Kalker's table; with the contact angle δ, r0, e0 of the table."""
    table = table_of(data)
    p, delta, r0 = _patch(data, table, 0.0)
    gc2 = data["wheelrail"]["shear_modulus_gpa"] * 1e9 * p["a"] * p["b"]
    return {
        "f11": gc2 * p["c11"],
        "f22": gc2 * p["c22"],
        "contact_angle": delta,
        "r0": r0,
        "e0": table.contact_distance_mm() * 0.5e-3,
        "a": p["a"],
        "b": p["b"],
    }


def required_channels() -> list[str]:
    """The raw engine channels ``derive_channels`` reads."""
    names = [f"{ELEMENT}.{c}" for c in ("y", "yaw", "roll")]
    for w in WHEELS:
        names += [f"{ELEMENT}.{w}.{c}" for c in ("q", "y", "l_v")]
    for p in POINTS:
        names += [
            f"{ELEMENT}.{p}.{c}"
            for c in ("fn", "fx", "fy", "xi_x", "xi_y", "phi", "angle", "wheel_y", "rail_y")
        ]
    names += [f"{WHEELSET}.{c}" for c in ("x", "z", "vy", "wy")]
    return names


def derive_channels(raw: pd.DataFrame) -> pd.DataFrame:
    """The wheelset channels (SI, units in the names) from the engine's raw channels.

    ``wheelset_y_m`` lateral shift relative to the track centre line (+ left), ``wheelset_yaw_rad``
    (angle of attack, + nose left), ``wheelset_roll_rad``; per wheel w (``left``/``right``)
    ``{w}_q_n`` (vertical load), ``{w}_y_n`` (lateral force on the rail towards the field side),
    ``{w}_l_v``; per point p (``left``, ``right``, ``left2``, ``right2``: the second, flange,
    points) ``{p}_normal_n``, ``{p}_creep_fx_n``, ``{p}_creep_fy_n``, ``{p}_xi_x``, ``{p}_xi_y``,
    ``{p}_spin_per_m``, ``{p}_contact_angle_rad``, ``{p}_wheel_y_m``, ``{p}_rail_y_m``."""
    import pandas as pd

    out: dict[str, np.ndarray] = {"time_s": raw["time"].to_numpy()}
    e = ELEMENT
    out["wheelset_y_m"] = raw[f"{e}.y"].to_numpy()
    out["wheelset_yaw_rad"] = raw[f"{e}.yaw"].to_numpy()
    out["wheelset_roll_rad"] = raw[f"{e}.roll"].to_numpy()
    out["wheelset_x_m"] = raw[f"{WHEELSET}.x"].to_numpy()
    out["wheelset_spin_rad_s"] = raw[f"{WHEELSET}.wy"].to_numpy()
    for w, name in zip(WHEELS, ("left", "right"), strict=True):
        out[f"{name}_q_n"] = raw[f"{e}.{w}.q"].to_numpy()
        out[f"{name}_y_n"] = raw[f"{e}.{w}.y"].to_numpy()
        out[f"{name}_l_v"] = raw[f"{e}.{w}.l_v"].to_numpy()
    columns = {
        "fn": "normal_n",
        "fx": "creep_fx_n",
        "fy": "creep_fy_n",
        "xi_x": "xi_x",
        "xi_y": "xi_y",
        "phi": "spin_per_m",
        "angle": "contact_angle_rad",
        "wheel_y": "wheel_y_m",
        "rail_y": "rail_y_m",
    }
    for p, name in zip(POINTS, ("left", "right", "left2", "right2"), strict=True):
        for c, col in columns.items():
            out[f"{name}_{col}"] = raw[f"{e}.{p}.{c}"].to_numpy()
    return pd.DataFrame(out)


def zero_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times where y changes sign, by linear interpolation between samples."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    i = np.nonzero(y[:-1] * y[1:] < 0)[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def compute_metrics(asm: WheelsetAssembly, ch: pd.DataFrame) -> dict:
    """Wavelength metrics of a wheelset run (docs/model.md, "Wheelset on track", metrics).

    ``kinematic_wavelength_m``: V × the mean period from the zero crossings of y (2 × the mean
    time between successive crossings, over all of them); ``amplitude_m``: mean |y| of the
    extremes between crossings; ``growth_rate_per_s``: least-squares slope of the log of those
    extremes against their times (> 0 above the critical speed); ``final_amplitude_m``: the
    last extreme; ``equivalent_conicity``: EN 15302's γ_e of the contact table at
    that amplitude; ``klingel_wavelength_m``: 2π√(r0·e/λ) with λ the cone's taper for a
    generated cone, else γ_e; ``conicity_wavelength_m``: 2π√(r0·e/γ_e) always (for a cone it
    differs from the taper's by the roll of the rigid wheelset, docs)."""
    t = ch["time_s"].to_numpy()
    y = ch["wheelset_y_m"].to_numpy()
    m: dict = {
        "speed_m_s": asm.speed_m_s,
        "r0_m": asm.r0_m,
        "e0_m": asm.e0_m,
        "max_lateral_m": float(np.max(np.abs(y))) if len(y) else math.nan,
        "max_l_v": float(np.max(ch[["left_l_v", "right_l_v"]].to_numpy())) if len(y) else 0.0,
    }
    data = asm.extra.get("data")
    if data is not None and data["track"]["curve"] != "none":
        m.update(curving_metrics(asm, data, ch))
        return m
    if asm.lateral_force_n != 0.0:
        m.update(flange_climb_metrics(asm, ch))
        return m
    tc = zero_crossings(t, y)
    if len(tc) >= 3 and asm.speed_m_s > 0:
        period = 2.0 * (tc[-1] - tc[0]) / (len(tc) - 1)
        m["kinematic_wavelength_m"] = asm.speed_m_s * period
        amps, times = [], []
        for a, b in zip(tc[:-1], tc[1:], strict=True):
            inside = (t > a) & (t < b)
            k = int(np.argmax(np.abs(y[inside])))
            amps.append(float(np.abs(y[inside])[k]))
            times.append(float(t[inside][k]))
        amp = float(np.mean(amps))
        m["amplitude_m"] = amp
        m["half_cycles"] = int(len(tc) - 1)
        # growth rate σ of the sway: least-squares slope of ln(amplitude) against time
        m["growth_rate_per_s"] = float(np.polyfit(times, np.log(amps), 1)[0])
        m["final_amplitude_m"] = amps[-1]
        gamma = asm.table.equivalent_conicity(amp * 1e3)
        m["equivalent_conicity"] = gamma
        m["conicity_wavelength_m"] = klingel_wavelength_m(gamma, asm.r0_m, asm.e0_m)
        lam = asm.taper if asm.taper is not None else gamma
        m["klingel_wavelength_m"] = klingel_wavelength_m(lam, asm.r0_m, asm.e0_m)
        m["wavelength_error"] = m["kinematic_wavelength_m"] / m["klingel_wavelength_m"] - 1.0
    else:
        m["metrics_error"] = (
            f"{len(tc)} zero crossings of the lateral shift: a wavelength needs at least 3 "
            "(run longer, or release the wheelset off centre)"
        )
    return m


#: the last share of a curving run whose means are its steady values
STEADY_SHARE = 0.25


def steady_curving(data: dict, table: ContactTable, y_m: float) -> dict:
    """The hand values of a wheelset on lateral and yaw springs (k_y, k_ψ) in the circular part
    of a scenario's curve (curvature κ, track roll θ), at speed V (docs/model.md, "Steady
    curving"): the linear wheelset (``linear_wheelset``) with the curve's terms, its
    creepages ξx = ∓(λ·y/r0 + e·κ) (left/right: the inner rail is shorter) and ξy = −ψ,
    in equilibrium

        k_y·y − 2·f22·ψ = F,      k_ψ·ψ + 2·f11·e·(λ·y/r0 + e·κ) = 0,

    F = m·(−κV²·cos θ − g·sin θ) the uncompensated lateral force in the track plane. So
    y = (F − 4·f11·f22·e²·κ/k_ψ)/(k_y + 4·f11·f22·e·λ/(r0·k_ψ)): the pure-rolling shift
    −κ·e·r0/λ when k_ψ → 0 (the free wheelset steers itself radial), F/k_y when k_ψ → ∞.
    Evaluated with λ the table's secant conicity Δr(y)/2y at the shift ``y_m``, f11 and f22 of
    the centred wheelset (``creep_coefficients``), and k_y plus the table's gravitational
    stiffness K_g = (W/2)·d(tan δ_L − tan δ_R)/dy at y; no spin creep (f23, f33: their curving
    terms are of order f23·κ, < 1 % here). Returns y, ψ, F, λ, K_g and the pure-rolling shift
    of the table (``layout.pure_rolling_shift_m``) and of the textbook cone, −κ·e·r0/λ."""
    from .wheelrail.layout import RAIL_CENTRE_DISTANCE_M

    tr, ws = data["track"], data["wheelset"]
    g = data["environment"]["gravity_m_per_s2"]
    v = tr["speed_kmh"] / 3.6
    sign = 1.0 if tr["curve"] == "left" else -1.0
    kappa = sign / tr["curve_radius_m"]
    theta = -sign * math.asin(tr["cant_mm"] * 1e-3 / RAIL_CENTRE_DISTANCE_M)
    cc = creep_coefficients(data)
    f11, f22, r0, e = cc["f11"], cc["f22"], cc["r0"], cc["e0"]
    c = table.columns
    yg = c["y_mm"] * 1e-3
    dr = np.interp(y_m, yg, c["left_r_m"] - c["right_r_m"])
    if y_m != 0.0:
        lam = float(dr / (2.0 * y_m))
    else:
        lam = float(np.gradient(c["left_r_m"], yg)[len(yg) // 2])
    tan_diff = np.tan(c["left_contact_angle_rad"]) - np.tan(c["right_contact_angle_rad"])
    weight = ws["mass_kg"] * g
    k_g = float(0.5 * weight * np.interp(y_m, yg, np.gradient(tan_diff, yg)))
    ky = ws["lateral_stiffness_kn_per_m"] * 1e3 + k_g
    kpsi = ws["yaw_stiffness_knm_per_rad"] * 1e3
    force = ws["mass_kg"] * (-kappa * v * v * math.cos(theta) - g * math.sin(theta))
    if kpsi > 0:
        a = 4.0 * f11 * f22 * e / kpsi
        y = (force - a * e * kappa) / (ky + a * lam / r0)
        psi = -2.0 * f11 * e * (lam * y / r0 + e * kappa) / kpsi
    else:
        y = -kappa * e * r0 / lam
        psi = (ky * y - force) / (2.0 * f22)
    taper = ws["cone_taper"] if ws["wheel_profile"].startswith("cone") else lam
    return {
        "closed_form_lateral_m": y,
        "closed_form_yaw_rad": psi,
        "uncompensated_force_n": force,
        "secant_conicity": lam,
        "gravitational_stiffness_n_per_m": k_g,
        "pure_rolling_lateral_m": pure_rolling_shift_m(table, kappa),
        "pure_rolling_cone_lateral_m": -kappa * e * r0 / taper,
    }


def curving_metrics(asm: WheelsetAssembly, data: dict, ch: pd.DataFrame) -> dict:
    """Steady curving of a wheelset run in a curve (docs/model.md, "Steady curving"): means over
    the last ``STEADY_SHARE`` of the run (which must then lie in the circular curve) of the
    lateral shift ``steady_lateral_m`` and angle of attack ``steady_yaw_rad`` (relative to the
    local track), per wheel Q, Y, L/V (``steady_{left,right}_{q_n,y_n,l_v}``, Y towards the
    field side), their drift over that window ``steady_lateral_drift_m`` (max − min), the
    quasi-static track quantities (``cant_deficiency_mm``, ``uncompensated_acceleration_m_per_s2``,
    ``balancing_speed_kmh``) and the hand values of ``steady_curving`` at the run's shift."""
    from .wheelrail.layout import (
        balancing_speed_m_per_s,
        cant_deficiency_mm,
        uncompensated_acceleration_m_per_s2,
    )

    tr = data["track"]
    t = ch["time_s"].to_numpy()
    win = t >= t[-1] * (1.0 - STEADY_SHARE)
    y = ch["wheelset_y_m"].to_numpy()[win]
    m: dict = {
        "curve_radius_m": tr["curve_radius_m"],
        "curve_direction": tr["curve"],
        "cant_mm": tr["cant_mm"],
        "steady_lateral_m": float(np.mean(y)),
        "steady_lateral_drift_m": float(np.ptp(y)),
        "steady_yaw_rad": float(np.mean(ch["wheelset_yaw_rad"].to_numpy()[win])),
    }
    for w in ("left", "right"):
        for q in ("q_n", "y_n", "l_v"):
            m[f"steady_{w}_{q}"] = float(np.mean(ch[f"{w}_{q}"].to_numpy()[win]))
    g = data["environment"]["gravity_m_per_s2"]
    v, r, h = asm.speed_m_s, tr["curve_radius_m"], tr["cant_mm"]
    m["cant_deficiency_mm"] = cant_deficiency_mm(r, h, v, g)
    m["uncompensated_acceleration_m_per_s2"] = uncompensated_acceleration_m_per_s2(r, h, v, g)
    m["balancing_speed_kmh"] = balancing_speed_m_per_s(r, h, g) * 3.6
    m.update(steady_curving(data, asm.table, m["steady_lateral_m"]))
    return m


def nadal_l_v(flange_angle_rad: float, mu: float) -> float:
    """Nadal's limit (1896) of a wheel climbing its flange: L/V = (tan δ − μ)/(1 + μ·tan δ) at
    the flange angle δ with the friction μ saturated against the climb (the rolling flange,
    led ahead of the axle by a positive angle of attack, slides down past the rail)."""
    t = math.tan(flange_angle_rad)
    return (t - mu) / (1.0 + mu * t)


#: the flanging wheel's first (tread) point counts as unloaded below this share of its load
CLIMB_UNLOADED_SHARE = 0.01


def flange_climb_metrics(asm: WheelsetAssembly, ch: pd.DataFrame) -> dict:
    """The flange-climb metrics of a pushed wheelset (``wheelset.lateral_force_kn``): the
    flanging wheel is the one pushed towards its rail; the climb starts where its first
    (tread) point carries less than ``CLIMB_UNLOADED_SHARE`` of the wheel's load Q, the wheel
    riding on its flank alone (its second point, steeper than the table's flange angle).
    ``climb_l_v``: its L/V = Y/Q there; ``flange_angle_rad``: the flank's contact angle
    there; ``nadal_l_v``: Nadal's limit at that angle and the creep law's μ;
    ``climb_time_s``; ``climb_rail_lateral_force_n``: Y_l − Y_r there (the push the rails
    take); ``max_flanging_l_v``: the largest L/V of that wheel over the run. Without a climb
    ``climbed`` = 0 and ``climb_error`` says how far it got."""
    side = "left" if asm.lateral_force_n > 0 else "right"
    q = ch[f"{side}_q_n"].to_numpy()
    n1 = ch[f"{side}_normal_n"].to_numpy()
    n2 = ch[f"{side}2_normal_n"].to_numpy()
    lv = ch[f"{side}_l_v"].to_numpy()
    flank = ch[f"{side}2_contact_angle_rad"].to_numpy() >= asm.flange_angle_rad
    m: dict = {
        "flanging_wheel": side,
        "max_flanging_l_v": float(np.nanmax(lv)) if len(lv) else math.nan,
    }
    on_flank = (q > 0) & (n2 > 0) & flank & (n1 < CLIMB_UNLOADED_SHARE * q)
    if not np.any(on_flank):
        m["climbed"] = 0
        m["climb_error"] = (
            f"the {side} wheel did not climb: its tread point kept at least "
            f"{CLIMB_UNLOADED_SHARE:.0%} of its load; its largest L/V was "
            f"{m['max_flanging_l_v']:.3g}"
        )
        return m
    i = int(np.argmax(on_flank))
    delta = float(ch[f"{side}2_contact_angle_rad"].to_numpy()[i])
    m.update(
        climbed=1,
        climb_time_s=float(ch["time_s"].to_numpy()[i]),
        climb_l_v=float(lv[i]),
        flange_angle_rad=delta,
        nadal_l_v=nadal_l_v(delta, asm.friction_coefficient),
        climb_rail_lateral_force_n=float(
            ch["left_y_n"].to_numpy()[i] - ch["right_y_n"].to_numpy()[i]
        ),
    )
    m["climb_l_v_over_nadal"] = m["climb_l_v"] / m["nadal_l_v"]
    return m


def plot_jobs(result, out: str | Path) -> list[tuple[str, dict]]:
    """The pictures of a wheelset run (``plots.plot_wheelset``), as in ``run.plot_jobs``."""
    ch = result.channels
    cols = [
        "time_s",
        "wheelset_y_m",
        "wheelset_yaw_rad",
        "left_q_n",
        "right_q_n",
        "left_l_v",
        "right_l_v",
    ]
    name = result.scenario.data.get("name", "run")
    return [
        (
            "plot_wheelset",
            {
                "df": {c: ch[c].to_numpy() for c in cols},
                "path_png": Path(out) / "time_histories.png",
                "title": f"{name}: wheelset on track",
                "speed_m_s": result.rig.speed_m_s,
            },
        )
    ]


def hunting_study(scenario, speeds_kmh, out: str | Path | None = None) -> dict:
    """The sway of a wheelset scenario on springs at each of ``speeds_kmh``: per speed the
    largest |y| over the last second (``amplitude_m``: the limit cycle's amplitude once it
    has settled) and the run's status; with the critical speed of the linearised model
    (``linear.wheelset_critical_speed_kmh``, bracketed by the lowest and highest speed) when
    the speeds bracket it. With ``out`` writes ``amplitude_vs_speed.png`` there."""
    from .linear import wheelset_critical_speed_kmh
    from .run import simulate
    from .scenario import Scenario, load_scenario

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    rows = []
    for v in speeds_kmh:
        r = simulate(sc.set("track.speed_kmh", float(v)))
        ch = r.channels
        t = ch["time_s"].to_numpy()
        last = t >= t[-1] - 1.0
        amp = float(np.max(np.abs(ch["wheelset_y_m"].to_numpy()[last])))
        rows.append({"speed_kmh": float(v), "amplitude_m": amp, "status": r.status})
    res: dict = {"runs": rows}
    try:
        res["critical_speed_kmh"] = wheelset_critical_speed_kmh(
            sc, float(min(speeds_kmh)), float(max(speeds_kmh)), tol_kmh=0.5
        )
    except ValueError as e:
        res["critical_speed_error"] = str(e)
    if out is not None:
        from .plots import plot_amplitude_vs_speed

        Path(out).mkdir(parents=True, exist_ok=True)
        res["plot"] = plot_amplitude_vs_speed(
            [row["speed_kmh"] for row in rows],
            [row["amplitude_m"] for row in rows],
            [row["status"] for row in rows],
            Path(out) / "amplitude_vs_speed.png",
            f"{sc.name}: sway amplitude against speed",
            res.get("critical_speed_kmh"),
        )
    return res
