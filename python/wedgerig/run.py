"""Running a scenario: build the rig, integrate in chunks, derive the rig channels, compute the
metrics, write the results folder. The CLI and the Python API use these same functions."""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import _engine
from .closed_forms import xia_k_loading, xia_k_unloading
from .lockup import crossing_edges, face_stick, lockup_metrics, periodic_edges
from .metrics import (
    branch_stiffness,
    cycle_energies,
    lateral_band,
    least_squares_slope,
    steady_mask,
)
from .rig import INTERFACES, Rig, build_rig
from .scenario import Scenario, ScenarioError, load_scenario

if TYPE_CHECKING:  # pandas is imported where a frame is made: `import wedgerig.run` stays light
    import pandas as pd

SimulationError = _engine.SimulationError

#: the statuses of a run (``RunResult.status``, ``"status"`` of metrics.json)
STATUSES = ("ok", "failed", "interrupted", "timeout")


class Terminated(BaseException):
    """Raised by the CLI's SIGTERM handler (``cli.main`` installs it; a library caller keeps
    its own handling). Like KeyboardInterrupt it derives from BaseException, so that no
    ``except Exception`` swallows it; ``simulate`` turns either into status "interrupted"."""

    def __init__(self, signum: int = 15):
        super().__init__(f"terminated by signal {signum}")
        self.signum = signum


@dataclass
class RunResult:
    """What a run produced: the scenario, derived channels (SI), metrics, solver statistics,
    and the error message if the run stopped early (channels then hold what was computed).

    ``status``: "ok" (ran to its end), "failed" (a numerical failure or a stall: ``error``
    says when and why), "interrupted" (Ctrl-C / SIGTERM) or "timeout" (``solver.max_wall_s``
    of wall time used); ``error`` is None exactly when the status is "ok"."""

    scenario: Scenario
    rig: Rig
    channels: pd.DataFrame
    metrics: dict
    stats: dict
    error: str | None = None
    raw: pd.DataFrame | None = field(default=None, repr=False)
    status: str = "ok"

    def __post_init__(self) -> None:
        if self.error is not None and self.status == "ok":
            self.status = "failed"

    @property
    def ok(self) -> bool:
        return self.error is None


def _solver_kwargs(data: dict) -> dict:
    s = data["solver"]
    return dict(
        rtol=s["rtol"],
        atol=s["atol_m"],
        max_step=s["max_step_s"],
        output_rate_hz=s["output_rate_hz"],
    )


#: the engine's global channels (energies and work), every run records them
GLOBAL_CHANNELS = (
    "energy.kinetic",
    "energy.gravity",
    "energy.spring",
    "energy.contact",
    "work.drive",
    "work.dissipated",
    "work.rails",
    "work.rails_along_x",
)


def required_channels(rig: Rig) -> list[str]:
    """The raw engine channels ``derive_channels`` reads for ``rig`` (what a run records by
    default: the metrics, plots and results folder use nothing else)."""
    names: list[str] = []
    for w, ifaces in rig.contacts.items():
        names += [f"{w}.{a}" for a in ("x", "y", "z", "rx", "ry", "rz")]
        for iface in INTERFACES:
            for c in ifaces[iface]:
                names += [f"{c}.fn", f"{c}.ft", f"{c}.mode"]
                if iface in ("slope", "pocket_wall"):
                    names += [f"{c}.fx", f"{c}.fy", f"{c}.fz"]
    bolster = ("x", "y", "z", "rx", "ry", "rz", "vy", "vz", "act_fx", "act_fy", "act_fz")
    names += [f"bolster.{a}" for a in bolster]
    for sf in ("side_frame_l", "side_frame_r"):
        names += [f"{sf}.{a}" for a in ("x", "y", "vx", "fx")]
    names += list(GLOBAL_CHANNELS)
    return list(dict.fromkeys(names))


def select_raw_channels(all_names: list[str], patterns: str) -> list[str]:
    """The raw channels matching a comma-separated list of glob patterns (``output.
    raw_channels``; "*" is every channel, "" none), in engine order. A pattern that matches
    nothing raises ScenarioError naming it."""
    import fnmatch

    pats = [p.strip() for p in patterns.split(",") if p.strip()]
    chosen: set[str] = set()
    for p in pats:
        hits = fnmatch.filter(all_names, p)
        if not hits:
            raise ScenarioError(
                f"key 'output.raw_channels' = {patterns!r}: pattern {p!r} matches no engine "
                f"channel (names are like {all_names[0]!r}, 'wedge_fl.rz', "
                "'wedge_fl.B1.fn'; see docs/model.md)",
                key="output.raw_channels",
                value=patterns,
            )
        chosen.update(hits)
    return [n for n in all_names if n in chosen]


