"""Command line: ``wedgerig run [SCENARIO] [--out DIR]``, ``wedgerig defaults``,
``wedgerig list``, ``wedgerig study``, ``wedgerig reproduce``, ``wedgerig modes``,
``wedgerig critical-speed``,
``wedgerig contact WHEEL RAIL``, ``wedgerig fmu [SCENARIO] -o FILE.fmu``.

Exit status: 0 done; 1 a run failed numerically, stalled or used up ``solver.max_wall_s``
(status "failed" / "timeout" in metrics.json, the output up to then written), or a study had
failed cases; 2 bad input (refused before any work); 130 interrupted by Ctrl-C (SIGINT) or
SIGTERM: what was computed is written (``run``: the results folder with status
"interrupted"; ``study`` / ``reproduce``: the finished cases and runs), one line says so on
stderr, no traceback.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path

# the engine runs on one core per process; numpy's thread pool only competes with it
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _wagon_track_lines(result) -> list[str]:
    # a wagon on track: what the run was for — the critical speed, the sway at constant
    # speed, wheel unloading and L/V, lock-up over a twist or dip, ride on irregular track
    m, tr = result.metrics, result.scenario.data.get("track", {})
    lines: list[str] = []
    if "critical_speed_kmh" in m:
        lines.append(
            f"critical speed {m['critical_speed_kmh']:6.1f} km/h (decreasing speed: the "
            "wheelsets' sway dies out below it)"
        )
    elif "hunting" in m and tr.get("kick_amplitude_mm", 0.0) != 0.0:
        state = "hunts" if m["hunting"] == 1 else "settles" if m["hunting"] == 0 else "undecided"
        lines.append(
            f"hunting       {state}: sway {m['hunting_amplitude_m'] * 1e3:.3f} mm in the last "
            f"window, growth {m['hunting_growth_rate_per_s']:+.3f} /s"
        )
    if "wheel_unloading_max" in m:
        nadal = f" (Nadal {m['nadal_limit']:.2f})" if "nadal_limit" in m else ""
        lines.append(
            f"unloading     ΔQ/Q max {m['wheel_unloading_max']:.3f} (least wheel load "
            f"{m['wheel_load_min_n'] / 1e3:.2f} kN of {m['wheel_static_load_n'] / 1e3:.2f}); "
            f"L/V max {m['lv_max']:.3f}, 2 m Y/Q {m['lv_2m_max']:.3f}{nadal}"
        )
    if "bogie1_lockup_window_start_s" in m:
        lines.append(
            f"lock-up       {m['wedges_locked']} of 8 wedges locked (both faces stuck through "
            f"≥ {100 * m['lockup_threshold']:g} % of their side's stroke); faces slid at most "
            f"{m['wedge_column_slip_mm_max']:.3f} mm (column), "
            f"{m['wedge_slope_slip_mm_max']:.3f} mm (sloped)"
        )
    if tr.get("irregularity", "none") != "none" and "sperling_wz_vertical_max" in m:
        lines.append(
            f"ride          Sperling Wz {m['sperling_wz_vertical_max']:.2f} vertical, "
            f"{m['sperling_wz_lateral_max']:.2f} lateral (largest of the c.g. and over the "
            f"bogies); carbody a_z rms {m['carbody_az_cg_rms_m_per_s2']:.3f} m/s²"
        )
    if m.get("derailed") == 1:
        lines.append(
            f"derailed      {m['derailed_wheelset']} left its contact table at "
            f"t = {m['derailment_time_s']:.3f} s ({m['derailment_distance_m']:.1f} m)"
        )
    return lines


def _summary(result) -> str:
    m = result.metrics
    lines = [f"scenario      {result.scenario.data.get('name', '?')}  ({result.scenario.source})"]

    def mn(v: float) -> str:
        return f"{v / 1e6:7.3f} MN/m"

    if "k_loading" in m:
        lines += [
            "                    "
            + ("Xia 2-D model " if m.get("model") == "xia2d" else "this model    ")
            + " Xia eq. 11/12",
            f"k_loading     {mn(m['k_loading'])}   {mn(m['xia_k_loading'])}",
            f"k_unloading   {mn(m['k_unloading'])}   {mn(m['xia_k_unloading'])}",
            f"energy/cycle  {m['energy_per_cycle']:9.3f} J  (loop area of the contact force)",
        ]
    if "band_width" in m:
        lines += [
            f"band width    {m['band_width'] * 1e3:7.2f} mm  (free travel over the wedges, "
            f"force in the band {m['band_force'] / 1e3:.2f} kN)",
            f"impact at     {m['impact_displacement'] * 1e3:7.2f} mm  "
            "(bolster meets the wedges in its direction of travel)",
            f"k outside     {mn(m['k_lateral_outside'])}",
            f"energy/cycle  {m['energy_per_cycle']:9.3f} J  (loop area of the contact force)",
        ]
    if "linear_frequency_hz" in m:
        if "frequency_hz" in m:
            lines.append(
                f"frequency     {m['frequency_hz']:7.3f} Hz  (linear system "
                f"{m['linear_frequency_hz']:.3f} Hz, eq. 10 {m['eq10_frequency_hz']:.3f} Hz)"
            )
            lines.append(
                f"damping ratio {100 * m['damping_ratio']:7.2f} %   (log decrement over "
                f"{m['decay_half_cycles']} half cycles; amplitude drop "
                f"{m['amplitude_drop_per_cycle'] * 1e3:.2f} mm/cycle)"
            )
        else:
            lines.append(f"decay         not measured: {m.get('decay_error')}")
    if "warp_stiffness_inside" in m:
        lines += [
            f"warp stiffness {m['warp_stiffness_inside'] / 1e3:8.1f} kN·m/rad inside ±50 mrad, "
            f"{m['warp_stiffness_outside'] / 1e3:.1f} outside",
            f"max yaw       {m['max_yaw'] * 1e3:7.2f} mrad, max warp moment "
            f"{m['max_warp_moment'] / 1e3:.2f} kN·m",
        ]
    if "wheel_load_sum_n" in m:
        lines += [
            f"wheel loads   {m['wheel_load_sum_n'] / 1e3:9.3f} kN summed over the 8 wheels "
            f"(weight {m['weight_n'] / 1e3:.3f} kN, {100 * m['wheel_load_error']:+.4f} %; "
            f"largest spread {100 * m['wheel_load_spread']:.3f} % of W/8)",
            f"deflection    {m['bogie1_bolster_deflection_m'] * 1e3:7.3f} mm bolster 1, "
            f"{m['bogie2_bolster_deflection_m'] * 1e3:.3f} mm bolster 2 (frictionless "
            f"{m['static_deflection_frictionless_m'] * 1e3:.3f} mm; the rig's δ_initial "
            f"{m['rig_delta_initial_m'] * 1e3:g} mm)",
            f"warp angle    {m['bogie1_warp_rad'] * 1e3:7.3f} mrad bogie 1, "
            f"{m['bogie2_warp_rad'] * 1e3:.3f} mrad bogie 2",
        ]
    lines += _wagon_track_lines(result)
    if "curve_radius_m" in m:
        lines.append(
            f"curve         R {m['curve_radius_m']:g} m {m['curve_direction']}, cant "
            f"{m['cant_mm']:g} mm, cant deficiency {m['cant_deficiency_mm']:.1f} mm "
            f"({m['uncompensated_acceleration_m_per_s2']:.3f} m/s² uncompensated)"
        )
    if "steady_lateral_m" in m:
        lines += [
            f"steady shift  {m['steady_lateral_m'] * 1e3:7.3f} mm, angle of attack "
            f"{m['steady_yaw_rad'] * 1e3:.3f} mrad (hand: {m['closed_form_lateral_m'] * 1e3:.3f} "
            f"mm, {m['closed_form_yaw_rad'] * 1e3:.3f} mrad; pure rolling "
            f"{m['pure_rolling_lateral_m'] * 1e3:.3f} mm)",
            f"wheels        Q {m['steady_left_q_n'] / 1e3:.2f} / {m['steady_right_q_n'] / 1e3:.2f}"
            f" kN, Y {m['steady_left_y_n'] / 1e3:.2f} / {m['steady_right_y_n'] / 1e3:.2f} kN, "
            f"L/V {m['steady_left_l_v']:.3f} / {m['steady_right_l_v']:.3f} (left / right)",
        ]
    if "bogie1_yaw_rel_carbody_rad" in m:
        lines += [
            f"bogie yaw     {m['bogie1_yaw_rel_carbody_rad'] * 1e3:.2f} / "
            f"{m['bogie2_yaw_rel_carbody_rad'] * 1e3:.2f} mrad against the carbody (chord "
            f"±{abs(m['bogie1_yaw_rel_carbody_hand_rad']) * 1e3:.2f} mrad); largest L/V "
            f"{m['max_l_v']:.3f}",
            "attack        "
            + ", ".join(f"{m[f'ws{k}_yaw_rad'] * 1e3:.2f}" for k in range(1, 5))
            + " mrad (wheelsets 1-4)",
        ]
    if "kinematic_wavelength_m" in m:
        lines += [
            f"wavelength    {m['kinematic_wavelength_m']:7.3f} m  (from the motion; Klingel "
            f"{m['klingel_wavelength_m']:.3f} m, {100 * m['wavelength_error']:+.2f} %)",
            f"amplitude     {m['amplitude_m'] * 1e3:7.3f} mm  (equivalent conicity "
            f"{m['equivalent_conicity']:.4f}: wavelength {m['conicity_wavelength_m']:.3f} m)",
        ]
    if "metrics_error" in m:
        lines.append(f"metrics       not computed: {m['metrics_error']}")
    if "energy_balance_error" in m:
        lines.append(f"energy balance error {m['energy_balance_error']:.2e}")
    s = m["solver"]
    work = (
        f"{s['steps']} steps, {s['rejected_steps']} rejected, "
        f"{s['newton_iterations']} Newton iterations"
        if "rejected_steps" in s
        else f"{s.get('steps', '?')} steps of Xia's 2-D model"
    )
    lines.append(
        f"simulated {m['simulated_time']:.3f} s in {m['wall_time']:.2f} s wall: "
        f"{m['real_time_factor']:.1f}× real time ({work})"
    )
    return "\n".join(lines)


def _cmd_modes(args: argparse.Namespace) -> int:
    from .linear import linearize, modes_table
    from .scenario import ScenarioError, load_scenario

    try:
        sc = load_scenario(args.scenario)
    except ScenarioError as e:
        print(f"wedgerig: {e}", file=sys.stderr)
        return 2
    lin = linearize(sc, settle_s=args.settle, friction=not args.no_friction)
    modes = lin.modes(min_frequency_hz=args.min_frequency)
    print(
        f"scenario      {sc.data.get('name', '?')}  ({sc.source}), linearised at "
        f"t = {lin.time_s:.3f} s, friction {'off' if args.no_friction else 'as settled'}"
    )
    print(modes_table(modes, limit=args.count))
    return 0


def _cmd_critical_speed(args: argparse.Namespace) -> int:
    from .critical import WEDGE_STATES, linear_critical_speed_kmh, linear_stability
    from .scenario import ScenarioError, load_scenario

    try:
        sc = load_scenario(args.scenario)
        if sc.data["assembly"] != "wagon":
            raise ScenarioError(
                f"scenario {sc.source!r}: key 'assembly' = {sc.data['assembly']!r}: the "
                "critical speed is the wagon's (assembly = 'wagon')"
            )
        if not 0.0 < args.lo < args.hi <= 500.0:
            raise ScenarioError(
                f"--from {args.lo:g} --to {args.hi:g} km/h: allowed 0 < from < to <= 500"
            )
        sc = sc.set("wheelrail.creep_law", args.creep)
    except ScenarioError as e:
        print(f"wedgerig: {e}", file=sys.stderr)
        return 2
    print(
        f"scenario      {sc.data.get('name', '?')}  ({sc.source}), linearised after 0.5 s "
        f"of centred rolling, creep law {args.creep}"
    )
    for wedges in WEDGE_STATES if args.wedges == "both" else (args.wedges,):
        try:
            v = linear_critical_speed_kmh(sc, args.lo, args.hi, wedges=wedges, tol_kmh=0.25)
        except ValueError as e:
            print(f"wedges {wedges:8s} {e}")
            continue
        m = linear_stability(sc, v + 0.25, wedges=wedges)
        top = sorted(m.energy_share.items(), key=lambda kv: -kv[1])[:2]
        share = ", ".join(f"{k} {100 * e:.0f} %" for k, e in top)
        print(
            f"wedges {wedges:8s} critical speed {v:.2f} km/h (± 0.13): the mode at "
            f"{m.frequency_hz:.2f} Hz ({share})"
        )
    return 0


def _cmd_fmu(args: argparse.Namespace) -> int:
    from .fmu import FmuError, export_fmu
    from .scenario import load_scenario

    sc = load_scenario(args.scenario)  # a ScenarioError exits with 2 (main)
    out = args.output or f"{sc.data.get('name', 'suspension')}.fmu"
    try:
        path = export_fmu(sc, out)
    except FmuError as e:
        print(f"wedgerig: {e}", file=sys.stderr)
        return 1
    print(f"wedgerig: wrote {path} (FMI 2.0 Co-Simulation, scenario {sc.data.get('name', '?')})")
    return 0


def _cmd_contact(args: argparse.Namespace) -> int:
    from .wheelrail.conicity import klingel_wavelength_m, regression_conicity
    from .wheelrail.geometry import ContactSetup, contact_table
    from .wheelrail.profiles import ProfileError, load_profile

    try:
        wheel = load_profile(args.wheel, "wheel")
        rail = load_profile(args.rail, "rail")
        setup = ContactSetup.from_toml(args.setup) if args.setup else ContactSetup()
        table = contact_table(wheel, rail, setup, y_max_mm=args.y_max, step_mm=args.step)
    except ProfileError as e:
        print(f"wedgerig: {_one_line(e)}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("results") / f"contact-{wheel.name}-{rail.name}"
    paths = table.write(out)
    if not args.no_plots:
        from .wheelrail.plots import plot_contact

        paths += plot_contact(table, out)
    s = setup
    print(f"contact       wheel {wheel.name} ({wheel.source}), rail {rail.name} ({rail.source})")
    print(
        f"set-up        gauge {s.gauge_mm:g} mm at {s.gauge_depth_mm:g} mm, rail inclination "
        f"{s.rail_inclination:g}, flange backs {s.flange_back_distance_mm:g} mm "
        f"(at wheel y = {s.flange_back_y_mm:g} mm), r0 {s.nominal_radius_m:g} m"
        + ("" if s.roll else ", wheelset kept level")
    )
    fl = table.flange_contact_shift_mm()
    fl_text = f"{fl:.1f} mm" if fl == fl else f"not within ±{args.y_max:g} mm"
    print(f"flange contact at |y| = {fl_text} (contact angle > 45° against the axle)")
    e0 = table.contact_distance_mm() / 2e3
    print("amplitude     γ_e (EN 15302, harmonic)   regression   Klingel wavelength")
    for a in range(1, 7):
        if a > args.y_max:
            break
        g = table.equivalent_conicity(a)
        lam = klingel_wavelength_m(g, s.nominal_radius_m, e0)
        print(
            f"{a:4d} mm       {g:8.4f}                   "
            f"{regression_conicity(table.y_mm, table.delta_r_mm, a):8.4f}     {lam:7.2f} m"
        )
    print(f"results in    {out}/  (" + ", ".join(p.name for p in paths) + ")")
    return 0


def _cmd_track(args: argparse.Namespace) -> int:
    from .wheelrail.irregularity import (
        FRA_WAVELENGTH_RANGE_M,
        QUANTITIES,
        IrregularityError,
        fra_band_variance,
        fra_track,
    )

    try:
        track = fra_track(
            args.track_class,
            args.length,
            seed=args.seed,
            step_m=args.step,
            wavelength_min_m=args.wavelength_min,
            wavelength_max_m=args.wavelength_max,
        )
    except IrregularityError as e:
        print(f"wedgerig: {_one_line(e)}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("results") / f"track-fra{args.track_class}"
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "track_irregularity.csv"
    track.frame().to_csv(csv, index=False, float_format="%.6g")
    paths = [csv]
    if not args.no_plots:
        from .wheelrail.track_plots import plot_irregularity

        paths.append(plot_irregularity(track, out / "track_irregularity.png"))
    band = (args.wavelength_min, args.wavelength_max)
    print(
        f"track         {track.source}, {track.s_m[-1] + args.step:g} m every {args.step:g} m, "
        f"wavelengths {band[0]:g}–{band[1]:g} m"
        + ("" if band == FRA_WAVELENGTH_RANGE_M else " (FRA fits: 1.5–300 m)")
    )
    print("quantity        rms (mm)   FRA band rms (mm)   max |x| (mm)")
    for q in QUANTITIES:
        x = getattr(track, f"{q}_m")
        rms_fra = fra_band_variance(q, args.track_class, *band) ** 0.5
        print(f"{q:14s} {x.std() * 1e3:9.3f}   {rms_fra * 1e3:17.3f}   {abs(x).max() * 1e3:12.3f}")
    print(f"results in    {out}/  (" + ", ".join(p.name for p in paths) + ")")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from .run import PlotProcess, simulate_model, write_results
    from .scenario import ScenarioError, load_scenario

    try:
        sc = load_scenario(args.scenario)
        if args.raw_channels is not None:
            sc = sc.set("output.raw_channels", args.raw_channels)
        if args.model == "xia2d" and sc.data["excitation"]["direction"] != "vertical":
            raise ScenarioError(
                f"scenario '{sc.source}': key 'excitation.direction' = "
                f"{sc.data['excitation']['direction']!r} is not supported by --model xia2d: "
                "allowed 'vertical'"
            )
    except ScenarioError as e:
        print(f"wedgerig: {e}", file=sys.stderr)
        return 2
    suffix = "" if args.model == "mbs" else f"-{args.model}"
    out = Path(args.out) if args.out else Path("results") / (sc.data.get("name", "run") + suffix)
    # the pictures are drawn by a child that imports matplotlib meanwhile (run.PlotProcess)
    plotter = None if args.no_plots else PlotProcess.start()
    try:
        # needed for the results anyway; imported before the run so that an interrupted
        # run writes its partial results at once
        import pandas  # noqa: F401
        import pyarrow.parquet  # noqa: F401

        if args.t_end is not None:
            if args.model != "mbs":
                print("wedgerig: --t-end works with --model mbs only", file=sys.stderr)
                return 2
            from .run import simulate

            result = simulate(sc, progress=not args.quiet, t_end=args.t_end)
        else:
            result = simulate_model(sc, model=args.model, progress=not args.quiet)
        if result.status == "interrupted":
            # quickly: the computed samples, metrics and scenario; no pictures
            write_results(result, out, csv=args.csv, plots=False)
            print(f"wedgerig: {result.error}; partial results in {out}/", file=sys.stderr)
            return 130
        write_results(result, out, csv=args.csv, plots=not args.no_plots, plotter=plotter)
    finally:
        if plotter is not None:
            plotter.cancel()  # nothing left to do for it, or interrupted
    print(_summary(result))
    print(f"results in    {out}/")
    if result.error:
        print(f"wedgerig: {result.error} (output up to then written)", file=sys.stderr)
        return 1
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .report import reproduce
    from .run import Terminated

    out = Path(args.out)
    try:
        path = reproduce(
            out,
            workers=args.workers,
            quick=args.quick,
            progress=not args.quiet,
            log=print,
            wagon=args.wagon,
        )
    except (KeyboardInterrupt, Terminated) as e:
        why = "SIGTERM" if isinstance(e, Terminated) else "SIGINT"
        print(
            f"wedgerig: reproduce interrupted ({why}); finished runs and study cases are kept "
            f"in {out}/, run the same command again to finish",
            file=sys.stderr,
        )
        return 130
    print(f"report        {path}")
    return 0


def _cmd_defaults(_args: argparse.Namespace) -> int:
    from .scenario import defaults_text

    sys.stdout.write(defaults_text())
    return 0


def _cmd_list(_args: argparse.Namespace) -> int:
    from .scenario import list_scenarios

    for name, desc in list_scenarios():
        print(f"{name:24s} {desc}")
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from .run import Terminated
    from .scenario import ScenarioError
    from .study import default_out, list_studies, load_study, run_study

    if args.study is None:
        # no study named: list the shipped ones
        for name, desc in list_studies():
            print(f"{name:24s} {desc}")
        return 0
    try:
        st = load_study(args.study)
    except ScenarioError as e:
        print(f"wedgerig: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        for c in st.cases:
            print(f"{c.id}  {c.label}")
        print(f"{len(st.cases)} cases, all valid")
        return 0
    out = Path(args.out) if args.out else default_out(st)
    try:
        table = run_study(
            st, out, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet
        )
    except (KeyboardInterrupt, Terminated) as e:
        why = "SIGTERM" if isinstance(e, Terminated) else "SIGINT"
        print(
            f"wedgerig: study interrupted ({why}); finished cases are kept in {out}/cases/, "
            "run the same command again to resume",
            file=sys.stderr,
        )
        return 130
    except (OSError, TimeoutError) as e:  # e.g. no Dask scheduler at that address
        print(f"wedgerig: {e}", file=sys.stderr)
        return 2
    failed = table[table["status"] != "ok"]
    print(f"study         {st.name}  ({st.source}), {len(table)} cases, {len(failed)} failed")
    for _, row in failed.iterrows():
        print(f"failed        {row['case']}: {row['error']}", file=sys.stderr)
    print(f"results in    {out}/  (metrics.parquet, metrics.csv, overlay_*.png, cases/)")
    return 1 if len(failed) else 0


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive number of seconds")
    return value


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = argparse.ArgumentParser(
        prog="wedgerig",
        description="Friction-wedge bogie suspension: multibody virtual test rig.",
    )
    p.add_argument("--version", action="version", version=f"wedgerig {__version__}")
    sub = p.add_subparsers(dest="command")
    r = sub.add_parser("run", help="run a scenario (default: the paper's baseline)")
    r.add_argument("scenario", nargs="?", default=None, help="shipped scenario name or TOML file")
    r.add_argument("--out", help="results folder (default results/NAME)")
    r.add_argument("--csv", action="store_true", help="also write timeseries.csv")
    r.add_argument("--no-plots", action="store_true", help="skip the PNG pictures")
    r.add_argument(
        "--raw-channels",
        metavar="PATTERNS",
        help="also record the raw engine channels matching these comma-separated glob "
        "patterns ('wedge_fl.*', '*.pen'; '*' for all) and write them to raw.parquet "
        "(sets output.raw_channels)",
    )
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument(
        "--t-end",
        type=_positive_seconds,
        metavar="S",
        help="stop at this simulated time (s), e.g. for a quick look; the metrics then count "
        "only the whole cycles reached",
    )
    r.add_argument(
        "--model",
        choices=("mbs", "xia2d"),
        default="mbs",
        help="mbs: this multibody rig (default); xia2d: Xia's 2-D wedge model (vertical only)",
    )
    r.set_defaults(func=_cmd_run)
    rp = sub.add_parser(
        "reproduce", help="run every experiment and study of the paper; write an HTML report"
    )
    rp.add_argument("--out", default="results/reproduce", help="folder (default %(default)s)")
    rp.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    rp.add_argument("--quick", action="store_true", help="shortened runs (pipeline check)")
    rp.add_argument("--quiet", action="store_true", help="no progress bars")
    rp.add_argument(
        "--wagon",
        action="store_true",
        help="add the vehicle part: flange climb, the wagon standing, curving, on a twist, "
        "its critical speed (about 50 s more on two cores)",
    )
    rp.set_defaults(func=_cmd_reproduce)
    mo = sub.add_parser(
        "modes",
        help="linearise a scenario's rig after settling and print its modes",
        description="Linearises the rig of SCENARIO about its state after --settle seconds "
        "(friction contacts as they are then: stuck ones as their stick springs, slipping "
        "ones through the Stribeck slope) and prints the modes: natural and damped frequency, "
        "damping ratio, and the coordinates with the largest shares of the mode's kinetic "
        "energy. A driven bolster is an input, not a body: use a free scenario "
        "(free-unloaded) for the bolster's own modes.",
    )
    mo.add_argument("scenario", nargs="?", default=None, help="shipped name or TOML file")
    mo.add_argument(
        "--settle",
        type=_positive_seconds,
        default=0.5,
        metavar="S",
        help="simulated time before linearising (s, default 0.5)",
    )
    mo.add_argument("--no-friction", action="store_true", help="all μ = 0")
    mo.add_argument(
        "--min-frequency",
        type=float,
        default=0.5,
        metavar="HZ",
        help="leave out modes below this damped frequency (default 0.5 Hz)",
    )
    mo.add_argument(
        "--count", type=int, default=12, metavar="N", help="print the N lowest modes (default 12)"
    )
    mo.set_defaults(func=_cmd_modes)
    cs = sub.add_parser(
        "critical-speed",
        help="the linearised wagon's critical speed, with the wedges stuck and sliding",
        description="Linearises the wagon of SCENARIO at constant speed on ideal track (no kick) "
        "after 0.5 s of centred rolling and finds, by bisection between --from (stable) and "
        "--to (unstable), the speed where its least damped oscillatory mode above 0.2 Hz "
        "crosses zero damping; the wedges stuck (their stick springs) and/or sliding (μ = 0 "
        "on both faces), the adapters, bowls and side bearings stuck (docs/model.md, 'The "
        "critical speed of the wagon'). The time-domain methods are the scenarios "
        "wagon-*-critical-speed and the studies wagon-*-speed-sweep.",
    )
    cs.add_argument("scenario", help="shipped name or TOML file of a wagon scenario")
    cs.add_argument("--from", dest="lo", type=float, default=30.0, metavar="KMH")
    cs.add_argument("--to", dest="hi", type=float, default=300.0, metavar="KMH")
    cs.add_argument("--wedges", choices=("stuck", "sliding", "both"), default="both")
    cs.add_argument(
        "--creep",
        choices=("linear", "polach", "she"),
        default="linear",
        help="creep law of the linearisation (default linear: Kalker's linear creep)",
    )
    cs.set_defaults(func=_cmd_critical_speed)
    ct = sub.add_parser(
        "contact",
        help="wheel–rail contact geometry of a profile pair: table, plots, conicity",
        description="Tabulates the rigid contact geometry of a wheelset with profile WHEEL on "
        "two rails with profile RAIL over its lateral shift (rolling radii, contact angles, "
        "contact positions, curvatures, roll, second points), writes contact_table.csv/"
        ".parquet and the plots, and prints the equivalent conicity (EN 15302) at 1–6 mm. "
        "WHEEL and RAIL: a shipped profile's name (S1002, UIC60; any case), a SIMPACK "
        ".prw/.prr file, or a CSV of y_mm, z_mm.",
    )
    ct.add_argument("wheel", help="wheel profile: S1002, or a .prw / CSV file")
    ct.add_argument("rail", help="rail profile: UIC60, or a .prr / CSV file")
    ct.add_argument("--out", help="results folder (default results/contact-WHEEL-RAIL)")
    ct.add_argument(
        "--setup",
        metavar="TOML",
        help="set-up keys (gauge_mm, gauge_depth_mm, rail_inclination, flange_back_distance_mm, "
        "flange_back_y_mm, nominal_radius_m, second_point_tolerance_mm, roll), top level or "
        "under [contact]; default: the Manchester benchmark's",
    )
    ct.add_argument(
        "--y-max", type=float, default=12.0, metavar="MM", help="largest shift (default 12 mm)"
    )
    ct.add_argument("--step", type=float, default=0.1, metavar="MM", help="step (default 0.1 mm)")
    ct.add_argument("--no-plots", action="store_true", help="skip the PNG pictures")
    ct.set_defaults(func=_cmd_contact)
    tr = sub.add_parser(
        "track",
        help="a seeded FRA track-irregularity realisation: CSV and plots",
        description="Draws vertical profile, alignment, cross-level and gauge irregularities "
        "of an FRA track class (1 worst … 6 best) by a seeded random-phase sum of its PSDs, "
        "writes track_irregularity.csv (s_m and the four quantities in mm, the format "
        "wedgerig reads back as measured geometry) and track_irregularity.png, and prints "
        "each quantity's rms against the FRA spectrum's over the band.",
    )
    tr.add_argument("track_class", type=int, metavar="CLASS", help="FRA track class 1–6")
    tr.add_argument("--length", type=float, default=1000.0, metavar="M", help="default 1000 m")
    tr.add_argument("--step", type=float, default=0.25, metavar="M", help="default 0.25 m")
    tr.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    tr.add_argument("--wavelength-min", type=float, default=1.5, metavar="M", help="default 1.5 m")
    tr.add_argument(
        "--wavelength-max", type=float, default=300.0, metavar="M", help="default 300 m"
    )
    tr.add_argument("--out", help="results folder (default results/track-fraCLASS)")
    tr.add_argument("--no-plots", action="store_true", help="skip the PNG picture")
    tr.set_defaults(func=_cmd_track)
    fm = sub.add_parser(
        "fmu",
        help="export the scenario's wedge suspension as an FMI 2.0 Co-Simulation FMU",
        description="Writes one bogie's wedge suspension (four wedges, their contacts and "
        "springs, the bolster nests) as an FMU: inputs the poses and velocities of the host's "
        "bolster and side frames, outputs the forces and moments on them (docs/model.md).",
    )
    fm.add_argument("scenario", nargs="?", default=None, help="shipped scenario name or TOML file")
    fm.add_argument("-o", "--output", metavar="FILE.fmu", help="the FMU (default NAME.fmu)")
    fm.set_defaults(func=_cmd_fmu)
    d = sub.add_parser("defaults", help="print the full default scenario (TOML)")
    d.set_defaults(func=_cmd_defaults)
    ls = sub.add_parser("list", help="list the shipped scenarios")
    ls.set_defaults(func=_cmd_list)
    st = sub.add_parser(
        "study",
        help="run a design study (a sweep of scenario keys) in parallel",
        description="Run every case of a study not yet finished in OUT (an interrupted study "
        "resumes), in parallel, then write metrics.parquet/.csv and overlay plots. Without "
        "NAME, list the shipped studies.",
    )
    st.add_argument("study", nargs="?", default=None, help="shipped study name or TOML file")
    st.add_argument("--out", help="results folder (default results/study-NAME)")
    st.add_argument("--workers", type=int, help="processes on this machine (default: all cores)")
    st.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on this Dask scheduler (tcp://host:8786)"
    )
    st.add_argument("--dry-run", action="store_true", help="list and validate the cases only")
    st.add_argument("--quiet", action="store_true", help="no progress bar")
    st.set_defaults(func=_cmd_study)
    return p


def _on_sigterm(signum: int, _frame) -> None:
    from .run import Terminated

    raise Terminated(signum)


def main(argv: list[str] | None = None) -> int:
    """Runs the command line; returns the exit status (see the module docstring)."""
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        # `wedgerig` alone runs the baseline, like `wedgerig run`
        args = parser.parse_args(["run", *argv])
    # SIGTERM stops a run like Ctrl-C does (only in the main thread: not when embedded)
    previous = None
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:
        pass
    try:
        return args.func(args)
    except Exception as e:
        from .scenario import ScenarioError

        if isinstance(e, ScenarioError):
            # refused input (also the engine's own model checks, via run.simulate)
            print(f"wedgerig: {_one_line(e)}", file=sys.stderr)
            return 2
        # a bug or an environment problem: one line, the traceback only for developers
        if os.environ.get("WEDGERIG_DEBUG"):
            raise
        print(
            f"wedgerig: failed: {type(e).__name__}: {_one_line(e)} "
            "(set WEDGERIG_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return 1
    except BaseException as e:
        from .run import Terminated

        if not isinstance(e, (KeyboardInterrupt, Terminated)):
            raise
        # a signal outside the integration (start-up, writing): one line, no traceback
        why = "SIGTERM" if isinstance(e, Terminated) else "SIGINT"
        print(f"wedgerig: interrupted ({why})", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _one_line(e: BaseException) -> str:
    # an exception's message on one line
    return " ".join(str(e).split()) or type(e).__name__


if __name__ == "__main__":
    raise SystemExit(main())
