"""Long-format pandas DataFrames of the results (pandas is imported only when one is asked
for). Labels are 1-based as in the CLI's CSV files (user, t, level); numpy arrays are 0-based."""

import numpy as np

from . import _smg


def _frame(columns):
    import pandas as pd
    return pd.DataFrame(columns)


def _solution_frame(self):
    """One row per user and stage game: user, t, level, omega, e, demand (demands.csv, long)."""
    T, L, n = self.demands.shape
    omega = np.asarray(self.omega, dtype=float)
    return _frame({
        "user": np.tile(np.arange(1, n + 1), T * L),
        "t": np.repeat(np.arange(1, T + 1), L * n),
        "level": np.tile(np.repeat(np.arange(1, L + 1), n), T),
        "omega": np.tile(np.repeat(omega, n), T),
        "e": np.repeat(self.energy.reshape(-1), n),
        "demand": self.demands.reshape(-1),
    })


def _solution_stages_frame(self):
    """One row per stage game, as stages.csv: t, level, omega, e, probability, total_demand, price,
    controllable, potential, ne_gap."""
    T, L = self.stages, self.levels
    return _frame({
        "t": np.repeat(np.arange(1, T + 1), L),
        "level": np.tile(np.arange(1, L + 1), T),
        "omega": np.tile(np.asarray(self.omega, dtype=float), T),
        "e": self.energy.reshape(-1),
        "probability": self.probability.reshape(-1),
        "total_demand": self.total_demand.reshape(-1),
        "price": self.price.reshape(-1),
        "controllable": self.controllable.reshape(-1),
        "potential": self.stage_potential.reshape(-1),
        "ne_gap": self.stage_ne_gap.reshape(-1),
    })


def _price_frame(self):
    """One row per grid point, as grid.csv: alpha, beta, leader_payoff, ne_gap on the demand game;
    alpha, beta, leader_payoff, leader_standard_error, exact, nashconv_mean, nashconv_sum,
    nashconv_method, iterations, converged on the storage game (with algorithm "cce": cce_gap_mean,
    cce_gap_sum, cce_gap_max, cce_gap_method in place of the nashconv columns)."""
    A, B = len(self.alpha), len(self.beta)
    columns = {"alpha": np.repeat(self.alpha, B), "beta": np.tile(self.beta, A),
               "leader_payoff": self.leader_payoff.reshape(-1)}
    if self.game == "demand":
        columns["ne_gap"] = self.ne_gap.reshape(-1)
    else:
        certificate = ((("cce_gap_mean", self.cce_gap), ("cce_gap_sum", self.cce_gap_sum),
                        ("cce_gap_max", self.cce_gap_max), ("cce_gap_method", self.cce_gap_method))
                       if self.cce_gap is not None else
                       (("nashconv_mean", self.nashconv), ("nashconv_sum", self.nashconv_sum),
                        ("nashconv_method", self.nashconv_method)))
        for name, values in (("leader_standard_error", self.leader_standard_error), ("exact", self.exact),
                             *certificate, ("iterations", self.iterations), ("converged", self.converged)):
            columns[name] = values.reshape(-1)
    return _frame(columns)


def _policy_frame(self):
    """One row per action with probability > 0, as policy.csv: class, t, level, omega, b, d, c, probability."""
    return _frame(self._frame_columns())


def _learn_frame(self):
    """The final policy, as policy.csv (see Policy.to_frame)."""
    return self.policy.to_frame()


def _learn_nashconv_frame(self):
    """NashConv at each checkpoint, as nashconv.csv: iteration, nashconv_sum_over_users,
    nashconv_mean_per_user, method."""
    return _frame({"iteration": self.nashconv_iterations, "nashconv_sum_over_users": self.nashconv_sum_over_users,
                   "nashconv_mean_per_user": self.nashconv_mean_per_user, "method": self.nashconv_methods})


def _evaluation_frame(self):
    """One row per class of identical users: class, count, value (of each member; and
    value_standard_error for Monte Carlo; best_response_value and gain when NashConv was
    computed)."""
    columns = {"class": np.arange(1, len(self.values) + 1), "count": self.counts, "value": self.values}
    if len(self.value_standard_errors):
        columns["value_standard_error"] = self.value_standard_errors
    nashconv = self.nashconv
    if nashconv is not None:
        columns["best_response_value"] = nashconv["best_response_values"]
        columns["gain"] = nashconv["best_response_values"] - nashconv["values"]
    return _frame(columns)


def _evaluation_stages_frame(self):
    """One row per stage game: t, level, e, probability, total_demand, price (expected)."""
    return _frame(self._stage_columns())


def _chain_frame(self):
    """One row per replicate and stage: replicate, stage, value (ζ), deviation, level (the ω it went to)."""
    return _frame(self._frame_columns())


def attach():
    _smg.Solution.to_frame = _solution_frame
    _smg.Solution.stages_frame = _solution_stages_frame
    _smg.PriceResult.to_frame = _price_frame
    _smg.Policy.to_frame = _policy_frame
    _smg.LearnResult.to_frame = _learn_frame
    _smg.LearnResult.nashconv_frame = _learn_nashconv_frame
    _smg.Evaluation.to_frame = _evaluation_frame
    _smg.Evaluation.stages_frame = _evaluation_stages_frame
    _smg.ChainEstimate.to_frame = _chain_frame
