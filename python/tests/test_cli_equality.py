"""The module's results are the CLI's: on every bundled scenario, each job that applies to it
(as smg report decides, smg.plan_report) gives the numbers `smg ... --format json` prints, and
save() writes the files `--out` writes, byte for byte."""

import filecmp
import functools
import json
import subprocess

import numpy as np
import pytest

from conftest import PVDAQ, ROOT, SCENARIOS, SMG, run_cli, smg

LEARN_ITERATIONS, LEARN_SEED = 60, 5


def optional(value):
    return np.nan if value is None else value


def check_solution(solution, doc):
    """`solution` (smg.Solution) against the JSON of smg solve (or of price's best point)."""
    assert solution.users == doc["users"]
    assert solution.solver == doc["solver"]
    assert solution.selection == doc["selection"]
    assert solution.ne_gap == doc["ne_gap"]
    assert solution.leader_payoff == doc["leader_payoff"]
    assert solution.expected_potential == doc["expected_potential"]
    stages = doc["stages"]
    assert len(stages) == solution.stages * solution.levels
    fields = {"e": solution.energy, "probability": solution.probability, "total_demand": solution.total_demand,
              "price": solution.price, "controllable": solution.controllable,
              "potential": solution.stage_potential, "ne_gap": solution.stage_ne_gap}
    for s, stage in enumerate(stages):
        t, level = divmod(s, solution.levels)
        assert stage["t"] == t + 1
        assert stage["omega"] == solution.omega[level]
        for name, values in fields.items():
            np.testing.assert_equal(values[t, level], optional(stage[name]), err_msg=f"{name} at stage game {s}")
        # The profile: per user where the JSON has it, else its sum.
        if "demands" in stage:
            np.testing.assert_array_equal(solution.demands[t, level], stage["demands"])
        assert solution.demands[t, level].sum(dtype=np.int64) == stage["total_demand"]
    if "values" in doc:
        np.testing.assert_array_equal(solution.values, doc["values"])


def _plans():
    """What smg report runs on each bundled scenario (loaded once at collection, then dropped)."""
    plans = {}
    for path in SCENARIOS:
        plans[path] = smg.plan_report(smg.load_scenario(path))
    return plans


PLANS = _plans()


def scenarios_where(*jobs):
    return [path for path, plan in PLANS.items() if all(plan[job] for job in jobs)]


@functools.lru_cache(maxsize=1)  # the 10^6-user scenarios one at a time
def load(path):
    return smg.load_scenario(path)


def test_every_bundled_scenario_has_a_job():
    for path, plan in PLANS.items():
        assert plan["g2"] or plan["learn"], path.name


@pytest.mark.parametrize("path", scenarios_where("g2"), ids=lambda p: p.stem)
def test_solve(path):
    scenario = load(path)
    solution = smg.solve(scenario)
    doc = run_cli("solve", path, "--format", "json")
    check_solution(solution, doc)
    assert solution.storage_nashconv == doc.get("storage_nashconv")


