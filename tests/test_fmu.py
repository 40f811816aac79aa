"""The suspension as an FMI 2.0 Co-Simulation FMU (`wedgerig fmu`), driven by FMPy.

The reference numbers are the in-process runs of the same scenarios: the FMU holds the same
engine model (the rig's own template) with the bolster and side frames moved by the host, so
the loop and the free decay must come out as in-process, up to the interpolation of the
host's motion over a communication step and the sampling at the communication points.
"""

from __future__ import annotations

import importlib.util
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

import wedgerig
from wedgerig.cli import main
from wedgerig.fmu import export_fmu
from wedgerig.metrics import free_decay
from wedgerig.rig import build_rig

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402

EXAMPLES = Path(__file__).parents[1] / "examples"


def _example(name: str):
    """a module of examples/ (the FMPy hosts the docs show)"""
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_loop = _example("fmu_baseline_loop")
Host, loop_metrics = _loop.Host, _loop.loop_metrics

#: a short baseline: 4 cycles, 2 of them steady
SHORT = {"excitation.cycles": 4, "excitation.discard_cycles": 2}


@pytest.fixture(scope="module")
def baseline():
    return wedgerig.load_scenario().replace(SHORT)


@pytest.fixture(scope="module")
def baseline_fmu(baseline, tmp_path_factory):
    path = export_fmu(baseline, tmp_path_factory.mktemp("fmu") / "baseline.fmu")
    md = read_model_description(path)
    return path, md, extract(path)


def test_the_fmu_validates_and_holds_the_rigs_own_model(baseline, baseline_fmu):
    path, md, _ = baseline_fmu
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(path)) == []
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        model = json.loads(z.read("resources/model.json"))
    assert {"modelDescription.xml", "binaries/linux64/wedgerig_suspension.so"} <= names
    # the model is the rig's, number for number (bolster and side frames at reference)
    rig = build_rig(baseline.set("excitation.direction", "vertical").data)
    fmu_part = model.pop("fmu")
    assert model == json.loads(rig.builder.to_json())
    # every suspension key is a parameter, with its unit; the 9 wedge monitors per wedge
    params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
    assert params["wedge.angle_deg"].unit == "deg"
    assert float(params["wedge.angle_deg"].start) == baseline.get("wedge.angle_deg")
    assert params["contact.wedge_bolster.stiffness_mn_per_m"].unit == "MN/m"
    assert "wedge.inertia_kg_m2[3]" in params and "layout" in params
    assert "bolster.mass_kg" not in params  # the host's body, not the suspension's
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert len(outputs) == 3 * 6 + 4 * 9 and "wedge_rr.slope_stick" in outputs
    assert fmu_part["host_bodies"] == ["bolster", "side_frame_l", "side_frame_r"]


@pytest.fixture(scope="module")
def in_process(baseline):
    return wedgerig.simulate(baseline).metrics


@pytest.mark.parametrize("h", [1e-4, 1e-3])
def test_fmpy_driving_the_baseline_motion_reproduces_the_in_process_loop(
    baseline, baseline_fmu, in_process, h
):
    m = loop_metrics(baseline_fmu, baseline, h, derivatives=True)
    # measured: ≤ 0.4 % at both steps (docs/model.md, the FMU's error against the step)
    for key in ("k_loading", "k_unloading", "energy_per_cycle"):
        assert m[key] == pytest.approx(in_process[key], rel=0.01), key


def test_a_restored_fmu_state_repeats_the_steps_bit_for_bit(baseline, baseline_fmu):
    host = Host(baseline_fmu, "rollback", baseline)
    host.start()
    h = 1e-3
    while host.t < 0.45:  # into the harmonic part: wedges sliding, contacts sticking
        host.step(h)
    s = host.slave
    state = s.getFMUstate()
    t0 = host.t
    first = []
    for _ in range(20):
        host.step(h)
        first.append(host.read())
    # rejected: back to the saved state, the same 20 steps again
    s.setFMUstate(state)
    host.t = t0
    again = []
    for _ in range(20):
        host.step(h)
        again.append(host.read())
    assert np.array_equal(np.array(first), np.array(again))
    # the state matters: redone with the bolster 0.1 mm lower, the forces differ
    s.setFMUstate(state)
    host.t = t0
    host.step(h, dz=-1e-4)
    assert not np.array_equal(host.read(), first[0])
    s.freeFMUstate(state)
    host.close()


