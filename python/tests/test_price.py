"""smg.price is the job of `smg price` on both games: against the demand game G2 (Example 2 + 4)
and against the storage game G1 by FP + MDP (the study's Example 5 with leader costs and a
3 x 3 grid), with and without the refinement of the best point. save() writes the command's
files byte for byte with the same options, the result's numbers are price.json's, and bad
keywords are refused as the command refuses its flags."""

import json
import pickle
import math
import re
import subprocess

import numpy as np
import pytest

from conftest import ROOT, SMG, run_cli, smg
from test_cli_equality import same_files

EXAMPLE2 = ROOT / "scenarios" / "example2_50_users.toml"
LEADER = ("\n[pricing.grid]\nalpha = { from = 0.5, to = 1.5, count = 3 }\nbeta = { from = 1, to = 2, count = 3 }\n"
          "[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 1\n")

# Keyword settings and the same as `smg price` flags (dashes for underscores, pairs as low:high).
G1_OPTIONS = {
    "defaults": {},
    "learn options": {"seed": 3, "nashconv_tolerance": 1e-3, "warm_step_offset": 4, "checkpoint_every": 5,
                      "policy_step_exponent": 0.8, "belief_step_exponent": 0.95, "iterations": 4000},
    "cold starts": {"warm_start": False, "nashconv": "markov", "averaging": "per-state", "iterations": 300},
    "monte carlo": {"node_limit": 2, "samples": 400, "seed": 2, "nashconv_tolerance": 1e-3},
    "refined": {"refine": "nelder-mead", "refine_max_evaluations": 12, "refine_gamma1_bounds": (0.5, 1.5)},
    "without storage refined": {"without_storage": True, "refine": "nelder-mead", "refine_max_evaluations": 8},
    "refined per stage": {"refine": "sbplx", "refine_max_evaluations": 8, "refine_per_stage": True},
    # The answer's NashConv bound by information relaxation, sampled (2 paths; there are 3), beside the tree's.
    "bounded refined": {"bound": "information-relaxation", "bound_samples": 2, "seed": 3, "refine": "nelder-mead",
                        "refine_max_evaluations": 6},
}
# Settings that are flags without a value on the command line.
FLAGS = {"without_storage"}
G2_OPTIONS = {
    "refined": {"refine": "nelder-mead", "refine_max_evaluations": 30, "refine_beta_bounds": (18.5, 21.5)},
    "refined fip": {"refine": "sbplx", "refine_max_evaluations": 15, "solver": "fip", "seed": 4},
}


def flags(options):
    out = []
    for name, value in options.items():
        if name in FLAGS:
            out += ["--" + name.replace("_", "-")] if value else []
            continue
        if isinstance(value, tuple):
            value = f"{value[0]}:{value[1]}"
        elif isinstance(value, bool):
            value = str(value).lower()
        out += ["--" + name.replace("_", "-"), value]
    return out


@pytest.fixture(scope="module")
def g1_file(tmp_path_factory):
    """Example 5 (utility table, batteries: G2 does not apply) with leader costs and a grid."""
    path = tmp_path_factory.mktemp("g1") / "example5_leader.toml"
    path.write_text((ROOT / "scenarios" / "example5_2_users.toml").read_text(encoding="utf-8") + LEADER,
                    encoding="utf-8")
    return path


def priced(path, options, tmp_path, name):
    """smg.price and smg price --out on the same file and options: (result, its folder, the CLI's)."""
    result = smg.price(smg.load_scenario(path), **options)
    ours, theirs = tmp_path / f"{name}-py", tmp_path / f"{name}-cli"
    result.save(ours)
    run_cli("price", path, *flags(options), "--out", theirs, "--quiet")
    return result, ours, theirs


def nan_for_none(value):
    return math.nan if value is None else value


