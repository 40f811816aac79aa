"""The wheelset template: a free wheelset on the rails of a rail body through the engine's
wheel–rail element and a rigid contact table (``wheelrail.geometry``), released at the
table's rigid pose less the Hertz approach of its load, rolling at the track speed. The
single-wheelset assembly (``wheelset.py``) and the wagon use it.

Frames: the rail body's (the track frame: x along the track, y left, z up, the origin on the
centre line at rail-top height); the wheelset's c.g. is its axle centre, its spin axis the
body y axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _engine


@dataclass
class WheelsetPart:
    """What the template added: the wheelset's engine index and name, its element's name, its
    reference axle centre on the design track (world, m: what the side frames are built
    around), where it starts (the reference moved with the rails' deviation there), and the
    centred rolling radius r0 (m)."""

    index: int
    name: str
    element: str
    axle: tuple[float, float, float]
    r0_m: float
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: the engine index of the body its element runs on: the rail body given, or its lumped
    #: track mass (``[track] rail_model = "lumped"``)
    rail_body: int = -1


def hertz_patch(data: dict, table, y_mm: float, load_n: float) -> tuple[dict, float, float]:
    """The engine's Hertz patch and Kalker's coefficients of the left wheel's first point at
    shift ``y_mm`` with ``load_n`` (N, vertical) on the wheelset, half per wheel:
    (patch, contact angle, rolling radius)."""
    c = table.columns
    y = c["y_mm"]
    delta = float(np.interp(y_mm, y, c["left_contact_angle_rad"]))
    r = float(np.interp(y_mm, y, c["left_r_m"]))
    curv = c["left_wheel_curvature_per_m"] + c["left_rail_curvature_per_m"]
    kappa = float(np.interp(y_mm, y, np.nan_to_num(curv, posinf=1e9, neginf=-1e9)))
    kappa = min(max(kappa, 1.0), 200.0)  # the element's min_curvature, max_curvature
    wr = data["wheelrail"]
    g_mod = wr["shear_modulus_gpa"] * 1e9
    nu = wr["poisson_ratio"]
    patch = _engine.hertz_kalker(
        0.5 * math.cos(delta) / r, 0.5 * kappa, g_mod / (1 - nu), load_n / (2 * math.cos(delta)), nu
    )
    return patch, delta, r


def static_drop_m(data: dict, table, y_mm: float, load_n: float) -> float:
    """How far (m) the wheelset at shift y_mm sinks below the rigid table height under
    ``load_n`` (N, vertical): the drop d at which the vertical parts of every contact point's
    Hertz force, N_k = K_k·((d − g_k)·cos δ_k)^{3/2} (g_k a second point's rigid clearance,
    0 for a first point), sum to the load (S1002 on UIC60 centred carries about a third of
    its load on the second points), found by bisection."""
    c = table.columns
    y = c["y_mm"]
    wr = data["wheelrail"]
    g_mod = wr["shear_modulus_gpa"] * 1e9
    nu = wr["poisson_ratio"]
    points = []
    for side in ("left", "right", "left2", "right2"):
        r = float(np.interp(y_mm, y, c[f"{side}_r_m"]))
        if not math.isfinite(r):
            continue
        delta = float(np.interp(y_mm, y, c[f"{side}_contact_angle_rad"]))
        gap = float(np.interp(y_mm, y, c[f"{side}_gap_mm"])) * 1e-3
        curv = c[f"{side}_wheel_curvature_per_m"] + c[f"{side}_rail_curvature_per_m"]
        kappa = float(np.interp(y_mm, y, np.nan_to_num(curv, posinf=1e9, neginf=-1e9)))
        kappa = min(max(kappa, 1.0), 200.0)  # the element's min_curvature, max_curvature
        # Hertz's constant K of N = K·δ^{3/2} from one patch at a trial load
        trial = 1e4
        patch = _engine.hertz_kalker(
            0.5 * math.cos(delta) / r, 0.5 * kappa, g_mod / (1 - nu), trial, nu
        )
        points.append((trial / patch["approach"] ** 1.5, delta, gap))

    def vertical(d: float) -> float:
        return sum(
            k * max(0.0, (d - gap) * math.cos(delta)) ** 1.5 * math.cos(delta)
            for k, delta, gap in points
        )

    lo, hi = 0.0, 1e-3
    while vertical(hi) < load_n and hi < 1.0:
        hi *= 2.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if vertical(mid) < load_n else (lo, mid)
    return 0.5 * (lo + hi)


#: half the distance between the rails' support lines (m), for the lumped track's roll
TRACK_HALF_WIDTH_M = 0.75


def add_track_mass(b, data: dict, rail: int, *, x_m: float, load_n: float, name: str) -> int:
    """Adds the lumped track mass under one wheelset (``[track] rail_model = "lumped"``): a
    free body at (x_m, 0, 0) standing for both rails and their share of sleepers, on a 6×6
    spring-damper to the rail body ``rail``: lateral k_y, c_y (both rails); vertical 2·k_z,
    2·c_z (k_z, c_z per rail); roll 2·k_z·s², 2·c_z·s² (s = ``TRACK_HALF_WIDTH_M``); along
    the track, pitch and yaw (assumed) k_y, k_z·(1 m)², k_y·(1 m)² and the like dampings.
    Preloaded by the wheelset's ``load_n`` and its own weight, so that it starts at rest at
    the design rail level (the track's static sag under its wheelset is taken as the design
    level). Returns the body's index, the rail body of the wheelset's element."""
    tr = data["track"]
    g = data["environment"]["gravity_m_per_s2"]
    m = tr["track_mass_kg"]
    kz = tr["track_vertical_stiffness_mn_per_m"] * 1e6
    cz = tr["track_vertical_damping_kn_s_per_m"] * 1e3
    ky = tr["track_lateral_stiffness_mn_per_m"] * 1e6
    cy = tr["track_lateral_damping_kn_s_per_m"] * 1e3
    s2 = TRACK_HALF_WIDTH_M**2
    k = np.diag([ky, ky, 2 * kz, 2 * kz * s2, kz, ky])
    c = np.diag([cy, cy, 2 * cz, 2 * cz * s2, cz, cy])
    body = b.add_free_body(name, m, [m * s2, m, m], [x_m, 0.0, 0.0])
    # the seat above the body by the static deflection: the support carries load + weight
    sink = (load_n + m * g) / (2 * kz)
    # the support: its own name, the body owns "{name}.fx" (its resultant force)
    b.add_spring(f"{name}.support", rail, body, k, [x_m, 0.0, sink], [0.0, 0.0, 0.0], damping=c)
    return body


def _quat(rotvec) -> np.ndarray:
    v = np.asarray(rotvec, float)
    a = float(np.linalg.norm(v))
    if a == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate([[math.cos(a / 2)], math.sin(a / 2) * v / a])


def _quat_mul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    w1, v1 = p[0], p[1:]
    w2, v2 = q[0], q[1:]
    return np.concatenate([[w1 * w2 - v1 @ v2], w1 * v2 + w2 * v1 + np.cross(v1, v2)])


def _rotation_vector(q: np.ndarray) -> list[float]:
    w, v = q[0], q[1:]
    s = float(np.linalg.norm(v))
    if s == 0.0:
        return [0.0, 0.0, 0.0]
    return (2.0 * math.atan2(s, w) * v / s).tolist()


def add_wheelset(
    b,
    data: dict,
    table,
    rail: int,
    engine_table: dict,
    *,
    x_m: float = 0.0,
    lateral_mm: float = 0.0,
    yaw_deg: float = 0.0,
    load_n: float | None = None,
    rails_offset_m: tuple[float, float] = (0.0, 0.0),
    name: str = "wheelset",
    element: str = "ws",
) -> WheelsetPart:
    """Adds a wheelset (the ``[wheelset]`` table's mass, inertia, profiles via ``table``) at
    x = ``x_m`` on the rail body ``rail`` through a wheel–rail element (``[wheelrail]``),
    shifted ``lateral_mm`` and yawed ``yaw_deg``, rolling at the track speed. ``load_n``: the
    vertical load it will carry (default its own weight), for the release height;
    ``rails_offset_m``: the rails' mean lateral and vertical deviation where it starts (m;
    ``lateral_mm`` is its shift from them); ``engine_table``: ``wheelset.engine_table(table)``."""
    ws, wr = data["wheelset"], data["wheelrail"]
    g = data["environment"]["gravity_m_per_s2"]
    v0 = data["track"]["speed_kmh"] / 3.6
    c = table.columns
    y = c["y_mm"]
    i0 = int(np.argmin(np.abs(y)))
    r0 = 0.5 * float(c["left_r_m"][i0] + c["right_r_m"][i0])
    roll0 = float(np.interp(lateral_mm, y, c["roll_rad"]))
    load = ws["mass_kg"] * g if load_n is None else load_n
    # released at the rigid height less the Hertz approach of its load (so that the contact
    # resonance, lightly damped, is hardly excited)
    z0 = float(np.interp(lateral_mm, y, c["axle_height_mm"])) * 1e-3
    z0 -= static_drop_m(data, table, lateral_mm, load)
    yaw0 = math.radians(yaw_deg)
    # roll about x, then yaw about z: R = Rz(ψ)·Rx(φ), as one rotation vector
    rotvec = _rotation_vector(_quat_mul(_quat([0.0, 0.0, yaw0]), _quat([roll0, 0.0, 0.0])))
    axle = np.array(
        [-math.sin(yaw0) * math.cos(roll0), math.cos(yaw0) * math.cos(roll0), math.sin(roll0)]
    )
    centre = (x_m, lateral_mm * 1e-3, z0)
    start = (x_m, centre[1] + rails_offset_m[0], z0 + rails_offset_m[1])
    iw = b.add_free_body(
        name,
        ws["mass_kg"],
        ws["inertia_kg_m2"],
        list(start),
        rotation_vector=rotvec,
        angular_velocity=(axle * v0 / r0).tolist(),
    )
    # the rails: the rail body itself, or a lumped track mass on it under this wheelset
    if data["track"]["rail_model"] == "lumped":
        rail = add_track_mass(b, data, rail, x_m=x_m, load_n=load, name=f"{name}_track")
    g_mod = wr["shear_modulus_gpa"] * 1e9
    nu = wr["poisson_ratio"]
    b.add_wheelrail(
        element,
        iw,
        rail,
        **engine_table,
        e_star=g_mod / (1.0 - nu),
        shear_modulus=g_mod,
        poisson=nu,
        damping=wr["damping_s_per_m"],
        creep_law=wr["creep_law"],
        mu=wr["friction_coefficient"],
    )
    return WheelsetPart(
        index=iw, name=name, element=element, axle=centre, r0_m=r0, start=start, rail_body=rail
    )
