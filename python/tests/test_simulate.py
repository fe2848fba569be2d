"""ars.simulate and ars.campaign against the installed `ars sim` and `ars campaign`."""

import json
import subprocess

import numpy as np
import pytest
from conftest import steps_while


def without_timing(summary):
    return {k: v for k, v in summary.items() if k != "timing"}


def run_ars(prefix, *args):
    subprocess.run([prefix / "bin" / "ars", *map(str, args), "--quiet"], check=True,
                   capture_output=True, text=True)


def test_simulation_summary_equals_ars_sim(ars_module, prefix, tmp_path):
    scenario = ars_module.data_dir() / "scenarios" / "fig3_velocity_robust.yaml"
    run_ars(prefix, "sim", scenario, "--out", tmp_path, "--no-plots")
    expected = json.loads((tmp_path / "summary.json").read_text())
    log, summary = ars_module.simulate(scenario)
    assert without_timing(summary) == without_timing(expected)
    # The log: one row per control step, named columns, the CSV's values (9 digits).
    lines = [line for line in (tmp_path / "log.csv").read_text().splitlines() if not line.startswith("#")]
    assert list(log.dtype.names) == lines[0].split(",")
    assert len(log) == summary["timing"]["steps"] == len(lines) - 1
    for row in (0, len(log) // 2, len(log) - 1):
        csv = np.array(lines[1 + row].split(","), dtype=float)
        np.testing.assert_allclose(log[row].tolist(), csv, rtol=1e-8, atol=1e-300, err_msg=f"row {row}")


def test_seed_and_gains(ars_module, tmp_path):
    scenario = ars_module.data_dir() / "scenarios" / "fig3_velocity_robust.yaml"
    a, _ = ars_module.simulate(scenario, seed=5)
    b, _ = ars_module.simulate(scenario, seed=5)
    c, _ = ars_module.simulate(scenario, seed=6)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    gains = {"k1": 3, "alpha1": 5, "k2": 10, "alpha2": 5,
             "K_r": [10, 10, 10, 1000, 1000, 1000, 1000, 1000],
             "alpha_r": [5, 5, 5, 2500, 2500, 12500, 12500, 2500]}
    file = tmp_path / "gains.yaml"
    file.write_text(json.dumps(gains))
    d, _ = ars_module.simulate(scenario, gains=gains)
    e, _ = ars_module.simulate(scenario, gains=file)
    assert np.array_equal(d, e)
    with pytest.raises(ValueError, match="K_r: expected 8 entries"):
        ars_module.simulate(scenario, gains=dict(gains, K_r=[1, 2, 3]))
    with pytest.raises(ValueError, match="no_such.yaml: .*expected a readable scenario file"):
        ars_module.simulate(tmp_path / "no_such.yaml")


def test_simulation_releases_the_gil(ars_module):
    scenario = ars_module.data_dir() / "scenarios" / "fig2_velocity_ideal.yaml"
    assert steps_while(lambda: ars_module.simulate(scenario)) >= 10


def test_campaign_equals_ars_campaign(ars_module, prefix, tmp_path):
    scenario = ars_module.data_dir() / "scenarios" / "fig5_visual_servo_robust.yaml"
    run_ars(prefix, "campaign", scenario, "--seeds", 2, "--jobs", 2, "--out", tmp_path)
    expected = json.loads((tmp_path / "summary.json").read_text())
    summary = ars_module.campaign(scenario, seeds=2, jobs=2)
    strip = lambda s: {k: v for k, v in s.items() if k not in ("wall_s", "jobs", "timing")}
    assert strip(summary) == strip(expected)