@pytest.mark.parametrize("path", [p for p in SCENARIOS if not PLANS[p]["g2"]], ids=lambda p: p.stem)
def test_solve_refuses_as_the_cli_does(path):
    with pytest.raises(smg.Error) as error:
        smg.solve(load(path))
    done = subprocess.run([str(SMG), "solve", str(path)], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 1
    assert done.stderr == f"smg: error: {error.value}\n"


@pytest.mark.parametrize("path", scenarios_where("fip"), ids=lambda p: p.stem)
def test_fip(path):
    seed = PLANS[path]["seed"]
    fip = smg.solve(load(path), solver="fip", seed=seed)
    doc = run_cli("solve", path, "--solver", "fip", "--seed", seed, "--format", "json")
    check_solution(fip, doc)
    assert fip.fip["iterations"] == doc["fip"]["iterations"]
    assert fip.fip["converged"] == doc["fip"]["converged"]
    assert fip.fip["max_delta_v"][-1] == doc["fip"]["final_max_delta_v"]


# Pricing against the demand game: the storage game's (minutes on the bundled value_of_storage
# scenarios) is compared with the command on small scenarios in test_price.py.
@pytest.mark.parametrize("path", scenarios_where("pricing", "g2"), ids=lambda p: p.stem)
def test_price(path):
    pricing = smg.price(load(path))
    doc = run_cli("price", path, "--format", "json")
    grid = doc["grid"]
    frame = pricing.to_frame()
    np.testing.assert_array_equal(frame["alpha"], [g["alpha"] for g in grid])
    np.testing.assert_array_equal(frame["beta"], [g["beta"] for g in grid])
    np.testing.assert_array_equal(pricing.leader_payoff.reshape(-1), [g["leader_payoff"] for g in grid])
    best = doc["best"]
    assert pricing.best == {k: best[k] for k in pricing.best}  # price.json's best but its stages
    assert set(best) - set(pricing.best) == {"stages"}
    equilibrium = pricing.equilibrium
    assert equilibrium.ne_gap == best["ne_gap"] and equilibrium.selection == best["selection"]
    for s, stage in enumerate(best["stages"]):
        t, level = divmod(s, equilibrium.levels)
        assert (equilibrium.total_demand[t, level], equilibrium.price[t, level]) == (stage["total_demand"],
                                                                                     stage["price"])


@pytest.mark.parametrize("path", scenarios_where("learn"), ids=lambda p: p.stem)
def test_learn_and_evaluate(path, tmp_path):
    scenario = load(path)
    learning = smg.learn(scenario, iterations=LEARN_ITERATIONS, seed=LEARN_SEED)
    doc = run_cli("learn", path, "--iterations", LEARN_ITERATIONS, "--seed", LEARN_SEED, "--format", "json",
                  "--out", tmp_path / "cli-learn")
    assert learning.iterations == doc["iterations"] and learning.variant == doc["variant"]
    assert learning.schedule == doc["checkpoints"]
    np.testing.assert_array_equal(learning.nashconv_iterations, [p["iteration"] for p in doc["nashconv"]])
    np.testing.assert_array_equal(learning.nashconv_sum_over_users, [p["sum_over_users"] for p in doc["nashconv"]])
    np.testing.assert_array_equal(learning.nashconv_mean_per_user, [p["mean_per_user"] for p in doc["nashconv"]])
    assert learning.nashconv_methods == [p["method"] for p in doc["nashconv"]]
    np.testing.assert_array_equal(learning.values, doc["values"])
    assert learning.leader_payoff == doc["evaluation"]["leader_payoff"]
    assert learning.evaluation.method == doc["evaluation"]["method"]
    rows = [(u["class"], s["t"], s["level"], s["b"], a["d"], a["c"], a["p"])
            for u in json.loads((tmp_path / "cli-learn" / "policy.json").read_text())["policy"]
            for s in u["states"] for a in s["actions"]]  # the policy is in policy.json, not learn.json
    frame = learning.to_frame()[["class", "t", "level", "b", "d", "c", "probability"]]
    assert list(learning.policy.counts) == [c["count"] for c in doc["classes"]]
    assert list(frame.itertuples(index=False, name=None)) == rows

    # The learned policy through a file, evaluated by both.
    policy_file = tmp_path / "policy.json"
    learning.policy.save(policy_file)
    doc = run_cli("evaluate", path, "--policy", policy_file, "--format", "json")
    for evaluation in (smg.evaluate(scenario, policy_file), smg.evaluate(scenario, learning.policy)):
        np.testing.assert_array_equal(evaluation.values, doc["values"])
        assert evaluation.leader_payoff == doc["evaluation"]["leader_payoff"]
        assert evaluation.nashconv["sum_over_users"] == doc["nashconv"]["sum_over_users"]
        assert evaluation.nashconv["mean_per_user"] == doc["nashconv"]["mean_per_user"]
        assert list(evaluation.counts) == doc["evaluation"]["counts"]
        assert evaluation.nashconv["method"] == doc["nashconv"]["method"]
        np.testing.assert_array_equal(evaluation.nashconv["best_response_values"],
                                      doc["nashconv"]["best_response_values"])
        stages = evaluation.stages_frame()
        np.testing.assert_array_equal(stages["total_demand"], [s["total_demand"] for s in doc["evaluation"]["stages"]])
        assert evaluation.sales == doc["evaluation"]["sales"]
        assert evaluation.sales_standard_errors == doc["evaluation"].get("sales_standard_errors")
        assert evaluation.nashconv_bound is None and "nashconv_bound" not in doc


def test_the_information_relaxation_bound_is_the_clis(storage_scenario, tmp_path):
    """bound="information-relaxation" gives evaluate's and learn's nashconv_bound (docs/model.md 4.8)."""
    path = storage_scenario.source
    learning = smg.learn(storage_scenario, iterations=20, bound="information-relaxation", bound_samples=50)
    doc = run_cli("learn", path, "--iterations", 20, "--bound", "information-relaxation", "--bound-samples", 50,
                  "--format", "json")
    for ours, theirs in ((learning.evaluation.nashconv_bound, doc["nashconv_bound"]),):
        for key in ("exact", "paths", "penalty", "mean_per_user", "sum_over_users", "standard_error",
                    "confidence_bound"):
            assert ours[key] == theirs[key], key
        np.testing.assert_array_equal(ours["gains"], theirs["gains"])
    policy_file = tmp_path / "policy.json"
    learning.policy.save(policy_file)
    doc = run_cli("evaluate", path, "--policy", policy_file, "--bound", "information-relaxation", "--format", "json")
    bound = smg.evaluate(storage_scenario, policy_file, bound="information-relaxation").nashconv_bound
    assert bound["kind"] == doc["nashconv_bound"]["kind"] == "information relaxation"
    assert bound["mean_per_user"] == doc["nashconv_bound"]["mean_per_user"]
    assert bound["mean_per_user"] >= doc["nashconv"]["mean_per_user"] - 1e-9 or not doc["nashconv_bound"]["exact"]


def test_the_cce_gaps_bound_is_the_clis_and_holds_the_exact_gap(storage_scenario):
    """algorithm="cce" with the bound: learn.json's cce_gap_bound, Evaluation.cce_gap_bound (docs/model.md 4.8)."""
    flags = dict(algorithm="cce", iterations=40, bound="information-relaxation", bound_penalty="none")
    learning = smg.learn(storage_scenario, **flags)
    doc = run_cli("learn", storage_scenario.source, "--algorithm", "cce", "--iterations", 40, "--bound",
                  "information-relaxation", "--bound-penalty", "none", "--format", "json")
    assert "nashconv_bound" not in doc and learning.evaluation.nashconv_bound is None
    ours, theirs = learning.evaluation.cce_gap_bound, doc["cce_gap_bound"]
    for key in ("kind", "method", "exact", "paths", "penalty", "mean_per_user", "sum_over_users", "standard_error"):
        assert ours[key] == theirs[key], key
    np.testing.assert_array_equal(ours["gains"], theirs["gains"])
    exact_gap = doc["cce_gap"][-1]  # a small game: every path enumerated, the history tree exact
    assert theirs["exact"] and exact_gap["method"] == "history tree (exact)"
    assert theirs["mean_per_user"] >= exact_gap["mean_per_user"] - 1e-12
    with pytest.raises(smg.SettingsError, match="bound_penalty"):
        smg.learn(storage_scenario, **{**flags, "bound_penalty": "markov"})


def same_files(ours, theirs):
    names = sorted(p.name for p in theirs.iterdir())
    assert sorted(p.name for p in ours.iterdir()) == names
    match, mismatch, errors = filecmp.cmpfiles(ours, theirs, names, shallow=False)
    assert not mismatch and not errors, f"differ: {mismatch + errors}"


def test_save_writes_the_cli_files(g2_scenario, storage_scenario, tmp_path):
    path = g2_scenario.source
    smg.solve(g2_scenario, solver="fip").save(tmp_path / "solve")
    run_cli("solve", path, "--solver", "fip", "--out", tmp_path / "cli-solve", "--quiet")
    same_files(tmp_path / "solve", tmp_path / "cli-solve")

    smg.price(g2_scenario).save(tmp_path / "price")
    run_cli("price", path, "--out", tmp_path / "cli-price", "--quiet")
    same_files(tmp_path / "price", tmp_path / "cli-price")

    smg.learn(storage_scenario, iterations=30, seed=2).save(tmp_path / "learn")
    run_cli("learn", storage_scenario.source, "--iterations", 30, "--seed", 2, "--out", tmp_path / "cli-learn",
            "--quiet")
    same_files(tmp_path / "learn", tmp_path / "cli-learn")

    # A saved policy reads back as the same policy.
    policy = smg.load_policy(storage_scenario, tmp_path / "learn" / "policy.json")
    np.testing.assert_array_equal(policy.probabilities,
                                  smg.learn(storage_scenario, iterations=30, seed=2).policy.probabilities)


CHAIN = {"layout": "day-hours", "from": "2012-01-01", "to": "2012-06-30", "days": 7, "per_stage": True,
         "initial": "empirical", "empty_rows": "stay", "nonnegative": True, "scale": 1e6, "round_levels": 1e4}


def chain_flags(settings):
    flags = []
    for name, value in settings.items():
        flag = "--" + name.replace("_", "-")
        flags += [flag] if value is True else [flag, value]
    return flags


def chain_keywords(settings):
    return {("from_" if k == "from" else k): v for k, v in settings.items()}


def test_chain_estimate_gives_the_cli_numbers_from_a_file_and_from_pandas():
    import pandas as pd

    doc = run_cli("chain", "estimate", "--csv", PVDAQ, "--time-column", "measured_on", "--value-column",
                  "ac_power_2", *chain_flags(CHAIN), "--format", "json")
    table = pd.read_csv(PVDAQ, float_precision="round_trip")  # pandas' default parser may round differently
    series = pd.Series(table["ac_power_2"].to_numpy(), index=pd.to_datetime(table["measured_on"]))
    estimates = [
        smg.estimate_chain(PVDAQ, time_column="measured_on", value_column="ac_power_2", **chain_keywords(CHAIN)),
        smg.estimate_chain(series, **chain_keywords(CHAIN)),
        smg.estimate_chain(table, time_column="measured_on", value_column="ac_power_2", **chain_keywords(CHAIN)),
        smg.estimate_chain((series.index.to_numpy(), series.to_numpy()), **chain_keywords(CHAIN)),
    ]
    for estimate in estimates:
        assert estimate.forecast == doc["forecast"]
        assert estimate.levels == doc["levels"]
        np.testing.assert_array_equal(estimate.transition, doc["transition"])
        np.testing.assert_array_equal(estimate.counts, doc["counts"])
        assert estimate.initial == doc["initial"]
        assert estimate.replicate_labels == [r["label"] for r in doc["replicates"]]
        np.testing.assert_array_equal(estimate.replicates, [r["values"] for r in doc["replicates"]])
        assert estimate.series["rows"] == doc["series"]["rows"]
        assert estimate.series["blanks"] == doc["series"]["blanks"]
    # numpy datetime64 stamps are UTC-naive: taken as local time at +00:00, so the days shift.
    assert estimates[3].series["clipped_negatives"] == doc["series"]["clipped_negatives"]

    # The estimated chain pastes into a scenario as the CLI's TOML does.
    toml = run_cli("chain", "estimate", "--csv", PVDAQ, "--time-column", "measured_on", "--value-column",
                   "ac_power_2", *chain_flags(CHAIN), "--format", "toml")
    assert estimates[0].to_toml() == toml


def test_a_saved_chain_is_the_clis_file_and_never_replaces_its_csv(tmp_path):
    """ChainEstimate.save writes (streamed, as the CLI does) the bytes of `smg chain estimate --format F
    --out FILE`; like the CLI (issue 25.1) it refuses to write over the CSV it was estimated from, or a folder."""
    import shutil

    csv = tmp_path / "pv.csv"
    shutil.copyfile(PVDAQ, csv)
    estimate = smg.estimate_chain(csv, time_column="measured_on", value_column="ac_power_2", **chain_keywords(CHAIN))
    for fmt in ("toml", "table"):
        run_cli("chain", "estimate", "--csv", csv, "--time-column", "measured_on", "--value-column", "ac_power_2",
                *chain_flags(CHAIN), "--format", fmt, "--out", tmp_path / f"cli.{fmt}")
        estimate.save(tmp_path / f"py.{fmt}", fmt)
        assert (tmp_path / f"py.{fmt}").read_bytes() == (tmp_path / f"cli.{fmt}").read_bytes(), fmt
    estimate.save(tmp_path / "py.json", "json")
    assert json.loads((tmp_path / "py.json").read_text())["transition"] == run_cli(
        "chain", "estimate", "--csv", csv, "--time-column", "measured_on", "--value-column", "ac_power_2",
        *chain_flags(CHAIN), "--format", "json")["transition"]
    with pytest.raises(smg.Error, match=r"pv\.csv: is the input file .*pv\.csv; writing the output there would "
                                        r"replace it: give another file$"):
        estimate.save(csv)
    assert csv.read_bytes() == PVDAQ.read_bytes()
    with pytest.raises(smg.Error, match=r": is a directory; the output is one file"):
        estimate.save(tmp_path)


def test_cce_learning_names_its_certificate_and_saves_what_the_cli_writes(storage_scenario, tmp_path):
    learned = smg.learn(storage_scenario, iterations=40, algorithm="cce", checkpoint_every=10)
    assert learned.certificate == "CCE gap"
    assert list(learned.cce_gap_iterations) == [0, 10, 20, 30, 40]
    assert len(learned.nashconv_iterations) == 0
    gaps = learned.cce_gap_mean_per_user
    assert gaps[-1] < gaps[0]
    assert all(m >= g - 1e-12 for m, g in zip(learned.cce_gap_max_per_user, gaps))
    assert learned.cce_gap_methods[0].endswith("(exact)") or learned.cce_gap_methods[0].endswith("(approximate)")
    learned.save(tmp_path / "learn")
    run_cli("learn", storage_scenario.source, "--iterations", 40, "--algorithm", "cce", "--checkpoint-every", 10,
            "--out", tmp_path / "cli-learn", "--quiet")
    same_files(tmp_path / "learn", tmp_path / "cli-learn")
    assert (tmp_path / "learn" / "cce_gap.csv").is_file()
    assert smg.learn(storage_scenario, iterations=40, algorithm="fp").certificate == "NashConv"


TWO_TIER = ROOT / "tests" / "data" / "tariffs" / "two_tier_50_users.toml"


def test_two_tier_solve_gives_the_cli_numbers_and_files(tmp_path):
    """A price nonlinear in demand (docs/model.md 3.3a): best-response dynamics of a general game,
    the same numbers and files from Python as from smg solve."""
    scenario = smg.load_scenario(TWO_TIER)
    solution = smg.solve(scenario)  # the scenario's [solver] method = "fip"
    doc = run_cli("solve", TWO_TIER, "--format", "json")
    check_solution(solution, doc)
    assert solution.solver == "best-response dynamics (general game)"
    assert solution.pricing == {"rule": "two-tier", "alpha": 19.0, "beta": 20.0, "gamma1": 1.0, "gamma2": 1.0,
                                "threshold": 100.0, "alpha_high": 57.0}
    assert solution.fip["converged"] and solution.fip["iterations"] == doc["fip"]["iterations"]
    assert solution.ne_gap == 0.0 and solution.expected_potential is None
    assert np.isnan(solution.fip["expected_potential"]).all() and solution.fip["ne_gap"][-1] == 0.0
    subprocess.run([str(SMG), "solve", str(TWO_TIER), "--out", str(tmp_path / "cli"), "--quiet"], check=True,
                   cwd=ROOT, capture_output=True)
    solution.save(tmp_path / "py")
    for name in ("stages.csv", "demands.csv", "users.csv", "fip_trace.csv"):
        assert filecmp.cmp(tmp_path / "cli" / name, tmp_path / "py" / name, shallow=False), name
    import pickle  # a sweep's worker sends it back whole: the rule with its threshold and alpha_high
    again = pickle.loads(pickle.dumps(solution))
    assert again.pricing == solution.pricing
    np.testing.assert_array_equal(again.fip["ne_gap"], solution.fip["ne_gap"])


def test_two_tier_refuses_the_potential_maximiser_and_the_storage_game():
    scenario = smg.load_scenario(TWO_TIER)
    with pytest.raises(smg.Error, match=r'solver=: is "potential".*not exact potential games.*solver = "fip"'):
        smg.solve(scenario, solver="potential")
    with pytest.raises(smg.Error, match=r'pricing\.rule: is "two-tier".*the storage game G1'):
        smg.learn(scenario, iterations=2)


def test_cce_band_is_learn_jsons_block(tmp_path):
    """LearnResult.cce_band (docs/python.md) is learn.json's "cce_band": Example 3 without batteries,
    with leader costs; None when not computed."""
    text = (ROOT / "scenarios" / "example3_3_users.toml").read_text()
    text = text.replace("bmax = 2 ", "bmax = 0 ").replace("cmax = 6 ", "cmax = 4 ")
    path = tmp_path / "no_batteries.toml"
    path.write_text(text + "\n[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 8\n")
    scenario = smg.load_scenario(path)
    learned = smg.learn(scenario, iterations=100, algorithm="cce", cce_band="true")
    doc = run_cli("learn", path, "--iterations", 100, "--algorithm", "cce", "--cce-band", "true", "--format", "json")
    assert learned.cce_band == doc["cce_band"]
    band = learned.cce_band
    assert band["lowest"] <= band["highest"]
    assert band["under_the_cce"]["leader_payoff"] == learned.leader_payoff
    learned.save(tmp_path / "learn")
    assert json.loads((tmp_path / "learn" / "learn.json").read_text())["cce_band"] == band
    assert smg.learn(scenario, iterations=10, algorithm="cce", cce_band="false").cce_band is None
    assert smg.learn(scenario, iterations=10).cce_band is None
    with pytest.raises(smg.SettingsError, match="cce_band"):
        smg.learn(scenario, iterations=10, cce_band="true")