def derive_channels(rig: Rig, raw: pd.DataFrame) -> pd.DataFrame:
    """Rig-level channels (SI units in the names) from the engine's raw channels.

    - ``drive_disp_m``: bolster displacement in the driven direction — vertical: downward from
      the reference height (compression positive); lateral: +y.
    - ``drive_vel_m_s``: its rate.
    - ``contact_force_n``: resultant of all wedge contact forces on the bolster (normal +
      friction, sloped faces and pocket walls, four wedges) in the driven direction, positive
      where it resists the displacement (vertical: upward; lateral: −y).
    - ``contact_f{x,y,z}_n``: the same resultant in world axes; ``actuator_f{x,y,z}_n``: the
      force of the virtual actuator on the bolster.
    - per wedge ``{w}_{x,y,z}_m`` displacement from the reference, ``{w}_{rx,ry,rz}_rad``,
      and per interface (column, slope, pocket_wall, column_guide) ``{w}_{i}_normal_n``,
      ``{w}_{i}_friction_n`` (sums over the interface's points) and ``{w}_{i}_stick`` (share of
      the interface's closed points that stick, NaN when all are open).
    - energies (J): ``energy_kinetic_j``, ``energy_gravity_j``, ``energy_spring_j``,
      ``energy_contact_j``, ``work_drive_j``, ``dissipated_j``.
    """
    import pandas as pd

    out: dict[str, np.ndarray] = {"time_s": raw["time"].to_numpy()}
    z0 = rig.reference["bolster"][2]
    bol_fx = np.zeros(len(raw))
    bol_fy = np.zeros(len(raw))
    bol_fz = np.zeros(len(raw))
    for w, names in rig.contacts.items():
        ref = rig.reference[w]
        for k, axis in enumerate("xyz"):
            out[f"{w}_{axis}_m"] = raw[f"{w}.{axis}"].to_numpy() - ref[k]
        for axis in ("rx", "ry", "rz"):
            out[f"{w}_{axis}_rad"] = raw[f"{w}.{axis}"].to_numpy()
        for iface in INTERFACES:
            cs = names[iface]
            out[f"{w}_{iface}_normal_n"] = sum(raw[f"{c}.fn"].to_numpy() for c in cs)
            out[f"{w}_{iface}_friction_n"] = sum(raw[f"{c}.ft"].to_numpy() for c in cs)
            out[f"{w}_{iface}_stick"] = face_stick([raw[f"{c}.mode"].to_numpy() for c in cs])
            if iface in ("slope", "pocket_wall"):
                # the bolster gets minus the force on the wedge
                for c in cs:
                    bol_fx -= raw[f"{c}.fx"].to_numpy()
                    bol_fy -= raw[f"{c}.fy"].to_numpy()
                    bol_fz -= raw[f"{c}.fz"].to_numpy()
    if rig.direction == "lateral":
        disp = raw["bolster.y"].to_numpy()
        vel = raw["bolster.vy"].to_numpy()
        force = -bol_fy
    elif rig.direction == "warp":
        # the left side frame's fore-and-aft travel; the right one moves opposite
        disp = raw["side_frame_l.x"].to_numpy()
        vel = raw["side_frame_l.vx"].to_numpy()
        force = bol_fx
    else:  # vertical, free
        disp = z0 - raw["bolster.z"].to_numpy()
        vel = -raw["bolster.vz"].to_numpy()
        force = bol_fz
    # warp moment (§3.5): the moment of the fore-and-aft suspension forces on the two side
    # frames, Σ y·F_x, that the longitudinal actuators must balance to lozenge the bogie
    # (quasi-static: the side frames' own inertia left out); positive when it resists a
    # positive (anticlockwise) bolster yaw
    warp = np.zeros(len(raw))
    for sf in ("side_frame_l", "side_frame_r"):
        warp += raw[f"{sf}.y"].to_numpy() * raw[f"{sf}.fx"].to_numpy()
    head = {
        "time_s": out.pop("time_s"),
        "drive_disp_m": disp,
        "drive_vel_m_s": vel,
        "contact_force_n": force,
        "contact_fx_n": bol_fx,
        "contact_fy_n": bol_fy,
        "contact_fz_n": bol_fz,
        "actuator_fx_n": raw["bolster.act_fx"].to_numpy(),
        "actuator_fy_n": raw["bolster.act_fy"].to_numpy(),
        "actuator_fz_n": raw["bolster.act_fz"].to_numpy(),
        "bolster_x_m": raw["bolster.x"].to_numpy(),
        "bolster_y_m": raw["bolster.y"].to_numpy(),
        "bolster_z_m": raw["bolster.z"].to_numpy() - z0,
        "bolster_rx_rad": raw["bolster.rx"].to_numpy(),
        "bolster_ry_rad": raw["bolster.ry"].to_numpy(),
        "bolster_yaw_rad": raw["bolster.rz"].to_numpy(),
        "warp_moment_nm": warp,
    }
    energies = {
        "energy_kinetic_j": raw["energy.kinetic"].to_numpy(),
        "energy_gravity_j": raw["energy.gravity"].to_numpy(),
        "energy_spring_j": raw["energy.spring"].to_numpy(),
        "energy_contact_j": raw["energy.contact"].to_numpy(),
        "work_drive_j": raw["work.drive"].to_numpy(),
        "dissipated_j": raw["work.dissipated"].to_numpy(),
    }
    return pd.DataFrame({**head, **out, **energies})