def test_a_serialized_fmu_state_resumes_in_another_instance(baseline, baseline_fmu):
    h = 1e-3
    a = Host(baseline_fmu, "saved", baseline)
    a.start()
    while a.t < 0.45:
        a.step(h)
    state = a.slave.getFMUstate()
    data = a.slave.serializeFMUstate(state)
    t0 = a.t
    ref = []
    for _ in range(20):
        a.step(h)
        ref.append(a.read())
    # a fresh instance (not even initialised) takes the state up from the bytes
    b = Host(baseline_fmu, "resumed", baseline)
    restored = b.slave.deSerializeFMUstate(data)
    b.slave.setFMUstate(restored)
    b.t = t0
    got = []
    for _ in range(20):
        b.step(h)
        got.append(b.read())
    ref, got = np.array(ref), np.array(got)
    # the engine restarts with a new Newton matrix: equal to within the solver tolerance
    # (forces to 0.1 % of the largest), not bit for bit
    forces = slice(0, 18)
    scale = np.abs(ref[:, forces]).max()
    assert np.abs(got[:, forces] - ref[:, forces]).max() < 1e-3 * scale
    assert not np.array_equal(got, np.zeros_like(got))
    # bytes of another FMU are refused
    with pytest.raises(FMICallException):
        b.slave.deSerializeFMUstate(data.replace(b"wedgerig-fmu-state 2", b"wedgerig-fmu-state 9"))
    for s in (a, b):
        s.close()


def test_outputs_follow_the_hosts_frame(tmp_path):
    # the same frictionless run (no path-dependent stick state to amplify round-off) with the
    # bogie moved 12.5 m along x and yawed 30° in the host's world: the forces and moments on
    # the host's bodies come out rotated by the same 30°
    frictionless = {
        f"contact.{i}.{m}": 0.0
        for i in ("wedge_bolster", "wedge_side_frame")
        for m in ("mu_static", "mu_sliding")
    }
    sc = wedgerig.load_scenario().replace({**SHORT, **frictionless})
    path = export_fmu(sc, tmp_path / "frictionless.fmu")
    fmu = (path, read_model_description(path), extract(path))
    yaw = math.radians(30.0)
    rot = np.array(
        [[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0, 0, 1.0]]
    )
    shift = np.array([12.5, 0.0, 0.0])
    bodies = ("bolster", "side_frame_l", "side_frame_r")

    def run(moved: bool) -> np.ndarray:
        host = Host(fmu, "frame", sc)
        vr = host.vr
        host.slave.setReal([vr["solver.rtol"], vr["solver.atol_m"]], [1e-6, 1e-10])
        ref = {b: np.array(host.slave.getReal([vr[f"{b}.{k}"] for k in "xyz"])) for b in bodies}
        q = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)) if moved else (1.0, 0, 0, 0)

        def put(b, pos, vel):
            if moved:
                pos, vel = rot @ pos + shift, rot @ vel
            names = ["x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz"]
            host.slave.setReal([vr[f"{b}.{k}"] for k in names], [*pos, *q, *vel])

        for b in bodies:
            put(b, ref[b], np.zeros(3))
        host.start()
        out = []
        for _ in range(400):
            d, v, _ = host.motion(host.t)
            put("bolster", ref["bolster"] - [0, 0, d], np.array([0.0, 0.0, -v]))
            host.slave.doStep(currentCommunicationPoint=host.t, communicationStepSize=1e-3)
            host.t += 1e-3
            out.append(host.read()[:18].reshape(6, 3))  # force, moment per body
        host.close()
        return np.array(out)

    here, moved = run(False), run(True)
    back = moved @ rot  # each row vector times R: Rᵀ·f
    for body in range(3):
        # forces against the body's largest force; moments against it times 1 m (the
        # bolster's moments cancel by symmetry to almost nothing in either frame)
        scale = np.abs(here[:, 2 * body]).max()
        assert scale > 1e3
        for k in (2 * body, 2 * body + 1):
            # measured: below 1e-4 of the scale except at single steps where a contact just
            # touching at the reference geometry closes one step apart (at 49 ms: 411 N on a
            # side frame in x); those are left out with the top 1 % of the samples
            diff = np.abs(back[:, k] - here[:, k]).max(axis=1)
            assert np.quantile(diff, 0.99) < 1e-3 * scale, (body, k)


def test_two_instances_in_one_process_give_the_results_of_one(baseline, baseline_fmu):
    h, n = 1e-3, 500
    alone = Host(baseline_fmu, "alone", baseline)
    alone.start()
    ref = []
    for _ in range(n):
        alone.step(h)
        ref.append(alone.read())
    alone.close()
    # two at once, stepped in turn, the second with another motion
    a = Host(baseline_fmu, "a", baseline)
    b = Host(baseline_fmu, "b", baseline, amplitude_scale=0.5)
    a.start()
    b.start()
    got, other = [], []
    for _ in range(n):
        a.step(h)
        b.step(h)
        got.append(a.read())
        other.append(b.read())
    a.close()
    b.close()
    assert np.array_equal(np.array(got), np.array(ref))
    assert not np.array_equal(np.array(other), np.array(ref))


