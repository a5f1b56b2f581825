"""Shared set-up of the Python tests: the package from the build tree (BUILD/python, BUILD =
$SMG_BUILD_DIR or ./build), the CLI beside it, the bundled scenarios."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("SMG_BUILD_DIR", ROOT / "build")).resolve()
SMG = BUILD / "smg"
sys.path.insert(0, str(BUILD / "python"))

import smg  # noqa: E402  (from the build tree)

SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
PVDAQ = ROOT / "data" / "pvdaq" / "pvdaq_system50_ac_power.csv"


def run_cli(*args):
    """Runs build/smg with `args`; its stdout parsed as JSON when it is JSON, else as text."""
    done = subprocess.run([str(SMG), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, f"smg {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}"
    return json.loads(done.stdout) if done.stdout.lstrip().startswith("{") else done.stdout


def _small_scenarios():
    """(path, scenario, plan) of the bundled scenarios with at most 1000 users."""
    out = []
    for path in SCENARIOS:
        scenario = smg.load_scenario(path)
        if scenario.users <= 1000:
            out.append((path, scenario, smg.plan_report(scenario)))
    return out


@pytest.fixture(scope="session")
def small_scenarios():
    return _small_scenarios()


def _first(scenarios, wanted, what):
    for path, scenario, plan in scenarios:
        if wanted(scenario, plan):
            return scenario
    pytest.fail(f"no bundled scenario is {what}")


@pytest.fixture(scope="session")
def g2_scenario(small_scenarios):
    """A bundled demand-game scenario with a pricing grid and leader costs (the study's Example 2 + 4)."""
    return _first(small_scenarios, lambda s, p: p["pricing"] and not s.has_storage, "G2 with a pricing grid")


@pytest.fixture(scope="session")
def storage_scenario(small_scenarios):
    """A bundled storage game with linear utility (the study's Example 3)."""
    return _first(small_scenarios, lambda s, p: p["learn"] and p["g2"], "a storage game with linear utility")


@pytest.fixture(scope="session")
def utility_scenario(small_scenarios):
    """A bundled storage game with a utility table, where G2 does not apply (the study's Example 5)."""
    return _first(small_scenarios, lambda s, p: p["learn"] and not p["g2"], "a storage game with a utility table")