def energy_balance_error(ch: pd.DataFrame) -> float:
    """|W_drive − ΔE_stored − E_dissipated| / E_dissipated over the run.

    W_drive is the work done on the mechanism by the driven bolster (through its springs and
    contacts); E_stored is the kinetic and gravitational energy of the free bodies plus the
    elastic energy of springs and contacts; E_dissipated is the energy lost in contact damping
    and friction. The driven bolster's own kinetic and potential energy cancel on both sides.
    """
    stored = (
        ch["energy_kinetic_j"]
        + ch["energy_gravity_j"]
        + ch["energy_spring_j"]
        + ch["energy_contact_j"]
    )
    w = ch["work_drive_j"].iloc[-1] - ch["work_drive_j"].iloc[0]
    d = ch["dissipated_j"].iloc[-1] - ch["dissipated_j"].iloc[0]
    de = stored.iloc[-1] - stored.iloc[0]
    if d <= 0.0:
        return float("nan")
    return float(abs(w - de - d) / d)


def compute_metrics(rig: Rig, data: dict, ch: pd.DataFrame, completed: bool = True) -> dict:
    """Metrics of a forced run (SI units). Vertical: equivalent stiffness of the loading and
    unloading branches and Xia's eq. 11/12 for the same parameters. Lateral: the low-force band
    of the wedge–bolster clearance (width, edges, force level) and the stiffness outside it.
    Both: loop energy per cycle, dissipated energy per cycle, energy balance.
    For a run that stopped early (``completed=False``) only the whole cycles it reached count."""
    ex = data["excitation"]
    t = ch["time_s"].to_numpy()
    m: dict = {}
    if rig.direction == "vertical":
        # Xia's quasi-static closed forms for the same wedge (sliding coefficients, eq. 11/12)
        kzz_w = data["wedge_spring"]["kzz_kn_per_m"] * 1e3
        mu_b = data["contact"]["wedge_bolster"]["mu_sliding"]
        mu_s = data["contact"]["wedge_side_frame"]["mu_sliding"]
        alpha = math.radians(data["wedge"]["angle_deg"])
        m["xia_k_loading"] = xia_k_loading(kzz_w, mu_b, mu_s, alpha)
        m["xia_k_unloading"] = xia_k_unloading(kzz_w, mu_b, mu_s, alpha)
    if "work_drive_j" in ch:
        m["energy_balance_error"] = energy_balance_error(ch)
        m["dissipated_energy"] = float(ch["dissipated_j"].iloc[-1])
        m["drive_work"] = float(ch["work_drive_j"].iloc[-1])
    if rig.direction == "free":
        m.update(free_metrics(rig, data, ch))
        # the lock-up detector over the bounce cycles after the release's first one
        w0 = data["free"]["window_start_s"]
        sel = t >= w0
        edges = crossing_edges(t[sel], ch["drive_disp_m"].to_numpy()[sel])
        m.update(lockup_metrics(t, rig_sticks(rig, ch), edges))
        return m
    cycles, discard = ex["cycles"], ex["discard_cycles"]
    if not completed:
        # stopped early: keep only what the data can support
        done = int((t[-1] - rig.excitation_start_s) * rig.frequency_hz)
        cycles = max(0, done)
    m["steady_cycles"] = max(0, cycles - discard)
    if cycles - discard < 1 or rig.amplitude_m <= 0.0:
        return m
    mask = steady_mask(t, rig.excitation_start_s, rig.frequency_hz, cycles, discard)
    u = ch["drive_disp_m"].to_numpy()
    if rig.direction == "vertical":
        u = u - rig.delta_initial_m
    v = ch["drive_vel_m_s"].to_numpy()
    f = ch["contact_force_n"].to_numpy()
    # the lock-up detector over the steady cycles
    edges = periodic_edges(rig.excitation_start_s, rig.frequency_hz, discard, cycles)
    m.update(lockup_metrics(t, rig_sticks(rig, ch), edges))
    if rig.direction == "warp":
        m.update(warp_metrics(ch, mask))
    elif rig.direction == "vertical":
        kl, ku = branch_stiffness(u[mask], v[mask], f[mask], rig.amplitude_m)
        m["k_loading"] = kl
        m["k_unloading"] = ku
    else:
        band = lateral_band(u[mask], v[mask], f[mask])
        m["band_width"] = band.band_width
        m["impact_displacement"] = band.impact_displacement
        m["band_force"] = band.band_force
        m["k_lateral_outside"] = band.k_outside
    if rig.direction == "warp":
        # the warp loop: moment against bolster yaw
        u = ch["bolster_yaw_rad"].to_numpy()
        f = ch["warp_moment_nm"].to_numpy()
    e = cycle_energies(t, u, f, rig.excitation_start_s, rig.frequency_hz, cycles, discard)
    m["energy_per_cycle"] = float(np.mean(e))
    m["energy_per_cycle_spread"] = float(np.ptp(e)) if e.size else 0.0
    # dissipated energy per steady cycle, from the engine's own power integral
    if "dissipated_j" not in ch:
        return m
    t0 = rig.excitation_start_s + discard / rig.frequency_hz
    t1 = rig.excitation_start_s + cycles / rig.frequency_hz
    d = ch["dissipated_j"].to_numpy()
    m["dissipated_per_cycle"] = float(
        (np.interp(t1, t, d) - np.interp(t0, t, d)) / (cycles - discard)
    )
    return m


