"""Properties over random valid scenarios (issue 25), with Hypothesis: a generator of small
scenarios, and what must hold on every one of them.

Budgets: the "ci" profile (the default, run by scripts/test.sh python) tries 50 examples per property (25 for
learning),
derandomized (the same examples every run), in well under a minute; the "long" profile tries
2000 per property with fresh random examples: scripts/properties.sh (SMG_HYPOTHESIS_PROFILE=long).
A counterexample Hypothesis shrinks is printed as a scenario text: add it below as a regression
case with @example.

Two properties of the storage game are C++ tests over seeded random scenarios instead
(src/smg/storage_game/storage_game_properties_test.cpp), because they need what the module does
not show: NashConv equal between the class and the per-user expansion of a game, and energy
conserved by the battery dynamics in expectation (the battery's step and lottery per action).
"""

import filecmp
import json
import os
import subprocess
from fractions import Fraction

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from conftest import SMG, smg  # noqa: E402

settings.register_profile("ci", max_examples=50, deadline=None, derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("long", max_examples=2000, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get("SMG_HYPOTHESIS_PROFILE", "ci"))


def toml_list(values):
    return "[" + ", ".join(str(v) for v in values) + "]"


@st.composite
def scenarios(draw, storage=False):
    """The text of a valid scenario: 1-3 stages, 1-3 levels, 1-3 groups of 1-4 users; with
    `storage`, batteries (bmax ≥ 1, cmax = dmax + bmax) and at most 3 users."""
    T = draw(st.integers(1, 3))
    L = draw(st.integers(1, 3))
    forecast = [draw(st.integers(4, 30)) for _ in range(T)]
    levels = sorted({draw(st.integers(-3, 3)) for _ in range(L)}, reverse=True)
    L = len(levels)
    rows = []
    for _ in range(L):
        w = [draw(st.integers(1, 6)) for _ in range(L)]
        cells = [Fraction(x, sum(w)) for x in w]
        rows.append("[" + ", ".join(str(c) if c.denominator == 1 else f'"{c}"' for c in cells) + "]")
    alpha = draw(st.sampled_from([0.5, 1, 1.5, 2, 3]))
    beta = draw(st.sampled_from([0.5, 1, 1.5, 2]))
    gamma1 = draw(st.sampled_from([0.5, 1, 2]))
    gamma2 = draw(st.sampled_from([0.5, 1, 2]))
    text = (f"[renewables]\nforecast = {toml_list(forecast)}\nlevels = {toml_list(levels)}\n"
            f"transition = [{', '.join(rows)}]\n"
            f"[pricing]\nalpha = {alpha}\nbeta = {beta}\ngamma1 = {gamma1}\ngamma2 = {gamma2}\n")
    if draw(st.booleans()):
        text += "[leader]\nunit_cost = 1\npenalty = 0.01\ntarget = 5\n"
    groups = draw(st.integers(1, 1 if storage else 3))
    for _ in range(groups):
        count = draw(st.integers(1, 3 if storage else 4))
        thetas = [draw(st.sampled_from([0.5, 0.9, 1, 1.1, 1.7, 3])) for _ in range(count)]
        dmax = draw(st.integers(1, 3 if storage else 4))
        text += f"[[users]]\ntheta = {toml_list(thetas)}\ndmax = {dmax}\n"
        if storage:
            bmax = draw(st.integers(1, 2))
            text += f"bmax = {bmax}\ncmax = {dmax + bmax}\n"
    return text


def cli(tmp_path, text, *args):
    path = tmp_path / "s.toml"
    path.write_text(text)
    done = subprocess.run([str(SMG), args[0], str(path), *args[1:]], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


# Shrunk by the long profile (scripts/properties.sh, 2026-12-25): users exactly at the
# threshold (θ = 0.5 = b + a·(D − 1) + a·d), whose tie rounding tipped to a gain of 4e-17.
@example('[renewables]\nforecast = [8]\nlevels = [1, 0]\ntransition = [["1/2", "1/2"], ["1/2", "1/2"]]\n'
         '[pricing]\nalpha = 2\nbeta = 1\ngamma1 = 1\ngamma2 = 1\n[[users]]\ntheta = [0.5, 0.5, 0.5]\ndmax = 2\n'
         '[[users]]\ntheta = [0.5]\ndmax = 1\n[[users]]\ntheta = [0.5, 0.5]\ndmax = 2\n')
@given(scenarios())
def test_the_demand_games_equilibrium_has_ne_gap_zero_and_fip_finds_no_higher_potential(text):
    scenario = smg.parse_scenario(text)
    exact = smg.solve(scenario)
    assert exact.ne_gap == 0
    assert np.all(exact.stage_ne_gap == 0)
    fip = smg.solve(scenario, solver="fip", seed=3)
    assert fip.ne_gap <= 1e-9 * max(1.0, abs(fip.expected_potential))
    # The potential maximiser maximises the potential of every stage game: FIP's Nash
    # equilibrium (a local maximum) is never above it.
    assert np.all(fip.stage_potential <= exact.stage_potential + 1e-9 * (1 + np.abs(exact.stage_potential)))


@given(scenarios())
def test_python_equals_the_cli_and_the_same_seed_gives_the_same_bytes(tmp_path_factory, text):
    tmp = tmp_path_factory.mktemp("p")
    doc = json.loads(cli(tmp, text, "solve", "--format", "json", "--solver", "fip", "--seed", "7"))
    again = cli(tmp, text, "solve", "--format", "json", "--solver", "fip", "--seed", "7")
    assert json.dumps(doc, indent=2) + "\n" == again or json.loads(again) == doc
    assert cli(tmp, text, "solve", "--format", "json", "--solver", "fip", "--seed", "7") == again
    solution = smg.solve(smg.parse_scenario(text), solver="fip", seed=7)
    assert solution.ne_gap == doc["ne_gap"]
    assert solution.expected_potential == doc["expected_potential"]
    assert solution.leader_payoff == doc["leader_payoff"]
    for s, stage in enumerate(doc["stages"]):
        t, level = divmod(s, solution.levels)
        assert solution.total_demand[t, level] == stage["total_demand"]
    # Written twice, the files are the same bytes, and the CLI's --out writes them too.
    solution.save(tmp / "a")
    solution.save(tmp / "b")
    cli(tmp, text, "solve", "--solver", "fip", "--seed", "7", "--out", str(tmp / "c"))
    names = sorted(p.name for p in (tmp / "a").iterdir())
    assert names == sorted(p.name for p in (tmp / "c").iterdir())
    _, mismatch, errors = filecmp.cmpfiles(tmp / "a", tmp / "b", names, shallow=False)
    assert not mismatch and not errors


@settings(max_examples=min(settings().max_examples, 25) if os.environ.get("SMG_HYPOTHESIS_PROFILE") != "long"
          else settings().max_examples)
@given(scenarios(storage=True), st.integers(0, 2**31))
def test_learned_policies_round_trip_and_nashconv_is_not_negative(tmp_path_factory, text, seed):
    scenario = smg.parse_scenario(text)
    learned = smg.learn(scenario, iterations=8, seed=seed)
    assert np.all(np.asarray(learned.nashconv_sum_over_users) >= -1e-9)
    assert np.all(np.asarray(learned.nashconv_mean_per_user) >= -1e-9)
    tmp = tmp_path_factory.mktemp("l")
    learned.save(tmp / "l")
    policy = smg.load_policy(scenario, tmp / "l" / "policy.json")
    evaluation = smg.evaluate(scenario, policy)
    np.testing.assert_allclose(evaluation.values, learned.evaluation.values, rtol=1e-12, atol=1e-12)
    if learned.evaluation.leader_payoff is not None:
        assert evaluation.leader_payoff == pytest.approx(learned.evaluation.leader_payoff, rel=1e-12, abs=1e-12)
    # The same seed gives the same bytes.
    smg.learn(scenario, iterations=8, seed=seed).save(tmp / "again")
    names = sorted(p.name for p in (tmp / "l").iterdir())
    _, mismatch, errors = filecmp.cmpfiles(tmp / "l", tmp / "again", names, shallow=False)
    assert not mismatch and not errors


@given(scenarios())
def test_the_potential_maximiser_beats_every_pairwise_move(text):
    """No two users changing their demands together raise a stage game's potential above the
    maximiser's (docs/model.md 3.3, 3.7): Φ = Σ(θ_i − b)·d_i − (a/2)·(D² + Σ d_i²)."""
    scenario = smg.parse_scenario(text)
    solution = smg.solve(scenario)
    theta, dmin, dmax = scenario.theta, scenario.dmin, scenario.dmax
    n = scenario.users

    def potential(d, a, b):
        return float(np.sum((theta - b) * d) - a / 2 * (d.sum() ** 2 + np.sum(d * d)))

    for t in range(scenario.stages):
        for level in range(scenario.levels):
            a, b = solution.price_slope[t, level], solution.price_intercept[t, level]
            best = np.asarray(solution.demands[t, level], dtype=np.int64)
            top = potential(best, a, b)
            assert top == pytest.approx(solution.stage_potential[t, level], rel=1e-12, abs=1e-12)
            for i in range(n):
                for j in range(i + 1, n):
                    for x in range(dmin[i], dmax[i] + 1):
                        for y in range(dmin[j], dmax[j] + 1):
                            moved = best.copy()
                            moved[i], moved[j] = x, y
                            assert potential(moved, a, b) <= top + 1e-9 * (1 + abs(top)), (t, level, i, j, x, y)


@given(scenarios())
def test_no_user_gains_by_a_unilateral_move(text):
    """The maximiser's profile is a Nash equilibrium by the definition, checked on each user's own
    utility u_i = θ_i·d_i − (a·D + b)·d_i (not the potential, not smg's NE gap): no user of any stage
    game, a single user included, gains by any other demand of their own range."""
    scenario = smg.parse_scenario(text)
    solution = smg.solve(scenario)
    theta, dmin, dmax = scenario.theta, scenario.dmin, scenario.dmax
    for t in range(scenario.stages):
        for level in range(scenario.levels):
            a, b = solution.price_slope[t, level], solution.price_intercept[t, level]
            d = np.asarray(solution.demands[t, level], dtype=np.int64)
            total = int(d.sum())
            for i in range(scenario.users):
                own = theta[i] * d[i] - (a * total + b) * d[i]
                for x in range(dmin[i], dmax[i] + 1):
                    moved = total - d[i] + x
                    gain = theta[i] * x - (a * moved + b) * x - own
                    assert gain <= 1e-9 * (1 + abs(own)), (t, level, i, x, gain)


@settings(max_examples=min(settings().max_examples, 25) if os.environ.get("SMG_HYPOTHESIS_PROFILE") != "long"
          else settings().max_examples)
@given(scenarios(storage=True), st.integers(0, 2**31))
def test_python_learning_and_pricing_write_what_the_cli_writes(tmp_path_factory, text, seed):
    """Python equals the CLI beyond solve: a learned policy's files (smg learn --out) and a price
    search's (smg price --out) are the same bytes from both, from the same file and seed."""
    tmp = tmp_path_factory.mktemp("q")
    path = tmp / "s.toml"
    path.write_text(text if "[leader]" in text else text + "[leader]\nunit_cost = 1\npenalty = 0.01\ntarget = 5\n")
    scenario = smg.load_scenario(path)
    smg.learn(scenario, iterations=6, seed=seed).save(tmp / "learn")
    cli(tmp, path.read_text(), "learn", "--iterations", "6", "--seed", str(seed), "--out", str(tmp / "cli-learn"))
    smg.price(scenario, alpha=[1, 2], beta=[1], iterations=6, seed=seed).save(tmp / "price")
    cli(tmp, path.read_text(), "price", "--alpha", "1,2", "--beta", "1", "--iterations", "6", "--seed", str(seed),
        "--out", str(tmp / "cli-price"))
    for ours, theirs in (("learn", "cli-learn"), ("price", "cli-price")):
        names = sorted(p.name for p in (tmp / theirs).iterdir())
        assert sorted(p.name for p in (tmp / ours).iterdir()) == names
        _, mismatch, errors = filecmp.cmpfiles(tmp / ours, tmp / theirs, names, shallow=False)
        assert not mismatch and not errors, (ours, mismatch, errors)


@settings(max_examples=min(settings().max_examples, 25) if os.environ.get("SMG_HYPOTHESIS_PROFILE") != "long"
          else settings().max_examples)
@given(scenarios(storage=True), st.integers(0, 2**31))
def test_the_lattice_the_path_tree_and_monte_carlo_agree_within_their_errors(text, seed):
    """The exact evaluations (the path tree, and the lattice where it applies) agree to rounding;
    Monte Carlo lies within 5 of its standard errors of them (or equals them where the standard
    error is 0: nothing random is left)."""
    scenario = smg.parse_scenario(text)
    policy = smg.learn(scenario, iterations=6, seed=seed).policy
    tree = smg.evaluate(scenario, policy, method="tree")
    try:
        lattice = smg.evaluate(scenario, policy, method="lattice")
    except smg.SettingsError as refused:  # the policy's demands depend on storage levels
        assert "lattice is exact only when" in str(refused)
    else:
        np.testing.assert_allclose(lattice.values, tree.values, rtol=1e-9, atol=1e-9)
        if tree.leader_payoff is not None:
            assert lattice.leader_payoff == pytest.approx(tree.leader_payoff, rel=1e-9, abs=1e-9)
    mc = smg.evaluate(scenario, policy, method="montecarlo", samples=4000, seed=seed % 1000 + 1)
    assert np.all(np.abs(mc.values - tree.values) <= 5 * mc.value_standard_errors + 1e-9 * (1 + np.abs(tree.values)))
    if tree.leader_payoff is not None:
        assert abs(mc.leader_payoff - tree.leader_payoff) <= 5 * mc.leader_standard_error + 1e-9 * (
            1 + abs(tree.leader_payoff))


@given(scenarios() | scenarios(storage=True))
def test_scenarios_and_solutions_round_trip_through_dicts_pickles_and_files(tmp_path_factory, text):
    """A random scenario read back from its dict (to_dict → from_dict) or a pickle is the same
    model and gives the same bytes when solved and saved; a pickled solution is the same answer."""
    import pickle

    from test_sweeps import same_model

    scenario = smg.parse_scenario(text)
    tmp = tmp_path_factory.mktemp("r")
    smg.solve(scenario).save(tmp / "a")
    for i, back in enumerate((smg.Scenario.from_dict(scenario.to_dict()), pickle.loads(pickle.dumps(scenario)))):
        same_model(back, scenario)
        smg.solve(back).save(tmp / f"b{i}")
        names = sorted(p.name for p in (tmp / "a").iterdir())
        assert names == sorted(p.name for p in (tmp / f"b{i}").iterdir())
        # summary.json names the scenario's file and SHA-256, which differ for the dict's copy
        # ("<dict>", the SHA-256 of its TOML text), and the manifest (.smg-output) its size.
        compared = [n for n in names if n not in ("summary.json", ".smg-output")] if i == 0 else names
        _, mismatch, errors = filecmp.cmpfiles(tmp / "a", tmp / f"b{i}", compared, shallow=False)
        assert not mismatch and not errors, (i, mismatch, errors)
        if i == 0:
            a, b = (json.loads((tmp / d / "summary.json").read_text()) for d in ("a", "b0"))
            for doc in (a, b):
                for key in ("scenario_file", "scenario_sha256"):
                    doc["metadata"].pop(key)
            assert a == b
    solution = smg.solve(scenario, solver="fip", seed=5)
    again = pickle.loads(pickle.dumps(solution))
    assert again.ne_gap == solution.ne_gap and again.expected_potential == solution.expected_potential
    np.testing.assert_array_equal(again.demands, solution.demands)
