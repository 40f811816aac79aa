"""Pictures of rig runs (matplotlib, files only).

Figures are built with ``matplotlib.figure.Figure`` and rendered by the Agg canvas, without
pyplot: no window opens and the caller's pyplot backend and state are left alone.

Input frames (a DataFrame, or a mapping of column name to array) have the run's channel
columns, at least:

- ``time_s``: time, s;
- ``drive_disp_m``: drive displacement u, m, positive in compression (absolute, from the
  reference height, so it includes δ_initial);
- ``drive_vel_m_s``: du/dt, m/s;
- ``contact_force_n``: resultant wedge contact force on the bolster in the driven direction, N,
  positive resisting compression.

Loops are drawn as the paper draws them: force in kN against displacement in mm relative to
δ_initial (so a 5 mm stroke spans ±5 mm) and against velocity in m/s; the loop runs clockwise.
Every function writes one PNG of a fixed pixel size (``FIGSIZE`` × ``DPI``) and returns its path.

Drawing is kept cheap, because every run and every study pays for it: each line is drawn from
at most ``MAX_POINTS`` points (loops: ``MAX_LOOP_POINTS``) chosen by ``decimate`` (per bucket of
consecutive samples the first, the last and the extremes of x and y, so stick spikes and the
loop's corners stay visible at the picture's resolution), the margins are fixed in inches
instead of a layout engine measuring every label, and PNGs are written as RGB with light zlib
compression.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import pairwise
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

if TYPE_CHECKING:
    import pandas as pd

    #: what the functions draw from: a DataFrame, or a mapping of column name to 1-D array
    #: (so that a process without pandas can draw)
    Frame = pd.DataFrame | Mapping[str, np.ndarray]

#: figure size in inches of each picture kind, and the resolution
FIGSIZE = {"loops": (11.0, 4.5), "time": (10.0, 2.2), "overlay": (11.0, 4.5)}
DPI = 120
#: most points a line against time is drawn with (a picture is 1320 px wide at most)
MAX_POINTS = 4000
#: most points of a loop (force against displacement or velocity): a line that goes round
#: the loop once per cycle is long on the picture, so it is decimated only beyond this
MAX_LOOP_POINTS = 20000
#: fixed margins in inches: left, right, bottom, top; and the gap between panels
_MARGINS = (0.8, 0.2, 0.55, 0.45)
_GAP_IN = 0.8

#: colours: steady cycles, transient
STEADY = "tab:blue"
TRANSIENT = "0.75"

#: column-name suffix -> (scale to display unit, display unit)
_DISPLAY = {
    "_m": (1e3, "mm"),
    "_n": (1e-3, "kN"),
    "_nm": (1e-3, "kN·m"),
    "_m_s": (1.0, "m/s"),
    "_rad": (1e3, "mrad"),
    "_j": (1.0, "J"),
    "_w": (1.0, "W"),
}


#: axis names of the standard channels
_NAMES = {
    "drive_disp_m": "displacement",
    "drive_vel_m_s": "velocity",
    "contact_force_n": "contact force",
}


def _display(column: str) -> tuple[float, str, str]:
    # (scale, unit, name): the longest matching suffix decides the display unit
    for suffix in sorted(_DISPLAY, key=len, reverse=True):
        if column.endswith(suffix):
            scale, unit = _DISPLAY[suffix]
            return scale, unit, _NAMES.get(column, column.removesuffix(suffix))
    return 1.0, "", _NAMES.get(column, column)


def _require(df: Frame, columns: Sequence[str]) -> None:
    missing = [c for c in columns if c not in df]
    if missing:
        raise KeyError(f"frame lacks column(s) {missing}; it has {list(df)}")


def _col(df: Frame, name: str) -> np.ndarray:
    return np.asarray(df[name], dtype=float)


def _rows(df: Frame) -> int:
    # a DataFrame's rows, or the length of a mapping's columns
    if hasattr(df, "index"):
        return len(df.index)
    return len(next(iter(df.values()))) if len(df) else 0


def _figure(size: tuple[float, float]) -> Figure:
    # a pyplot-free figure on an Agg canvas; margins are set with the panels (_subplots)
    fig = Figure(figsize=size, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def _subplots(fig: Figure, rows: int, cols: int, **kw) -> np.ndarray:
    # panels inside fixed margins (in inches), gaps of _GAP_IN between columns and of
    # _GAP_IN / 3 between rows (rows share their x axis); always a 2-D array of axes
    width, height = fig.get_size_inches()
    left, right, bottom, top = _MARGINS
    panel_w = (width - left - right - (cols - 1) * _GAP_IN) / cols
    row_gap = _GAP_IN / 3
    panel_h = (height - bottom - top - (rows - 1) * row_gap) / rows
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        bottom=bottom / height,
        top=1 - top / height,
        wspace=_GAP_IN / panel_w,
        hspace=row_gap / panel_h,
    )
    return fig.subplots(rows, cols, squeeze=False, **kw)


def _save(fig: Figure, path_png: str | Path) -> Path:
    path = Path(path_png)
    path.parent.mkdir(parents=True, exist_ok=True)
    # the figure is opaque: RGB without the alpha channel, light zlib compression (a third
    # of savefig's encoding time, files about as large)
    from PIL import Image

    canvas = fig.canvas
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[..., :3]
    Image.fromarray(rgb).save(path, format="PNG", compress_level=1, dpi=(DPI, DPI))
    return path


def decimate(x: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS) -> np.ndarray:
    """Indices (sorted) of at most about ``max_points`` samples of the line (x, y) that draw
    like all of them at a picture's resolution: the samples are cut into buckets of
    consecutive samples and each bucket keeps its first and last sample and those where x
    and y are smallest and largest (min/max preserving, so a one-sample spike stays), plus
    the edges of NaN gaps so that the line still breaks there. All indices when the line
    has no more than ``max_points`` samples."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = len(x)
    if n <= max_points:
        return np.arange(n)
    per = max(1, max_points // 6)
    size = -(-n // per)  # samples per bucket
    pad = per * size - n
    keep = [np.arange(0, n, size), np.minimum(np.arange(size - 1, n + size - 1, size), n - 1)]
    starts = np.arange(per) * size
    for a in (x, y):
        lo = np.where(np.isnan(a), np.inf, a)
        hi = np.where(np.isnan(a), -np.inf, a)
        lo = np.concatenate([lo, np.full(pad, np.inf)]).reshape(per, size)
        hi = np.concatenate([hi, np.full(pad, -np.inf)]).reshape(per, size)
        keep += [starts + lo.argmin(axis=1), starts + hi.argmax(axis=1)]
    gaps = np.isnan(x) | np.isnan(y)
    edges = np.nonzero(np.diff(gaps))[0]
    keep += [edges, edges + 1]
    idx = np.unique(np.concatenate(keep))
    return idx[idx < n]


def warm_up() -> None:
    """Draws a small figure with text to nowhere: loads the fonts and fills matplotlib's
    caches, so that the next picture draws at full speed (``run.PlotProcess`` does this
    while the run is computing)."""
    fig = _figure((3.0, 2.0))
    ax = _subplots(fig, 1, 1)[0, 0]
    ax.plot([0.0, 1.0], [0.0, 1.0])
    ax.set_xlabel("warm-up, mm")
    fig.suptitle("warm-up")
    fig.canvas.draw()


def _segments(mask: np.ndarray) -> list[tuple[int, int, bool]]:
    # runs of equal mask value as (start, stop, value); stop exclusive
    if mask.size == 0:
        return []
    edges = np.nonzero(np.diff(mask.astype(np.int8)))[0] + 1
    bounds = np.concatenate(([0], edges, [mask.size]))
    return [(int(a), int(b), bool(mask[a])) for a, b in pairwise(bounds)]


def _plot_masked(ax: Axes, x: np.ndarray, y: np.ndarray, mask: np.ndarray) -> None:
    # transient runs in grey, steady runs in colour; runs overlap by one sample to stay joined
    for a, b, steady in _segments(mask):
        sl = slice(max(a - 1, 0), b)
        xs, ys = x[sl], y[sl]
        keep = decimate(xs, ys, MAX_LOOP_POINTS)
        ax.plot(
            xs[keep],
            ys[keep],
            color=STEADY if steady else TRANSIENT,
            lw=1.0 if steady else 0.7,
            zorder=3 if steady else 2,
        )


def _loop_axes(fig: Figure, delta_initial_m: float) -> tuple[Axes, Axes]:
    ax_u, ax_v = _subplots(fig, 1, 2)[0]
    if delta_initial_m:
        ax_u.set_xlabel(f"displacement − δ_initial ({delta_initial_m * 1e3:g} mm), mm")
    else:
        ax_u.set_xlabel("displacement, mm")
    ax_v.set_xlabel("velocity, m/s")
    for ax in (ax_u, ax_v):
        ax.set_ylabel("contact force, kN")
        ax.grid(True, lw=0.4, alpha=0.6)
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.axvline(0.0, color="0.5", lw=0.5)
    return ax_u, ax_v


def plot_loops(
    df: Frame,
    path_png: str | Path,
    title: str,
    steady_mask: np.ndarray | None = None,
    delta_initial_m: float = 0.0,
) -> Path:
    """Force-displacement and force-velocity loops (paper Figs. 6, 8, 9).

    Left: contact force (kN) against drive displacement minus δ_initial (mm, positive in
    compression); right: contact force against drive velocity (m/s). Samples where
    ``steady_mask`` is True are drawn in colour, the rest (transient) in grey; None = all
    steady.

    Args:
        df: frame with time_s, drive_disp_m, drive_vel_m_s, contact_force_n.
        path_png: output file.
        title: figure title.
        steady_mask: boolean array, one per row.
        delta_initial_m: δ_initial, m, subtracted from the displacement.
    """
    _require(df, ["drive_disp_m", "drive_vel_m_s", "contact_force_n"])
    u_mm = (_col(df, "drive_disp_m") - delta_initial_m) * 1e3
    v = _col(df, "drive_vel_m_s")
    f_kn = _col(df, "contact_force_n") * 1e-3
    mask = _mask(steady_mask, _rows(df))
    fig = _figure(FIGSIZE["loops"])
    ax_u, ax_v = _loop_axes(fig, delta_initial_m)
    _plot_masked(ax_u, u_mm, f_kn, mask)
    _plot_masked(ax_v, v, f_kn, mask)
    if not mask.all():
        # legend for the two colours
        ax_u.plot([], [], color=STEADY, label="steady cycles")
        ax_u.plot([], [], color=TRANSIENT, label="transient")
        ax_u.legend(loc="best", fontsize="small")
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_warp_loop(
    df: Frame, path_png: str | Path, title: str, steady_mask: np.ndarray | None = None
) -> Path:
    """Warp loop (paper Fig. 14b): warp moment (kN·m) against bolster yaw (mrad), and the
    yaw against time. Columns: time_s, bolster_yaw_rad, warp_moment_nm."""
    _require(df, ["time_s", "bolster_yaw_rad", "warp_moment_nm"])
    psi = _col(df, "bolster_yaw_rad") * 1e3
    mom = _col(df, "warp_moment_nm") * 1e-3
    t = _col(df, "time_s")
    mask = _mask(steady_mask, _rows(df))
    fig = _figure(FIGSIZE["loops"])
    ax_l, ax_t = _subplots(fig, 1, 2)[0]
    _plot_masked(ax_l, psi, mom, mask)
    ax_l.set_xlabel("bolster yaw, mrad")
    ax_l.set_ylabel("warp moment, kN·m")
    for x in (-50.0, 50.0):
        ax_l.axvline(x, color="0.6", linewidth=0.8, linestyle=":")
    keep = decimate(t, psi)
    ax_t.plot(t[keep], psi[keep], color=STEADY, linewidth=1.0)
    ax_t.set_xlabel("time, s")
    ax_t.set_ylabel("bolster yaw, mrad")
    for ax in (ax_l, ax_t):
        ax.grid(True, alpha=0.4)
    fig.suptitle(title)
    return _save(fig, path_png)


def _mask(steady_mask: np.ndarray | None, n: int) -> np.ndarray:
    if steady_mask is None:
        return np.ones(n, dtype=bool)
    mask = np.asarray(steady_mask, dtype=bool)
    if mask.shape != (n,):
        raise ValueError(f"steady_mask has shape {mask.shape}, the frame has {n} rows")
    return mask


def plot_time_histories(
    df: Frame,
    path_png: str | Path,
    title: str,
    columns: Sequence[str | Sequence[str]] | None = None,
) -> Path:
    """Stacked time histories: drive displacement, contact force, then any extra columns.

    Each item of ``columns`` is one more panel: a column name, or a list of names drawn in the
    same panel (e.g. the four wedges' normal forces). Columns ending in _m are shown in mm,
    _n in kN, _nm in kN·m, _rad in mrad; others as they are. The picture grows by one panel
    height (FIGSIZE["time"][1]) per panel.

    Args:
        df: frame with time_s, drive_disp_m, contact_force_n (+ the extra columns).
        path_png: output file.
        title: figure title.
        columns: extra panels.
    """
    panels: list[list[str]] = [["drive_disp_m"], ["contact_force_n"]]
    for item in columns or []:
        panels.append([item] if isinstance(item, str) else list(item))
    _require(df, ["time_s"] + [c for p in panels for c in p])
    return _stacked_panels(df, _col(df, "time_s"), panels, "time, s", title, path_png)


def _stacked_panels(
    df: Frame, x: np.ndarray, panels: list[list[str]], xlabel: str, title: str, path_png
) -> Path:
    # one panel per list of columns against x, in display units, sharing the x axis
    width, height = FIGSIZE["time"]
    fig = _figure((width, height * len(panels)))
    axes = _subplots(fig, len(panels), 1, sharex=True)[:, 0]
    for ax, panel in zip(axes, panels, strict=True):
        scale, unit, name = _display(panel[0])
        for col in panel:
            y = _col(df, col)
            keep = decimate(x, y)
            ax.plot(x[keep], y[keep] * scale, lw=0.8, label=_display(col)[2])
        label = name if len(panel) == 1 else ""
        ax.set_ylabel(", ".join(v for v in (label, unit) if v), fontsize="small")
        if len(panel) > 1:
            ax.legend(loc="upper right", fontsize="x-small", ncol=min(len(panel), 4))
        ax.grid(True, lw=0.4, alpha=0.6)
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_overlay(
    dfs: Mapping[str, Frame],
    path_png: str | Path,
    title: str,
    steady_masks: Mapping[str, np.ndarray] | None = None,
    delta_initial_m: float | Mapping[str, float] = 0.0,
) -> Path:
    """Loops of several runs on the same axes, one colour per label (paper Figs. 10-13).

    Left: force (kN) against displacement − δ_initial (mm); right: force against velocity
    (m/s). Only the steady samples of each run are drawn when ``steady_masks`` gives its mask.

    Args:
        dfs: label (e.g. "A", "B", "C" or "α = 30°") -> frame as for ``plot_loops``.
        path_png: output file.
        title: figure title.
        steady_masks: label -> boolean mask of that frame's rows (missing label = all rows).
        delta_initial_m: δ_initial, m, one for all runs or one per label.
    """
    if not dfs:
        raise ValueError("no runs to overlay")
    fig = _figure(FIGSIZE["overlay"])
    d_all = delta_initial_m if isinstance(delta_initial_m, (int, float)) else 0.0
    ax_u, ax_v = _loop_axes(fig, d_all)
    colours = mpl.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (label, df) in enumerate(dfs.items()):
        _require(df, ["drive_disp_m", "drive_vel_m_s", "contact_force_n"])
        d = delta_initial_m.get(label, 0.0) if isinstance(delta_initial_m, Mapping) else d_all
        mask = _mask((steady_masks or {}).get(label), _rows(df))
        u_mm = (_col(df, "drive_disp_m") - d) * 1e3
        v = _col(df, "drive_vel_m_s")
        f_kn = _col(df, "contact_force_n") * 1e-3
        colour = colours[i % len(colours)]
        # nan breaks the line between separate steady runs
        for ax, x in ((ax_u, u_mm), (ax_v, v)):
            keep = decimate(
                np.where(mask, x, np.nan), np.where(mask, f_kn, np.nan), MAX_LOOP_POINTS
            )
            ax.plot(
                np.where(mask, x, np.nan)[keep],
                np.where(mask, f_kn, np.nan)[keep],
                color=colour,
                lw=1.0,
                label=str(label) if ax is ax_u else None,
            )
    ax_u.legend(loc="best", fontsize="small")
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_wheelset(df: Frame, path_png: str | Path, title: str, speed_m_s: float) -> Path:
    """A wheelset run against the distance travelled (V·t, m; time when V = 0): lateral shift
    (mm), yaw (mrad), wheel loads Q (kN) and L/V of both wheels."""
    panels = [
        ["wheelset_y_m"],
        ["wheelset_yaw_rad"],
        ["left_q_n", "right_q_n"],
        ["left_l_v", "right_l_v"],
    ]
    _require(df, ["time_s"] + [c for p in panels for c in p])
    t = _col(df, "time_s")
    x = t * speed_m_s if speed_m_s > 0 else t
    xlabel = "distance travelled, m" if speed_m_s > 0 else "time, s"
    return _stacked_panels(df, x, panels, xlabel, title, path_png)


def plot_wagon(df: Frame, path_png: str | Path, title: str) -> Path:
    """A wagon run against time: the eight wheel loads Q and their sum (kN), the bolsters'
    deflections and the carbody's sink (mm), the bogies' warp angles (mrad)."""
    wheels = [c for c in df if c.endswith("_q_n")]
    bogies = sorted({c.split("_")[0] for c in df if c.startswith("bogie")})
    panels = [
        wheels,
        ["wheel_load_sum_n"],
        [f"{b}_bolster_deflection_m" for b in bogies] + ["carbody_sink_m"],
        [f"{b}_warp_rad" for b in bogies],
    ]
    _require(df, ["time_s"] + [c for p in panels for c in p])
    return _stacked_panels(df, _col(df, "time_s"), panels, "time, s", title, path_png)


def plot_amplitude_vs_speed(
    speeds_kmh: Sequence[float],
    amplitudes_m: Sequence[float],
    statuses: Sequence[str],
    path_png: str | Path,
    title: str,
    critical_speed_kmh: float | None = None,
    line_label: str = "linear critical speed",
    ylabel: str = "largest |y|, mm",
) -> Path:
    """Limit-cycle amplitude (mm) of a wheelset against speed (km/h); runs that did not end
    "ok" (derailed: the wheelset left its contact table) as crosses; the linear critical speed
    (or what ``line_label`` says) as a vertical line."""
    fig = _figure(FIGSIZE["time"])
    ax = _subplots(fig, 1, 1)[0, 0]
    v = np.asarray(speeds_kmh, float)
    a = np.asarray(amplitudes_m, float) * 1e3
    ok = np.array([s == "ok" for s in statuses])
    ax.plot(v[ok], a[ok], "o-", lw=0.8, label="limit cycle / decay (last second)")
    if (~ok).any():
        ax.plot(v[~ok], a[~ok], "x", ms=8, label="left the contact table (derailed)")
    if critical_speed_kmh is not None:
        ax.axvline(critical_speed_kmh, ls="--", lw=0.8, color="k", label=line_label)
    ax.set_xlabel("speed, km/h")
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize="x-small")
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_hunting_groups(
    groups: dict[str, tuple[list[float], list[float], list[bool], float | None]],
    path_png: str | Path,
    title: str,
) -> Path:
    """The sway (mm, the last window's) against speed (km/h) of several parameter sets, one
    line each: ``groups`` maps a set's label to (speeds, sways in m, failed flags, the middle
    of its critical-speed bracket or None); failed runs as crosses, each set's bracket middle
    as a short tick on the speed axis and in the legend."""
    fig = _figure(FIGSIZE["time"])
    ax = _subplots(fig, 1, 1)[0, 0]
    for label, (speeds, sways, failed, middle) in groups.items():
        v = np.asarray(speeds, float)
        a = np.asarray(sways, float) * 1e3
        bad = np.asarray(failed, bool)
        tail = f" (critical ≈ {middle:.1f} km/h)" if middle is not None else " (not bracketed)"
        (line,) = ax.plot(v[~bad], a[~bad], "o-", lw=0.8, ms=3, label=label + tail)
        if bad.any():
            ax.plot(v[bad], a[bad], "x", ms=7, color=line.get_color())
        if middle is not None:
            ax.plot([middle], [0.0], "|", ms=14, mew=2, color=line.get_color())
    ax.set_xlabel("speed, km/h")
    ax.set_ylabel("sway (last window), mm")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize="x-small")
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_ride_vs_speed(groups: dict[str, list[dict]], path_png: str | Path, title: str) -> Path:
    """Ride and safety of a wagon against speed, one line per group (e.g. an FRA class): each
    group's rows are dicts with ``speed_kmh``, ``derailed`` and the metrics
    ``sperling_wz_vertical_max``, ``sperling_wz_lateral_max``, ``wheel_lift_share_max``,
    ``lv_2m_max`` and ``nadal_limit`` (docs/model.md, "Lock-up, ride and safety on the
    wagon"). Four panels: Sperling's Wz vertical and lateral, the largest share of the run a
    wheel is off its rail (ΔQ/Q itself reaches 1 at the first lift), the largest 2 m Y/Q with
    Nadal's limit; a run that derailed is marked x at its speed (its metrics are
    those up to the derailment)."""
    panels = (
        ("sperling_wz_vertical_max", "Sperling Wz, vertical"),
        ("sperling_wz_lateral_max", "Sperling Wz, lateral"),
        ("wheel_lift_share_max", "share lifted (Q < 0.1·Q0)"),
        ("lv_2m_max", "largest Y/Q over 2 m"),
    )
    fig, axes = _metric_grid(groups, panels, "speed_kmh", "speed, km/h", mark_key="derailed")
    nadal = next(
        (r["nadal_limit"] for rows in groups.values() for r in rows if "nadal_limit" in r), None
    )
    if nadal is not None:
        axes[1, 1].axhline(nadal, ls="--", lw=0.8, color="k", label="Nadal's limit")
    axes[0, 0].plot([], [], "x", color="k", label="derailed (left its table)")
    axes[0, 0].legend(fontsize="x-small")
    axes[1, 1].legend(fontsize="x-small")
    fig.suptitle(title)
    return _save(fig, path_png)


