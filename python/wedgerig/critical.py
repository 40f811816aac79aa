"""The critical speed of the wagon (issue 8): hunting by the decreasing-speed method, the
constant-speed runs that bracket it, and the linearised wagon's eigenvalues.

**Envelope** (``envelope``). The lateral oscillation of a wheelset is measured by its half
peak-to-peak over consecutive windows of ``hunting.window_s`` (1 s: two to four hunting
cycles at 1.5–3 Hz); a steady offset (a wheelset held off centre by the friction) drops out,
a drift at a rate ẏ adds ẏ·window/2 (no detrending: a least-squares line through a window of
a non-whole number of cycles tilts and takes up to 15 % of the amplitude off). Each window is
labelled by its end time and the track speed there.

**Decreasing-speed method** (``decreasing_speed``): the track frame runs at ``track.speed_kmh``
(above the critical speed), a lateral kick of the rails (``track.kick_amplitude_mm``) starts
the hunting, and from ``track.ramp_start_s`` the speed falls at ``track.acceleration_m_per_s2``
(< 0) for ``track.ramp_duration_s``. For each wheelset, its critical speed is the speed in the
middle of the last window (after the ramp start) whose envelope is at least
``hunting.threshold_mm``: the speed where its oscillation dies out (it died inside that
window, so to within half a window's change of speed: ±0.9 km/h at 0.5 m/s² and 1 s).
``critical_speed_kmh`` is the highest of the four (the wagon hunts while any wheelset
does). There is no estimate, with the reason in ``critical_speed_error``, when the envelopes
are all below the threshold when the deceleration starts (the kick did not start hunting),
when one is still above it at the end (the ramp does not end below the critical speed), or
when the run stopped first (a wheelset left its contact table).

``envelope_peak_speed_kmh`` is the speed at the largest envelope after the ramp start: for a
run that stays linear (small amplitude, no friction breaking loose) the envelope grows while
the speed is above the linear critical speed and decays below it, so it peaks there (late by
the deceleration over the window's half length).

**Constant speed** (``constant_speed``): the envelope of the last window
(``hunting_amplitude_m``, largest over the wheelsets), the least-squares slope of its log over
the windows after the kick has passed the last wheelset (``hunting_growth_rate_per_s``), and
``hunting`` = 1 when the run hunts (a wheelset's last envelope at or above the threshold
while its own log-envelope slope is not below −``hunting.decay_rate_per_s``, or it left its
contact table on the way), 0 when it settled (every sway below the threshold at the end, or
still above it but dying out faster than that rate: the slow, nearly linear decays of a
dry-friction system outlast a short run), −1 when it stopped otherwise first, below the
threshold (undecided). A bracket (``bracket``) is the highest settling speed below the lowest
hunting one.

**Linearised** (``linear_stability``, ``linear_critical_speed_kmh``): the wagon linearised
after ``settle_s`` of centred rolling on ideal track (no kick, no irregularity), with the
wedges either ``"stuck"`` (their contacts linearise as the stick springs and dampers: the
friction at rest) or ``"sliding"`` (μ = 0 on both wedge faces: the warp restraint of the
springs alone, the limit of wedges that slide freely); the adapters, centre bowls and side
bearings keep their friction and linearise stuck. The creep law is the scenario's
(``"linear"`` for Kalker's linear creep, as the comparison with the time domain uses). The
growth rate is the largest real part of the oscillatory modes above 0.2 Hz; the critical speed
is its zero, by bisection.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

#: the wedge contact interfaces whose friction the "sliding" linearisation sets to zero
WEDGE_MU_KEYS = (
    "contact.wedge_side_frame.mu_static",
    "contact.wedge_side_frame.mu_sliding",
    "contact.wedge_bolster.mu_static",
    "contact.wedge_bolster.mu_sliding",
)
WEDGE_STATES = ("stuck", "sliding")
#: modes below this frequency are left out of the linear growth rate (rigid-body drifts)
MIN_MODE_HZ = 0.2


def speed_kmh(data: dict, t: np.ndarray) -> np.ndarray:
    """The track speed (km/h) at times t of a scenario's ``[track]`` ramp."""
    tr = data["track"]
    t = np.asarray(t, float)
    ramp = np.clip(t - tr["ramp_start_s"], 0.0, tr["ramp_duration_s"])
    return tr["speed_kmh"] + 3.6 * tr["acceleration_m_per_s2"] * ramp


