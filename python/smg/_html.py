"""Rich display in Jupyter: _repr_html_ of Scenario, Solution, PriceResult, LearnResult and
Evaluation, a small table of what the result is and its certificate (the numbers of repr and
brief_report, no new ones)."""

import html

from . import _smg


def _table(title, rows):
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
                   f"<td style='text-align:left'>{html.escape(_text(v))}</td></tr>" for k, v in rows if v is not None)
    return f"<div><strong>{html.escape(title)}</strong><table>{body}</table></div>"


def _text(value):
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} = {_text(v)}" for k, v in value.items())
    return str(value)


def _scenario_html(self):
    return _table(f"smg.Scenario {self.name}", [
        ("source", self.source), ("users", self.users), ("stages × levels", f"{self.stages} × {self.levels}"),
        ("ω (levels)", list(self.omega)), ("forecast", list(self.forecast)), ("pricing", self.pricing),
        ("leader", self.leader), ("grid", self.grid), ("storage", "yes" if self.has_storage else "no"),
        ("units", {k: v for k, v in self.units.items() if v} or None)])


def _solution_html(self):
    return _table("smg.Solution (demand game G2)", [
        ("solver", f"{self.solver} ({self.selection})"), ("users", self.users), ("pricing", self.pricing),
        ("NE gap", self.ne_gap), ("U (leader)", self.leader_payoff), ("seconds", self.seconds),
        ("storage NashConv", self.storage_nashconv)])


def _price_html(self):
    return _table(f"smg.PriceResult ({self.game} game)", [
        ("grid", f"{len(self.alpha)} × {len(self.beta)}"), ("best", self.best),
        ("refinement", None if self.refinement is None else self.refinement.get("best")), ("seconds", self.seconds)])


def _learn_html(self):
    return _table("smg.LearnResult (FP + MDP)", [
        ("iterations", self.iterations), ("variant", self.variant),
        ("NashConv per user", self.nashconv_mean_per_user[-1] if len(self.nashconv_mean_per_user) else None),
        ("NashConv summed", self.nashconv_sum_over_users[-1] if len(self.nashconv_sum_over_users) else None),
        ("method", self.nashconv_methods[-1] if len(self.nashconv_methods) else None),
        ("U (leader)", self.leader_payoff), ("seconds", self.seconds)])


def _evaluation_html(self):
    return _table("smg.Evaluation", [
        ("method", f"{self.method} ({'exact' if self.exact else 'Monte Carlo'})"), ("classes", len(self.values)),
        ("U (leader)", self.leader_payoff), ("U standard error", self.leader_standard_error),
        ("NashConv", None if self.nashconv is None else self.nashconv["mean_per_user"])])


def attach():
    _smg.Scenario._repr_html_ = _scenario_html
    _smg.Solution._repr_html_ = _solution_html
    _smg.PriceResult._repr_html_ = _price_html
    _smg.LearnResult._repr_html_ = _learn_html
    _smg.Evaluation._repr_html_ = _evaluation_html
