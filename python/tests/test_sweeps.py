"""Scenarios as data for sweeps: they pickle (multiprocessing, concurrent.futures) into the same
model, to_dict round-trips through from_dict, and the what-if copies change only what they say."""

import concurrent.futures
import multiprocessing
import pickle

import numpy as np
import pytest

from conftest import ROOT, SCENARIOS

import smg

MODEL = ("name", "users", "stages", "levels", "omega", "forecast", "initial", "pricing", "leader", "grid", "solver",
         "units", "baseline_flat_price", "has_storage")
ARRAYS = ("energy", "probability", "transition", "theta", "dmin", "dmax", "bmax", "cmax", "initial_storage")


def same_model(a, b):
    for name in MODEL:
        assert getattr(a, name) == getattr(b, name), name
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name


@pytest.mark.parametrize("path", [p for p in SCENARIOS if "1m" not in p.name], ids=lambda p: p.stem)
def test_a_scenario_pickles_and_round_trips_through_a_dict(path):
    scenario = smg.load_scenario(path)
    back = pickle.loads(pickle.dumps(scenario))
    same_model(back, scenario)
    assert back.source == scenario.source and back.source_sha256 == scenario.source_sha256
    same_model(smg.Scenario.from_dict(scenario.to_dict()), scenario)


def test_with_pricing_survives_pickle_and_to_dict():
    scenario = smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml").with_pricing(alpha=20.5, gamma2=2)
    same_model(pickle.loads(pickle.dumps(scenario)), scenario)
    assert scenario.to_dict()["pricing"]["alpha"] == 20.5
    same_model(smg.Scenario.from_dict(scenario.to_dict()), scenario)


def solve_gap_and_payoff(scenario):
    solution = smg.solve(scenario)
    return scenario.pricing["alpha"], solution.leader_payoff


def test_a_sweep_runs_in_worker_processes_with_the_numbers_of_this_one():
    base = smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml")
    sweep = [base.with_pricing(alpha=a) for a in (19.0, 20.0, 21.0)]
    here = [solve_gap_and_payoff(s) for s in sweep]
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert list(pool.map(solve_gap_and_payoff, sweep)) == here
    with multiprocessing.get_context("fork").Pool(2) as pool:
        assert pool.map(solve_gap_and_payoff, sweep) == here


def test_what_ifs_change_one_group():
    storage = smg.load_scenario(ROOT / "scenarios" / "example3_3_users.toml")
    bigger = storage.with_battery(bmax=int(storage.bmax.max()) + 2)
    assert (bigger.bmax == storage.bmax.max() + 2).all() and np.array_equal(bigger.theta, storage.theta)
    assert np.array_equal(bigger.dmax, storage.dmax)
    none = storage.with_battery(bmax=0, cmax=int(storage.dmax.max()), initial_storage=0)
    assert not none.has_storage
    example2 = smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml")
    fewer = example2.with_population(theta=example2.theta[:10])
    assert fewer.users == 10 and np.array_equal(fewer.theta, example2.theta[:10])
    assert fewer.pricing == example2.pricing
    with pytest.raises(IndexError, match="group=3"):
        example2.with_battery(3, bmax=1)
    with pytest.raises(smg.Error, match="users"):
        example2.with_population(dmax=-1)


def solve_it(scenario):
    return smg.solve(scenario, solver="fip")


def files(directory):
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.mark.parametrize("solver", ["potential", "fip"])
def test_a_solution_pickles_into_the_same_result(solver, tmp_path):
    scenario = smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml")
    for solution in (smg.solve(scenario, solver=solver), smg.price(scenario).equilibrium):
        back = pickle.loads(pickle.dumps(solution))
        out = tmp_path / f"{solver}-{id(back)}"
        solution.save(out / "a")
        back.save(out / "b")
        assert files(out / "a") == files(out / "b")  # every file, byte for byte
        assert back.demands.dtype == solution.demands.dtype and np.array_equal(back.demands, solution.demands)
        assert back.indicators().keys() == solution.indicators().keys()
        assert all(np.array_equal(back.indicators()[k], v) if isinstance(v, np.ndarray) else back.indicators()[k] == v
                   for k, v in solution.indicators().items())
        assert back.scenario.source_sha256 == scenario.source_sha256


def test_solutions_come_back_from_worker_processes():
    base = smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml")
    sweep = [base.with_pricing(alpha=a) for a in (19.0, 21.0)]
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        solutions = list(pool.map(solve_it, sweep))
    for scenario, solution in zip(sweep, solutions):
        here = solve_it(scenario)
        assert np.array_equal(solution.demands, here.demands) and solution.fip["iterations"] == here.fip["iterations"]
        assert solution.leader_payoff == here.leader_payoff