@pytest.mark.parametrize("case", G1_OPTIONS, ids=str)
def test_the_storage_game_gives_the_cli_files_and_numbers(g1_file, tmp_path, case):
    options = G1_OPTIONS[case]
    result, ours, theirs = priced(g1_file, options, tmp_path, "g1")
    same_files(ours, theirs)  # price.json, grid.csv, policy.json, byte for byte
    doc = json.loads((theirs / "price.json").read_text())
    assert result.game == "storage" and doc["lower_level"] == "storage game, FP + MDP"

    # The settings reached the library (metadata.options are the resolved options).
    learning = doc["metadata"]["options"]["learning"]
    assert learning["nashconv_tolerance"] == options.get("nashconv_tolerance", 1e-4)
    assert learning["warm_start"] == options.get("warm_start", True)
    assert learning["warm_step_offset"] == options.get("warm_step_offset", 0)
    assert doc["metadata"]["options"]["evaluation"]["node_limit"] == options.get("node_limit", 1_000_000)
    assert learning["seed"] == doc["metadata"]["options"]["evaluation"]["monte_carlo_seed"] == options.get("seed", 1)

    # The per-point arrays are price.json's grid (and grid.csv's method column).
    grid = doc["grid"]
    shape = (len(result.alpha), len(result.beta))
    assert shape == (3, 3) and len(grid) == 9
    np.testing.assert_array_equal(result.alpha, sorted({g["alpha"] for g in grid}))
    np.testing.assert_array_equal(result.beta, sorted({g["beta"] for g in grid}))
    for name, key in (("leader_payoff", "leader_payoff"), ("nashconv", "nashconv_mean"),
                      ("nashconv_sum", "nashconv_sum"), ("iterations", "iterations"), ("exact", "exact"),
                      ("converged", "converged")):
        values = getattr(result, name)
        assert values.shape == shape, name
        np.testing.assert_array_equal(values.reshape(-1), [g[key] for g in grid], err_msg=name)
    np.testing.assert_array_equal(result.leader_standard_error.reshape(-1),
                                  [nan_for_none(g["leader_standard_error"]) for g in grid])
    rows = (theirs / "grid.csv").read_text().splitlines()
    assert rows[0].split(",")[7] == "nashconv_method"
    assert result.nashconv_method.reshape(-1).tolist() == [r.split(",")[7] for r in rows[1:]]
    assert result.unconverged_points == doc["unconverged_points"]
    if case == "monte carlo":  # a path tree above the node limit: U by Monte Carlo, with its standard error
        assert not result.exact.any() and (result.leader_standard_error > 0).all()
        assert set(result.evaluation.reshape(-1)) == {"montecarlo"}
    assert result.ne_gap is None and result.solver is None
    frame = result.to_frame()
    assert list(frame.columns) == rows[0].split(",")
    np.testing.assert_array_equal(frame["alpha"], [g["alpha"] for g in grid])
    np.testing.assert_array_equal(frame["beta"], [g["beta"] for g in grid])

    # The best point: price.json's best (its stages are the equilibrium's evaluation).
    best = doc["best"]
    assert result.best == {k: best.get(k) for k in result.best}
    assert set(best) - set(result.best) == {"stages"}
    a, b = result.best_index
    assert (result.alpha[a], result.beta[b]) == (best["alpha"], best["beta"])
    assert result.evaluation[a, b] == best["evaluation"]
    evaluation_options = doc["metadata"]["options"]["evaluation"]
    bound_options = doc["metadata"]["options"].get("bound")
    if case == "monte carlo":  # no tree under the node limit, the Markov MDP approximate: bound = "auto" bounds it
        assert best["nashconv_bound"]["certificate"] is True and bound_options["samples"] == 1000
    if case == "bounded refined":
        assert best["nashconv_bound"]["certificate"] == "statistical" and best["nashconv_bound"]["paths"] == 2
    if case == "defaults":  # the tree certifies the answer: no bound, and the options do not name one
        assert "nashconv_bound" not in best and bound_options is None
    check_equilibrium(result.equilibrium, best, theirs / "policy.json" if "refinement" not in doc or
                      not doc["refinement"]["improved"] else None, evaluation_options, bound_options)

    refinement = result.refinement
    if "refinement" not in doc:
        assert refinement is None
        return
    check_refinement(refinement, doc["refinement"])
    check_equilibrium(refinement["equilibrium"], doc["refinement"]["best"],
                      theirs / "policy.json" if doc["refinement"]["improved"] else None, evaluation_options,
                      bound_options)


