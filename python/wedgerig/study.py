"""Design studies: many rig runs that differ in a few scenario keys, run in parallel.

A study file names one or more base scenarios and the keys to sweep. Every combination is one
*case*: its scenario is the base, then the study's ``[overrides]``, then the case's values.
``wedgerig study NAME|FILE`` (and ``run_study``) builds and validates every case before the
first one runs, runs them over the machine's cores (a process pool) or on a Dask cluster
(``--scheduler ADDRESS``), writes each case's folder as soon as it finishes, and at the end
writes a metrics table with one row per case and one overlay plot per base scenario (the
paper's Figs. 10-13). The shipped studies are in ``wedgerig/studies/`` (``list_studies()``).

Study file (TOML)
-----------------
::

    name = "wedge-angle"             # optional; default: the file stem
    description = "..."              # optional, one line
    title = "Effects of wedge angle" # optional, for the plot titles; default: name
    bases = ["vertical-unloaded", "lateral-unloaded"]   # or: base = "vertical-unloaded"

    [overrides]                      # optional: set in every case, before the swept values
    excitation.cycles = 4
    excitation.discard_cycles = 1

    [[sweep]]                        # one axis of the design
    wedge.angle_deg = [30.0, 45.0, 60.0]
    labels = ["A: 30°", "B: 45°", "C: 60°"]   # optional, one per value

- **Bases** are shipped scenario names (``wedgerig list``) or scenario files; a relative path
  is looked up next to the study file first, then from the working directory.
- **Keys** are the dotted scenario keys of the scenario files, units in the names
  (``wedgerig defaults``). ``wedge.angle_deg = ...`` (a TOML dotted key), ``"wedge.angle_deg"
  = ...`` (quoted) and ``[sweep.wedge]`` / ``[overrides.wedge]`` sub-tables mean the same.
- **Values** of a swept key are a list, or a range table:

  - ``{start = 30, stop = 60, num = 3}``: ``num`` evenly spaced values, both ends included;
  - ``{start = 30, stop = 60, step = 15}``: start, start + step, ... up to stop (included
    when it falls on the grid, to 1e-9 of a step).

  Integer ``start``/``stop``/``step`` give integers (for integer keys such as
  ``excitation.cycles``); other values are rounded to 12 significant digits, so a range gives
  0.3 rather than 0.30000000000000004.
- **Zipped keys**: several keys in one ``[[sweep]]`` block change together, value i of each
  in case i; their lists must have the same length. For example both μ of one interface::

      [[sweep]]
      contact.wedge_side_frame.mu_static = [0.225, 0.30, 0.375]
      contact.wedge_side_frame.mu_sliding = [0.1875, 0.25, 0.3125]

- **Grids**: several ``[[sweep]]`` blocks combine full-factorially; the first block varies
  slowest. The bases are the outermost loop. Without any ``[[sweep]]`` block a study has one
  case per base.
- **Labels**: ``labels`` (one per value) names a block's values; a case's label joins the
  labels of its blocks with ", ". A block without labels is labelled by its values
  (``angle_deg=30``, the last part of each key). Labels are the legends of the overlay plots.
- A key may be swept by one block only, and not be swept and overridden at once.

Every case is validated with ``load_scenario`` + ``Scenario.replace`` when the study is loaded.
A bad study file or value raises ``StudyError`` (a ``ScenarioError``) naming the study file,
the case (its number, base and values) and the key, with the scenario loader's explanation::

    study 'my.toml': case 3 of 6 (base 'vertical-unloaded', wedge.angle_deg = 95.0): key
    'wedge.angle_deg' = 95.0 is out of range: allowed 0 < value < 90 (deg)

Cases and their ids
-------------------
A case id is ``<base>__<leaf>=<value>[_<leaf>=<value>...]__<hash>``, e.g.
``vertical-unloaded__angle_deg=30__4f0c2b9a1e``. The hash is the first 10 hex digits of the
SHA-256 of the fully resolved scenario and the wedgerig version, so the same study gives the
same ids at every load (and on every machine), and anything that changes what a case computes
(an override, a changed default, another release) gives it a new id: a resumed study never
reuses a result of other inputs. (An editable install keeps its version while its code
changes: delete the case folders after changing the engine there.)

Results (OUT, default ``results/study-NAME``)
---------------------------------------------
- ``cases/<id>/``: ``metrics.json``, ``timeseries.parquet``, ``scenario.toml`` of each case
  (``run.write_results`` without plots), written as soon as the case finishes, into a
  temporary folder that is renamed when complete (by the pool worker that ran the case; on
  Dask by this process). A folder that exists is a finished case.
- ``metrics.parquet`` and ``metrics.csv``: one row per case, in study order: ``study``,
  ``case`` (the id), ``label``, ``base``, one column per swept key (dotted name, the
  validated value), the metrics of metrics.json flattened (``solver`` statistics as
  ``solver_steps``, ``solver_rejected_steps``, ...), ``status`` ("ok", "failed" or
  "timeout") and ``error``.
- ``overlay_<base>.png``: steady loops of every finished case of that base on the same axes,
  force against displacement and against velocity (``plots.plot_overlay``; drawn by one of
  the pool's workers when the study ran on the local pool).
- ``ride_<base>.png`` for a wagon base on irregular track: Sperling's Wz, ΔQ/Q and the 2 m
  Y/Q against speed, one line per combination of the other swept values, derailed runs
  marked (``plots.plot_ride_vs_speed``).
- ``hunting_<base>.png`` instead for a wagon base (``assembly = "wagon"``): each finished
  case's sway against its track speed and the bracket of the critical speed
  (``critical.bracket_of``); a wheelset base draws nothing.
- ``errors/<id>.txt``: the traceback of a case that raised.
- ``study.toml``: the study file as run.

Resuming, failures, determinism
-------------------------------
- Rerunning the same study into the same OUT (after Ctrl-C, ``kill -9``, a lost machine)
  runs only the cases without a folder; finished cases are neither recomputed nor rewritten.
- Ctrl-C (or SIGTERM under the CLI) stops the study within a second: the pool's workers are
  terminated (or the Dask tasks cancelled), the cases they were running leave no folder
  (a case interrupted in this process, ``workers=1``, is not recorded either), and
  ``run_study`` raises KeyboardInterrupt (``run.Terminated``); ``wedgerig study`` prints one
  line and exits with status 130.
- A case that uses up ``solver.max_wall_s`` is a result like a numerical failure: status
  "timeout", its samples up to then written, not rerun.
- The local pool's workers are forked from a fork server that imports numpy, pandas and the
  engine once for all of them (``_WORKER_MODULES``), and the pool is kept for the next
  ``run_study`` of the same process (starting it costs about as much as a case);
  ``shutdown_pools()`` stops it, and it stops when the process exits.
- A run that fails numerically or stalls (``RunResult.error``) is a result: its folder is
  written with the samples up to the failure and status "failed", and it is not rerun
  (delete its folder to rerun it). A case that raises (any exception, or a worker process
  lost three times) is recorded in the table with status "failed" and ``error`` "Type:
  message", its traceback in ``errors/<id>.txt``; it has no folder, so the next run tries it
  again. Either way the other cases go on.
- On a Dask cluster the workers only compute: each returns its channels and metrics, and this
  process writes every file, so the workers need wedgerig installed but no shared disk. Dask
  reruns the tasks of a lost worker itself.
- A case runs the same ``simulate`` call in a pool process, a Dask worker or this process, so
  it gives the same metrics everywhere (``wall_time`` and ``real_time_factor`` excepted).
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import signal
import threading
import time
import tomllib
import traceback
import uuid
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .scenario import Scenario, ScenarioError, load_scenario

if TYPE_CHECKING:  # imported where used: a pool worker loading this module stays light
    import pandas as pd

#: folder of the shipped study files
STUDY_DIR = Path(__file__).resolve().parent / "studies"

#: keys of a study file's top level
TOP_KEYS = ("name", "description", "title", "base", "bases", "overrides", "sweep")
#: keys of a range table
RANGE_KEYS = ("start", "stop", "num", "step")
#: most values one range may give
MAX_RANGE = 100_000
#: times a case is tried when its pool worker process dies under it
MAX_ATTEMPTS = 3
#: timing metrics, the only ones that differ between two runs of the same case
TIMING_METRICS = ("wall_time", "real_time_factor")


class StudyError(ScenarioError):
    """Invalid study input. The message names the study file, the case and the key; ``file``
    is the study file, ``key`` and ``value`` the offending scenario key and value (if any),
    ``case`` the case's description (if any)."""

    def __init__(
        self, message: str, *, file: str = "", key: str = "", value: Any = None, case: str = ""
    ):
        super().__init__(message, file=file, key=key, value=value)
        self.case = case


