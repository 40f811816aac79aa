"""Wedge lock-up: the share of each cycle in which a wedge's column-face and sloped-face contacts
stick (pure numpy; the rig and the wagon both use it, docs/model.md, "Wedge lock-up").

A friction wedge damps only while it slides: on its column face against the side-frame column
and on its sloped face against the bolster pocket. A wedge whose two faces both stick through
a whole cycle of the motion carries the bolster on its stuck contacts, so the suspension acts
rigid over that cycle ("lock-up"). This module measures that from the contacts' modes:

- **face stick** at a sample (``face_stick``): the share of the face's closed contact points
  (A1..A4 on the column face, B1..B4 on the sloped face) that stick; NaN when all are open;
- **stick share of a cycle** (``stick_shares``): the time average of the face stick over the
  cycle (trapezoidal in time), an open face counting 0 (it carries nothing: it cannot lock);
- **locked cycle** (``locked``): both faces' stick shares ≥ ``threshold`` (default
  ``LOCK_THRESHOLD`` = 0.95, "nearly the whole cycle"); the lock-up share of a wedge is the
  share of its cycles that locked, and a wedge counts as locked (``lockup_metrics``) when
  every cycle locked;
- **stroke share** (``stick_shares(..., weight)`` with ``stroke_weight``): the face stick
  weighted by how fast the suspension moves (|dF/dt| of a spring across it), the share of
  the stroke during which the face stuck; the wagon's events lock by it, since a time share
  counts the stretches where nothing moves and every contact sticks;
- **slid distance** (``slid_distance_m``): how far a face slid over a window, the time
  integral of its slip speed while slipping (the wagon's ``{w}_{face}_slip_mm``).

The cycles are given by their edges (s): the rig's excitation cycles (``periodic_edges``), the
bounce of a free bolster (``crossing_edges``, upward crossings of its mean), or a single window
such as the passage of a twist or dip under a bogie (two edges).
"""

from __future__ import annotations

import numpy as np

#: a face "sticks for the whole cycle" above this stick share
LOCK_THRESHOLD = 0.95
#: the two faces whose stick makes a lock-up (suspension-template interface names)
FACES = ("column", "slope")
#: contact mode codes of the engine's ``.mode`` channels
MODE_OPEN, MODE_STICK, MODE_SLIP = 0, 1, 2