def envelope(t: np.ndarray, y: np.ndarray, window_s: float, t0: float = 0.0):
    """Half peak-to-peak of y over consecutive windows of ``window_s`` from ``t0``: (end
    times, amplitudes). A last partial window is dropped."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    ends, amps = [], []
    a = t0
    while a + window_s <= t[-1] + 1e-9:
        w = (t >= a) & (t <= a + window_s)
        if np.count_nonzero(w) >= 4:
            yw = y[w]
            ends.append(a + window_s)
            amps.append(0.5 * float(yw.max() - yw.min()))
        a += window_s
    return np.array(ends), np.array(amps)


def _wheelset_columns(ch) -> list[str]:
    return sorted(c for c in ch.columns if c.startswith("ws") and c.endswith("_y_m"))


def decreasing_speed(data: dict, ch, *, completed: bool, stopped: str | None = None) -> dict:
    """The decreasing-speed metrics of a wagon run (module docs): per wheelset
    ``ws1_critical_speed_kmh`` …, ``critical_speed_kmh``, or ``critical_speed_error``; with
    ``hunting_start_amplitude_m`` (largest envelope of the first window after the ramp start)
    and the threshold and window used."""
    hu, tr = data["hunting"], data["track"]
    thr = hu["threshold_mm"] * 1e-3
    win = hu["window_s"]
    t = ch["time_s"].to_numpy()
    t_ramp = tr["ramp_start_s"]
    m: dict = {"hunting_threshold_m": thr, "hunting_window_s": win}
    if not completed:
        v = float(speed_kmh(data, t[-1:])[0])
        m["critical_speed_error"] = (
            f"the run stopped at t = {t[-1]:.3g} s, {v:.4g} km/h, before the end of its "
            f"deceleration: {stopped or 'see the run error'}"
        )
        return m
    starts, crit = [], {}
    still = []
    peak = (-1.0, math.nan)
    for col in _wheelset_columns(ch):
        ends, amps = envelope(t, ch[col].to_numpy(), win, t_ramp)
        if len(amps) and amps.max() > peak[0]:
            k = int(np.argmax(amps))
            peak = (float(amps[k]), float(speed_kmh(data, ends[k : k + 1])[0]))
        if len(amps) == 0:
            m["critical_speed_error"] = (
                f"no whole {win:g} s window after the ramp start (track.ramp_start_s = "
                f"{t_ramp:g} s): lengthen the run"
            )
            return m
        name = col.removesuffix("_y_m")
        starts.append(amps[0])
        above = np.nonzero(amps >= thr)[0]
        if len(above) == 0:
            crit[name] = None
        elif above[-1] == len(amps) - 1:
            still.append(name)
        else:
            # the oscillation died inside this window: its middle, within half a window
            crit[name] = float(speed_kmh(data, ends[above[-1] : above[-1] + 1] - 0.5 * win)[0])
    m["hunting_start_amplitude_m"] = float(max(starts))
    m["envelope_peak_m"], m["envelope_peak_speed_kmh"] = peak
    v_end = float(speed_kmh(data, t[-1:])[0])
    if max(starts) < thr:
        m["critical_speed_error"] = (
            f"no wheelset oscillated by hunting.threshold_mm = {thr * 1e3:g} mm when the "
            f"deceleration started (largest {max(starts) * 1e3:.3g} mm): the kick did not start "
            "hunting at track.speed_kmh, or it is below the critical speed"
        )
        return m
    if still:
        m["critical_speed_error"] = (
            f"{', '.join(still)} still oscillating by at least {thr * 1e3:g} mm at the end of "
            f"the run ({v_end:.4g} km/h): decelerate to a lower speed"
        )
        return m
    for name, v in crit.items():
        m[f"{name}_critical_speed_kmh"] = math.nan if v is None else v
    m["critical_speed_kmh"] = max(v for v in crit.values() if v is not None)
    return m


def constant_speed(
    data: dict, ch, *, left_table: bool, kick_passed_s: float, completed: bool = True
) -> dict:
    """The constant-speed hunting metrics of a wagon run (module docs); a run that stopped
    (``completed`` False) for another reason than leaving its table, below the threshold,
    has ``hunting`` = −1: undecided, left out of a bracket."""
    hu = data["hunting"]
    thr = hu["threshold_mm"] * 1e-3
    win = hu["window_s"]
    t = ch["time_s"].to_numpy()
    decay = hu["decay_rate_per_s"]
    last, rate, sways = 0.0, -math.inf, False
    for col in _wheelset_columns(ch):
        ends, amps = envelope(t, ch[col].to_numpy(), win, 0.0)
        if len(amps) == 0:
            continue
        last = max(last, float(amps[-1]))
        # this wheelset's growth: the log-envelope's slope after the kick has passed
        own = math.nan
        sel = (ends - win >= kick_passed_s) & (amps > 0)
        if np.count_nonzero(sel) >= 2:
            own = float(np.polyfit(ends[sel], np.log(amps[sel]), 1)[0])
            rate = max(rate, own)
        # it hunts while above the threshold at the end and not dying out faster than decay
        if amps[-1] >= thr and not own < -decay:
            sways = True
    hunts = left_table or sways
    m: dict = {
        "hunting_threshold_m": thr,
        "hunting_window_s": win,
        "hunting_decay_rate_per_s": decay,
        "hunting_amplitude_m": last,
        "hunting_growth_rate_per_s": rate if math.isfinite(rate) else math.nan,
        "hunting": int(hunts) if completed or hunts else -1,
        "left_contact_table": int(left_table),
    }
    return m


def kick_passed_s(data: dict, length_m: float) -> float:
    """When the kick's end has passed under the last wheelset (s), at the starting speed: the
    constant-speed growth rate is fitted after it."""
    tr = data["track"]
    if tr["kick_amplitude_mm"] == 0.0:
        return 0.0
    v = max(tr["speed_kmh"] / 3.6, 1e-6)
    return (tr["kick_position_m"] + tr["kick_wavelength_m"] + length_m) / v


# ------------------------------------------------------------------ constant-speed brackets


@dataclass
class Bracket:
    """Constant-speed runs around a critical speed: the highest settling speed below the
    lowest hunting one (km/h), and every run's (speed, hunting, amplitude m, growth /s)."""

    settles_kmh: float
    hunts_kmh: float
    runs: list[tuple[float, int, float, float]]

    def contains(self, v_kmh: float) -> bool:
        return self.settles_kmh <= v_kmh <= self.hunts_kmh


