"""``wedgerig reproduce``: every experiment and study of the paper, and one self-contained HTML
report that holds this model against the paper's numbers and statements.

The report embeds its pictures (PNG as base64), so the single file can be mailed or archived.
Each table row gives the paper's value, this model's, Xia's where it applies and the
difference; where this model disagrees with the paper the row says so. Nothing is tuned to
agree.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

#: scenario runs of the report: (shipped scenario, model)
EXPERIMENTS = [
    ("vertical-unloaded", "mbs"),
    ("vertical-unloaded-fig8", "mbs"),
    ("vertical-loaded", "mbs"),
    ("lateral-unloaded", "mbs"),
    ("lateral-loaded", "mbs"),
    ("free-unloaded", "mbs"),
    ("free-loaded", "mbs"),
    ("warp-unloaded", "mbs"),
    ("warp-loaded", "mbs"),
    ("vertical-constant-damping", "mbs"),
    ("lateral-constant-damping", "mbs"),
    ("vertical-unloaded", "xia2d"),
    ("vertical-loaded", "xia2d"),
]

#: shipped studies of the report
STUDIES = ["wedge-angle", "toe", "mu-side-frame", "mu-bolster", "contact-identification"]

#: the vehicle part (``reproduce(wagon=True)``, ``wedgerig reproduce --wagon``): the wheelset's
#: flange climb and the wagon's experiments, beside the literature (issues 7 and 8)
WAGON_EXPERIMENTS = [
    "wheelset-flange-climb",
    "wagon-empty-static",
    "wagon-loaded-static",
    "wagon-curving",
    "wagon-empty-twist",
    "wagon-empty-twist-high-friction",
    "wagon-empty-twist-small",
    "wagon-empty-twist-small-locked",
    "wagon-empty-critical-speed",
]

#: quick mode of the vehicle part: every run cut to this much simulated time (s)
WAGON_QUICK_DURATION_S = 0.5

#: overrides that shorten everything for a quick check of the pipeline (tests)
QUICK = {
    "forced": {"excitation.cycles": 2, "excitation.discard_cycles": 1},
    "free": {"free.duration_s": 0.6},
    "warp": {"excitation.frequency_hz": 2.0, "excitation.cycles": 2},
}


def _quick_overrides(direction: str) -> dict:
    if direction == "free":
        return QUICK["free"]
    if direction == "warp":
        return QUICK["warp"]
    return QUICK["forced"]


def _vehicle_quick_overrides(data: dict) -> dict:
    # a wheelset or wagon run cut short (a speed ramp too, so that it still ends inside)
    d = WAGON_QUICK_DURATION_S
    tr = data["track"]
    out = {"track.duration_s": d}
    if tr["acceleration_m_per_s2"] != 0.0:
        out["track.ramp_start_s"] = min(tr["ramp_start_s"], 0.5 * d)
        out["track.ramp_duration_s"] = min(tr["ramp_duration_s"], 0.5 * d)
    return out


def _run_experiment(args: tuple[str, str, bool, str]) -> dict:
    # one scenario run in a worker process: results folder + metrics
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from .run import simulate, write_results
    from .scenario import load_scenario

    name, model, quick, out = args
    folder = Path(out) / f"{name}{'' if model == 'mbs' else '-' + model}"
    try:
        sc = load_scenario(name)
        if quick and sc.data["assembly"] != "rig":
            sc = sc.replace(_vehicle_quick_overrides(sc.data))
        elif quick:
            sc = sc.replace(_quick_overrides(sc.data["excitation"]["direction"]))
        if model == "xia2d":
            from .run import simulate_model

            result = simulate_model(sc, model="xia2d")
        else:
            result = simulate(sc)
        write_results(result, folder)
    except Exception as e:  # a failed run is reported, the others go on
        return {
            "name": name,
            "model": model,
            "folder": str(folder),
            "metrics": {},
            "error": f"{type(e).__name__}: {e}",
        }
    return {
        "name": name,
        "model": model,
        "folder": str(folder),
        "metrics": result.metrics,
        "error": result.error,
    }


@dataclass
class Reproduction:
    """What ``reproduce`` computed: runs by (scenario, model), study tables by name."""

    out: Path
    runs: dict[tuple[str, str], dict] = field(default_factory=dict)
    studies: dict[str, pd.DataFrame] = field(default_factory=dict)
    study_dirs: dict[str, Path] = field(default_factory=dict)
    wall_time: float = 0.0
    quick: bool = False
    wagon: bool = False

    def m(self, name: str, model: str = "mbs") -> dict:
        return self.runs.get((name, model), {}).get("metrics", {})


def reproduce(
    out: str | Path = "results/reproduce",
    *,
    workers: int | None = None,
    quick: bool = False,
    progress: bool = False,
    log: Callable[[str], None] | None = None,
    wagon: bool = False,
) -> Path:
    """Runs every experiment and study and writes ``out/report.html``; returns its path.

    ``quick`` shortens every run (2 cycles, short free decays, a faster warp) to check the
    pipeline in seconds; its numbers are not the paper comparison. ``wagon`` adds the vehicle
    part (``WAGON_EXPERIMENTS``: the flange climb, the wagon standing, curving, on a twist,
    its critical speed; about 50 s more on two cores), beside the literature."""
    from .study import _drop_pool, _pool, load_study, run_study

    say = log or (lambda s: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rep = Reproduction(out=out, quick=quick, wagon=wagon)
    t0 = time.perf_counter()
    workers = workers or os.cpu_count() or 1
    experiments = EXPERIMENTS + ([(n, "mbs") for n in WAGON_EXPERIMENTS] if wagon else [])
    say(f"experiments: {len(experiments)} runs on {workers} workers")
    jobs = [(n, mdl, quick, str(out / "runs")) for n, mdl in experiments]
    # the studies' pool (workers that leave Ctrl-C to this process), kept for the studies
    pool = _pool(workers)
    try:
        for r in pool.map(_run_experiment, jobs):
            rep.runs[(r["name"], r["model"])] = r
    except BaseException:
        # Ctrl-C, SIGTERM or a lost worker: stop the workers now; finished runs stay written
        _drop_pool(workers, terminate=True)
        raise
    for name in STUDIES:
        say(f"study {name}")
        st_out = out / "studies" / name
        study = load_study(name, overrides=dict(QUICK["forced"]) if quick else None)
        table = run_study(study, st_out, workers=workers, progress=progress)
        rep.studies[name] = table
        rep.study_dirs[name] = st_out
    rep.wall_time = time.perf_counter() - t0
    path = out / "report.html"
    path.write_text(render(rep))
    from .run import json_safe

    summary = {
        "wall_time": rep.wall_time,
        "quick": quick,
        "wagon": wagon,
        "runs": {f"{k[0]}:{k[1]}": v["metrics"] for k, v in rep.runs.items()},
    }
    (out / "summary.json").write_text(json.dumps(json_safe(summary), indent=1, allow_nan=False))
    return path


# ---------------------------------------------------------------------------
# the report
# ---------------------------------------------------------------------------


def _img(path: Path, alt: str) -> str:
    if not path.exists():
        return f'<p class="missing">picture not produced: {html.escape(str(path.name))}</p>'
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


def _fmt(v: float | None, scale: float = 1.0, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v * scale:.{digits}g}"


def _diff(model: float | None, paper: float | None) -> str:
    if model is None or paper is None or not math.isfinite(model) or paper == 0:
        return "—"
    return f"{100 * (model - paper) / abs(paper):+.0f} %"


def _table(head: list[str], rows: list[list[str]]) -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _verdict(ok: bool | None, yes: str = "agrees", no: str = "disagrees") -> str:
    if ok is None:
        return "—"
    cls = "ok" if ok else "bad"
    return f'<span class="{cls}">{yes if ok else no}</span>'


def _study_effect(table: pd.DataFrame, base: str, key: str, metric: str) -> list[float]:
    t = table[(table["base"] == base) & (table["status"] == "ok")]
    if metric not in t or key not in t:
        return []
    t = t.sort_values(key)
    return [float(v) for v in t[metric]]


def _monotone(values: list[float]) -> int:
    # +1 increasing, −1 decreasing, 0 neither
    d = np.diff(values)
    if len(d) and np.all(d > 0):
        return 1
    if len(d) and np.all(d < 0):
        return -1
    return 0


def _direction_rows(rep: Reproduction) -> list[list[str]]:
    rows = []

    def row(study, statement, base, key, metric, expect, what):
        tab = rep.studies.get(study)
        if tab is None:
            return
        vals = _study_effect(tab, base, key, metric)
        if len(vals) < 2:
            got = None
        elif expect == 0:
            # "not affected": within 3 % of the mean across the study
            spread = (max(vals) - min(vals)) / abs(np.mean(vals))
            got = 0 if spread < 0.03 else _monotone(vals) or 2
        else:
            got = _monotone(vals)
        shown = ", ".join(_fmt(v, 1, 4) for v in vals) if vals else "—"
        rows.append(
            [
                html.escape(study),
                html.escape(statement),
                html.escape(f"{what} ({metric}) as {key} increases: {shown}"),
                _verdict(None if got is None else got == expect),
            ]
        )

    row(
        "wedge-angle",
        "§3.2: a higher wedge angle gives higher damping (vertical)",
        "vertical-unloaded",
        "wedge.angle_deg",
        "energy_per_cycle",
        1,
        "energy per cycle, J",
    )
    row(
        "wedge-angle",
        "§3.2: a higher wedge angle gives higher lateral friction forces",
        "lateral-unloaded",
        "wedge.angle_deg",
        "band_force",
        1,
        "force in the clearance band, N",
    )
    row(
        "toe",
        "§3.3: toe-in (−1°) raises the vertical contact forces, toe-out (+1°) lowers them slightly",
        "vertical-unloaded",
        "wedge.toe_deg",
        "k_loading",
        -1,
        "loading stiffness, N/m",
    )
    row(
        "mu-side-frame",
        "§3.4: higher side-frame friction gives higher loading forces, lower unloading forces "
        "(more damping)",
        "vertical-unloaded",
        "contact.wedge_side_frame.mu_sliding",
        "energy_per_cycle",
        1,
        "energy per cycle, J",
    )
    row(
        "mu-side-frame",
        "§3.4: the ±10 mm lateral band is not affected by the side-frame friction",
        "lateral-unloaded",
        "contact.wedge_side_frame.mu_sliding",
        "band_width",
        0,
        "band width, m",
    )
    row(
        "mu-bolster",
        "§3.4: higher wedge-bolster friction reduces the slope of the loading cycle",
        "vertical-unloaded",
        "contact.wedge_bolster.mu_sliding",
        "k_loading",
        -1,
        "loading stiffness, N/m",
    )
    row(
        "mu-bolster",
        "§3.4: higher wedge-bolster friction raises the lateral contact forces in the band",
        "lateral-unloaded",
        "contact.wedge_bolster.mu_sliding",
        "band_force",
        1,
        "force in the clearance band, N",
    )
    return rows


def contact_convergence(table: pd.DataFrame, tolerance: float = 0.02) -> pd.DataFrame:
    """Per damping ratio: the smallest K_c from which k_loading, k_unloading and the energy per
    cycle all stay within ``tolerance`` of the stiffest run's (the convergence criterion of
    the contact identification), with the cost (steps, wall time) of every K_c."""
    key = "contact.wedge_side_frame.stiffness_mn_per_m"
    t = table[table["status"] == "ok"].copy()
    t["zeta"] = [
        round(float(lbl.split("ζ")[-1]), 3) if "ζ" in str(lbl) else float("nan")
        for lbl in t["label"]
    ]
    rows = []
    for zeta, g in t.groupby("zeta"):
        g = g.sort_values(key)
        ref = g.iloc[-1]
        picked = None
        for i in range(len(g)):
            tail = g.iloc[i:]
            ok = all(
                (abs(tail[m] - ref[m]) <= tolerance * abs(ref[m])).all()
                for m in ("k_loading", "k_unloading", "energy_per_cycle")
            )
            if ok:
                picked = float(g.iloc[i][key])
                break
        for _, r in g.iterrows():
            rows.append(
                {
                    "zeta": zeta,
                    "K_c_MN_per_m": float(r[key]),
                    "k_loading": float(r["k_loading"]),
                    "k_unloading": float(r["k_unloading"]),
                    "energy_per_cycle": float(r["energy_per_cycle"]),
                    "steps": int(r["solver_steps"]),
                    "wall_time": float(r["wall_time"]),
                    "converged_from_MN_per_m": picked,
                }
            )
    return pd.DataFrame(rows)


CSS = """
body { font-family: system-ui, sans-serif; max-width: 1150px; margin: 2em auto; color: #222;
       line-height: 1.45; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
.ok { color: #1a7f37; font-weight: 600; } .bad { color: #b42318; font-weight: 600; }
.note { background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.5em 1em; }
.missing { color: #b42318; }
"""

CHECK_JS = """
<script>
// self-check for headless browsers: every image decoded, no script or resource errors
window.__errors = [];
window.addEventListener('error', function (e) {
  window.__errors.push(String(e.message || (e.target && e.target.src) || 'error'));
}, true);
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var s = document.getElementById('selfcheck');
  s.setAttribute('data-images', imgs.length);
  s.setAttribute('data-images-loaded', ok);
  s.setAttribute('data-errors', window.__errors.length);
  s.textContent = 'pictures loaded: ' + ok + ' of ' + imgs.length;
});
</script>
"""


def _overlay_fidelities(rep: Reproduction, name: str) -> Path | None:
    """The steady loops of the multibody model and of Xia's 2-D model of one scenario on the
    same axes (both write the same channels)."""
    from .metrics import steady_mask
    from .plots import plot_overlay
    from .scenario import load_scenario

    runs = {m: rep.runs.get((name, m), {}) for m in ("mbs", "xia2d")}
    if not all(r.get("folder") and not r.get("error") for r in runs.values()):
        return None
    ex = load_scenario(name).data["excitation"]
    dfs, masks = {}, {}
    for label, model in (("this model (MBS)", "mbs"), ("Xia 2-D model", "xia2d")):
        path = Path(runs[model]["folder"]) / "timeseries.parquet"
        if not path.exists():
            return None
        df = pd.read_parquet(path)
        t = df["time_s"].to_numpy()
        t0 = ex["settle_time_s"] + ex["dwell_time_s"]
        f = ex["frequency_hz"]
        cycles = int(round((t[-1] - t0) * f))
        masks[label] = steady_mask(t, t0, f, cycles, min(ex["discard_cycles"], cycles - 1))
        dfs[label] = df
    out = rep.out / "runs" / f"{name}-fidelities.png"
    return plot_overlay(dfs, out, f"{name}: MBS and Xia 2-D", masks, ex["delta_initial_mm"] * 1e-3)


def render(rep: Reproduction) -> str:
    """The report as one HTML string (pictures embedded)."""
    from . import __version__

    parts: list[str] = []
    add = parts.append
    m = rep.m
    add("<!doctype html><html lang='en'><head><meta charset='utf-8'>")
    add("<title>wedgerig: reproduction of Serajian et al.</title>")
    add(f"<style>{CSS}</style>{CHECK_JS}</head><body>")
    add("<h1>wedgerig reproduction of Serajian, Abedi &amp; Hazrati Ashtiani</h1>")
    add(
        "<p><i>Evaluation of frictional suspension system performance in three-piece bogie by "
        "the multi-body-system approach</i>: the paper's virtual test rig (built there in "
        "Universal Mechanism, 'UM') rebuilt in wedgerig and run again, experiment by "
        "experiment. Nothing is tuned to the paper's numbers: where this model disagrees, the "
        "tables say so.</p>"
    )
    mode = " <b>Quick mode: shortened runs, not the comparison.</b>" if rep.quick else ""
    add(
        f"<p>wedgerig {html.escape(__version__)}; {len(rep.runs)} runs and "
        f"{sum(len(t) for t in rep.studies.values())} study cases in "
        f"{rep.wall_time:.0f} s on {os.cpu_count()} cores.{mode}</p>"
    )
    add('<p id="selfcheck">pictures: checking…</p>')

    # --- summary table
    add("<h2>Summary: paper against this model</h2>")
    b = m("vertical-unloaded")
    bx = m("vertical-unloaded", "xia2d")
    rows = [
        [
            "k_loading, MN/m (unloaded, §2.4)",
            "≈ 2.79",
            _fmt(b.get("k_loading"), 1e-6),
            f"{_fmt(b.get('xia_k_loading'), 1e-6)} (eq. 11); {_fmt(bx.get('k_loading'), 1e-6)}"
            " (2-D)",
            _diff(b.get("k_loading"), 2.79e6),
        ],
        [
            "k_unloading, MN/m (unloaded, §2.4)",
            "≈ 1.77",
            _fmt(b.get("k_unloading"), 1e-6),
            f"{_fmt(b.get('xia_k_unloading'), 1e-6)} (eq. 12); "
            f"{_fmt(bx.get('k_unloading'), 1e-6)} (2-D)",
            _diff(b.get("k_unloading"), 1.77e6),
        ],
    ]
    fu, fl = m("free-unloaded"), m("free-loaded")
    rows += [
        [
            "free oscillation frequency, Hz, unloaded (§3.1)",
            "5.42",
            _fmt(fu.get("frequency_hz"), 1, 4),
            f"{_fmt(fu.get('eq10_frequency_hz'), 1, 4)} (eq. 10)",
            _diff(fu.get("frequency_hz"), 5.42),
        ],
        [
            "free oscillation frequency, Hz, loaded (§3.1)",
            "2.43",
            _fmt(fl.get("frequency_hz"), 1, 4),
            f"{_fmt(fl.get('eq10_frequency_hz'), 1, 4)} (eq. 10)",
            _diff(fl.get("frequency_hz"), 2.43),
        ],
        [
            "damping ratio (log decrement), unloaded",
            "0.3 %",
            _fmt(fu.get("damping_ratio"), 100, 3) + " %",
            "—",
            '<span class="bad">disagrees</span>',
        ],
        [
            "damping ratio (log decrement), loaded",
            "2 %",
            _fmt(fl.get("damping_ratio"), 100, 3) + " %",
            "—",
            '<span class="bad">disagrees</span>',
        ],
    ]
    lu, ll = m("lateral-unloaded"), m("lateral-loaded")
    rows += [
        [
            "lateral: where the bolster meets the wedges, mm, unloaded (§3.1, Fig. 9)",
            "10 (the clearance)",
            _fmt(lu.get("impact_displacement"), 1e3),
            "—",
            _diff(lu.get("impact_displacement"), 10e-3),
        ],
        [
            "lateral: same, loaded",
            "6",
            _fmt(ll.get("impact_displacement"), 1e3),
            "—",
            _diff(ll.get("impact_displacement"), 6e-3),
        ],
        [
            "lateral band width (free travel), mm, unloaded",
            "20 (±10)",
            _fmt(lu.get("band_width"), 1e3),
            "—",
            _diff(lu.get("band_width"), 20e-3),
        ],
    ]
    wu, wl = m("warp-unloaded"), m("warp-loaded")
    ok_warp = None
    if wu.get("warp_stiffness_inside") and wl.get("warp_stiffness_inside"):
        ok_warp = wl["warp_stiffness_inside"] > wu["warp_stiffness_inside"]
    rows.append(
        [
            "warp: unloaded restraint lower than loaded (§3.5)",
            "yes",
            f"{_fmt(wu.get('warp_stiffness_inside'), 1e-3)} vs "
            f"{_fmt(wl.get('warp_stiffness_inside'), 1e-3)} kN·m/rad inside ±50 mrad",
            "—",
            _verdict(ok_warp),
        ]
    )
    conv = None
    if "contact-identification" in rep.studies:
        conv = contact_convergence(rep.studies["contact-identification"])
        picks = conv.groupby("zeta")["converged_from_MN_per_m"].first()
        shown = ", ".join(f"ζ {z:g}: {_fmt(v, 1, 3)}" for z, v in picks.items())
        rows.append(
            [
                "contact convergence: results stop changing above K_c, MN/m (§2.4)",
                "≈ 58 (5–7× 8.29)",
                shown,
                "—",
                "see the section below",
            ]
        )
    add(_table(["quantity", "paper", "this model", "Xia", "model vs paper"], rows))
    add(
        '<div class="note"><p><b>Where this model disagrees and why (likely causes, nothing '
        "tuned):</b></p><ul>"
        "<li><b>Equivalent stiffness</b> below Xia and UM: the wedges' inertia "
        "(4·m_w·ω² times the wedge factor, ≈ 0.13 MN/m loading) explains most of the gap to "
        "Xia's quasi-static eq. 11/12; for UM's higher values one candidate is a sloped face "
        "that sticks and carries no friction (that quasi-static limit gives 2.77 / 1.66 MN/m). "
        "The wedge and contact-point geometry is assumed (not given in the paper).</li>"
        "<li><b>Damping ratio of the free oscillation</b>: dry friction at Table 3's "
        "coefficients removes a fixed amplitude per cycle (about 4·F_friction/k, mm per cycle), "
        "so the bolster stops within a few cycles; a log-decrement ζ of 0.3 % would need an "
        "amplitude of the order of 0.1 m. The paper's 0.3 % / 2 % cannot be reconciled with "
        "sliding wedges; the frequencies, which depend on the springs and masses, agree.</li>"
        "<li><b>Loaded free frequency</b> is set by the lumped mass (half of carbody + cargo) "
        "on the springs; eq. 10 gives the same within 0.2 %.</li></ul></div>"
    )

    # --- vertical
    add("<h2>Vertical excitation (§2.4, §3.1: Figs. 6, 8)</h2>")
    vrows = []
    for name in ("vertical-unloaded", "vertical-unloaded-fig8", "vertical-loaded"):
        mm = m(name)
        mx = m(name, "xia2d")
        vrows.append(
            [
                name,
                _fmt(mm.get("k_loading"), 1e-6),
                _fmt(mm.get("k_unloading"), 1e-6),
                _fmt(mm.get("xia_k_loading"), 1e-6) + " / " + _fmt(mm.get("xia_k_unloading"), 1e-6),
                _fmt(mx.get("k_loading"), 1e-6) + " / " + _fmt(mx.get("k_unloading"), 1e-6),
                _fmt(mm.get("energy_per_cycle")),
                _fmt(mm.get("real_time_factor"), 1, 3),
            ]
        )
    add(
        _table(
            [
                "scenario",
                "k_loading MN/m",
                "k_unloading MN/m",
                "Xia eq. 11/12",
                "Xia 2-D model",
                "energy/cycle J",
                "× real time",
            ],
            vrows,
        )
    )
    for name in ("vertical-unloaded", "vertical-loaded"):
        add(_img(Path(rep.runs.get((name, "mbs"), {}).get("folder", "")) / "loops.png", name))
        png = _overlay_fidelities(rep, name)
        if png is not None:
            add(f"<p>{html.escape(name)}: this model and Xia's 2-D model on the same axes:</p>")
            add(_img(png, f"{name} mbs and xia2d"))

    # --- lateral
    add("<h2>Lateral excitation (§3.1, Fig. 9)</h2>")
    lrows = []
    for name in ("lateral-unloaded", "lateral-loaded", "lateral-constant-damping"):
        mm = m(name)
        lrows.append(
            [
                name,
                _fmt(mm.get("band_width"), 1e3),
                _fmt(mm.get("impact_displacement"), 1e3),
                _fmt(mm.get("band_force"), 1e-3),
                _fmt(mm.get("k_lateral_outside"), 1e-6),
                _fmt(mm.get("energy_per_cycle")),
            ]
        )
    add(
        _table(
            [
                "scenario",
                "band width mm",
                "impact at mm",
                "force in band kN",
                "k outside MN/m",
                "energy/cycle J",
            ],
            lrows,
        )
    )
    for name in ("lateral-unloaded", "lateral-loaded"):
        add(_img(Path(rep.runs.get((name, "mbs"), {}).get("folder", "")) / "loops.png", name))

    # --- free
    add("<h2>Free oscillation (§3.1, Fig. 7)</h2>")
    frows = []
    for name in ("free-unloaded", "free-loaded"):
        mm = m(name)
        frows.append(
            [
                name,
                _fmt(mm.get("frequency_hz"), 1, 4),
                _fmt(mm.get("linear_frequency_hz"), 1, 4),
                _fmt(mm.get("eq10_frequency_hz"), 1, 4),
                _fmt(mm.get("damping_ratio"), 100, 3) + " %",
                _fmt(mm.get("amplitude_drop_per_cycle"), 1e3),
            ]
        )
    add(
        _table(
            [
                "scenario",
                "frequency Hz",
                "linear system Hz",
                "eq. 10 Hz",
                "ζ (log decrement)",
                "amplitude drop mm/cycle",
            ],
            frows,
        )
    )
    for name in ("free-unloaded", "free-loaded"):
        add(
            _img(
                Path(rep.runs.get((name, "mbs"), {}).get("folder", "")) / "time_histories.png",
                name,
            )
        )

    # --- warp
    add("<h2>Warp (§3.5, Fig. 14)</h2>")
    add(
        "<p>Warp moment: the moment Σ y·F_x of the fore-and-aft suspension forces on the two "
        "side frames, which the longitudinal actuators balance to lozenge the bogie (side "
        "frames' own inertia left out); warp angle: the bolster's yaw.</p>"
    )
    wrows = []
    for name in ("warp-unloaded", "warp-loaded"):
        mm = m(name)
        wrows.append(
            [
                name,
                _fmt(mm.get("warp_stiffness_inside"), 1e-3),
                _fmt(mm.get("warp_stiffness_outside"), 1e-3),
                _fmt(mm.get("max_yaw"), 1e3),
                _fmt(mm.get("max_warp_moment"), 1e-3),
                _fmt(mm.get("energy_per_cycle")),
            ]
        )
    add(
        _table(
            [
                "scenario",
                "stiffness inside ±50 mrad kN·m/rad",
                "outside",
                "max yaw mrad",
                "max moment kN·m",
                "energy/cycle J",
            ],
            wrows,
        )
    )
    for name in ("warp-unloaded", "warp-loaded"):
        add(_img(Path(rep.runs.get((name, "mbs"), {}).get("folder", "")) / "loops.png", name))

    # --- constant damping
    add("<h2>Constant-damping layout (Fig. 1b)</h2>")
    add(
        _img(
            Path(rep.runs.get(("vertical-constant-damping", "mbs"), {}).get("folder", ""))
            / "loops.png",
            "constant damping",
        )
    )

    # --- studies
    add("<h2>Design studies (§3.2–3.4, Figs. 10–13): direction of each effect</h2>")
    add(_table(["study", "the paper says", "this model", "verdict"], _direction_rows(rep)))
    add(
        '<div class="note"><p><b>Wedge angle.</b> With α measured from the vertical (the '
        "convention under which eq. 11 tends to 4·k_w/(1 + μ_b·μ_s) as the sloped face turns "
        "horizontal), a steeper wedge (smaller α) wedges harder: larger normal forces, more "
        "friction, a wider loop. This model and Xia's eq. 11/12 agree on that (eq. 11/12 give a "
        "loop factor difference of 0.89 at 30°, 0.49 at 45°, 0.28 at 60°); the paper's §3.2 "
        "statement that a higher angle damps more runs the other way. Either the study's angles "
        "are measured from the horizontal, or the statement does not follow from its own "
        "eq. 11. Nothing was changed to agree.</p></div>"
    )
    for name in ("wedge-angle", "toe", "mu-side-frame", "mu-bolster"):
        d = rep.study_dirs.get(name)
        if d is None:
            continue
        add(f"<h3>{html.escape(name)}</h3>")
        for png in sorted(d.glob("overlay_*.png")):
            add(_img(png, f"{name} {png.stem}"))

    # --- contact identification
    if conv is not None:
        add("<h2>Contact identification (§2.4, Fig. 6)</h2>")
        add(
            "<p>K_c swept over 1×…20× the 100 Hz partial-frequency value 8.29 MN/m (m = 21.0 kg),"
            " C_c = 2ζ√(m·K_c). Criterion: the smallest K_c from which k_loading, k_unloading "
            "and the energy per cycle all stay within 2 % of the stiffest run's. Cost: "
            "integrator steps and wall time of each run.</p>"
        )
        crow = [
            [
                _fmt(r.zeta, 1, 2),
                _fmt(r.K_c_MN_per_m, 1, 4),
                _fmt(r.k_loading, 1e-6),
                _fmt(r.k_unloading, 1e-6),
                _fmt(r.energy_per_cycle),
                str(r.steps),
                _fmt(r.wall_time, 1, 3),
                _fmt(r.converged_from_MN_per_m, 1, 4),
            ]
            for r in conv.itertuples()
        ]
        add(
            _table(
                [
                    "ζ",
                    "K_c MN/m",
                    "k_loading MN/m",
                    "k_unloading MN/m",
                    "energy/cycle J",
                    "steps",
                    "wall s",
                    "converged from MN/m",
                ],
                crow,
            )
        )
        d = rep.study_dirs.get("contact-identification")
        if d is not None:
            for png in sorted(d.glob("overlay_*.png")):
                add(_img(png, "contact identification"))
    if rep.wagon:
        _render_wagon(rep, add)
    add("</body></html>")
    return "\n".join(parts)


#: the literature's critical speed of an empty three-piece-bogie wagon (km/h): Iwnicki,
#: Stichel, Orlova & Hecht, "Dynamics of railway freight vehicles", Vehicle System Dynamics
#: 53 (2015), where empty three-piece wagons hunt at about 70 km/h
LITERATURE_EMPTY_CRITICAL_SPEED_KMH = 70.0


def _render_wagon(rep: Reproduction, add: Callable[[str], None]) -> None:
    # the vehicle part: each row the model's number beside a hand value or the literature's
    add("<h2>Vehicle part: the wheelset and the wagon on track (issues 7 and 8)</h2>")
    add(
        "<p>Beyond the paper: the suspension template of the rig in a freight wagon (a carbody "
        "on two three-piece bogies, S1002 wheels on UIC60 rails). Every number is set against "
        "a value by hand or the literature's; parameters outside the paper's Tables 1–3 are "
        "typical or assumed (docs/model.md, 'The wagon').</p>"
    )
    rows: list[list[str]] = []
    fc = rep.m("wheelset-flange-climb")
    rows.append(
        [
            "flange climb: L/V at climb (wheelset-flange-climb)",
            f"{_fmt(fc.get('nadal_l_v'))} (Nadal at δ = "
            f"{_fmt(fc.get('flange_angle_rad'), 180 / math.pi)}°)",
            _fmt(fc.get("climb_l_v"))
            if fc.get("climbed")
            else html.escape(str(fc.get("climb_error", "—"))),
            _diff(fc.get("climb_l_v"), fc.get("nadal_l_v")),
        ]
    )
    for name in ("wagon-empty-static", "wagon-loaded-static"):
        st = rep.m(name)
        rows.append(
            [
                f"wheel loads sum / weight − 1 ({name})",
                "0",
                _fmt(st.get("wheel_load_error"), 100, 2) + " %",
                "—",
            ]
        )
        rows.append(
            [
                f"bolster deflection, mm ({name})",
                f"{_fmt(st.get('rig_delta_initial_m'), 1e3)} (the rig's δ_initial); "
                f"{_fmt(st.get('static_deflection_frictionless_m'), 1e3)} (frictionless, by "
                "hand)",
                _fmt(st.get("bogie1_bolster_deflection_m"), 1e3),
                _diff(st.get("bogie1_bolster_deflection_m"), st.get("rig_delta_initial_m")),
            ]
        )
    cu = rep.m("wagon-curving")
    for k in (1, 2):
        rows.append(
            [
                f"curving R = {_fmt(cu.get('curve_radius_m'))} m: bogie {k} yaw against the "
                "carbody, mrad",
                f"{_fmt(cu.get(f'bogie{k}_yaw_rel_carbody_hand_rad'), 1e3)} (±a/R, the chord)",
                _fmt(cu.get(f"bogie{k}_yaw_rel_carbody_rad"), 1e3),
                _diff(
                    cu.get(f"bogie{k}_yaw_rel_carbody_rad"),
                    cu.get(f"bogie{k}_yaw_rel_carbody_hand_rad"),
                ),
            ]
        )
    rows.append(
        [
            "curving: largest L/V; leading angle of attack, mrad",
            "— (no hand value; the study wagon-curving runs 300/600/1000 m)",
            f"{_fmt(cu.get('max_l_v'))}; {_fmt(cu.get('ws1_yaw_rad'), 1e3)}",
            "—",
        ]
    )
    for name in (
        "wagon-empty-twist",
        "wagon-empty-twist-high-friction",
        "wagon-empty-twist-small",
        "wagon-empty-twist-small-locked",
    ):
        tw = rep.m(name)
        rows.append(
            [
                f"twist: largest wheel unloading ΔQ/Q; wedges locked; most a column face "
                f"slid, mm ({name})",
                "ΔQ/Q ≤ 0.6 (EN 14363's twist test limit)",
                f"{_fmt(tw.get('wheel_unloading_max'))}; {_fmt(tw.get('wedges_locked'))}; "
                f"{_fmt(tw.get('wedge_column_slip_mm_max'))}",
                "—",
            ]
        )
    cr = rep.m("wagon-empty-critical-speed")
    model = cr.get("critical_speed_kmh")
    rows.append(
        [
            "empty wagon critical speed, km/h (decreasing-speed method; constant-contact "
            "side bearings, the default)",
            f"≈ {LITERATURE_EMPTY_CRITICAL_SPEED_KMH:g} (Iwnicki et al. 2015)",
            _fmt(model)
            if model is not None
            else html.escape(str(cr.get("critical_speed_error", "—"))),
            _diff(model, LITERATURE_EMPTY_CRITICAL_SPEED_KMH),
        ]
    )
    add(_table(["quantity", "hand or literature", "this model", "difference"], rows))
    if rep.quick:
        add(
            f"<p><b>Quick mode: every vehicle run cut to {WAGON_QUICK_DURATION_S:g} s; the "
            "wagon has not settled and the climb and critical speed are not reached.</b></p>"
        )
    for name in ("wheelset-flange-climb", "wagon-curving", "wagon-empty-critical-speed"):
        folder = rep.runs.get((name, "mbs"), {}).get("folder")
        if folder:
            add(f"<h3>{html.escape(name)}</h3>")
            add(_img(Path(folder) / "time_histories.png", f"{name} time histories"))
