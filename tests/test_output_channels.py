"""Output that costs what is asked: a run records only the raw channels its derived channels
need, unless ``output.raw_channels`` asks for more."""

import numpy as np
import pandas as pd
import pytest

from wedgerig.run import required_channels, simulate, write_results
from wedgerig.scenario import ScenarioError, load_scenario

SHORT = {"excitation.cycles": 2, "excitation.discard_cycles": 1}


def test_a_default_run_records_only_what_the_derived_channels_need():
    r = simulate(load_scenario(overrides=SHORT), keep_raw=False)
    assert r.raw is None
    # and the derived channels equal those of a run that records every raw channel
    full = simulate(load_scenario(overrides=SHORT), keep_raw=True)
    assert len(full.raw.columns) > 600
    pd.testing.assert_frame_equal(r.channels, full.channels)
    assert r.metrics["energy_per_cycle"] == full.metrics["energy_per_cycle"]
    # the default selection is a small part of the engine's channels
    assert len(required_channels(r.rig)) < 0.6 * len(full.raw.columns)


def test_raw_channel_patterns_select_and_write_raw_parquet(tmp_path):
    sc = load_scenario(overrides={**SHORT, "output.raw_channels": "wedge_fl.*, *.pen"})
    r = simulate(sc)
    cols = list(r.raw.columns)
    assert cols[0] == "time"
    # "*" matches across dots, as in fnmatch: the wedge's spring and contacts are in
    assert "wedge_fl.act_fz" in cols and "wedge_fl.spring.fz" in cols
    assert "wedge_fr.B1.pen" in cols and "wedge_fr.B1.fn" not in cols
    assert all(c == "time" or c.startswith("wedge_fl.") or c.endswith(".pen") for c in cols)
    write_results(r, tmp_path, plots=False)
    back = pd.read_parquet(tmp_path / "raw.parquet")
    assert list(back.columns) == cols
    assert np.isfinite(back.to_numpy()).all()


def test_a_pattern_that_matches_nothing_is_refused_naming_the_key():
    sc = load_scenario(overrides={**SHORT, "output.raw_channels": "wedge_zz.*"})
    with pytest.raises(ScenarioError, match=r"output\.raw_channels.*'wedge_zz\.\*'"):
        simulate(sc)


def test_the_cli_option_selects_raw_channels(tmp_path):
    from wedgerig.cli import main

    out = tmp_path / "res"
    args = ["run", "--t-end", "0.2", "--no-plots", "--quiet", "--out", str(out)]
    assert main([*args, "--raw-channels", "bolster.act_*"]) == 0
    cols = list(pd.read_parquet(out / "raw.parquet").columns)
    assert cols == ["time", *(f"bolster.act_{a}" for a in ("fx", "fy", "fz", "mx", "my", "mz"))]
    # every raw channel
    assert main([*args, "--raw-channels", "*"]) == 0
    assert len(pd.read_parquet(out / "raw.parquet").columns) == 1 + 706
    # and none: no raw.parquet left from before
    assert main(args) == 0
    assert not (out / "raw.parquet").exists()