def rig_sticks(rig: Rig, ch: pd.DataFrame) -> dict[str, dict[str, np.ndarray]]:
    """Per wedge the column- and sloped-face stick series of a rig run (``lockup``)."""
    return {
        w: {f: ch[f"{w}_{f}_stick"].to_numpy() for f in ("column", "slope")} for w in rig.contacts
    }


#: half-width of the warp band (paper §3.5: "± 50 mrad margin"), rad
WARP_BAND_RAD = 0.05


def warp_metrics(ch: pd.DataFrame, mask: np.ndarray) -> dict:
    """Warp test (§3.5): the loop of warp moment (N·m) against bolster yaw (rad) over the
    steady cycles. ``warp_stiffness_inside`` / ``_outside``: least-squares slope of moment
    against yaw over the samples with |yaw| ≤ 50 mrad / > 50 mrad (N·m/rad; NaN when the yaw
    never leaves or never enters the band); ``max_yaw``, ``max_warp_moment``."""
    psi = ch["bolster_yaw_rad"].to_numpy()[mask]
    mom = ch["warp_moment_nm"].to_numpy()[mask]
    out: dict = {
        "max_yaw": float(np.max(np.abs(psi))),
        "max_warp_moment": float(np.max(np.abs(mom))),
    }
    for name, sel in (
        ("inside", np.abs(psi) <= WARP_BAND_RAD),
        ("outside", np.abs(psi) > WARP_BAND_RAD),
    ):
        if np.count_nonzero(sel) >= 10 and np.ptp(psi[sel]) > 0:
            out[f"warp_stiffness_{name}"] = least_squares_slope(psi[sel], mom[sel])
        else:
            out[f"warp_stiffness_{name}"] = float("nan")
    return out