def check_equilibrium(eq, doc, policy_file, evaluation_options, bound_options=None):
    """A G1 equilibrium dict against its price.json entry (and the policy file, if it is this one's);
    `evaluation_options`: price.json's metadata.options.evaluation, `bound_options` its bound (or None)."""
    assert {"alpha", "beta", "gamma1", "gamma2"} <= set(eq["pricing"])  # and "rule" for a per-stage rule
    assert eq["pricing"] == {k: doc[k] for k in eq["pricing"]}
    for key in ("leader_payoff", "leader_standard_error", "exact", "nashconv_mean", "nashconv_sum", "nashconv_method",
                "certificate", "iterations", "converged"):
        assert eq[key] == doc[key], key
    assert eq["tree_certificate"] == doc.get("tree_certificate")
    assert eq["nashconv_bound"] == doc.get("nashconv_bound")
    evaluation = eq["evaluation"]
    assert evaluation.method == doc["evaluation"] and evaluation.leader_payoff == doc["leader_payoff"]
    stages = evaluation.stages_frame()
    np.testing.assert_array_equal(stages["total_demand"], [s["total_demand"] for s in doc["stages"]])
    np.testing.assert_array_equal(stages["price"], [s["price"] for s in doc["stages"]])
    policy = eq["policy"]
    assert policy.scenario.pricing == eq["pricing"]  # the game at the equilibrium's prices
    if policy_file is not None:
        np.testing.assert_array_equal(smg.load_policy(policy.scenario, policy_file).probabilities,
                                      policy.probabilities)
    # The policy is the equilibrium's: evaluated again (with the same paths if by Monte Carlo) it gives the same U.
    o = evaluation_options
    again = smg.evaluate(policy.scenario, policy, method=o["method"], node_limit=o["node_limit"], samples=o["samples"],
                         relative_error=o["relative_error"], max_samples=o["max_samples"], seed=o["monte_carlo_seed"],
                         nashconv="none")
    assert again.leader_payoff == doc["leader_payoff"]
    if "nashconv_bound" in doc:  # the bound is smg.evaluate's of the same policy with the same paths
        b = bound_options
        bounded = smg.evaluate(policy.scenario, policy, nashconv="none", bound="information-relaxation",
                               bound_samples=b["samples"], bound_penalty=b["penalty"], seed=b["seed"])
        assert eq["evaluation"].nashconv_bound["mean_per_user"] == doc["nashconv_bound"]["nashconv_mean"]
        for key, theirs in (("mean_per_user", "nashconv_mean"), ("sum_over_users", "nashconv_sum"),
                            ("standard_error", "standard_error"), ("method", "nashconv_method")):
            assert bounded.nashconv_bound[key] == doc["nashconv_bound"][theirs], key


def check_refinement(refinement, doc):
    for key in ("method", "max_evaluations", "relative_tolerance", "start", "improved", "evaluations", "stop_reason"):
        assert refinement[key] == doc[key], key
    assert refinement["bounds"] == {k: tuple(v) for k, v in doc["bounds"].items()}
    assert refinement["best"] == {k: doc["best"][k] for k in refinement["best"]}
    trace = refinement["trace"]
    for key in ("alpha", "beta", "gamma1", "gamma2", "leader_payoff", "admissible"):
        np.testing.assert_array_equal(trace[key], [row[key] for row in doc["trace"]], err_msg=key)
    assert len(trace["alpha"]) == refinement["evaluations"] == len(doc["trace"])
    if "nashconv_mean" in doc["trace"][0]:  # the storage game: every evaluated point's NashConv
        np.testing.assert_array_equal(trace["nashconv_mean"], [row["nashconv_mean"] for row in doc["trace"]])
    else:
        assert "nashconv_mean" not in trace


@pytest.mark.parametrize("case", G2_OPTIONS, ids=str)
def test_the_demand_game_refined_gives_the_cli_files_and_numbers(tmp_path, case):
    options = G2_OPTIONS[case]
    result, ours, theirs = priced(EXAMPLE2, options, tmp_path, "g2")
    same_files(ours, theirs)
    doc = json.loads((theirs / "price.json").read_text())
    assert result.game == "demand" and result.solver == doc["solver"]
    assert result.leader_standard_error is None and result.nashconv is None and result.iterations is None
    np.testing.assert_array_equal(result.leader_payoff.reshape(-1), [g["leader_payoff"] for g in doc["grid"]])
    assert result.leader_payoff.base is result  # still the strided view
    best = doc["best"]
    assert result.best == {k: best[k] for k in result.best}
    assert set(best) - set(result.best) == {"stages"}
    check_refinement(result.refinement, doc["refinement"])
    solution = result.refinement["equilibrium"]  # the refined point's equilibrium with its NE gap
    assert isinstance(solution, smg.Solution)
    assert solution.pricing == {k: doc["refinement"]["best"][k] for k in ("alpha", "beta", "gamma1", "gamma2")}
    assert solution.ne_gap == doc["refinement"]["best"]["ne_gap"]
    assert solution.leader_payoff == doc["refinement"]["best"]["leader_payoff"]
    # The refined U checked by the lower level solved afresh at the refined prices.
    at = smg.load_scenario(EXAMPLE2).with_pricing(**solution.pricing)
    again = smg.solve(at, **{k: v for k, v in options.items() if k in ("solver", "seed")})
    assert again.leader_payoff == pytest.approx(solution.leader_payoff, rel=1e-12)
    assert "refined" in repr(result) or "no better point" in repr(result)