def bracket_of(rows: Iterable[tuple[float, int, float, float]]) -> Bracket:
    """The bracket of a set of constant-speed runs (speed, hunting, amplitude, growth rate);
    ValueError when no settling speed lies below a hunting one."""
    runs = sorted(r for r in rows if r[1] >= 0)  # undecided runs (−1) left out
    hunts = [v for v, h, _, _ in runs if h]
    if not hunts:
        raise ValueError(f"none of the speeds {[r[0] for r in runs]} km/h hunts")
    lo = [v for v, h, _, _ in runs if not h and v < min(hunts)]
    if not lo:
        raise ValueError(f"every speed from {runs[0][0]:g} km/h on hunts")
    return Bracket(max(lo), min(hunts), runs)


def bracket_of_table(table) -> Bracket:
    """The bracket of a study's metrics table (``metrics.parquet``) whose cases sweep
    ``track.speed_kmh`` at constant speed (``studies/wagon-empty-speed-sweep.toml``)."""
    rows = zip(
        table["track.speed_kmh"],
        table["hunting"],
        table["hunting_amplitude_m"],
        table["hunting_growth_rate_per_s"],
        strict=True,
    )
    return bracket_of((float(v), int(h), float(a), float(g)) for v, h, a, g in rows)


def bracket(scenario, speeds_kmh: Sequence[float]) -> Bracket:
    """Runs a wagon scenario at constant speed (no ramp) at each of ``speeds_kmh`` and returns
    the bracket of its critical speed (``bracket_of``)."""
    from .run import simulate
    from .scenario import Scenario, load_scenario

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    sc = sc.replace({"track.acceleration_m_per_s2": 0.0, "track.ramp_duration_s": 0.0})
    rows = []
    for v in speeds_kmh:
        m = simulate(sc.set("track.speed_kmh", float(v))).metrics
        rows.append(
            (float(v), m["hunting"], m["hunting_amplitude_m"], m["hunting_growth_rate_per_s"])
        )
    return bracket_of(rows)