def _metric_grid(groups, panels, x_key: str, xlabel: str, mark_key: str | None = None):
    # a 2 × 2 grid of metrics against x_key, one line per group (rows sorted by x); rows
    # whose mark_key is true are also marked x. Returns the figure and its axes
    fig = _figure(FIGSIZE["loops"])
    axes = _subplots(fig, 2, 2)
    for label, rows in groups.items():
        rows = sorted(rows, key=lambda r: r[x_key])
        x = np.array([r[x_key] for r in rows], float)
        bad = np.array([bool(r.get(mark_key)) for r in rows]) if mark_key else None
        for ax, (key, _) in zip(axes.flat, panels, strict=True):
            y = np.array([r.get(key, np.nan) for r in rows], float)
            (line,) = ax.plot(x, y, "o-", lw=0.8, ms=3, label=label)
            if bad is not None and bad.any():
                ax.plot(x[bad], y[bad], "x", ms=8, color=line.get_color())
    for ax, (_, name) in zip(axes.flat, panels, strict=True):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(name)
        ax.grid(True, lw=0.4, alpha=0.6)
    return fig, axes


def plot_lockup_vs_amplitude(
    groups: dict[str, list[dict]], path_png: str | Path, title: str, xlabel: str
) -> Path:
    """The wedges' lock-up on the wagon against a track event's amplitude (a twist or dip),
    one line per group (e.g. a friction set): each group's rows are dicts with
    ``amplitude_mm`` and the metrics ``wheel_unloading_max``, ``wedges_locked``,
    ``wedge_column_slip_mm_max`` and ``wedge_slope_slip_mm_max`` (docs/model.md, "Lock-up,
    ride and safety on the wagon"). Four panels: ΔQ/Q, the wedges counted locked (both faces
    stuck through ≥ 95 % of their side's suspension stroke over their bogie's window), and
    the most any wedge's column and sloped face slid."""
    panels = (
        ("wheel_unloading_max", "wheel unloading ΔQ/Q (max)"),
        ("wedges_locked", "wedges locked (of 8)"),
        ("wedge_column_slip_mm_max", "column face slid, mm (most of any wedge)"),
        ("wedge_slope_slip_mm_max", "sloped face slid, mm (most of any wedge)"),
    )
    fig, axes = _metric_grid(groups, panels, "amplitude_mm", xlabel)
    axes[0, 0].legend(fontsize="x-small")
    fig.suptitle(title)
    return _save(fig, path_png)