def test_a_host_set_parameter_takes_effect_as_in_the_scenario(baseline, baseline_fmu):
    # the baseline's FMU with α = 60° set by the host gives the loop of the 60° scenario
    steep = baseline.set("wedge.angle_deg", 60.0)
    ref = wedgerig.simulate(steep).metrics
    vr = {v.name: v.valueReference for v in baseline_fmu[1].modelVariables}
    # (measured at 0.5 ms: +0.35 %, +0.02 %, +0.15 %; at 1 ms the energy is +0.85 %)
    m = loop_metrics(baseline_fmu, baseline, 5e-4, parameters={vr["wedge.angle_deg"]: 60.0})
    for key in ("k_loading", "k_unloading", "energy_per_cycle"):
        assert m[key] == pytest.approx(ref[key], rel=0.01), key
    # and it is not the 45° loop (66 J against 37 J per cycle)
    assert m["energy_per_cycle"] < 0.7 * wedgerig.simulate(baseline).metrics["energy_per_cycle"]


def test_parameters_out_of_range_or_that_cannot_fit_are_refused(baseline, baseline_fmu, capfd):
    path, md, _ = baseline_fmu
    vr = {v.name: v.valueReference for v in md.modelVariables}
    host = Host(baseline_fmu, "params", baseline)
    s = host.slave
    # out of its range: key, value and the allowed range (the scenario's)
    with pytest.raises(FMICallException):
        s.setReal([vr["wedge.angle_deg"]], [95.0])
    out = capfd.readouterr().out
    assert "'wedge.angle_deg' = 95.0 is out of range: allowed 1.0 <= value < 90.0 (deg)" in out
    with pytest.raises(FMICallException):
        s.setReal([vr["solver.rtol"]], [0.5])
    assert "allowed 1e-10 <= value <= 0.1" in capfd.readouterr().out
    assert s.getReal([vr["wedge.angle_deg"]])[0] == baseline.get("wedge.angle_deg")
    with pytest.raises(FMICallException):
        s.setString([vr["layout"]], ["no-damping"])
    assert "'layout' = \"no-damping\" is not allowed" in capfd.readouterr().out
    # each in range, but together the sloped face would cross the bolster centre: refused
    # when the run starts, naming the rule
    s.setReal([vr["wedge.cg_longitudinal_m"]], [0.05])
    with pytest.raises(FMICallException):
        host.start()
    out = capfd.readouterr().out
    assert "fmi2ExitInitializationMode" in out and "past the bolster centre" in out
    host.close()
    # an applied solver tolerance is used: the run differs from one at the default
    tight = Host(baseline_fmu, "tight", baseline)
    tight.slave.setReal([vr["solver.rtol"]], [1e-6])
    tight.start()
    default = Host(baseline_fmu, "default", baseline)
    default.start()
    for _ in range(100):
        tight.step(1e-3)
        default.step(1e-3)
    assert not np.array_equal(tight.read(), default.read())
    # a step from the wrong time is refused through the logger, with the time and the cause
    with pytest.raises(FMICallException):
        tight.slave.doStep(currentCommunicationPoint=5.0, communicationStepSize=1e-3)
    out = capfd.readouterr().out
    assert "fmi2DoStep at t = 0.1" in out and "currentCommunicationPoint 5" in out
    # parameters are fixed once the run has started
    with pytest.raises(FMICallException):
        tight.slave.setReal([vr["wedge.angle_deg"]], [50.0])
    tight.close()
    default.close()


def test_wedgerig_fmu_command(tmp_path, capsys):
    out = tmp_path / "free.fmu"
    assert main(["fmu", "free-unloaded", "-o", str(out)]) == 0
    assert zipfile.is_zipfile(out)
    assert "free-unloaded" in read_model_description(out).modelName
    bad = tmp_path / "bad.toml"
    bad.write_text("[wedge]\nangle_deg = 95.0\n")
    assert main(["fmu", str(bad), "-o", str(tmp_path / "x.fmu")]) == 2
    assert "wedge.angle_deg" in capsys.readouterr().err


def test_the_worked_example_host_reproduces_free_unloaded(tmp_path):
    # docs/model.md's worked example: the bolster with its carbody share in a Python host
    example = _example("fmu_free_oscillation")
    sc = wedgerig.load_scenario("free-unloaded")
    path = export_fmu(sc, tmp_path / "free.fmu")
    t, x = example.free_oscillation(path, sc, h=1e-4)
    host = free_decay(t, x, t_start=sc.data["free"]["window_start_s"])
    ref = wedgerig.simulate(sc).metrics
    # measured: 5.411 vs 5.410 Hz, ζ 6.12 vs 6.15 %, 1.76 mm/cycle both
    assert host.frequency_hz == pytest.approx(ref["frequency_hz"], rel=0.005)
    assert host.damping_ratio == pytest.approx(ref["damping_ratio"], rel=0.03)
    assert host.amplitude_drop_per_cycle == pytest.approx(ref["amplitude_drop_per_cycle"], rel=0.03)