# ------------------------------------------------------------------------- linearised


def linear_scenario(scenario, speed_kmh: float, wedges: str = "stuck"):
    """The scenario as linearised at ``speed_kmh``: constant speed, ideal track, no kick; with
    ``wedges = "sliding"`` μ = 0 on both wedge faces."""
    from .scenario import Scenario, load_scenario

    if wedges not in WEDGE_STATES:
        raise ValueError(f"wedges = {wedges!r}: allowed {', '.join(map(repr, WEDGE_STATES))}")
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    changes: dict = {
        "track.speed_kmh": float(speed_kmh),
        "track.acceleration_m_per_s2": 0.0,
        "track.ramp_duration_s": 0.0,
        "track.kick_amplitude_mm": 0.0,
        "track.irregularity": "none",
    }
    if wedges == "sliding":
        changes.update({k: 0.0 for k in WEDGE_MU_KEYS})
    elif any(sc.get(k) == 0.0 for k in WEDGE_MU_KEYS if k.endswith("mu_static")):
        raise ValueError(
            f"scenario {sc.source!r}: wedges = 'stuck' needs friction on both wedge faces, "
            "and a wedge face's contact.*.mu_static is 0 there"
        )
    return sc.replace(changes)


def linear_stability(scenario, speed_kmh: float, *, wedges: str = "stuck", settle_s=0.5):
    """The least stable oscillatory mode (above 0.2 Hz) of the wagon linearised at
    ``speed_kmh`` (``linear.Mode``; its eigenvalue's real part > 0: unstable)."""
    from .linear import linearize

    lin = linearize(linear_scenario(scenario, speed_kmh, wedges), settle_s=settle_s)
    modes = lin.modes(min_frequency_hz=MIN_MODE_HZ)
    return max(modes, key=lambda m: m.eigenvalue.real)


def linear_critical_speed_kmh(
    scenario,
    lo_kmh: float,
    hi_kmh: float,
    *,
    wedges: str = "stuck",
    tol_kmh: float = 0.5,
    settle_s: float = 0.5,
) -> float:
    """The speed (km/h) where the linearised wagon's least stable mode crosses zero damping,
    by bisection between ``lo_kmh`` (stable) and ``hi_kmh`` (unstable); ValueError when they
    do not bracket it."""

    def growth(v: float) -> float:
        return linear_stability(scenario, v, wedges=wedges, settle_s=settle_s).eigenvalue.real

    g_lo, g_hi = growth(lo_kmh), growth(hi_kmh)
    if not (g_lo < 0.0 < g_hi):
        raise ValueError(
            f"{lo_kmh:g} and {hi_kmh:g} km/h do not bracket the linear critical speed with the "
            f"wedges {wedges}: growth rates {g_lo:.3g} and {g_hi:.3g} 1/s"
        )
    while hi_kmh - lo_kmh > tol_kmh:
        mid = 0.5 * (lo_kmh + hi_kmh)
        if growth(mid) < 0.0:
            lo_kmh = mid
        else:
            hi_kmh = mid
    return 0.5 * (lo_kmh + hi_kmh)