@dataclass(frozen=True)
class Case:
    """One run of a study.

    Attributes:
        id: stable id, also the name of its results folder (``cases/<id>``).
        label: legend text (from the study's labels, or the values).
        base: the base scenario as the study names it.
        values: swept key -> validated value, for this case.
        overrides: every key changed on the base: the study's overrides, then ``values``.
        scenario: the validated scenario to run.
        index: position in the study (0-based).
    """

    id: str
    label: str
    base: str
    values: dict[str, Any]
    overrides: dict[str, Any]
    scenario: Scenario = field(repr=False)
    index: int = 0


@dataclass(frozen=True)
class Study:
    """An expanded, validated study (``load_study``).

    Attributes:
        name: study name (output folder ``results/study-NAME``).
        source: where it came from: a shipped study name or a file path.
        description, title: from the file (title defaults to the name).
        bases: the base scenarios, as named in the file.
        keys: the swept keys, in file order.
        overrides: keys set in every case (the file's, then those given to ``load_study``).
        cases: the cases, in run order.
        text: the study file's text; folder, stem: its folder and file stem.
    """

    name: str
    source: str
    description: str
    title: str
    bases: tuple[str, ...]
    keys: tuple[str, ...]
    overrides: dict[str, Any]
    cases: tuple[Case, ...]
    text: str = field(default="", repr=False)
    folder: Path | None = field(default=None, repr=False)
    stem: str = field(default="study", repr=False)

    def select(self, which: Callable[[Case], bool] | Iterable[str]) -> Study:
        """A study with only some cases: those for which ``which(case)`` is true, or whose id
        is in ``which``. Ids, labels and scenarios stay as they were."""
        if callable(which):
            keep = [c for c in self.cases if which(c)]
        else:
            ids = set(which)
            unknown = ids - {c.id for c in self.cases}
            if unknown:
                raise StudyError(
                    f"study {self.source!r}: no case(s) {sorted(unknown)}", file=self.source
                )
            keep = [c for c in self.cases if c.id in ids]
        return dataclasses.replace(self, cases=tuple(keep))


# ---------------------------------------------------------------------------
# loading and expansion
# ---------------------------------------------------------------------------


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _resolve(source: str | Path) -> tuple[Path, str, str]:
    """-> (file, label for messages, source text)."""
    text = str(source)
    if isinstance(source, str) and not re.search(r"[/\\]|\.toml$", text):
        shipped = STUDY_DIR / f"{text}.toml"
        if shipped.is_file():
            return shipped, shipped.name, text
    path = Path(source)
    if path.is_file():
        return path, text, text
    names = ", ".join(name for name, _ in list_studies()) or "none"
    raise StudyError(
        f"study {text!r}: no such file and no shipped study of that name (shipped: {names})",
        file=text,
    )


def _parse(path: Path, label: str) -> tuple[dict[str, Any], str]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise StudyError(f"study {label!r}: cannot read file: {err}", file=label) from err
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as err:
        raise StudyError(f"study {label!r}: TOML syntax error: {err}", file=label) from err


