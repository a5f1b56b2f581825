"""smg: Stackelberg Markov games for real-time electricity pricing, from Python.

    import smg
    scenario = smg.load_scenario("scenarios/example2_50_users.toml")
    solution = smg.solve(scenario)            # the users' equilibrium (demand game G2)
    solution.demands                          # numpy view, shape (stages, levels, users)
    solution.to_frame()                       # long pandas DataFrame: user, t, level, omega, e, demand
    smg.price(scenario).best                  # the leader's best (alpha, beta) on the grid
    smg.learn(scenario, iterations=100)       # the storage game G1 by FP + MDP

Each job takes its settings as keyword arguments named as the settings fields (see
help(smg.learn)); bad input raises smg.Error (a ValueError) with smg's message. Results save
the CLI's files with save(dir). docs/python.md has a worked example; docs/model.md the model.
"""

from ._smg import (
    ChainEstimate,
    Error,
    Evaluation,
    InternalError,
    LearnResult,
    Policy,
    PriceResult,
    ProgressEvent,
    ReportResults,
    Scenario,
    SettingsError,
    Solution,
    __version__,
    evaluate,
    learn,
    load_policy,
    plan_report,
    price,
    run_report,
    solve,
    version_string,
)
from ._chain import estimate_chain
from ._html import attach as _attach_html
from ._labelled import attach as _attach_labelled
from ._labelled import compare
from ._scenario import attach as _attach_scenario
from ._scenario import load_scenario, parse_scenario
from ._frames import attach as _attach_frames
from ._toml import scenario_from_dict as _scenario_from_dict

from ._signatures import with_signature as _with_signature

evaluate, learn, plan_report, price, run_report, solve = map(
    _with_signature, (evaluate, learn, plan_report, price, run_report, solve))
Scenario.from_dict = staticmethod(_scenario_from_dict)
_attach_frames()
_attach_scenario()
_attach_labelled()
_attach_html()
for _type in (ChainEstimate, Error, Evaluation, InternalError, LearnResult, Policy, PriceResult, ProgressEvent,
              ReportResults, Scenario, SettingsError, Solution):
    _type.__module__ = __name__  # smg.Solution, not smg._smg.Solution
del _type

__all__ = [
    "ChainEstimate", "Error", "Evaluation", "InternalError", "LearnResult", "Policy", "PriceResult",
    "ProgressEvent", "ReportResults", "Scenario", "SettingsError", "Solution", "compare", "estimate_chain", "evaluate",
    "learn", "load_policy", "load_scenario", "parse_scenario", "plan_report", "price", "run_report", "solve",
    "version_string",
]


def __getattr__(name):
    # smg.plots (the figures as functions, matplotlib) is imported only when asked for.
    if name == "plots":
        import importlib
        try:
            return importlib.import_module(".plots", __name__)
        except ModuleNotFoundError as e:
            if e.name != __name__ + ".plots":
                raise  # smg.plots is there but needs something missing (matplotlib: python3-matplotlib)
            raise ImportError("smg.plots (python/smg/plots.py, the figures drawn from result folders as smg "
                              "report does) is missing from this installation of smg") from None
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