def plot_critical_vs_warp(df, path_png: str | Path) -> Path:
    """The wagon's critical speed against the rig's warp restraint, one point per parameter set
    (``critical.warp_study``): the constant-speed bracket as a bar from the highest settling
    to the lowest hunting speed, the linearised critical speed with sliding wedges as a
    marker, each labelled."""
    fig = _figure(FIGSIZE["loops"])
    ax = _subplots(fig, 1, 1)[0, 0]
    k = np.asarray(df["warp_stiffness_nm_per_rad"], float) * 1e-3
    lo = np.asarray(df["settles_kmh"], float)
    hi = np.asarray(df["hunts_kmh"], float)
    mid = 0.5 * (lo + hi)
    ax.errorbar(
        k,
        mid,
        yerr=0.5 * (hi - lo),
        fmt="o",
        ms=4,
        capsize=3,
        lw=0.8,
        label="constant-speed bracket (settles … hunts), 6 mm kick",
    )
    below = ~np.isfinite(lo) & np.isfinite(hi)
    if below.any():
        ax.plot(k[below], hi[below], "v", ms=6, label="hunts at the lowest speed run (≤)")
        mid = np.where(below, hi, mid)
    if "linear_sliding_kmh" in df:
        ax.plot(k, df["linear_sliding_kmh"], "x", ms=6, label="linearised, wedges sliding")
    for i, (x, y, text) in enumerate(zip(k, mid, df["label"], strict=True)):
        if np.isfinite(x) and np.isfinite(y):
            # alternate above and below: neighbouring parameter sets often share a warp
            ax.annotate(
                str(text),
                (x, y),
                fontsize="x-small",
                xytext=(4, 6 if i % 2 == 0 else -12),
                textcoords="offset points",
            )
    ax.set_xlabel("rig warp stiffness within ±50 mrad, kN·m/rad")
    ax.set_ylabel("critical speed, km/h")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize="x-small")
    fig.suptitle("Empty wagon's critical speed against the rig's warp restraint")
    return _save(fig, path_png)