def _flatten(table: Mapping[str, Any], prefix: str = "", ranges: bool = False) -> dict[str, Any]:
    # nested tables -> dotted keys; with ``ranges`` a table holding range keys is a leaf
    out: dict[str, Any] = {}
    for name, value in table.items():
        dotted = f"{prefix}.{name}" if prefix else name
        if isinstance(value, dict) and value and not (ranges and value.keys() & set(RANGE_KEYS)):
            out.update(_flatten(value, dotted, ranges))
        else:
            out[dotted] = value
    return out


def _range(spec: Mapping[str, Any], where: str, label: str, key: str) -> list:
    """Values of a range table {start, stop, num} or {start, stop, step}."""

    def bad(why: str) -> StudyError:
        return StudyError(
            f"{where}: bad range {spec!r}: {why}", file=label, key=key, value=dict(spec)
        )

    unknown = [k for k in spec if k not in RANGE_KEYS]
    if unknown:
        raise bad(f"unknown key(s) {unknown}; a range has start, stop and num or step")
    if "start" not in spec or "stop" not in spec:
        raise bad("needs start and stop")
    if ("num" in spec) == ("step" in spec):
        raise bad("give exactly one of num and step")
    start, stop = spec["start"], spec["stop"]
    if not (_is_number(start) and _is_number(stop)):
        raise bad("start and stop must be numbers")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise bad("start and stop must be finite")
    ints = isinstance(start, int) and isinstance(stop, int)
    if "num" in spec:
        num = spec["num"]
        if not isinstance(num, int) or isinstance(num, bool) or not 1 <= num <= MAX_RANGE:
            raise bad(f"num must be an integer from 1 to {MAX_RANGE}")
        if num == 1:
            values: list = [start]
        else:
            ints = ints and (stop - start) % (num - 1) == 0
            if ints:
                values = [start + (stop - start) // (num - 1) * i for i in range(num)]
            else:
                values = [start + (stop - start) * i / (num - 1) for i in range(num)]
                values[-1] = stop
    else:
        step = spec["step"]
        if not _is_number(step) or not math.isfinite(step) or step == 0:
            raise bad("step must be a finite number other than 0")
        if (stop - start) * step < 0:
            raise bad("step goes away from stop")
        n = math.floor((stop - start) / step + 1e-9) + 1
        if n > MAX_RANGE:
            raise bad(f"gives {n} values, more than {MAX_RANGE}")
        ints = ints and isinstance(step, int)
        values = [start + i * step for i in range(n)]
    if not ints:
        values = [float(f"{float(v):.12g}") for v in values]
    return values


@dataclass
class _Axis:
    keys: list[str]
    values: list[list[Any]]  # per key, the list of values
    labels: list[str] | None

    def __len__(self) -> int:
        return len(self.values[0])


def _axes(sweep: Any, label: str) -> list[_Axis]:
    """Parse the [[sweep]] blocks."""
    if isinstance(sweep, dict):
        sweep = [sweep]
    if not isinstance(sweep, list) or not all(isinstance(b, dict) for b in sweep):
        raise StudyError(
            f"study {label!r}: key 'sweep' must be [[sweep]] tables of keys to sweep", file=label
        )
    axes: list[_Axis] = []
    for i, block in enumerate(sweep):
        where = f"study {label!r}: [[sweep]] block {i + 1}"
        block = dict(block)
        labels = block.pop("labels", None)
        flat = _flatten(block, ranges=True)
        if not flat:
            raise StudyError(f"{where}: no key to sweep", file=label)
        keys, values = [], []
        for key, spec in flat.items():
            here = f"{where}, key {key!r}"
            if isinstance(spec, list):
                if not spec:
                    raise StudyError(f"{here}: empty list of values", file=label, key=key)
                vals = list(spec)
            elif isinstance(spec, dict) and spec:
                vals = _range(spec, here, label, key)
            else:
                raise StudyError(
                    f"{here} = {_fmt(spec)}: expected a list of values or a range table "
                    "{start = ..., stop = ..., num = ...} (or step = ...)",
                    file=label,
                    key=key,
                    value=spec,
                )
            keys.append(key)
            values.append(vals)
        lengths = {k: len(v) for k, v in zip(keys, values, strict=True)}
        if len(set(lengths.values())) > 1:
            raise StudyError(
                f"{where}: keys changing together (zipped) need the same number of values, "
                f"got {lengths}",
                file=label,
                key=keys[0],
            )
        if labels is not None:
            n = len(values[0])
            if (
                not isinstance(labels, list)
                or len(labels) != n
                or not all(isinstance(x, str) for x in labels)
            ):
                raise StudyError(
                    f"{where}: 'labels' must be a list of {n} strings, one per value, got "
                    f"{_fmt(labels)}",
                    file=label,
                    key="labels",
                    value=labels,
                )
        axes.append(_Axis(keys, values, labels))
    seen: dict[str, int] = {}
    for i, ax in enumerate(axes):
        for key in ax.keys:
            if key in seen:
                raise StudyError(
                    f"study {label!r}: key {key!r} is swept by [[sweep]] blocks "
                    f"{seen[key] + 1} and {i + 1}; zip keys in one block instead",
                    file=label,
                    key=key,
                )
            seen[key] = i
    return axes


def _resolve_base(base: str, folder: Path | None) -> str | Path:
    # a shipped name as is; a relative file next to the study file first
    if folder is not None and re.search(r"[/\\]|\.toml$", base):
        here = folder / base
        if not Path(base).is_absolute() and here.is_file():
            return here
    return base


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=+-]+", "_", text).strip("_")


def _base_name(base: str) -> str:
    # folder-friendly name of a base: the shipped name or the file stem
    return _slug(Path(base).stem if re.search(r"[/\\]|\.toml$", base) else base) or "base"


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        return "[" + ",".join(_short(v) for v in value) + "]"
    return str(value)


def _digest(sc: Scenario) -> str:
    # the resolved scenario and the version that computes it: a resume after an upgrade
    # recomputes rather than mixing results of two engines
    from . import __version__

    text = json.dumps(sc.data, sort_keys=True, separators=(",", ":")) + "|" + __version__
    return hashlib.sha256(text.encode()).hexdigest()[:10]