def face_stick(modes) -> np.ndarray:
    """Per sample the share of a face's closed points that stick, from their ``.mode``
    channels (array [points, samples] or a list of per-point arrays; 0 open, 1 stick, 2 slip);
    NaN where every point is open."""
    m = np.atleast_2d(np.asarray(modes, dtype=float))
    closed = np.count_nonzero(m > 0.5, axis=0)
    stick = np.count_nonzero(np.abs(m - MODE_STICK) < 0.5, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(closed > 0, stick / np.maximum(closed, 1), np.nan)


def periodic_edges(t_start: float, frequency_hz: float, first: int, last: int) -> np.ndarray:
    """Edges (s) of cycles ``first`` .. ``last − 1`` of a harmonic input starting at
    ``t_start``: t_start + k/f for k = first .. last."""
    if frequency_hz <= 0.0:
        raise ValueError(f"frequency_hz = {frequency_hz!r} must be > 0")
    return t_start + np.arange(first, last + 1) / frequency_hz


def crossing_edges(t, y) -> np.ndarray:
    """Edges (s) of the cycles of an oscillation ``y(t)`` (e.g. a bolster's bounce): its
    upward crossings of its mean, linearly interpolated between samples."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float) - np.mean(y)
    i = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def stick_shares(t, stick, edges, weight=None) -> np.ndarray:
    """The stick share of each cycle between consecutive ``edges``: the time average of the
    face stick (``face_stick``; NaN, an open face, counts 0) over [edges[k], edges[k+1]],
    trapezoidal on the samples with the ends interpolated. Returns one share per cycle.

    With ``weight`` (≥ 0, the samples' shape) the average is weighted by it instead,
    ∫ s·w dt / ∫ w dt over the cycle: with w the rate at which the suspension moves there
    (the wagon's ``stroke_weight``) the share of the *stroke* during which the face stuck,
    which a stretch of standing still does not dilute; a cycle without weight counts 0."""
    t = np.asarray(t, dtype=float)
    s = np.nan_to_num(np.asarray(stick, dtype=float), nan=0.0)
    edges = np.asarray(edges, dtype=float)
    if t.shape != s.shape:
        raise ValueError(f"t and stick must have the same shape, got {t.shape}, {s.shape}")
    if weight is not None:
        wt = np.nan_to_num(np.asarray(weight, dtype=float), nan=0.0)
        if wt.shape != t.shape or np.any(wt < 0.0):
            raise ValueError(f"weight must be ≥ 0 with the samples' shape {t.shape}")
        num = stick_shares(t, s * wt, edges)
        den = stick_shares(t, wt, edges)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 0.0)
    out = np.empty(max(0, edges.size - 1))
    for k in range(out.size):
        a, b = edges[k], edges[k + 1]
        if not (b > a) or a < t[0] - 1e-12 or b > t[-1] + 1e-12:
            raise ValueError(
                f"cycle {k} [{a:.6g}, {b:.6g}] s is empty or outside the samples "
                f"[{t[0]:.6g}, {t[-1]:.6g}] s"
            )
        inner = (t > a) & (t < b)
        tt = np.concatenate([[a], t[inner], [b]])
        ss = np.concatenate([[np.interp(a, t, s)], s[inner], [np.interp(b, t, s)]])
        out[k] = float(np.sum(0.5 * (ss[1:] + ss[:-1]) * np.diff(tt)) / (b - a))
    return out


def slid_distance_m(t, slip_m_s, a: float, b: float) -> float:
    """How far a contact (or a face's mean point) slid over [a, b] (m): the time integral of
    its slip speed (the engine's ``.slip`` channel, ≥ 0; 0 while stuck or open), trapezoidal
    on the samples with the ends interpolated."""
    t = np.asarray(t, dtype=float)
    v = np.nan_to_num(np.asarray(slip_m_s, dtype=float), nan=0.0)
    if t.shape != v.shape:
        raise ValueError(f"t and slip_m_s must have the same shape, got {t.shape}, {v.shape}")
    if not (b > a) or a < t[0] - 1e-12 or b > t[-1] + 1e-12:
        raise ValueError(f"[{a:.6g}, {b:.6g}] s is empty or outside [{t[0]:.6g}, {t[-1]:.6g}] s")
    inner = (t > a) & (t < b)
    tt = np.concatenate([[a], t[inner], [b]])
    vv = np.concatenate([[np.interp(a, t, v)], v[inner], [np.interp(b, t, v)]])
    return float(np.sum(0.5 * (vv[1:] + vv[:-1]) * np.diff(tt)))


def locked(column_shares, slope_shares, threshold: float = LOCK_THRESHOLD) -> np.ndarray:
    """Per cycle whether the wedge locked: both faces stuck for at least ``threshold`` of it."""
    if not 0.0 < threshold <= 1.0:
        raise ValueError(f"threshold = {threshold!r} must be in (0, 1]")
    c = np.asarray(column_shares, dtype=float)
    s = np.asarray(slope_shares, dtype=float)
    return (c >= threshold) & (s >= threshold)


def stroke_weight(t, spring_force_n) -> np.ndarray:
    """The rate at which a suspension moves, from the force of a spring across it (the spring
    nest between bolster and side frame): |dF/dt| (N/s), proportional to its deflection
    rate; the weight of ``stick_shares`` for the share of the stroke."""
    return np.abs(np.gradient(np.asarray(spring_force_n, dtype=float), np.asarray(t, dtype=float)))


def lockup_metrics(
    t,
    sticks: dict[str, dict[str, np.ndarray]],
    edges,
    *,
    prefix: str = "",
    threshold: float = LOCK_THRESHOLD,
    weights: dict[str, np.ndarray] | None = None,
) -> dict:
    """Lock-up metrics of a set of wedges over the cycles between ``edges``.

    ``sticks``: per wedge name (e.g. "wedge_fl", "bogie1_wedge_fl") the face stick time
    series (``face_stick``) of its "column" and "slope" faces. Per wedge ``w``:
    ``{prefix}{w}_column_stick_share`` and ``_slope_stick_share`` (mean over the cycles of the
    per-cycle share), ``_column_stick_share_min`` / ``_slope_stick_share_min`` (the least
    cycle), ``_lockup_share`` (share of the cycles locked); and over all wedges
    ``{prefix}wedges_locked`` (wedges locked in every cycle), ``{prefix}lockup_cycles`` (the
    number of cycles), ``{prefix}lockup_threshold``. With ``weights`` (per wedge a weight
    series, ``stroke_weight``) also ``_column_stroke_stick_share`` and
    ``_slope_stroke_stick_share`` (the weighted shares, ``stick_shares``), and a cycle locks
    by those: both faces stuck through ≥ ``threshold`` of the stroke."""
    edges = np.asarray(edges, dtype=float)
    n = max(0, edges.size - 1)
    m: dict = {f"{prefix}lockup_cycles": n, f"{prefix}lockup_threshold": threshold}
    if n == 0:
        m[f"{prefix}wedges_locked"] = 0
        return m
    count = 0
    for w, faces in sticks.items():
        shares = {f: stick_shares(t, faces[f], edges) for f in FACES}
        for f in FACES:
            m[f"{prefix}{w}_{f}_stick_share"] = float(np.mean(shares[f]))
            m[f"{prefix}{w}_{f}_stick_share_min"] = float(np.min(shares[f]))
        if weights is not None:
            shares = {f: stick_shares(t, faces[f], edges, weights[w]) for f in FACES}
            for f in FACES:
                m[f"{prefix}{w}_{f}_stroke_stick_share"] = float(np.mean(shares[f]))
        lk = locked(shares["column"], shares["slope"], threshold)
        m[f"{prefix}{w}_lockup_share"] = float(np.mean(lk))
        count += int(np.all(lk))
    m[f"{prefix}wedges_locked"] = count
    return m