# ------------------------------------------------------------ warp restraint and critical speed

#: the study that pairs them (``studies/wedge-warp-critical-speed.toml``)
WARP_BASE, WAGON_BASE = "warp-unloaded", "wagon-empty-critical-speed"


def warp_study(out, *, linear: bool = True):
    """The summary of a ``wedge-warp-critical-speed`` study in ``out``: per parameter set (the
    swept keys other than ``track.speed_kmh``) the rig's ``warp_stiffness_inside`` (N·m/rad),
    the wagon's constant-speed bracket (``settles_kmh``, ``hunts_kmh``; ``settles_kmh`` NaN when
    the lowest speed already hunts, both NaN when none does; ``settles_above_onset_kmh`` lists
    the speeds above the lowest hunting one that settle, when there are) and, with ``linear``,
    the linearised critical speed with the wedges sliding (``linear_sliding_kmh``, between 30
    and 120 km/h). Writes ``critical_vs_warp.csv`` and
    ``critical_vs_warp.png`` there and returns the table."""
    from pathlib import Path

    import pandas as pd

    from .plots import plot_critical_vs_warp
    from .scenario import load_scenario

    out = Path(out)
    table = pd.read_parquet(out / "metrics.parquet")
    keys = [
        c
        for c in table.columns
        if "." in c and c != "track.speed_kmh" and c.split(".")[0] in _SWEPT_TABLES
    ]
    rows = []
    for values, group in table.groupby(keys, sort=False):
        values = values if isinstance(values, tuple) else (values,)
        rig = group[group["base"] == WARP_BASE]
        wag = group[group["base"] == WAGON_BASE]
        label = str(group["label"].iloc[0]).split(", speed_kmh")[0]
        row: dict = {"label": label, **dict(zip(keys, values, strict=True))}
        row["warp_stiffness_nm_per_rad"] = float(rig["warp_stiffness_inside"].mean())
        runs = list(zip(wag["track.speed_kmh"], wag["hunting"], strict=True))
        hunts = sorted(float(v) for v, h in runs if h == 1)
        calm = sorted(float(v) for v, h in runs if h == 0)
        try:
            b = bracket_of_table(wag)
            row["settles_kmh"], row["hunts_kmh"] = b.settles_kmh, b.hunts_kmh
        except (ValueError, KeyError):
            # every speed hunts (the critical speed is below the lowest) or none does
            row["settles_kmh"] = math.nan
            row["hunts_kmh"] = hunts[0] if hunts else math.nan
        # a speed above the lowest hunting one that settles: the onset is not one speed
        row["settles_above_onset_kmh"] = ", ".join(f"{v:g}" for v in calm if hunts and v > hunts[0])
        if linear:
            sc = load_scenario(WAGON_BASE).replace(
                {**row_keys(row, keys), "wheelrail.creep_law": "linear"}
            )
            try:
                row["linear_sliding_kmh"] = linear_critical_speed_kmh(
                    sc, 30.0, 120.0, wedges="sliding", tol_kmh=0.5
                )
            except ValueError:
                row["linear_sliding_kmh"] = math.nan
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_csv(out / "critical_vs_warp.csv", index=False)
    plot_critical_vs_warp(df, out / "critical_vs_warp.png")
    return df


#: the scenario tables whose keys a warp study sweeps (the suspension)
_SWEPT_TABLES = ("wedge", "wedge_spring", "bolster_spring", "contact", "clearance")


def row_keys(row: dict, keys: Sequence[str]) -> dict:
    return {k: float(row[k]) for k in keys}
