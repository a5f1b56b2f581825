"""Labelled results: the demand-response indicators as pandas frames (smg.compare) and xarray
Datasets with named dimensions (t, level, user) and coordinates (Solution.to_xarray). pandas
and xarray are imported only when asked for. Labels are 1-based, as in the CLI's files."""

import numpy as np

from . import _smg

# indicators.json's keys of one tariff, in its order (the load curves are arrays, kept apart).
INDICATORS = ("peak_demand", "peak_stage", "average_demand", "peak_to_average", "energy", "revenue", "average_price",
              "leader_payoff", "users_value", "surplus_renewable", "controllable_energy", "demand_spread",
              "revenue_standard_error", "surplus_renewable_standard_error", "controllable_energy_standard_error")


def _indicators_of(result):
    if isinstance(result, dict):
        return result
    if isinstance(result, _smg.ReportResults):
        raise TypeError("give a report's tariffs one by one (ReportResults.indicators is a list of dicts)")
    if hasattr(result, "indicators"):
        return result.indicators()
    raise TypeError(f"compare takes smg.Solution, smg.Evaluation or an indicators dict, not {type(result).__name__}")


def compare(*results, labels=None):
    """The demand-response indicators of results side by side, one row per result (index: its
    tariff name, or `labels`), one column per number of indicators.json (None there is NaN here).

        smg.compare(solution)                    # the equilibrium against its flat-tariff baseline
        smg.compare(solution, other_solution)    # two results
        smg.compare(*report.indicators)          # the tariffs of smg.run_report, as indicators.json

    Results are smg.Solution, smg.Evaluation or dicts from their indicators() (or a flat
    baseline's ["indicators"]). With two results the frame has a third row, `difference`
    (second − first). Then come each [[users]] group's bill per user, `bill_per_user[users[0]]`, …"""
    import pandas as pd
    if not results:
        raise TypeError("compare needs at least one result")
    if len(results) == 1 and isinstance(results[0], _smg.Solution):
        results = (results[0], results[0].flat_baseline()["indicators"])
    entries = [_indicators_of(r) for r in results]
    index = list(labels) if labels is not None else [e.get("tariff", f"result {i + 1}") for i, e in enumerate(entries)]
    if len(index) != len(entries):
        raise ValueError(f"labels: {len(index)} labels for {len(entries)} results")
    frame = pd.DataFrame([[np.nan if e.get(k) is None else e[k] for k in INDICATORS] for e in entries],
                         index=pd.Index(index, name="tariff"), columns=list(INDICATORS), dtype=float)
    frame["peak_stage"] = frame["peak_stage"].astype("int64")
    # Each [[users]] group's bill per user (NaN where a result has no bills, e.g. a learned policy).
    groups = list(dict.fromkeys(b["group"] for e in entries for b in e.get("bills", [])))
    for group in groups:
        frame[f"bill_per_user[{group}]"] = [
            next((b["per_user"] for b in e.get("bills", []) if b["group"] == group), np.nan) for e in entries]
    if len(entries) == 2:
        difference = frame.iloc[1] - frame.iloc[0]
        frame.loc["difference"] = difference
    return frame


def _stage_length(scenario):
    import pandas as pd
    length = scenario.units["stage_length"]
    if not length:
        return None
    try:
        return pd.Timedelta(length)
    except ValueError:
        return None  # a unit pandas does not know ("1 stage"): no time coordinate


def _time(scenario, T, start):
    """The time coordinate over t: start + (t − 1)·stage length (datetime64) with a start, else the
    elapsed time (t − 1)·stage length (timedelta64); None without a stage length pandas reads."""
    import pandas as pd
    step = _stage_length(scenario)
    if step is None:
        if start is not None:
            raise ValueError(f"start=: the scenario's [units] stage_length {scenario.units['stage_length']!r} is not "
                             "a duration pandas reads (e.g. \"1 h\", \"15 min\")")
        return None
    elapsed = pd.to_timedelta(np.arange(T) * step.value, unit="ns")
    return elapsed if start is None else pd.Timestamp(start) + elapsed


def _solution_xarray(self, start=None):
    """The equilibrium as an xarray.Dataset: demand (t, level, user); total_demand, price,
    controllable, price_slope, price_intercept, potential, ne_gap (t, level); value (user). Coordinates
    t, level, user (1-based, as the CSV files), omega (level), e and probability (t, level), theta
    (user) and, when the scenario's [units] stage_length is a duration, time (t): the elapsed
    time, or timestamps from `start` (anything pandas.Timestamp takes)."""
    import xarray as xr
    T, L, n = self.stages, self.levels, self.users
    stage = ("t", "level")
    data = {
        "demand": (("t", "level", "user"), np.asarray(self.demands)),
        "total_demand": (stage, self.total_demand), "price": (stage, self.price),
        "controllable": (stage, self.controllable), "price_slope": (stage, self.price_slope),
        "price_intercept": (stage, self.price_intercept), "potential": (stage, self.stage_potential),
        "ne_gap": (stage, self.stage_ne_gap), "value": (("user",), np.asarray(self.values)),
    }
    coords = {"t": np.arange(1, T + 1), "level": np.arange(1, L + 1), "user": np.arange(1, n + 1),
              "omega": ("level", np.asarray(self.omega, dtype=float)), "e": (stage, self.energy),
              "probability": (stage, self.probability), "theta": ("user", np.asarray(self.scenario.theta))}
    time = _time(self.scenario, T, start)
    if time is not None:
        coords["time"] = ("t", np.asarray(time))
    units = self.scenario.units
    attrs = {"solver": self.solver, "ne_gap": np.nan if self.ne_gap is None else self.ne_gap,
             "energy_unit": units["energy"], "money_unit": units["money"], "stage_length": units["stage_length"],
             **{k: v for k, v in self.pricing.items()}}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _evaluation_xarray(self, start=None):
    """The evaluated policy per stage game as an xarray.Dataset: total_demand and price (expected),
    dims (t, level), coordinates e, probability (and time, as Solution.to_xarray)."""
    import xarray as xr
    c = self._stage_columns()
    T, L = int(c["t"].max()), int(c["level"].max())
    grid = lambda a: np.asarray(a, dtype=float).reshape(T, L)  # noqa: E731 (rows are t-major, as stages.csv)
    stage = ("t", "level")
    coords = {"t": np.arange(1, T + 1), "level": np.arange(1, L + 1), "e": (stage, grid(c["e"])),
              "probability": (stage, grid(c["probability"]))}
    return xr.Dataset({"total_demand": (stage, grid(c["total_demand"])), "price": (stage, grid(c["price"]))},
                      coords=coords, attrs={"method": self.method, "exact": int(self.exact)})


def attach():
    _smg.Solution.to_xarray = _solution_xarray
    _smg.Evaluation.to_xarray = _evaluation_xarray
