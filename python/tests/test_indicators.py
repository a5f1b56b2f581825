"""The demand-response indicators in Python are the numbers of `smg report`'s
demand_response/indicators.json, bit for bit: Solution.indicators() (real-time pricing),
Solution.flat_baseline() (the flat tariff), Evaluation.indicators() (a learned policy),
ReportResults.indicators (every tariff), and smg.compare lays them side by side."""

import json
import math
import subprocess

import numpy as np
import pytest

from conftest import ROOT, SMG

import smg


def report_indicators(scenario_path, out, *flags):
    subprocess.run([str(SMG), "report", str(scenario_path), "--out", str(out), "--quiet", *flags], check=True,
                   cwd=ROOT, capture_output=True)
    doc = json.loads((out / "demand_response" / "indicators.json").read_text())
    return {t["tariff"]: t for t in doc["tariffs"]}, doc.get("flat_price")


def same(ours, file_entry):
    """Every key of the file's entry has the same value (None for null, floats bit for bit)."""
    for key, value in file_entry.items():
        mine = ours[key]
        assert type(mine) is type(value) and mine == value, f"{key}: {mine!r} in Python, {value!r} in the file"


@pytest.fixture(scope="module")
def example2(tmp_path_factory):
    path = ROOT / "scenarios" / "example2_50_users.toml"
    return smg.load_scenario(path), *report_indicators(path, tmp_path_factory.mktemp("report2"))


def test_a_solution_and_its_flat_baseline_give_indicators_json(example2):
    scenario, tariffs, flat_price = example2
    solution = smg.solve(scenario)
    same(solution.indicators(), {**tariffs["rtp"], "label": solution.indicators()["label"]})
    baseline = solution.flat_baseline()
    assert baseline["flat_price"] == flat_price
    same(baseline["indicators"], tariffs["flat"])
    # The best point of the leader's search is rtp_best.
    best = smg.price(scenario).equilibrium
    same(best.indicators(tariff="rtp_best"), {**tariffs["rtp_best"], "label": best.indicators()["label"]})


def test_the_indicators_say_what_they_are(example2):
    scenario, _, _ = example2
    solution = smg.solve(scenario)
    i = solution.indicators()
    load = i["expected_demand"]
    assert load.shape == (scenario.stages,)
    assert np.allclose(load, (solution.total_demand * solution.probability).sum(axis=1), rtol=1e-14)
    assert i["peak_demand"] == load.max() and i["peak_stage"] == int(np.argmax(load)) + 1
    assert math.isclose(i["peak_to_average"], load.max() / load.mean(), rel_tol=1e-14)
    assert i["leader_payoff"] == solution.leader_payoff
    # A flat price above every θ: nobody buys (dmin = 0), nothing is controllable, no revenue.
    flat = solution.flat_baseline(price=10 * scenario.theta.max())
    assert flat["flat_price"]["rule"] == "argument" and flat["indicators"]["energy"] == 0
    assert not flat["demands"].any()


def test_report_results_carry_every_tariff_of_the_file(tmp_path):
    path = ROOT / "scenarios" / "example3_3_users.toml"  # a storage game: rtp, flat and learned
    tariffs, flat_price = report_indicators(path, tmp_path)
    report = smg.run_report(smg.load_scenario(path))
    assert [t["tariff"] for t in report.indicators] == list(tariffs)
    for entry in report.indicators:
        same(entry, tariffs[entry["tariff"]])
    assert report.flat_price == flat_price
    same(report.learning.evaluation.indicators(), {**tariffs["learned"], "label": "the storage game's policy"})


def test_the_reports_time_of_use_blocks_are_a_setting_of_cli_and_python_alike(tmp_path):
    path = ROOT / "scenarios" / "example2_50_users.toml"
    tariffs, _ = report_indicators(path, tmp_path, "--compare-blocks", "1-3,4-7", "--fip-max-users", "0")
    assert tariffs["tou_best"]["label"].startswith("the time-of-use tariff at its exact optimum (stages 1-3 ")
    assert ", 4-7 " in tariffs["tou_best"]["label"]
    report = smg.run_report(smg.load_scenario(path), compare_blocks="1-3,4-7", fip_max_users=0)
    (entry,) = [t for t in report.indicators if t["tariff"] == "tou_best"]
    same(entry, tariffs["tou_best"])
    with pytest.raises(smg.SettingsError, match="compare_blocks"):
        smg.run_report(smg.load_scenario(path), compare_blocks="1-3,4-6")


def test_compare_lays_results_side_by_side(example2):
    scenario, tariffs, _ = example2
    solution = smg.solve(scenario)
    frame = smg.compare(solution)  # against its flat baseline
    assert list(frame.index) == ["rtp", "flat", "difference"]
    assert frame.loc["rtp", "peak_demand"] == tariffs["rtp"]["peak_demand"]
    assert frame.loc["flat", "revenue"] == tariffs["flat"]["revenue"]
    assert frame.loc["difference", "peak_demand"] == tariffs["flat"]["peak_demand"] - tariffs["rtp"]["peak_demand"]
    assert np.isnan(frame.loc["rtp", "revenue_standard_error"])  # null in the file
    other = smg.solve(scenario.with_pricing(alpha=21))
    two = smg.compare(solution, other, labels=["alpha 19", "alpha 21"])
    assert list(two.index) == ["alpha 19", "alpha 21", "difference"]
    with pytest.raises(TypeError, match="compare takes"):
        smg.compare(solution, 3)


def test_every_group_has_its_bill_and_the_bills_sum_to_the_revenue(tmp_path):
    path = tmp_path / "two_groups.toml"
    text = (ROOT / "scenarios" / "example2_50_users.toml").read_text()
    # The same 50 users as two groups: the first 20 and the last 30.
    head, users = text.split("[[users]]")
    thetas = [float(x) for x in users.split("[", 1)[1].split("]", 1)[0].replace("\n", " ").split(",")]
    groups = "".join(f"[[users]]\ndmin = 0\ndmax = 4\ntheta = {part}\n" for part in (thetas[:20], thetas[20:]))
    path.write_text(head + groups)
    solution = smg.solve(smg.load_scenario(path))
    i = solution.indicators()
    assert [(b["group"], b["users"]) for b in i["bills"]] == [("users[0]", 20), ("users[1]", 30)]
    assert math.isclose(sum(b["total"] for b in i["bills"]), i["revenue"], rel_tol=1e-12)
    # User by user: Σ_{t,e} Pr·P·d_i.
    paid = (solution.demands * (solution.probability * solution.price)[:, :, None]).sum(axis=(0, 1))
    assert math.isclose(i["bills"][0]["total"], paid[:20].sum(), rel_tol=1e-12)
    assert math.isclose(i["bills"][1]["per_user"], paid[20:].sum() / 30, rel_tol=1e-12)
    frame = smg.compare(solution)
    flat = solution.flat_baseline()["indicators"]["bills"]
    assert frame.loc["flat", "bill_per_user[users[1]]"] == flat[1]["per_user"]
    assert frame.loc["difference", "bill_per_user[users[0]]"] == flat[0]["per_user"] - i["bills"][0]["per_user"]
