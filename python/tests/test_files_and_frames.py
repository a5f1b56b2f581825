"""Frames equal the CLI's CSV files as pandas reads them (values, dtypes, row order), the CSV
files read as what they are, and Solution.to_xarray labels the same numbers by (t, level, user)
with the scenario's time."""

import json

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, SCENARIOS

import smg

SMALL_G2 = ["example2_50_users", "example3_3_users", "pvdaq_daily_50_users"]


@pytest.mark.parametrize("name", SMALL_G2)
@pytest.mark.parametrize("solver", ["potential", "fip"])
def test_stages_frame_is_stages_csv_as_pandas_reads_it(name, solver, tmp_path):
    solution = smg.solve(smg.load_scenario(ROOT / "scenarios" / f"{name}.toml"), solver=solver)
    solution.save(tmp_path)
    # pandas' default float parser may round the last bit; its round-trip parser reads what was written.
    exact = pd.read_csv(tmp_path / "stages.csv", float_precision="round_trip")
    pd.testing.assert_frame_equal(solution.stages_frame(), exact, check_exact=True)
    pd.testing.assert_series_equal(solution.stages_frame().dtypes, pd.read_csv(tmp_path / "stages.csv").dtypes)
    demands = pd.read_csv(tmp_path / "demands.csv")
    frame = solution.to_frame()
    assert demands.dtypes["omega"] == np.float64 and frame.dtypes["omega"] == np.float64
    ordered = frame.sort_values(["user", "t", "level"], kind="stable").reset_index(drop=True)
    assert np.array_equal(ordered["demand"], demands["demand"]) and np.array_equal(ordered["omega"], demands["omega"])


def test_fip_trace_is_1_based_as_its_file_and_carries_the_final_max_delta_v(tmp_path):
    solution = smg.solve(smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml"), solver="fip")
    solution.save(tmp_path)
    trace = pd.read_csv(tmp_path / "fip_trace.csv")
    assert trace.dtypes["updated_user"] == np.int64  # no empty cell on the converged iteration
    fip = solution.fip
    assert np.array_equal(fip["updated_user"], trace["updated_user"])
    assert fip["updated_user"][-1] == 0 and 1 <= fip["updated_user"][:-1].min() <= fip["updated_user"].max() <= 50
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert fip["final_max_delta_v"] == summary["fip"]["final_max_delta_v"]


def test_classes_csv_keeps_theta_a_number(tmp_path):
    learned = smg.learn(smg.load_scenario(ROOT / "scenarios" / "example5_2_users.toml"), iterations=5)
    learned.save(tmp_path)
    classes = pd.read_csv(tmp_path / "classes.csv")
    assert classes.dtypes["theta"] == np.float64
    assert set(classes["utility"]) <= {"linear", "table"}
    assert classes.loc[classes.utility == "table", "theta"].isna().all()


def test_to_xarray_labels_the_solution_by_t_level_and_user():
    scenario = smg.parse_scenario((ROOT / "scenarios" / "example2_50_users.toml").read_text()
                                  + '\n[units]\nstage_length = "1 h"\n')
    solution = smg.solve(scenario)
    ds = solution.to_xarray(start="2024-06-01T06:00")
    assert ds["demand"].dims == ("t", "level", "user") and ds["demand"].shape == (7, 3, 50)
    assert np.array_equal(ds["demand"].values, solution.demands)
    assert list(ds["t"].values) == list(range(1, 8)) and list(ds["user"].values) == list(range(1, 51))
    assert np.array_equal(ds["omega"].values, [20.0, 0.0, -20.0])
    assert np.array_equal(ds["probability"].values, solution.probability)
    assert ds["time"].values[0] == np.datetime64("2024-06-01T06:00") and \
        ds["time"].values[-1] == np.datetime64("2024-06-01T12:00")
    # Selection by label: user 7 at t = 2 and ω = 0 is demands[1, 1, 6].
    assert ds["demand"].sel(t=2, user=7).where(ds.omega == 0, drop=True).item() == solution.demands[1, 1, 6]
    # Without a start, the time is elapsed; without [units] stage_length there is none.
    assert ds.attrs["stage_length"] == "1 h"
    assert solution.to_xarray()["time"].values[1] == np.timedelta64(1, "h")
    assert "time" not in smg.solve(smg.load_scenario(ROOT / "scenarios" / "example3_3_users.toml")).to_xarray().coords
    # The stages frame is the same numbers flattened.
    assert np.array_equal(ds["total_demand"].values.reshape(-1), solution.stages_frame()["total_demand"])


def test_an_evaluation_as_xarray():
    storage = smg.load_scenario(ROOT / "scenarios" / "example3_3_users.toml")
    evaluation = smg.learn(storage, iterations=20).evaluation
    ds = evaluation.to_xarray()
    assert ds["total_demand"].dims == ("t", "level")
    assert np.array_equal(ds["total_demand"].values.reshape(-1), evaluation.stages_frame()["total_demand"])