def _strip(message: str) -> str:
    # the loader's message without its "scenario '<code>': " prefix
    return re.sub(r"^scenario '<code>': ", "", message)


def load_study(source: str | Path | Study, overrides: Mapping[str, Any] | None = None) -> Study:
    """Load a study file, expand it into cases and validate every case.

    Args:
        source: a shipped study name (``list_studies()``), a path to a study file, or a Study
            (returned as is unless ``overrides`` are given).
        overrides: dotted scenario keys set in every case on top of the file's ``[overrides]``
            (e.g. ``{"excitation.cycles": 2, "excitation.discard_cycles": 1}`` to shorten).

    Raises:
        StudyError: unreadable file, TOML syntax, unknown top-level key, bad sweep or range,
            bad base scenario, or a case whose scenario does not validate (the message names
            the study file, the case and the key).
    """
    if isinstance(source, Study):
        if not overrides:
            return source
        # again from its text, with more overrides; the same cases (by position)
        keep = {c.index for c in source.cases}
        spec = tomllib.loads(source.text)
        label = source.source
        extra = {**source.overrides, **overrides}
        new = _expand(spec, source.text, label, source.source, source.folder, source.stem, extra)
        return dataclasses.replace(new, cases=tuple(c for c in new.cases if c.index in keep))
    path, label, source_text = _resolve(source)
    spec, text = _parse(path, label)
    return _expand(spec, text, label, source_text, path.parent, path.stem, overrides or {})


def _expand(
    spec: dict[str, Any],
    text: str,
    label: str,
    source_text: str,
    base_dir: Path | None,
    stem: str,
    extra: Mapping[str, Any],
) -> Study:
    for key in spec:
        if key not in TOP_KEYS:
            close = difflib.get_close_matches(key, TOP_KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise StudyError(
                f"study {label!r}: unknown key {key!r}{hint}; allowed: {', '.join(TOP_KEYS)}",
                file=label,
                key=key,
            )
    name = spec.get("name", stem)
    for key in ("name", "description", "title"):
        if key in spec and not isinstance(spec[key], str):
            raise StudyError(
                f"study {label!r}: key {key!r} = {_fmt(spec[key])} must be a string",
                file=label,
                key=key,
            )
    if not name.strip():
        raise StudyError(f"study {label!r}: key 'name' must not be empty", file=label, key="name")
    # bases
    if "base" in spec and "bases" in spec:
        raise StudyError(
            f"study {label!r}: give 'base' or 'bases', not both", file=label, key="bases"
        )
    bases = spec.get("bases", spec.get("base"))
    which = "bases" if "bases" in spec else "base"
    if bases is None:
        raise StudyError(
            f'study {label!r}: no base scenario: set base = "NAME" or bases = [...]',
            file=label,
            key="bases",
        )
    if isinstance(bases, str):
        bases = [bases]
    if not isinstance(bases, list) or not bases or not all(isinstance(b, str) for b in bases):
        raise StudyError(
            f"study {label!r}: key {which!r} = {_fmt(bases)} must be a scenario name or file, "
            "or a non-empty list of them",
            file=label,
            key=which,
            value=bases,
        )
    if len(set(bases)) != len(bases):
        raise StudyError(f"study {label!r}: a base is listed twice: {bases}", file=label)
    names = [_base_name(b) for b in bases]
    if len(set(names)) != len(names):
        raise StudyError(
            f"study {label!r}: bases {bases} do not have distinct names ({names})", file=label
        )
    # overrides
    ov = spec.get("overrides", {})
    if not isinstance(ov, dict):
        raise StudyError(
            f"study {label!r}: 'overrides' must be a table [overrides] of scenario keys",
            file=label,
            key="overrides",
        )
    overrides = {**_flatten(ov), **dict(extra)}
    axes = _axes(spec.get("sweep", []), label)
    keys = [k for ax in axes for k in ax.keys]
    for key in keys:
        if key in overrides:
            raise StudyError(
                f"study {label!r}: key {key!r} is both swept and in [overrides]",
                file=label,
                key=key,
            )
    # the bases, with the overrides applied
    based: list[Scenario] = []
    for base in bases:
        try:
            sc = load_scenario(_resolve_base(base, base_dir))
        except ScenarioError as e:
            raise StudyError(
                f"study {label!r}: base {base!r}: {e}", file=label, key=e.key, value=e.value
            ) from e
        try:
            sc = sc.replace(overrides) if overrides else sc
        except ScenarioError as e:
            raise StudyError(
                f"study {label!r}: [overrides] on base {base!r}: {_strip(str(e))}",
                file=label,
                key=e.key,
                value=e.value,
            ) from e
        based.append(sc)
    # every combination: bases outermost, then the blocks, the first slowest
    combos = list(itertools.product(*(range(len(ax)) for ax in axes)))
    total = len(bases) * len(combos)
    cases: list[Case] = []
    ids: dict[str, int] = {}
    for b, (base, sc0) in enumerate(zip(bases, based, strict=True)):
        for c, combo in enumerate(combos):
            n = b * len(combos) + c
            values = {
                key: ax.values[j][i]
                for ax, i in zip(axes, combo, strict=True)
                for j, key in enumerate(ax.keys)
            }
            what = ", ".join([f"base {base!r}"] + [f"{k} = {_fmt(v)}" for k, v in values.items()])
            desc = f"case {n + 1} of {total} ({what})"
            try:
                sc = sc0.replace(values) if values else sc0
            except ScenarioError as e:
                raise StudyError(
                    f"study {label!r}: {desc}: {_strip(str(e))}",
                    file=label,
                    key=e.key,
                    value=e.value,
                    case=desc,
                ) from e
            canon = {k: sc.get(k) for k in values}
            parts = []
            for ax, i in zip(axes, combo, strict=True):
                if ax.labels is not None:
                    parts.append(ax.labels[i])
                else:
                    parts.append(
                        ", ".join(f"{k.rsplit('.', 1)[-1]}={_short(canon[k])}" for k in ax.keys)
                    )
            case_label = ", ".join(parts) if parts else names[b]
            slug = _slug("_".join(f"{k.rsplit('.', 1)[-1]}={_short(v)}" for k, v in canon.items()))
            cid = "__".join(x for x in (names[b], slug[:100], _digest(sc)) if x)
            if cid in ids:
                raise StudyError(
                    f"study {label!r}: {desc} is the same run as case {ids[cid] + 1} "
                    f"(id {cid!r}); a value is listed twice",
                    file=label,
                    case=desc,
                )
            ids[cid] = n
            cases.append(
                Case(
                    id=cid,
                    label=case_label,
                    base=base,
                    values=canon,
                    overrides={**{k: sc.get(k) for k in overrides}, **canon},
                    scenario=sc,
                    index=n,
                )
            )
    return Study(
        name=name,
        source=source_text,
        description=spec.get("description", ""),
        title=spec.get("title", name),
        bases=tuple(bases),
        keys=tuple(keys),
        overrides={k: based[0].get(k) for k in overrides},
        cases=tuple(cases),
        text=text,
        folder=base_dir,
        stem=stem,
    )


def list_studies() -> list[tuple[str, str]]:
    """(name, description) of each shipped study file, sorted by name."""
    out = []
    for path in sorted(STUDY_DIR.glob("*.toml")):
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError):
            data = {}
        description = data.get("description", "")
        out.append((path.stem, description if isinstance(description, str) else ""))
    return out