def free_metrics(rig: Rig, data: dict, ch: pd.DataFrame) -> dict:
    """Free oscillation (§3.1, Fig. 7): frequency, damping ratio (logarithmic decrement) and
    amplitude drop per cycle of the bolster's vertical motion from half cycles
    (metrics.free_decay) over the window from ``free.window_start_s`` after the release to the
    end, beside the linear system's frequency (all moving mass on the springs, friction off)
    and eq. 10's."""
    from .closed_forms import bolster_frequency_eq10
    from .metrics import free_decay

    fr = data["free"]
    t = ch["time_s"].to_numpy()
    m: dict = {
        "linear_frequency_hz": math.sqrt(rig.vertical_stiffness_n_per_m / rig.moving_mass_kg)
        / (2 * math.pi),
        "eq10_frequency_hz": bolster_frequency_eq10(
            data["bolster_spring"]["kzz_kn_per_m"] * 1e3,
            data["wedge_spring"]["kzz_kn_per_m"] * 1e3,
            data["bolster"]["mass_kg"],
            2 * rig.lumped_mass_kg,
        ),
        "static_deflection": rig.static_deflection_m,
        "lumped_mass": rig.lumped_mass_kg,
    }
    try:
        d = free_decay(t, ch["drive_disp_m"].to_numpy(), t_start=fr["window_start_s"])
    except ValueError as e:
        m["decay_error"] = str(e)
        return m
    m["frequency_hz"] = d.frequency_hz
    m["damping_ratio"] = d.damping_ratio
    m["log_decrement"] = d.log_decrement
    m["amplitude_drop_per_cycle"] = d.amplitude_drop_per_cycle
    m["rest_deflection"] = d.rest_value
    m["decay_half_cycles"] = int(len(d.amplitudes) - 1)
    m["first_amplitude"] = float(d.amplitudes[0])
    return m


