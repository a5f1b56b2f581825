"""smg.plots draws from results in memory the figures it draws from their folders (the same
bytes: a result is saved with the CLI's writers and drawn from there)."""

import pytest

from conftest import ROOT

import smg

plots = pytest.importorskip("smg.plots")


def png(fig, tmp_path, name):
    plots.save(fig, tmp_path, name, formats=("png",))
    return (tmp_path / f"{name}.png").read_bytes()


def test_figures_from_memory_are_those_from_folders(tmp_path):
    scenario = smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml")
    report = smg.run_report(scenario)
    report.equilibrium.save(tmp_path / "solve")
    report.pricing.save(tmp_path / "price")
    report.save_demand_response(tmp_path / "demand_response")
    report.fip.save(tmp_path / "fip")
    pairs = [
        (plots.stages(report.equilibrium, price=report.pricing), plots.stages(tmp_path / "solve", tmp_path / "price")),
        (plots.demand_curve(report, report), plots.demand_curve(tmp_path / "demand_response", tmp_path / "solve")),
        (plots.fip_convergence(report.fip), plots.fip_convergence(tmp_path / "fip")),
        (plots.leader_payoff(report), plots.leader_payoff(str(tmp_path / "price"))),
    ]
    for k, (memory, folder) in enumerate(pairs):
        assert png(memory, tmp_path, f"m{k}") == png(folder, tmp_path, f"f{k}"), k


def test_a_learned_policy_draws_and_a_wrong_argument_says_what_is_wanted(tmp_path):
    learned = smg.learn(smg.load_scenario(ROOT / "scenarios" / "example3_3_users.toml"), iterations=50)
    assert png(plots.nashconv(learned), tmp_path, "a") == png(plots.nashconv(learned), tmp_path, "b")
    with pytest.raises(TypeError, match="solve=: a results folder or an smg result"):
        plots.stages(42)
    report = smg.run_report(smg.load_scenario(ROOT / "scenarios" / "example2_50_users.toml"))
    with pytest.raises(ValueError, match="no learning"):
        plots.nashconv(report)