# ---------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------


def _run_case(scenario: Scenario) -> dict[str, Any]:
    """Run one case (in a pool process, a Dask worker or this process). Returns the metrics,
    the error of a run that stopped, the channels; or the exception of a case that raised."""
    from . import __version__

    try:
        from .run import simulate

        r = simulate(scenario)
        if r.status == "interrupted":
            # Ctrl-C / SIGTERM in this process: not a result; the study stops, the case is
            # run again by the next study run
            raise KeyboardInterrupt(r.error)
        return {
            "metrics": r.metrics,
            "error": r.error,
            "status": r.status,
            "channels": r.channels,
            "version": __version__,
        }
    except Exception as e:  # recorded as a failed case; the study goes on
        return {
            "exception": f"{type(e).__name__}: {e}",
            "traceback": traceback.format_exc(),
            "version": __version__,
        }


def _run_case_to(scenario: Scenario, folder: str) -> dict[str, Any]:
    """``_run_case`` in a local pool process, which shares this machine's disk: the worker
    writes the case's files (``run.write_results`` without plots) into ``folder`` itself, in
    parallel with the other workers, and returns the payload without the channels and with
    ``written`` = folder; the parent only renames the folder into place."""
    payload = _run_case(scenario)
    if "exception" in payload:
        return payload
    from .run import RunResult, write_results

    result = RunResult(
        scenario=scenario,
        rig=None,  # type: ignore[arg-type]  # not needed without plots
        channels=payload.pop("channels"),
        metrics=dict(payload["metrics"]),
        stats=dict(payload["metrics"].get("solver", {})),
        error=payload["error"],
        status=payload.get("status", "ok"),
    )
    try:
        write_results(result, folder, plots=False)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    payload["written"] = folder
    return payload


def _pool_init(parent: int) -> None:
    # Ctrl-C is the parent's to handle: it stops the pool and keeps what is finished
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # a parent killed with SIGKILL cannot stop its workers: they stop themselves
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _watch_parent(parent: int) -> None:
    # the worker's own parent is the fork server, which outlives a killed study process
    # only briefly: watch the study process itself
    ppid = os.getppid()
    while True:
        time.sleep(0.5)
        if os.getppid() != ppid or not _alive(parent):
            os._exit(1)


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def _clean_temp(cases_dir: Path) -> None:
    # temporary folders of writers that are gone (a killed run)
    for tmp in cases_dir.glob(".tmp-*"):
        m = re.match(r"\.tmp-(\d+)-", tmp.name)
        if m and int(m.group(1)) != os.getpid() and _alive(int(m.group(1))):
            continue
        shutil.rmtree(tmp, ignore_errors=True)


def _finished(case_dir: Path) -> bool:
    meta = case_dir / "metrics.json"
    if not meta.is_file():
        return False
    try:
        json.loads(meta.read_text())
    except (OSError, ValueError):
        # unreadable (disk trouble): run it again
        shutil.rmtree(case_dir, ignore_errors=True)
        return False
    return True


def _write_case(case: Case, payload: dict[str, Any], out: Path) -> None:
    """Write a finished case: its folder (atomically) or, for an exception, errors/<id>.txt."""
    from . import __version__
    from .run import RunResult, write_results

    errors = out / "errors"
    err_file = errors / f"{case.id}.txt"
    written = payload.get("written")
    if "exception" not in payload and payload.get("version") != __version__:
        if written:
            shutil.rmtree(written, ignore_errors=True)
        payload = {
            "exception": f"VersionMismatch: the worker runs wedgerig {payload.get('version')}, "
            f"this process {__version__}",
            "traceback": "",
        }
    if "exception" in payload:
        errors.mkdir(parents=True, exist_ok=True)
        err_file.write_text(f"{payload['exception']}\n\n{payload.get('traceback', '')}")
        return
    cases_dir = out / "cases"
    if written:
        # a pool worker wrote the files already (_run_case_to)
        tmp = Path(written)
    else:
        metrics = dict(payload["metrics"])
        result = RunResult(
            scenario=case.scenario,
            rig=None,  # type: ignore[arg-type]  # not needed without plots
            channels=payload["channels"],
            metrics=metrics,
            stats=dict(metrics.get("solver", {})),
            error=payload["error"],
            status=payload.get("status", "ok"),
        )
        tmp = _temp_folder(cases_dir, case)
        try:
            write_results(result, tmp, plots=False)
        except BaseException:
            # interrupted while writing: leave no half folder behind
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    try:
        os.rename(tmp, cases_dir / case.id)
    except OSError:
        # finished meanwhile by another run into the same folder: keep that one
        shutil.rmtree(tmp, ignore_errors=True)
        if not _finished(cases_dir / case.id):
            raise
    err_file.unlink(missing_ok=True)