def test_the_defaults_are_smg_prices_not_smg_learns():
    doc = smg.price.__doc__.splitlines()[0]
    for setting in ("iterations=20000", "variant='expected'", "averaging='reach-weighted'", "checkpoint_every=10",
                    "policy_step_exponent=0.9", "belief_step_exponent=0.9", "nashconv_tolerance=0.0001",
                    "warm_start=None", "warm_step_offset=0", "refine='none'", "refine_alpha_bounds=None",
                    "refine_max_evaluations=200"):
        assert setting in doc, setting
    assert doc.count("seed=") == 1  # one seed for both games, as the command's --seed


def test_the_result_keeps_its_objects_alive(g1_file):
    result = smg.price(smg.load_scenario(g1_file), alpha=[1.0], beta=[1.5, 2.0])
    payoff = result.leader_payoff
    assert payoff.base is result and payoff.shape == (1, 2)
    eq = result.equilibrium
    probabilities, values = eq["policy"].probabilities.copy(), eq["evaluation"].values.copy()
    policy, evaluation = eq["policy"], eq["evaluation"]
    del result, eq
    smg.price(smg.load_scenario(g1_file), alpha=[0.7], beta=[1.2])  # reuse the memory, had it been freed
    np.testing.assert_array_equal(policy.probabilities, probabilities)
    np.testing.assert_array_equal(evaluation.values, values)
    assert repr(smg.price(smg.load_scenario(g1_file), alpha=[1.0], beta=[1.5])).startswith(
        "<smg.PriceResult storage game, 1 x 1 grid, best alpha = 1, beta = 1.5, U = ")


