"""The value-of-storage figure (python/smg/plots.py value_of_storage): two smg price runs of
the study's Example 5 with leader costs, with and without its batteries, on the same grid."""

import importlib.util
import subprocess

import pytest

from conftest import ROOT, run_cli

LEADER = ("\n[pricing.grid]\nalpha = { from = 0.5, to = 1.5, count = 3 }\nbeta = { from = 1, to = 2, count = 3 }\n"
          "[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 1\n")


def load_plots():
    spec = importlib.util.spec_from_file_location("plots", ROOT / "python" / "smg" / "plots.py")
    plots = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(plots)
    return plots


@pytest.fixture(scope="module")
def priced(tmp_path_factory):
    """price/ folders of Example 5 with batteries (bmax = 1) and without (bmax = 0)."""
    base = tmp_path_factory.mktemp("vos")
    text = (ROOT / "scenarios" / "example5_2_users.toml").read_text(encoding="utf-8") + LEADER
    assert "\nbmax = 1" in text
    out = {}
    for name, scenario in (("with", text), ("without", text.replace("\nbmax = 1", "\nbmax = 0"))):
        (base / f"{name}.toml").write_text(scenario, encoding="utf-8")
        run_cli("price", base / f"{name}.toml", "--quiet", "--out", base / name)
        out[name] = base / name
    out["base"] = base
    return out


def test_reads_both_grids_and_their_best_points(priced):
    plots = load_plots()
    alphas, betas, cell, best = plots.read_pricing(priced["with"])
    assert (alphas, betas) == ([0.5, 1.0, 1.5], [1.0, 1.5, 2.0])
    assert best["leader_payoff"] == max(cell.values())
    assert cell[(best["alpha"], best["beta"])] == best["leader_payoff"]
    ts, demand, price = plots.expected_stages(priced["without"])
    assert ts == [1, 2] and len(demand) == len(price) == 2 and all(p > 0 for p in price)


def test_the_figure_is_byte_reproducible(priced):
    plots = load_plots()
    for k in (1, 2):
        fig = plots.value_of_storage(str(priced["with"]), str(priced["without"]))
        plots.save(fig, str(priced["base"] / f"fig{k}"), "value_of_storage", ("png", "svg"))
    for fmt in ("png", "svg"):
        assert (priced["base"] / "fig1" / f"value_of_storage.{fmt}").read_bytes() == \
            (priced["base"] / "fig2" / f"value_of_storage.{fmt}").read_bytes()


def test_grids_that_differ_are_refused_naming_the_file(priced, tmp_path):
    plots = load_plots()
    other = tmp_path / "other.toml"
    other.write_text((priced["base"] / "without.toml").read_text(encoding="utf-8")
                     .replace("count = 3 }\n[leader]", "count = 2 }\n[leader]"), encoding="utf-8")
    run_cli("price", other, "--quiet", "--out", tmp_path / "other")
    with pytest.raises(plots.InputError, match="other/grid.csv: is a 3 × 2 grid, not the 3 × 3 grid"):
        plots.value_of_storage(str(priced["with"]), str(tmp_path / "other"))


def test_the_command_draws_it(priced):
    done = subprocess.run(["/usr/bin/python3", str(ROOT / "python" / "smg" / "plots.py"), "--out",
                           str(priced["base"] / "cmd"), "--price", str(priced["with"]), "--compare-price",
                           str(priced["without"]), "--figures", "value_of_storage"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (priced["base"] / "cmd" / "value_of_storage.png").stat().st_size > 10_000
    missing = subprocess.run(["/usr/bin/python3", str(ROOT / "python" / "smg" / "plots.py"), "--out",
                              str(priced["base"] / "cmd"), "--price", str(priced["with"]), "--figures",
                              "value_of_storage"], capture_output=True, text=True)
    assert missing.returncode == 2 and "needs --compare-price" in missing.stderr