def _temp_folder(cases_dir: Path, case: Case) -> Path:
    # named after this process, the writer of record (see _clean_temp)
    return cases_dir / f".tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}-{case.id}"


def _exception_payload(e: BaseException) -> dict[str, Any]:
    return {
        "exception": f"{type(e).__name__}: {e}",
        "traceback": "".join(traceback.format_exception(e)),
    }


def _run_serial(todo: Sequence[Case], done: Callable[[Case, dict], None]) -> None:
    for case in todo:
        done(case, _run_case(case.scenario))


#: the local process pools, by number of workers: kept for the next study of this process
#: (a worker's start, a fresh interpreter importing numpy, pandas and the engine, costs
#: about as much as a case); dropped when a worker dies or the study is interrupted
_POOLS: dict[int, Any] = {}


#: what every pool worker imports (preloaded by the fork server)
_WORKER_MODULES = ("wedgerig.run", "wedgerig.study", "pandas", "pyarrow.parquet")


def _pool(workers: int):
    """The process pool of ``workers`` workers of this process, started on first use."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    ex = _POOLS.get(workers)
    if ex is None:
        # forkserver: the workers are forked from a fresh single-threaded server process
        # (no fork of this process, which may hold threads: tqdm, Dask), which imports what a
        # case needs once for all of them
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(list(_WORKER_MODULES))
        ex = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=ctx,
            initializer=_pool_init,
            initargs=(os.getpid(),),
        )
        if not _POOLS:
            # stop the kept workers before the interpreter tears its modules down (else the
            # pool's own clean-up can fail noisily at exit)
            import atexit

            atexit.register(shutdown_pools)
        _POOLS[workers] = ex
    return ex


def _drop_pool(workers: int, terminate: bool) -> None:
    """Forget the pool of ``workers`` workers; ``terminate``: stop its processes now."""
    ex = _POOLS.pop(workers, None)
    if ex is None:
        return
    if terminate:
        _silence_manager_thread(ex)
        procs = getattr(ex, "_processes", None) or {}
        for proc in list(procs.values()):
            proc.terminate()
    ex.shutdown(wait=not terminate, cancel_futures=True)


def _silence_manager_thread(ex) -> None:
    # workers terminated under the executor's manager thread ("Thread-1") can make it raise on
    # its way out (a pipe closed under it) and print a traceback after the one-line message of
    # a Ctrl-C (seen rarely, under load): the pool is being dropped with its futures
    # cancelled, so what that one thread raises now is not the user's to read
    import threading

    manager = getattr(ex, "_executor_manager_thread", None)
    if manager is None:
        return
    previous = threading.excepthook

    def hook(args) -> None:
        if args.thread is not manager:
            previous(args)

    threading.excepthook = hook


def shutdown_pools() -> None:
    """Stop the worker processes that ``run_study`` keeps for the next study (they also stop
    when this process exits)."""
    for workers in list(_POOLS):
        _drop_pool(workers, terminate=False)


def _run_pool(
    todo: Sequence[Case], workers: int, done: Callable[[Case, dict], None], cases_dir: Path
) -> None:
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    attempts = dict.fromkeys((c.id for c in todo), 0)
    pending = list(todo)
    while pending:
        ex = _pool(workers)
        try:
            futures = {
                ex.submit(_run_case_to, c.scenario, str(_temp_folder(cases_dir, c))): c
                for c in pending
            }
            pending = []
            for fut in as_completed(futures):
                case = futures[fut]
                try:
                    payload = fut.result()
                except BrokenProcessPool as e:
                    # a worker died (killed, out of memory): run its cases again, a few times,
                    # in a new pool
                    _POOLS.pop(workers, None)
                    attempts[case.id] += 1
                    if attempts[case.id] < MAX_ATTEMPTS:
                        pending.append(case)
                        continue
                    payload = _exception_payload(e)
                    payload["exception"] = (
                        f"WorkerLost: the worker process died {MAX_ATTEMPTS} times running it"
                    )
                except Exception as e:
                    payload = _exception_payload(e)
                done(case, payload)
        except BaseException:
            # Ctrl-C or an error here: stop the workers now, keep what is written
            _POOLS[workers] = ex
            _drop_pool(workers, terminate=True)
            raise
        if pending:
            # the pool broke: let its processes go, the next round starts a new one
            ex.shutdown(wait=True)
        pending.sort(key=lambda c: c.index)


def _run_dask(todo: Sequence[Case], scheduler: Any, done: Callable[[Case, dict], None]) -> None:
    from distributed import Client, as_completed

    own = not isinstance(scheduler, Client)
    if own:
        address = getattr(scheduler, "scheduler_address", scheduler)  # a cluster object
        client = Client(address, set_as_default=False)
    else:
        client = scheduler
    futures = {}
    try:
        for case in todo:
            # the key names the case in the Dask dashboard
            key = f"wedgerig-{case.id}-{uuid.uuid4().hex[:8]}"
            futures[client.submit(_run_case, case.scenario, key=key, pure=False)] = case
        for fut in as_completed(list(futures), loop=client.loop):
            case = futures[fut]
            try:
                payload = fut.result()
            except Exception as e:  # e.g. KilledWorker: its workers kept dying
                payload = _exception_payload(e)
            done(case, payload)
            fut.release()
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        if own:
            client.close()


def _flat_metrics(metrics: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        if key in ("status", "error"):
            continue
        if isinstance(value, Mapping):
            for k, v in value.items():
                out[f"{key}_{k}"] = v
        else:
            out[key] = value
    return out


def _table(study: Study, out: Path, raised: Mapping[str, str]) -> pd.DataFrame:
    import pandas as pd

    rows = []
    for case in study.cases:
        row: dict[str, Any] = {
            "study": study.name,
            "case": case.id,
            "label": case.label,
            "base": case.base,
            **{k: case.values[k] for k in study.keys},
        }
        meta = out / "cases" / case.id / "metrics.json"
        if meta.is_file():
            m = json.loads(meta.read_text())
            row.update(_flat_metrics(m))
            row["status"] = m.get("status", "ok")
            row["error"] = m.get("error")
        else:
            row["status"] = "failed"
            row["error"] = raised.get(case.id, "not run")
        rows.append(row)
    df = pd.DataFrame(rows)
    if not rows:
        df = pd.DataFrame(columns=["study", "case", "label", "base", *study.keys])
    if "status" in df.columns:
        # status and error last
        df = df[[c for c in df.columns if c not in ("status", "error")] + ["status", "error"]]
    return df


def _write_table(df: pd.DataFrame, out: Path) -> None:
    for name in ("metrics.parquet", "metrics.csv"):
        tmp = out / f".tmp-{os.getpid()}-{name}"
        if name.endswith(".parquet"):
            df.to_parquet(tmp, index=False)
        else:
            df.to_csv(tmp, index=False)
        os.replace(tmp, out / name)


def _plot_overlays(study: Study, out: Path, table: pd.DataFrame, pool: Any = None) -> list[Path]:
    """One overlay picture per base (``_plot_overlay_base``). With ``pool`` (a local process
    pool, whose workers share this disk) one of its workers draws them, so that this process
    need not import matplotlib (one task, not one per base: a worker's first picture costs
    the import, more than drawing a base); if that fails they are drawn here (so that the
    error shows)."""
    status = dict(zip(table["case"], table["status"], strict=True)) if len(table) else {}
    ok = {cid for cid, st in status.items() if st == "ok"}
    if pool is not None:
        try:
            return [Path(p) for p in pool.submit(_overlays_of, study, out, ok).result()]
        except Exception:
            pass
    return _overlays_of(study, out, ok)


def _overlays_of(study: Study, out: Path, ok: set[str]) -> list[Path]:
    paths = [_plot_overlay_base(study, out, ok, base) for base in study.bases]
    return [p for p in paths if p is not None]


def _plot_overlay_base(study: Study, out: Path, ok: set[str], base: str) -> Path | None:
    """``overlay_<base>.png``: the steady loops of the finished cases of ``base`` (those
    whose id is in ``ok``), read from their timeseries.parquet; None when there are none."""
    import pandas as pd

    from .metrics import steady_mask
    from .plots import plot_overlay

    mine = [c for c in study.cases if c.base == base]
    if mine and mine[0].scenario.data["assembly"] == "wagon":
        if mine[0].scenario.data["track"]["curve"] != "none":
            # a curving study: its cases are the metrics table's rows
            return None
        if mine[0].scenario.data["track"]["irregularity"] != "none":
            return _plot_ride_base(study, out, base)
        if any(k in EVENT_AMPLITUDES for c in mine for k in c.values):
            return _plot_lockup_base(study, out, base)
        return _plot_hunting_base(study, out, base, ok)
    if mine and mine[0].scenario.data["assembly"] != "rig":
        return None
    columns = ["time_s", "drive_disp_m", "drive_vel_m_s", "contact_force_n"]
    dfs: dict[str, pd.DataFrame] = {}
    masks: dict[str, Any] = {}
    deltas: dict[str, float] = {}
    for case in study.cases:
        ts = out / "cases" / case.id / "timeseries.parquet"
        if case.base != base or case.id not in ok or not ts.is_file():
            continue
        label = case.label if case.label not in dfs else f"{case.label} [{case.id}]"
        df = pd.read_parquet(ts, columns=columns)
        ex = case.scenario.data["excitation"]
        start = ex["settle_time_s"] + ex["dwell_time_s"]
        dfs[label] = df
        masks[label] = steady_mask(
            df["time_s"].to_numpy(),
            start,
            ex["frequency_hz"],
            ex["cycles"],
            ex["discard_cycles"],
        )
        vertical = ex["direction"] == "vertical"
        deltas[label] = ex["delta_initial_mm"] * 1e-3 if vertical else 0.0
    if not dfs:
        return None
    d = set(deltas.values())
    return plot_overlay(
        dfs,
        out / f"overlay_{_base_name(base)}.png",
        f"{study.title}: {base}",
        steady_masks=masks,
        delta_initial_m=d.pop() if len(d) == 1 else deltas,
    )


def _plot_ride_base(study: Study, out: Path, base: str) -> Path | None:
    """``ride_<base>.png`` of a wagon base on irregular track: ride and safety against the
    track speed (``plots.plot_ride_vs_speed``), one line per combination of the other swept
    values (e.g. an FRA class), derailed runs marked; None without finished cases."""
    from .plots import plot_ride_vs_speed

    groups: dict[str, list[dict]] = {}
    for case in study.cases:
        f = out / "cases" / case.id / "metrics.json"
        if case.base != base or not f.is_file():
            continue
        m = json.loads(f.read_text())
        others = {k: v for k, v in case.values.items() if k != "track.speed_kmh"}
        key = ", ".join(f"{k.split('.')[-1]} {v}" for k, v in others.items()) or base
        row = {"speed_kmh": case.scenario.data["track"]["speed_kmh"], **m}
        groups.setdefault(key, []).append(row)
    if not groups:
        return None
    return plot_ride_vs_speed(groups, out / f"ride_{_base_name(base)}.png", study.title)


#: the swept keys that make a wagon study a lock-up map (``lockup_<base>.png``)
EVENT_AMPLITUDES = ("track.twist_mm", "track.dip_mm")


def _plot_lockup_base(study: Study, out: Path, base: str) -> Path | None:
    """``lockup_<base>.png`` of a wagon base whose study sweeps a twist's or dip's amplitude
    (``EVENT_AMPLITUDES``): the wheel unloading, the wedges locked and how far the column and
    sloped faces slid, against the amplitude, one line per combination of the other swept
    values (e.g. a friction set; ``plots.plot_lockup_vs_amplitude``); None without finished
    cases."""
    from .plots import plot_lockup_vs_amplitude

    groups: dict[str, list[dict]] = {}
    xlabel = ""
    for case in study.cases:
        f = out / "cases" / case.id / "metrics.json"
        key = next((k for k in EVENT_AMPLITUDES if k in case.values), None)
        if case.base != base or key is None or not f.is_file():
            continue
        xlabel = key.split(".")[-1].replace("_mm", ", mm")
        m = json.loads(f.read_text())
        parts = [p for p in case.label.split(", ") if not p.startswith(key.split(".")[-1] + "=")]
        groups.setdefault(", ".join(parts) or base, []).append(
            {"amplitude_mm": case.values[key], **m}
        )
    if not groups:
        return None
    return plot_lockup_vs_amplitude(
        groups, out / f"lockup_{_base_name(base)}.png", f"{study.title}: {base}", xlabel
    )


def _plot_hunting_base(study: Study, out: Path, base: str, ok: set[str]) -> Path | None:
    """``hunting_<base>.png`` of a wagon base: each finished case's hunting amplitude
    (``hunting_amplitude_m``, the last window's sway) against its track speed, the runs that
    did not end "ok" (left their contact table, or stalled) as crosses, the middle of the
    bracket of the critical speed (``critical.bracket_of``) as a line when the speeds bracket
    it; None without cases. A study that sweeps other keys beside the speed (a parameter
    set per line, as ``wedge-warp-critical-speed``) draws one line per set, each with its
    own bracket in the legend."""
    from .critical import bracket_of
    from .plots import plot_amplitude_vs_speed, plot_hunting_groups

    groups: dict[str, list] = {}
    for case in study.cases:
        f = out / "cases" / case.id / "metrics.json"
        if case.base != base or not f.is_file():
            continue
        m = json.loads(f.read_text())
        if "hunting_amplitude_m" not in m:
            continue
        v = case.scenario.data["track"]["speed_kmh"]
        row = (v, m["hunting"], m["hunting_amplitude_m"], case.id not in ok)
        groups.setdefault(_set_label(case), []).append(row)
    if not groups:
        return None

    def middle(rows) -> float | None:
        try:
            b = bracket_of([(v, h, a, 0.0) for v, h, a, _ in rows])
        except ValueError:
            return None
        return 0.5 * (b.settles_kmh + b.hunts_kmh)

    path = out / f"hunting_{_base_name(base)}.png"
    if len(groups) > 1:
        # one line per parameter set, its bracket's middle in the legend
        series = {k: sorted(rows) for k, rows in groups.items()}
        return plot_hunting_groups(
            {
                k: ([r[0] for r in rows], [r[2] for r in rows], [r[3] for r in rows], middle(rows))
                for k, rows in series.items()
            },
            path,
            f"{study.title}: {base}",
        )
    rows = sorted(next(iter(groups.values())))
    return plot_amplitude_vs_speed(
        [r[0] for r in rows],
        [r[2] for r in rows],
        ["failed" if r[3] else "ok" for r in rows],
        path,
        f"{study.title}: {base}",
        middle(rows),
        line_label="bracket of the critical speed (middle)",
        ylabel="sway (last window), mm",
    )


def _set_label(case: Case) -> str:
    """A case's parameter set: its swept values but the track speed, as the study labels
    them ("" when only the speed is swept)."""
    others = {k: v for k, v in case.values.items() if k != "track.speed_kmh"}
    if not others:
        return ""
    parts = [p for p in case.label.split(", ") if not p.startswith("speed_kmh=")]
    return ", ".join(parts) or ", ".join(f"{k.split('.')[-1]}={v}" for k, v in others.items())


def default_out(study: Study) -> Path:
    """The default results folder of a study: ``results/study-NAME``."""
    return Path("results") / f"study-{_slug(study.name)}"


def run_study(
    study: str | Path | Study,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Run every case of a study that is not finished in ``out`` yet; return the metrics table.

    Args:
        study: a Study, a shipped study name or a study file (see ``load_study``).
        out: results folder; default ``results/study-NAME``.
        workers: processes on this machine (default: the usable cores; 1 runs the cases in
            this process). Ignored with ``scheduler``.
        scheduler: run on a Dask cluster instead: a scheduler address ("tcp://host:8786"), a
            ``distributed.Client`` (kept open) or a cluster object (e.g. ``LocalCluster``).
        progress: show a progress bar counting cases (on a terminal).

    Returns:
        The table also written to ``metrics.parquet`` / ``metrics.csv``: one row per case, in
        study order (columns in the module docstring).

    Raises:
        StudyError: the study does not load or validate (before anything runs).
        KeyboardInterrupt: interrupted; the finished cases are kept, rerun to resume.
    """
    from tqdm import tqdm

    st = study if isinstance(study, Study) else load_study(study)
    out = Path(out) if out is not None else default_out(st)
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    cases_dir = out / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    _clean_temp(cases_dir)
    header = f"# study {st.source!r}"
    if st.overrides:
        header += f"; overrides in every case: {json.dumps(st.overrides)}"
    (out / "study.toml").write_text(f"{header}\n{st.text}")

    todo = [c for c in st.cases if not _finished(cases_dir / c.id)]
    raised: dict[str, str] = {}
    bar = tqdm(
        total=len(st.cases),
        initial=len(st.cases) - len(todo),
        desc=st.name,
        unit="case",
        disable=None if progress else True,  # None: off when stderr is not a terminal
        mininterval=0.2,
    )

    def done(case: Case, payload: dict[str, Any]) -> None:
        _write_case(case, payload, out)
        if "exception" in payload:
            raised[case.id] = payload["exception"]
            bar.set_postfix(failed=len(raised), refresh=False)
        bar.update(1)

    try:
        if todo:
            if scheduler is not None:
                _run_dask(todo, scheduler, done)
            else:
                pool_size = workers or _cpu_count()
                if min(pool_size, len(todo)) == 1:
                    _run_serial(todo, done)
                else:
                    _run_pool(todo, pool_size, done, cases_dir)
    finally:
        bar.close()
    table = _table(st, out, raised)
    _write_table(table, out)
    pool = _POOLS.get(workers or _cpu_count()) if scheduler is None else None
    _plot_overlays(st, out, table, pool)
    return table