def test_progress_is_the_commands(g1_file):
    options = {"refine": "nelder-mead", "refine_max_evaluations": 5}
    events = []
    result = smg.price(smg.load_scenario(g1_file), progress=events.append, **options)
    done = subprocess.run([str(SMG), "--progress", "price", str(g1_file), *map(str, flags(options))],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    # The command's steps end with their timing, " (0:01 elapsed, 2.5/s, about 0:02 left)".
    timing = re.compile(r" \(\d+:\d\d elapsed, [^()]*\)$")
    lines = [timing.sub("", line.removeprefix("smg price: ")) for line in done.stderr.splitlines()]
    phases = [e.task for e in events if e.phase]
    assert phases[0].startswith("FP + MDP on the storage game at 9 grid points")
    assert phases[-1] == "refining the best grid point (nelder-mead, at most 5 lower-level solves)"
    steps = [f"{e.task} {e.done}/{e.total}, best U = {e.value:.8g}" for e in events if not e.phase]
    assert [line for line in lines if line in phases] == phases
    assert set(lines) - set(phases) <= set(steps)  # the command prints some steps, at most one a second
    points = [(e.done, e.total) for e in events if e.task == "pricing grid point"]
    assert points[-1] == (9, 9) and [d for d, _ in points] == sorted(d for d, _ in points)
    last = [e for e in events if e.task == "pricing grid point"][-1]
    assert last.elapsed_seconds > 0 and last.steps_per_second > 0 and last.remaining_seconds == 0
    assert any(timing.search(line) for line in done.stderr.splitlines())
    assert len([e for e in events if e.task == "refinement evaluation"]) == result.refinement["evaluations"]


def cli_error(path, *args):
    done = subprocess.run([str(SMG), "price", str(path), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("smg: error: ")
    return done.stderr.removeprefix("smg: error: ").rstrip("\n")


@pytest.mark.parametrize("keywords,flag", [
    ({"refine": "nelder-mead", "refine_alpha_bounds": (21, 19)}, "--refine-alpha-bounds"),
    ({"refine": "nelder-mead", "refine_gamma2_bounds": (0, 1)}, "--refine-gamma2-bounds"),
    ({"refine_beta_bounds": (19, 21)}, "--refine-beta-bounds"),
    ({"refine": "nelder-mead", "refine_beta_bounds": (19.5, 20)}, "--refine-beta-bounds"),  # does not hold the grid
    ({"nashconv_tolerance": 0}, "--nashconv-tolerance"),
    ({"nashconv_tolerance": -1e-3}, "--nashconv-tolerance"),
    ({"refine": "nelder-mead", "refine_max_evaluations": 0}, "--refine-max-evaluations"),
    ({"warm_step_offset": -1}, "--warm-step-offset"),
    ({"nashconv": "none"}, "--nashconv"),
    ({"algorithm": "cce", "refine": "nelder-mead"}, "--refine"),
    ({"algorithm": "cce", "bound": "information-relaxation"}, "--bound-penalty"),
], ids=lambda v: v if isinstance(v, str) else None)
def test_bad_settings_are_the_commands_errors_naming_the_keyword(keywords, flag):
    with pytest.raises(smg.SettingsError) as error:
        smg.price(smg.load_scenario(EXAMPLE2), **keywords)
    keyword = flag.removeprefix("--").replace("-", "_")
    assert error.value.field == keyword
    assert str(error.value).startswith(f"{keyword}=: ")
    theirs = cli_error(EXAMPLE2, *flags(keywords))
    assert theirs.startswith(f"{flag}: ")
    # The same words; a setting the message mentions is a flag there and a keyword here.
    theirs = re.sub(r"--([a-z0-9-]+)", lambda m: m.group(1).replace("-", "_"), theirs.removeprefix(f"{flag}: "))
    assert str(error.value).removeprefix(f"{keyword}=: ") == theirs


def test_an_unknown_refinement_method_or_a_bad_pair_is_refused(g2_scenario):
    with pytest.raises(smg.SettingsError) as error:
        smg.price(g2_scenario, refine="simplex")
    assert error.value.field == "refine"
    assert str(error.value) == 'refine=: "simplex" is not known, must be none, nelder-mead, bobyqa, sbplx or cobyla'
    with pytest.raises(TypeError, match=r"^refine_alpha_bounds=: is a string, must be a pair of numbers"):
        smg.price(g2_scenario, refine="nelder-mead", refine_alpha_bounds="19:21")
    with pytest.raises(TypeError, match=r"^refine_alpha_bounds=: is list, must be a pair of numbers"):
        smg.price(g2_scenario, refine="nelder-mead", refine_alpha_bounds=[19, 20, 21])
    with pytest.raises(TypeError, match=r"price\(\) got an unexpected keyword argument 'refine_alpha_bound' "
                                        r"\(did you mean 'refine_alpha_bounds'\?\)"):
        smg.price(g2_scenario, refine_alpha_bound=(19, 21))
    # A numpy pair is a pair.
    result = smg.price(g2_scenario, refine="nelder-mead", refine_alpha_bounds=np.array([18.0, 22.0]),
                       refine_max_evaluations=3)
    assert result.refinement["bounds"]["alpha"] == (18.0, 22.0)


def test_the_report_prices_the_users_without_batteries_too(g1_file, tmp_path):
    """smg.run_report on a priced storage game: pricing and pricing_without_storage are the
    results of smg price and smg price --without-storage."""
    scenario = smg.load_scenario(g1_file)
    assert smg.plan_report(scenario)["storage_comparison"]
    assert not smg.plan_report(scenario, storage_comparison=False)["storage_comparison"]
    report = smg.run_report(scenario, learn_iterations=10)
    for result, name, extra in ((report.pricing, "with", ()), (report.pricing_without_storage, "without",
                                                                 ("--without-storage",))):
        assert result.game == "storage"
        result.save(tmp_path / f"{name}-py")
        run_cli("price", g1_file, *extra, "--out", tmp_path / f"{name}-cli", "--quiet")
        same_files(tmp_path / f"{name}-py", tmp_path / f"{name}-cli")
    without = report.pricing_without_storage.equilibrium["policy"].scenario
    assert without.bmax.tolist() == [0, 0] and scenario.bmax.tolist() == [1, 1]


def test_the_exact_search_gives_the_cli_files_and_numbers(tmp_path):
    options = {"search": "exact", "exact_alpha_bounds": (15.0, 25.0), "exact_beta_bounds": (15.0, 25.0)}
    result, ours, theirs = priced(EXAMPLE2, options, tmp_path, "exact")
    same_files(ours, theirs)  # price.json only, byte for byte
    assert "grid.csv" not in {p.name for p in theirs.iterdir()}
    doc = json.loads((theirs / "price.json").read_text())["exact"]
    assert result.search == "exact" and result.game == "demand"
    assert result.leader_payoff is None and result.ne_gap is None and result.best_index is None
    x = result.exact_optimum
    for key in ("supremum", "leader_payoff", "attained", "converged", "boxes", "tolerance", "max_boxes", "tie_rule"):
        assert x[key] == doc[key], key
    assert x["box"] == {"alpha": (15.0, 25.0), "beta": (15.0, 25.0)}
    assert x["supremum"] >= x["leader_payoff"] >= x["supremum"] - 1e-9 * abs(x["supremum"])
    assert result.best["alpha"] == doc["best"]["alpha"] and result.best["leader_payoff"] == doc["best"]["leader_payoff"]
    solution = x["equilibrium"]
    assert isinstance(solution, smg.Solution) and solution.ne_gap == 0
    assert solution.leader_payoff == x["leader_payoff"]
    # Above every point of the 101 x 101 grid over the same box.
    grid = smg.price(smg.load_scenario(EXAMPLE2), alpha=np.linspace(15, 25, 101), beta=np.linspace(15, 25, 101))
    assert x["supremum"] >= grid.best["leader_payoff"]
    assert result.search == "exact" and grid.search == "grid" and grid.exact_optimum is None


def test_the_exact_search_refuses_fip_and_bounds_without_it(g2_scenario):
    with pytest.raises(smg.SettingsError) as error:
        smg.price(g2_scenario, search="exact", solver="fip")
    assert error.value.field == "solver"
    with pytest.raises(smg.SettingsError) as error:
        smg.price(g2_scenario, exact_alpha_bounds=(15, 25))
    assert error.value.field == "exact_alpha_bounds"
    with pytest.raises(smg.SettingsError) as error:
        smg.price(g2_scenario, search="exact", exact_beta_bounds=(25, 15))
    assert error.value.field == "exact_beta_bounds"


def test_constraints_give_the_clis_answer_and_block(tmp_path):
    path = ROOT / "scenarios" / "example2_50_users.toml"
    options = {"alpha": [15, 17, 19, 21, 23, 25], "beta": [15, 17, 19, 21, 23, 25], "price_cap": 1.1,
               "bill_increase_max": 0.05}
    result = smg.price(smg.load_scenario(path), **options)
    done = subprocess.run([str(SMG), "price", str(path), "--alpha", "15:25:6", "--beta", "15:25:6", "--price-cap",
                           "1.1", "--bill-increase-max", "0.05", "--format", "json", "--quiet"],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert result.constraints == doc["constraints"]
    assert result.best["leader_payoff"] == doc["best"]["leader_payoff"]
    assert all(check["holds"] for check in result.constraints["at_best"])
    assert smg.price(smg.load_scenario(path)).constraints is None
    with pytest.raises(smg.SettingsError, match="price_cap"):
        smg.price(smg.load_scenario(path), price_cap=-1)


def test_constraints_on_the_storage_game_give_the_clis_answer(g1_file):
    result = smg.price(smg.load_scenario(g1_file), revenue_max=5, peak_cap=7)
    done = subprocess.run([str(SMG), "price", str(g1_file), "--revenue-max", "5", "--peak-cap", "7", "--format",
                           "json", "--quiet"], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert result.constraints == doc["constraints"]
    assert doc["constraints"]["binding"] == ["revenue_max"]
    assert result.best["leader_payoff"] == doc["best"]["leader_payoff"]
    feasible = [p for p in doc["grid"] if p["feasible"]]
    assert 0 < len(feasible) < len(doc["grid"])
    assert doc["best"]["leader_payoff"] == max(p["leader_payoff"] for p in feasible)


def test_the_bill_constraint_on_the_storage_game_gives_the_clis_answer(g1_file):
    """Utility tables and batteries: the flat tariff's bills from the users' MDP responses (issue 21)."""
    result = smg.price(smg.load_scenario(g1_file), bill_increase_max=0.05)
    done = subprocess.run([str(SMG), "price", str(g1_file), "--bill-increase-max", "0.05", "--format", "json",
                           "--quiet"], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert result.constraints == doc["constraints"]
    assert doc["constraints"]["binding"] == ["bill_increase_max[users[0]]"]
    assert all(check["holds"] for check in result.constraints["at_best"])
    assert result.best["leader_payoff"] <= smg.price(smg.load_scenario(g1_file)).best["leader_payoff"]


def test_the_exact_search_under_constraints_gives_the_clis_answer():
    path = ROOT / "scenarios" / "example2_50_users.toml"
    result = smg.price(smg.load_scenario(path), search="exact", exact_alpha_bounds=(15.0, 25.0),
                       exact_beta_bounds=(15.0, 25.0), price_cap=1.1, revenue_min=1000)
    done = subprocess.run([str(SMG), "price", str(path), "--search", "exact", "--exact-alpha-bounds", "15:25",
                           "--exact-beta-bounds", "15:25", "--price-cap", "1.1", "--revenue-min", "1000", "--format",
                           "json", "--quiet"], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert result.constraints == doc["constraints"]
    assert doc["constraints"]["binding"] == ["price_cap"]
    assert all(check["holds"] for check in doc["constraints"]["at_best"])
    assert result.exact_optimum["leader_payoff"] == doc["exact"]["leader_payoff"]
    with pytest.raises(smg.SettingsError, match="bill_increase_max"):
        smg.price(smg.load_scenario(path), search="exact", bill_increase_max=0.05)


def test_compare_gives_the_clis_tariffs(tmp_path):
    path = ROOT / "scenarios" / "example2_50_users.toml"
    result = smg.price(smg.load_scenario(path), alpha=[15, 20, 25], beta=[15, 20, 25], compare=True)
    done = subprocess.run([str(SMG), "price", str(path), "--alpha", "15:25:3", "--beta", "15:25:3", "--compare",
                           "--format", "json", "--quiet"], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert [t["tariff"] for t in result.comparison] == ["flat", "time_of_use_best", "scenario", "best",
                                                        "per_stage_best"]
    for mine, theirs in zip(result.comparison, doc["comparison"]):
        assert {k: v for k, v in mine.items() if not k.startswith("expected_")} == theirs
    frame = smg.compare(*result.comparison)
    assert list(frame.index) == ["flat", "time_of_use_best", "scenario", "best", "per_stage_best"]
    assert smg.price(smg.load_scenario(path)).comparison is None


def test_compare_blocks_gives_the_clis_time_of_use_tariff():
    path = ROOT / "scenarios" / "example2_50_users.toml"
    result = smg.price(smg.load_scenario(path), alpha=[19, 20], beta=[19, 20], compare=True, compare_blocks="1-3,4-7")
    done = subprocess.run([str(SMG), "price", str(path), "--alpha", "19:20:2", "--beta", "19:20:2", "--compare",
                           "--compare-blocks", "1-3,4-7", "--format", "json", "--quiet"],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    theirs = json.loads(done.stdout)["comparison"][1]
    mine = result.comparison[1]
    assert {k: v for k, v in mine.items() if not k.startswith("expected_")} == theirs
    blocks = mine["optimum"]["blocks"]
    assert [(b["first_stage"], b["last_stage"]) for b in blocks] == [(1, 3), (4, 7)]
    assert mine["leader_payoff"] <= mine["optimum"]["supremum"]
    with pytest.raises(smg.SettingsError, match="compare_blocks"):
        smg.price(smg.load_scenario(path), alpha=[19], beta=[19], compare=True, compare_blocks="1-3,5-7")


def test_the_per_stage_refinement_gives_the_cli_files_and_one_alpha_and_beta_per_stage(tmp_path):
    """refine_per_stage: the refinement starts from the best grid point as a per-stage rule (every
    α_t = α, β_t = β) and searches 2T parameters; Python's result is the command's files."""
    options = {"refine": "sbplx", "refine_max_evaluations": 40, "refine_per_stage": True}
    result, ours, theirs = priced(EXAMPLE2, options, tmp_path, "g2")
    same_files(ours, theirs)
    doc = json.loads((theirs / "price.json").read_text())
    refinement = result.refinement
    check_refinement(refinement, doc["refinement"])
    stages = 7
    assert refinement["trace"]["alpha"].shape == refinement["trace"]["beta"].shape == (refinement["evaluations"], stages)
    start, best = refinement["start"], refinement["best"]
    assert start["rule"] == best["rule"] == "per-stage"
    assert start["alpha"] == [result.best["alpha"]] * stages and start["beta"] == [result.best["beta"]] * stages
    assert best["leader_payoff"] >= result.best["leader_payoff"]
    assert refinement["improved"] and "refined per stage (sbplx)" in repr(result)
    solution = refinement["equilibrium"]
    assert solution.pricing["rule"] == "per-stage"
    assert solution.pricing["alpha"] == best["alpha"] and solution.pricing["beta"] == best["beta"]
    assert solution.leader_payoff == best["leader_payoff"]
    with pytest.raises(smg.SettingsError) as error:
        smg.price(smg.load_scenario(EXAMPLE2), refine_per_stage=True)
    assert error.value.field == "refine_per_stage"


def test_every_grid_point_of_the_demand_game_carries_its_ne_gap(tmp_path):
    """Issue 24: grid.csv's ne_gap was empty on every row but the best. Every point of G2's grid now
    carries the NE gap of its solved profile, in PriceResult.ne_gap, to_frame() and grid.csv, the
    CLI's too, and equal to the gap of the profile smg.solve finds at that point's prices."""
    scenario = smg.load_scenario(EXAMPLE2)
    alpha, beta = [15, 20, 25], [15, 20, 25]
    result = smg.price(scenario, alpha=alpha, beta=beta)
    assert result.ne_gap.shape == (3, 3) and not np.isnan(result.ne_gap).any()
    for i, a in enumerate(alpha):
        for j, b in enumerate(beta):
            assert result.ne_gap[i, j] == smg.solve(scenario.with_pricing(alpha=a, beta=b)).ne_gap
    assert result.to_frame()["ne_gap"].notna().all()
    run_cli("price", EXAMPLE2, "--alpha", "15:25:3", "--beta", "15:25:3", "--out", tmp_path / "out", "--quiet")
    rows = (tmp_path / "out" / "grid.csv").read_text().splitlines()
    assert rows[0] == "alpha,beta,leader_payoff,ne_gap" and len(rows) == 10
    assert all(row.split(",")[3] != "" for row in rows[1:]), rows
    doc = json.loads((tmp_path / "out" / "price.json").read_text())
    assert all("ne_gap" in point for point in doc["grid"])


def test_the_leader_against_the_learned_cce_is_the_commands(g1_file, tmp_path):
    """algorithm="cce": every point to CCE gap <= the tolerance, the certificate named the CCE gap
    in the arrays, best, equilibrium and to_frame(), and the command's files byte for byte."""
    options = {"algorithm": "cce", "nashconv_tolerance": 1e-3, "alpha": "0.5,1.5", "beta": "1,2"}
    result = smg.price(smg.load_scenario(g1_file), algorithm="cce", nashconv_tolerance=1e-3, alpha=[0.5, 1.5],
                       beta=[1.0, 2.0])
    ours, theirs = tmp_path / "cce-py", tmp_path / "cce-cli"
    result.save(ours)
    run_cli("price", g1_file, *flags(options), "--out", theirs, "--quiet")
    same_files(ours, theirs)
    doc = json.loads((theirs / "price.json").read_text())
    assert doc["lower_level"] == "storage game, regret matching (the learned CCE)"
    grid = doc["grid"]
    for name, key in (("cce_gap", "cce_gap_mean"), ("cce_gap_sum", "cce_gap_sum"), ("cce_gap_max", "cce_gap_max"),
                      ("leader_payoff", "leader_payoff"), ("iterations", "iterations")):
        np.testing.assert_array_equal(getattr(result, name).reshape(-1), [g[key] for g in grid], err_msg=name)
    assert (result.cce_gap <= 1e-3).all() and result.converged.all() and np.isnan(result.nashconv).all()
    assert result.best == {k: doc["best"].get(k) for k in result.best}
    assert result.best["certified"] == "CCE gap" and "nashconv_mean" not in result.best
    assert result.equilibrium["cce_gap_mean"] == doc["best"]["cce_gap_mean"]
    rows = (theirs / "grid.csv").read_text().splitlines()
    frame = result.to_frame()
    assert list(frame.columns) == rows[0].split(",")
    assert frame["cce_gap_method"].tolist() == [r.split(",")[8] for r in rows[1:]]
    assert result.leader_payoff.max() == doc["best"]["leader_payoff"]
    assert "CCE gap" in repr(result)
    back = pickle.loads(pickle.dumps(result))  # the points' CCE gaps and regret matching's options travel too
    assert back.best == result.best
    np.testing.assert_array_equal(back.cce_gap, result.cce_gap)
    back.save(tmp_path / "cce-pickled")
    same_files(tmp_path / "cce-pickled", theirs)
    fp = smg.price(smg.load_scenario(g1_file), alpha=[0.5], beta=[1.0])
    assert fp.cce_gap is None and fp.cce_gap_max is None