def simulate(
    scenario: Scenario | str | None = None,
    *,
    progress: bool = False,
    friction: bool = True,
    chunks: int = 200,
    keep_raw: bool = False,
    t_end: float | None = None,
    friction_law: str = "stick-spring",
    solver: dict | None = None,
) -> RunResult:
    """Runs a scenario (a Scenario, a shipped name, a TOML path, or None for the baseline) and
    returns channels and metrics. Raises nothing for a numerical failure: the result then has
    ``error`` set and holds the samples up to it. Nor for Ctrl-C (KeyboardInterrupt) or
    ``Terminated`` while integrating: the engine looks at Python's signals every ~20 ms, and
    the result has status "interrupted" with what was computed until then (a second signal
    while the result is being assembled does propagate). With ``solver.max_wall_s`` set the
    run stops once that much wall time has passed, with status "timeout". Raises
    ScenarioError for input the scenario checks or the engine's model checks refuse (e.g.
    ``solver={"min_step": 1.0}``).

    Expert options: ``friction=False`` (all μ = 0: the rig's contacts; on the wagon the wedges',
    centre bowls', side bearings' and adapters', never the wheel-rail creep),
    ``friction_law="regularized"`` (the creeping alternative, the rig only), ``solver``
    (engine settings that override the scenario's, e.g.
    ``{"min_step": ..., "initial_step": ...}``), ``keep_raw`` (all engine channels in
    ``result.raw``; the scenario key ``output.raw_channels`` selects some), ``t_end`` (stop
    early; the metrics then count only the whole cycles reached). Only the raw channels the
    derived channels need are recorded otherwise."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    data = sc.data
    wheelset = data["assembly"] == "wheelset"
    wagon = data["assembly"] == "wagon"
    if (wheelset or wagon) and friction_law != "stick-spring":
        raise ScenarioError(
            f"scenario {sc.source!r}: friction_law = {friction_law!r} applies to the rig only; "
            f"the {data['assembly']} assembly's contacts use the stick spring"
        )
    if wheelset and not friction:
        raise ScenarioError(
            f"scenario {sc.source!r}: friction=False: a bare wheelset has no suspension "
            "friction to switch off (its wheel-rail creep stays)"
        )
    try:
        if wheelset:
            from . import wheelset as ws

            rig = ws.build_wheelset(data)
        elif wagon:
            from . import wagon as wg

            rig = wg.build_wagon_assembly(data, friction=friction)
        else:
            rig = build_rig(data, friction=friction, friction_law=friction_law)
        sim = _engine.Simulator(rig.builder, **{**_solver_kwargs(data), **(solver or {})})
    except ValueError as e:
        # the engine's own model and settings checks: refused input, like a ScenarioError
        raise ScenarioError(f"scenario {sc.source!r}: the engine refused the model: {e}") from e
    # record what the derived channels need, plus the raw channels asked for
    all_names = sim.all_channel_names()
    if keep_raw:
        raw_names = all_names
    else:
        raw_names = select_raw_channels(all_names, data["output"]["raw_channels"])
    if wheelset:
        needed = ws.required_channels()
    elif wagon:
        needed = wg.required_channels(rig)
    else:
        needed = required_channels(rig)
    sim.select_channels(list(dict.fromkeys(needed + raw_names)))
    end = rig.end_time_s if t_end is None else t_end
    bar = None
    # tqdm shows nothing when stderr is not a terminal: then it is not even imported
    if progress and getattr(sys.stderr, "isatty", lambda: False)():
        from tqdm import tqdm

        bar = tqdm(
            total=end,
            desc=sc.data.get("name", "run"),
            bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s simulated [{elapsed}<{remaining}]",
            leave=False,
            disable=None,  # off when stderr is not a terminal
            mininterval=0.2,
        )
    error = None
    status = "ok"
    max_wall = sc.si()["solver"]["max_wall"]
    wall0 = time.perf_counter()
    try:
        for k in range(1, chunks + 1):
            t_k = end * k / chunks
            if max_wall is None:
                sim.advance_to(t_k)
            elif not sim.advance_to(t_k, max(0.0, max_wall - (time.perf_counter() - wall0))):
                status = "timeout"
                error = (
                    f"stopped at t = {sim.time:.6g} s of {end:.6g} s: the wall-time budget "
                    f"solver.max_wall_s = {max_wall:g} s is used up"
                )
                break
            if bar is not None:
                bar.update(t_k - bar.n)
    except SimulationError as e:
        error = str(e)
    except (KeyboardInterrupt, Terminated) as e:
        status = "interrupted"
        why = "SIGTERM" if isinstance(e, Terminated) else "SIGINT"
        error = f"interrupted ({why}) at t = {sim.time:.6g} s of {end:.6g} s"
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    sim.record_final_sample()
    import pandas as pd

    # the engine hands its samples over without a copy, and the frame views them (copy=False:
    # a copy into pandas' column blocks costs a second per 100 MB of samples)
    times, samples = sim.take_samples()
    raw = pd.DataFrame(samples, columns=sim.channel_names(), copy=False)
    raw.insert(0, "time", times)
    if wheelset:
        ch = ws.derive_channels(raw)
    elif wagon:
        ch = wg.derive_channels(rig, raw)
    else:
        ch = derive_channels(rig, raw)
    stats = dict(sim.stats())
    try:
        if wheelset:
            metrics = ws.compute_metrics(rig, ch)
        elif wagon:
            metrics = wg.compute_metrics(rig, data, ch, error=error)
        else:
            completed = error is None and end >= rig.end_time_s
            metrics = compute_metrics(rig, data, ch, completed=completed)
    except ValueError as e:  # too little data for a metric
        metrics = {"metrics_error": str(e)}
    metrics["simulated_time"] = float(sim.time)
    metrics["wall_time"] = wall
    metrics["real_time_factor"] = float(sim.time) / wall if wall > 0 else float("inf")
    metrics["solver"] = stats
    raw_out = raw[["time", *raw_names]] if raw_names else None
    return RunResult(sc, rig, ch, metrics, stats, error, raw_out, status)


MODELS = ("mbs", "xia2d")


def simulate_model(
    scenario: Scenario | str | None = None, *, model: str = "mbs", progress: bool = False
) -> RunResult:
    """``simulate`` with a choice of model: "mbs" (this multibody rig) or "xia2d" (Xia's 2-D
    structure-varying wedge model, eq. 1–4; vertical experiments only). Both give the same
    channels and metrics, so their results overlay."""
    if model == "mbs":
        return simulate(scenario, progress=progress)
    if model != "xia2d":
        raise ValueError(f"model {model!r} must be one of {', '.join(MODELS)}")
    from .xia2d import simulate_xia2d

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    wall0 = time.perf_counter()
    ch, info = simulate_xia2d(sc)
    wall = time.perf_counter() - wall0
    rig = Rig(builder=None)
    rig.direction = info["direction"]
    rig.excitation_start_s = info["excitation_start_s"]
    rig.end_time_s = info["end_time_s"]
    rig.frequency_hz = info["frequency_hz"]
    rig.amplitude_m = info["amplitude_m"]
    rig.delta_initial_m = info["delta_initial_m"]
    try:
        metrics = compute_metrics(rig, sc.data, ch)
    except (ValueError, KeyError) as e:
        metrics = {"metrics_error": str(e)}
    stats = dict(info.get("stats", {}))
    t_end = float(ch["time_s"].iloc[-1])
    metrics.update(
        model="xia2d",
        simulated_time=t_end,
        wall_time=wall,
        real_time_factor=t_end / wall if wall > 0 else float("inf"),
        solver=stats,
    )
    return RunResult(sc, rig, ch, metrics, stats, None)


def json_safe(value):
    """A copy of a metrics mapping that strict JSON can hold (NaN and ±inf become None)."""
    # strict JSON: NaN and infinities (a metric that is undefined for this run) become null
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def write_results(
    result: RunResult,
    out: str | Path,
    *,
    csv: bool = False,
    plots: bool = True,
    plotter: PlotProcess | None = None,
) -> Path:
    """Writes the results folder: timeseries.parquet (and .csv with ``csv``), metrics.json,
    scenario.toml (resolved, with the package version) and PNG pictures. With ``plotter``
    (started before the run) the pictures are drawn in that process while this one writes
    the files; if it fails they are drawn here."""
    from . import __version__

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = None
    if plots and plotter is not None:
        jobs = plot_jobs(result, out)
        plotter.draw(jobs)
    # float columns: dictionary encoding and column statistics cost 60 % of the writing
    # time and give nothing (the readers take whole columns)
    result.channels.to_parquet(
        out / "timeseries.parquet", index=False, use_dictionary=False, write_statistics=False
    )
    if csv:
        result.channels.to_csv(out / "timeseries.csv", index=False)
    if result.raw is not None:
        # the raw engine channels asked for with output.raw_channels (or keep_raw)
        result.raw.to_parquet(out / "raw.parquet", index=False)
    else:
        # not from an earlier run into the same folder
        (out / "raw.parquet").unlink(missing_ok=True)
    metrics = dict(result.metrics)
    metrics["status"] = result.status
    if result.error:
        metrics["error"] = result.error
    (out / "metrics.json").write_text(
        json.dumps(json_safe(metrics), indent=2, allow_nan=False) + "\n"
    )
    header = {"wedgerig_version": __version__, "source": result.scenario.source}
    (out / "scenario.toml").write_text(result.scenario.to_toml(header))
    if jobs is not None:
        if not plotter.wait():  # type: ignore[union-attr]
            draw_plot_jobs(jobs)  # drawn here instead: an error shows as it would
    elif plots:
        write_plots(result, out)
    return out


def write_plots(result: RunResult, out: str | Path) -> None:
    """loops.png (force–displacement and force–velocity; for warp the moment–yaw loop) and
    time_histories.png of a run, into folder ``out``."""
    draw_plot_jobs(plot_jobs(result, out))


#: columns of the time-history picture after displacement and force, by direction
_TIME_EXTRA = {
    "vertical": ["actuator_fz_n"],
    "lateral": ["actuator_fy_n", "wedge_fl_pocket_wall_normal_n", "wedge_fl_y_m"],
    "free": ["bolster_z_m"],
    "warp": ["warp_moment_nm", "bolster_yaw_rad", "wedge_fl_x_m"],
}


def plot_jobs(result: RunResult, out: str | Path) -> list[tuple[str, dict]]:
    """The pictures ``write_plots`` draws, as (name of a ``plots`` function, its keyword
    arguments), the frames reduced to the columns drawn as plain numpy arrays: small and
    picklable, so that another process (``PlotProcess``) can draw them without pandas."""
    out = Path(out)
    rig = result.rig
    if rig.direction == "wheelset":
        from .wheelset import plot_jobs as wheelset_plot_jobs

        return wheelset_plot_jobs(result, out)
    if rig.direction == "wagon":
        from .wagon import plot_jobs as wagon_plot_jobs

        return wagon_plot_jobs(result, out)
    ch = result.channels
    t = ch["time_s"].to_numpy()
    ex = result.scenario.data["excitation"]
    name = result.scenario.data.get("name", "run")

    def cols(names: list[str]) -> dict[str, np.ndarray]:
        return {c: ch[c].to_numpy() for c in names}

    if rig.direction == "free":
        mask = None
    else:
        mask = steady_mask(
            t, rig.excitation_start_s, rig.frequency_hz, ex["cycles"], ex["discard_cycles"]
        )
    jobs: list[tuple[str, dict]] = []
    if rig.direction == "warp":
        loops = {
            "df": cols(["time_s", "bolster_yaw_rad", "warp_moment_nm"]),
            "path_png": out / "loops.png",
            "title": f"{name}: warp moment against bolster yaw",
            "steady_mask": mask,
        }
        jobs.append(("plot_warp_loop", loops))
    else:
        delta = rig.delta_initial_m if rig.direction in ("vertical", "free") else 0.0
        loops = {
            "df": cols(["drive_disp_m", "drive_vel_m_s", "contact_force_n"]),
            "path_png": out / "loops.png",
            "title": f"{name}: wedge contact force on the bolster",
            "steady_mask": mask,
            "delta_initial_m": delta,
        }
        jobs.append(("plot_loops", loops))
    extra = [
        c
        for c in [
            *_TIME_EXTRA[rig.direction],
            "wedge_fl_column_normal_n",
            "wedge_fl_slope_normal_n",
            "wedge_fl_z_m",
        ]
        if c in ch
    ]
    histories = {
        "df": cols(["time_s", "drive_disp_m", "contact_force_n", *extra]),
        "path_png": out / "time_histories.png",
        "title": f"{name}: time histories",
        "columns": extra,
    }
    jobs.append(("plot_time_histories", histories))
    return jobs


def draw_plot_jobs(jobs: list[tuple[str, dict]]) -> None:
    """Draws the pictures of ``plot_jobs`` in this process."""
    from . import plots

    for func, kwargs in jobs:
        getattr(plots, func)(**kwargs)


class PlotProcess:
    """A child process, forked before a run, that draws the run's pictures.

    The child imports matplotlib and warms its font cache while this process integrates and
    writes the data, then draws what ``draw`` sends it (the ``plot_jobs``), the pictures
    each in a process of its own; so the whole command waits for the pictures about as long
    as the largest takes to draw rather than for matplotlib's import and every picture in
    turn. Only where ``os.fork`` exists, and only before this process starts threads
    (``start`` returns None otherwise and the caller draws in-process). The child ignores
    SIGINT (the run decides) and leaves every error to this process: when ``wait`` returns
    False the caller draws the pictures itself.
    """

    def __init__(self, pid: int, pipe: int):
        self.pid = pid
        self._pipe: int | None = pipe
        self._status: int | None = None

    @classmethod
    def start(cls) -> PlotProcess | None:
        """Forks the child; None where that is not possible or not safe."""
        if not hasattr(os, "fork") or threading.active_count() > 1:
            return None
        sys.stdout.flush()
        sys.stderr.flush()
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: never returns
            code = 1
            try:
                os.close(w)
                code = _plot_child(r)
            finally:
                os._exit(code)
        os.close(r)
        return cls(pid, w)

    def draw(self, jobs: list[tuple[str, dict]]) -> None:
        """Sends the pictures to draw (once)."""
        import pickle

        if self._pipe is None:
            return
        try:
            with os.fdopen(self._pipe, "wb") as f:
                self._pipe = None
                pickle.dump(jobs, f, protocol=pickle.HIGHEST_PROTOCOL)
        except OSError:  # the child is gone: wait() says so
            pass

    def wait(self) -> bool:
        """Waits for the child; True when it drew every picture."""
        if self._pipe is not None:
            os.close(self._pipe)  # nothing to draw: the child ends
            self._pipe = None
        if self._status is None:
            _, status = os.waitpid(self.pid, 0)
            self._status = status
        return os.waitstatus_to_exitcode(self._status) == 0

    def cancel(self) -> None:
        """Stops the child now (an interrupted run draws nothing)."""
        if self._status is None:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.wait()


def _plot_child(pipe: int) -> int:
    # PlotProcess's child: -> exit status (0: every picture drawn)
    import pickle

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        from . import plots

        plots.warm_up()
        with os.fdopen(pipe, "rb") as f:
            data = f.read()
        if not data:
            return 0
        jobs = pickle.loads(data)
        # the first picture in a process of its own, the others here
        pids = []
        for job in jobs[:-1]:
            pid = os.fork()
            if pid == 0:
                code = 1
                try:
                    draw_plot_jobs([job])
                    code = 0
                finally:
                    os._exit(code)
            pids.append(pid)
        draw_plot_jobs(jobs[-1:])
        ok = all(os.waitstatus_to_exitcode(os.waitpid(p, 0)[1]) == 0 for p in pids)
        return 0 if ok else 1
    except BaseException:
        return 1


def run(
    scenario: Scenario | str | None = None,
    out: str | Path | None = None,
    *,
    csv: bool = False,
    plots: bool = True,
    progress: bool = False,
) -> RunResult:
    """simulate() and, with ``out``, write_results()."""
    result = simulate(scenario, progress=progress)
    if out is not None:
        write_results(result, out, csv=csv, plots=plots)
    return result
