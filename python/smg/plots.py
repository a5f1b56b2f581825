#!/usr/bin/python3
"""smg's figures, drawn from its result folders (the files `smg solve/price/learn/report
--out` write, docs/output-format.md). Nothing is recomputed: every number drawn is read
from those files; the only arithmetic is presentation (the forecast ê = e − ω,
probability-weighted means over the error levels of a stage).

As a module (``import smg.plots``, or this file on its own: it needs matplotlib and numpy,
not the compiled smg module), one function per figure, each returning a matplotlib Figure:

    stages(solve, price=None)                 renewables(solve)
    demand_response(demand_response)          demand_curve(demand_response, solve, price=None)
    theta_demand(solve, stage=None)           fip_convergence(fip)
    leader_payoff(price)                      nashconv(learn)
    action_probabilities(learn, states=None)  storage_profile(learn)
    value_of_storage(price, compare)

Each folder argument may also be a result in memory: an smg.Solution (solve, fip),
smg.PriceResult (price, compare), smg.LearnResult (learn) or an smg.ReportResults (any of
them, and demand_response); it is saved with the CLI's writers into a temporary folder and
drawn from there, so the figure is the one of the files. And
save(figure, directory, name, formats) to write it as the report does (PNG at 200 dpi,
SVG, PDF; the same input gives the same bytes). A malformed or missing file raises
InputError naming the file and what is wrong. Axes and tables name the units of the
scenario's [units] table, read from the metadata of the folder's JSON result.

As a command (run it with Debian's /usr/bin/python3, which sees python3-matplotlib):

    /usr/bin/python3 python/smg/plots.py --out FIGDIR [--solve DIR] [--fip DIR]
        [--price DIR] [--compare-price DIR] [--learn DIR] [--demand-response DIR] [--figures NAME,...]
        [--theta-stage T,OMEGA] [--action-states C:T:LEVEL:B,...] [--formats png,svg,pdf]

Figures (written to FIGDIR/NAME.png, and .svg/.pdf with --formats) and the files each reads:

    stages           SOLVE/stages.csv (and PRICE/price.json: the best prices, dashed)
    renewables       SOLVE/stages.csv
    demand_response  DEMAND/load_curves.csv, DEMAND/indicators.json (written by smg report)
    demand_curve     DEMAND/demand_curve.csv, DEMAND/load_curves.csv, SOLVE/stages.csv
                     (and PRICE/price.json)
    theta_demand     SOLVE/stages.csv, SOLVE/theta.npy, SOLVE/demands.npy
    fip_convergence  FIP/summary.json, FIP/fip_trace.csv (with the per-user dv_i columns)
    leader_payoff    PRICE/grid.csv, PRICE/price.json
    compare_leader_payoff
                     COMPARE/grid.csv, COMPARE/price.json (the leader_payoff figure of --compare-price)
    nashconv         LEARN/nashconv.csv (iteration,nashconv_sum_over_users,nashconv_mean_per_user,
                     method; written by smg learn --out)
    action_probabilities
                     LEARN/action_probabilities.csv (iteration,class,t,level,omega,b,d,c,probability)
    storage_profile  LEARN/storage_profile.csv (per class with a battery or own generation, t and
                     level: expected state of charge, charge, discharge, losses and their value;
                     written by smg learn --out for such scenarios)
    value_of_storage PRICE/ and COMPARE/ (grid.csv, price.json of two smg price runs on the same
                     grid, e.g. a population with and without batteries; --compare-price COMPARE)

Without --figures it draws every figure whose inputs were given (storage_profile only if
LEARN/storage_profile.csv exists). Exit status: 0 on
success, 2 on a missing or malformed input (the message names the file and what is
wrong) or a bad argument, 3 if matplotlib is missing.
"""

import sys
import os

if __name__ == "__main__" and sys.path and os.path.abspath(sys.path[0]) == os.path.dirname(os.path.abspath(__file__)):
    # Run as a script: this file's directory is the smg package, not a place to import from
    # (a module there must not shadow the standard library).
    del sys.path[0]

import argparse
import csv
import json
import math
import tempfile
import textwrap

FIGURES = ["stages", "renewables", "demand_response", "demand_curve", "theta_demand", "fip_convergence",
           "leader_payoff", "compare_leader_payoff", "nashconv", "action_probabilities", "storage_profile",
           "value_of_storage"]
# The folders each figure needs (command-line options).
SOURCES_OF = {"stages": ["solve"], "renewables": ["solve"], "demand_response": ["demand_response"],
              "demand_curve": ["demand_response", "solve"], "theta_demand": ["solve"], "fip_convergence": ["fip"],
              "leader_payoff": ["price"], "compare_leader_payoff": ["compare_price"], "nashconv": ["learn"],
              "action_probabilities": ["learn"], "storage_profile": ["learn"],
              "value_of_storage": ["price", "compare_price"]}
SOURCES_ALL = {"solve", "fip", "price", "compare", "learn", "demand_response"}  # the folder parameters
STORAGE_PROFILE_CLASSES = 6  # classes drawn in the storage-profile figure (the first ones)
FORMATS = ["png", "svg", "pdf"]
DPI = 200  # PNG resolution; SVG and PDF are vector
SCATTER_USERS = 5000  # the θ figure draws a point per user up to this many users


class InputError(Exception):
    """A results file is missing or malformed: `path` and what is wrong."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")


# ---------------------------------------------------------------------------- reading

def read_table(path, columns):
    """Header and data rows of a CSV file, each row as (line number, values); checks that
    the file exists, is text CSV, has the `columns` and at least one row, and that every
    row has as many fields as the header. Blank lines are skipped."""
    if not os.path.isfile(path):
        raise InputError(path, "is missing (no such file); run smg with --out to write it")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise InputError(path, "is empty; expected a header line " + ",".join(columns))
            missing = [c for c in columns if c not in header]
            if missing:
                raise InputError(path, f"has no column {', '.join(missing)} "
                                 f"(header is {','.join(header[:12])}{',...' if len(header) > 12 else ''})")
            rows = [(line, values) for line, values in enumerate(reader, start=2) if values]
    except UnicodeDecodeError as e:
        raise InputError(path, f"is not a text CSV file ({e.reason})") from None
    except csv.Error as e:
        raise InputError(path, f"is not a valid CSV file ({e})") from None
    if not rows:
        raise InputError(path, "has a header but no data rows")
    for line, values in rows:
        if len(values) != len(header):
            raise InputError(path, f"line {line} has {len(values)} fields, the header has {len(header)}")
    return header, rows


def read_csv(path, columns):
    """Rows of a CSV file as dicts (checks as read_table)."""
    header, rows = read_table(path, columns)
    return header, [dict(zip(header, values)) for _, values in rows]


def read_columns(path, columns):
    """The named columns of a CSV file as lists of finite floats (fast path for large files,
    same checks as read_table)."""
    header, rows = read_table(path, columns)
    out = {}
    for c in columns:
        k = header.index(c)
        try:
            v = [float(values[k]) for _, values in rows]
            bad = next((j for j, x in enumerate(v) if not math.isfinite(x)), None)
        except ValueError:
            bad = None
            for j, (_, values) in enumerate(rows):
                try:
                    if not math.isfinite(float(values[k])):
                        bad = j
                        break
                except ValueError:
                    bad = j
                    break
        if bad is not None:
            line, values = rows[bad]
            raise InputError(path, f"line {line}, column {c}: \"{values[k]}\" is not a finite number")
        out[c] = v
    return out


def number(path, row_index, row, column, allow_empty=False):
    """The finite number in `column` of a row (row_index 0 is file line 2)."""
    text = row[column]
    if allow_empty and text == "":
        return None
    try:
        v = float(text)
    except ValueError:
        v = None
    if v is None or not math.isfinite(v):
        raise InputError(path, f"line {row_index + 2}, column {column}: \"{text}\" is not a finite number")
    return v


def column(path, rows, name, allow_empty=False):
    return [number(path, k, r, name, allow_empty) for k, r in enumerate(rows)]


def read_json(path, keys):
    if not os.path.isfile(path):
        raise InputError(path, "is missing (no such file); run smg with --out to write it")
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise InputError(path, f"is not valid JSON ({e})") from None
    if not isinstance(doc, dict):
        raise InputError(path, "must hold a JSON object")
    for k in keys:
        if k not in doc:
            raise InputError(path, f"has no key \"{k}\"")
    return doc


def json_number(path, value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(path, f"{where} is {json.dumps(value)}, must be a finite number")
    return float(value)


class Units:
    """The units of a result (its JSON's metadata.units, from the scenario's [units]) as axis
    labels name them; what the scenario does not name is said as "units of the scenario"."""

    def __init__(self, units=None):
        u = units if isinstance(units, dict) else {}
        name = lambda key: u[key] if isinstance(u.get(key), str) and u[key].strip() else None  # noqa: E731
        energy, money, self.stage_length = name("energy"), name("money"), name("stage_length")
        self.energy = energy or "energy, units of the scenario"
        self.money = money or "money, units of the scenario"
        if energy and money:
            self.price = f"{money}/{energy}"
        elif not energy and not money:
            self.price = "money per energy, units of the scenario"
        else:
            self.price = f"{money or 'money'} per {energy or 'energy'}, units of the scenario"

    def stage_axis(self):
        return "stage t" + (f" ({self.stage_length} each)" if self.stage_length else "")

    @staticmethod
    def of(directory, names=("summary.json", "price.json", "learn.json", "indicators.json")):
        """The units in the metadata of the first JSON result of `directory`."""
        for name in names:
            path = os.path.join(directory, name)
            if os.path.isfile(path):
                doc = read_json(path, [])
                meta = doc.get("metadata")
                return Units(meta.get("units") if isinstance(meta, dict) else None)
        return Units()


def read_npy(path):
    """A NumPy array from an .npy file (memory-mapped, so a slice of a large profile is cheap)."""
    import numpy as np
    if not os.path.isfile(path):
        raise InputError(path, "is missing (no such file); run smg with --out to write it")
    try:
        return np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        raise InputError(path, f"is not a valid NumPy .npy file ({e})") from None


class Stages:
    """stages.csv: one row per stage game (t, ω)."""

    def __init__(self, directory):
        self.path = os.path.join(directory, "stages.csv")
        _, rows = read_csv(self.path, ["t", "level", "omega", "e", "probability", "total_demand", "price",
                                       "controllable"])
        self.rows = rows
        for name in ("t", "level"):
            values = [int(v) if v == int(v) and v >= 1 else None for v in column(self.path, rows, name)]
            for k, v in enumerate(values):
                if v is None:
                    raise InputError(self.path, f"line {k + 2}, column {name}: \"{rows[k][name]}\" is not a number ≥ 1")
            setattr(self, "level_index" if name == "level" else name, values)
        self.omega = column(self.path, rows, "omega")
        self.e = column(self.path, rows, "e")
        self.probability = column(self.path, rows, "probability")
        self.demand = column(self.path, rows, "total_demand")
        self.price = column(self.path, rows, "price")
        self.controllable = column(self.path, rows, "controllable")
        self.stages = sorted(set(self.t))
        self.levels = sorted(set(self.omega), reverse=True)
        if len(self.rows) != len(self.stages) * len(self.levels):
            raise InputError(self.path, f"has {len(self.rows)} rows, expected one per stage game: "
                             f"{len(self.stages)} stages × {len(self.levels)} levels")

    def by_level(self, values, level):
        """(t, value) of one error level, in stage order."""
        pairs = sorted((t, v) for t, w, v in zip(self.t, self.omega, values) if w == level)
        return [p[0] for p in pairs], [p[1] for p in pairs]

    def expected(self, values):
        """Σ_ω Pr(t, ω)·value(t, ω) per stage (Pr sums to 1 over ω at every t)."""
        out = {t: 0.0 for t in self.stages}
        for t, p, v in zip(self.t, self.probability, values):
            out[t] += p * v
        return self.stages, [out[t] for t in self.stages]


# ---------------------------------------------------------------------------- drawing

# Every figure is drawn and saved under this style, without touching the caller's global
# matplotlib settings; svg.hashsalt makes the SVG's element ids the same at every run.
STYLE = {"font.size": 9, "axes.titleweight": "bold", "svg.hashsalt": "smg"}


def _figure(**subplots):
    """A new Figure (not registered with pyplot, so nothing to close) and its axes."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=subplots.pop("figsize"))
    return fig, fig.subplots(**subplots)


# A figure's folder argument may be a result in memory: the part of an smg.ReportResults each
# folder is (the rest are smg.Solution, smg.PriceResult, smg.LearnResult, saved as they are).
_REPORT_PART = {"solve": "equilibrium", "fip": "fip", "price": "pricing", "compare": "pricing_without_storage",
                "learn": "learning"}


def _folder(name, value, stack):
    """`value` as a results folder: a path as it is; a result in memory saved (with the CLI's
    writers, so the figure is drawn from the same bytes) into a temporary folder."""
    if value is None or isinstance(value, (str, bytes, os.PathLike)):
        return value
    if type(value).__name__ == "ReportResults":
        if name == "demand_response":
            save = value.save_demand_response
        else:
            part = getattr(value, _REPORT_PART.get(name, ""), None)
            if part is None:
                raise ValueError(f"{name}=: this smg.ReportResults has no {_REPORT_PART.get(name, name)} (not run)")
            return _folder(name, part, stack)
    else:
        save = getattr(value, "save", None)
        if save is None:
            raise TypeError(f"{name}=: a results folder or an smg result (Solution, PriceResult, LearnResult, "
                            f"ReportResults), not {type(value).__name__}")
    directory = stack.enter_context(tempfile.TemporaryDirectory(prefix="smg-plot-"))
    save(directory)
    return directory


def _style(function):
    """Draws `function`'s figure under STYLE, from folders or from results in memory."""
    import contextlib
    import functools
    import inspect
    signature = inspect.signature(function)

    @functools.wraps(function)
    def drawn(*args, **kwargs):
        import matplotlib
        bound = signature.bind(*args, **kwargs)
        with contextlib.ExitStack() as stack, matplotlib.rc_context(STYLE):
            for name in list(bound.arguments):
                if name in SOURCES_ALL:
                    bound.arguments[name] = _folder(name, bound.arguments[name], stack)
            return function(*bound.args, **bound.kwargs)
    return drawn


def _colormap(name):
    import matplotlib
    return matplotlib.colormaps[name]


def save(fig, directory, name, formats=("png", "svg"), dpi=DPI):
    """Writes DIRECTORY/NAME.FORMAT for each format (png, svg, pdf), each atomically
    (a temporary file, then rename), without time stamps or other varying metadata."""
    import matplotlib
    metadata = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}
    os.makedirs(directory, exist_ok=True)
    umask = os.umask(0)
    os.umask(umask)
    for fmt in formats:
        target = os.path.join(directory, f"{name}.{fmt}")
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=f".{fmt}.tmp", dir=directory)
        try:
            with os.fdopen(fd, "wb") as f, matplotlib.rc_context(STYLE):
                fig.savefig(f, format=fmt, dpi=dpi, metadata=metadata[fmt])
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise


def level_label(w):
    return f"ω = {w:+g}" if w != 0 else "ω = 0"


def level_colours(levels):
    """Highest error level blue, zero dark grey, lowest red (levels sorted high to low)."""
    from matplotlib.colors import LinearSegmentedColormap
    cmap = LinearSegmentedColormap.from_list("levels", ["#2166ac", "#4d4d4d", "#b2182b"])
    return {w: cmap(0.5 if len(levels) == 1 else k / (len(levels) - 1)) for k, w in enumerate(levels)}


@_style
def stages(solve, price=None):
    """Per stage: total demand, price and controllable generation at each error level (thin)
    and their expectation (bold); with `price`, the expectation at the leader's best prices
    (dashed). Reads SOLVE/stages.csv, SOLVE/summary.json and PRICE/price.json."""
    table = Stages(solve)
    best = None
    if price:
        path = os.path.join(price, "price.json")
        doc = read_json(path, ["best"])
        b = doc["best"]
        if not isinstance(b, dict) or "stages" not in b or not isinstance(b["stages"], list):
            raise InputError(path, "best has no \"stages\" list (the equilibrium at the best prices)")
        best = b
    summary_path = os.path.join(solve, "summary.json")
    pricing = read_json(summary_path, ["pricing"])["pricing"] if os.path.isfile(summary_path) else None

    units = Units.of(solve)
    colours = level_colours(table.levels)
    fig, axes = _figure(nrows=3, ncols=1, figsize=(7.5, 8.6), sharex=True)
    panels = [("demand", table.demand, "total_demand", f"total demand $D^t$\n({units.energy})"),
              ("price", table.price, "price", f"price $P(D^t, e^t)$\n({units.price})"),
              ("controllable", table.controllable, "controllable",
               f"controllable generation\n$e_C^t = D^t - e^t$\n({units.energy})")]
    if isinstance(pricing, dict) and "rule" in pricing:  # a price rule family other than the study's
        prices = f" ({pricing['rule']} rule)"
    else:
        prices = f" (α = {pricing['alpha']:g}, β = {pricing['beta']:g})" if isinstance(pricing, dict) and "alpha" in pricing else ""
    for ax, (_, values, key, ylabel) in zip(axes, panels):
        for w in table.levels:
            ts, vs = table.by_level(values, w)
            ax.plot(ts, vs, marker="o", ms=3.5, lw=1, color=colours[w], alpha=0.8, label=f"at {level_label(w)}")
        ts, ev = table.expected(values)
        ax.plot(ts, ev, color="black", lw=2.4, marker="s", ms=5, label="expected" + prices)
        if best is not None:
            bpath = os.path.join(price, "price.json")
            bt = {}
            for k, s in enumerate(best["stages"]):
                if not isinstance(s, dict) or any(x not in s for x in ("t", "probability", key)):
                    raise InputError(bpath, f"best.stages[{k}] lacks t, probability or {key}")
                t = int(json_number(bpath, s["t"], f"best.stages[{k}].t"))
                bt[t] = bt.get(t, 0.0) + json_number(bpath, s["probability"], f"best.stages[{k}].probability") * \
                    json_number(bpath, s[key], f"best.stages[{k}].{key}")
            tb = sorted(bt)
            ax.plot(tb, [bt[t] for t in tb], color="tab:green", lw=2, ls="--", marker="D", ms=4,
                    label=f"expected at the best prices (α = {best.get('alpha', float('nan')):g}, "
                          f"β = {best.get('beta', float('nan')):g})")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    if min(table.controllable) < 0:
        axes[2].axhline(0, color="black", lw=0.8)
        axes[2].text(0.01, 0.03, "below 0: renewable surplus (D < e)", transform=axes[2].transAxes, fontsize=8,
                     color="#555555", va="bottom")
    axes[-1].set_xlabel(units.stage_axis())
    axes[-1].set_xticks(table.stages)
    axes[0].legend(fontsize=8, loc="best", ncol=2)
    axes[0].set_title("Equilibrium per stage: demand, price and controllable generation\n"
                      "(thin: each renewable error level; bold: expectation over the levels)", fontsize=10)
    fig.tight_layout()
    return fig


@_style
def renewables(solve):
    """The scenario's renewable chain: forecast, the band of the error levels, e at every level
    (area ∝ reach probability) and E[e]. Reads SOLVE/table.csv."""
    table = Stages(solve)
    forecast = {}
    for t, w, e, k in zip(table.t, table.omega, table.e, range(len(table.t))):
        f = e - w
        if t in forecast and abs(forecast[t] - f) > 1e-9 * max(1.0, abs(f)):
            raise InputError(table.path, f"line {k + 2}: e − ω = {f:g} differs from {forecast[t]:g} at another level of stage {t}")
        forecast.setdefault(t, f)
    ts = table.stages
    fc = [forecast[t] for t in ts]
    lo = [forecast[t] + min(table.levels) for t in ts]
    hi = [forecast[t] + max(table.levels) for t in ts]
    colours = level_colours(table.levels)
    fig, ax = _figure(figsize=(7.5, 5.2))
    ax.fill_between(ts, lo, hi, color="tab:orange", alpha=0.22, step=None,
                    label=f"forecast + error levels ω ∈ {{{', '.join(f'{w:+g}' if w else '0' for w in table.levels)}}}")
    for w in table.levels:
        lt, le = table.by_level(table.e, w)
        _, lp = table.by_level(table.probability, w)
        ax.scatter(lt, le, s=[12 + 160 * p for p in lp], color=colours[w], edgecolor="black", lw=0.4, zorder=3,
                   label=f"$e = \\hat e + \\omega$ at {level_label(w)} (area ∝ Pr)")
    ax.plot(ts, fc, color="tab:orange", lw=2.4, marker="o", ms=4, label="forecast $\\hat e^t$", zorder=4)
    et, ee = table.expected(table.e)
    ax.plot(et, ee, color="black", lw=1.4, ls="--", label="expected E[$e^t$] (reach probabilities from $p^1$)", zorder=4)
    units = Units.of(solve)
    ax.set_xlabel(units.stage_axis())
    ax.set_ylabel(f"renewable generation $e^t$ ({units.energy})")
    ax.set_xticks(ts)
    ax.set_title("Renewable generation: forecast and forecast-error levels", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    fig.tight_layout()
    return fig


TARIFF_STYLE = {"rtp": dict(color="tab:blue", lw=2.2, marker="o", ms=3.5),
                "rtp_best": dict(color="tab:green", lw=1.8, ls="--", marker="D", ms=3),
                "flat": dict(color="tab:orange", lw=2.2, ls="-.", marker="s", ms=3),
                "rtp_per_stage_best": dict(color="tab:red", lw=1.6, ls=(0, (5, 1.5)), marker="v", ms=3.5),
                "tou_best": dict(color="tab:brown", lw=1.8, ls=(0, (1, 1)), marker="P", ms=3.5),
                "learned": dict(color="tab:purple", lw=1.6, ls=":", marker="^", ms=3)}


class LoadCurves:
    """DEMAND/load_curves.csv (tariff,t,expected_demand,expected_price,expected_renewable) and
    the tariffs' labels and indicators from DEMAND/indicators.json."""

    def __init__(self, directory):
        self.path = os.path.join(directory, "load_curves.csv")
        _, rows = read_csv(self.path, ["tariff", "t", "expected_demand", "expected_price", "expected_renewable"])
        self.curves = {}  # tariff -> {column: [values by t]}
        for k, row in enumerate(rows):
            curve = self.curves.setdefault(row["tariff"], {"t": [], "expected_demand": [], "expected_price": [],
                                                           "expected_renewable": []})
            for name in curve:
                curve[name].append(number(self.path, k, row, name))
        for tariff, curve in self.curves.items():
            if curve["t"] != sorted(curve["t"]) or len(set(curve["t"])) != len(curve["t"]):
                raise InputError(self.path, f"the stages of tariff {tariff} are not 1, 2, … in order")
        jpath = os.path.join(directory, "indicators.json")
        doc = read_json(jpath, ["tariffs"])
        if not isinstance(doc["tariffs"], list) or not all(isinstance(t, dict) and "tariff" in t for t in doc["tariffs"]):
            raise InputError(jpath, "tariffs must be a list of objects with \"tariff\"")
        self.indicators = {t["tariff"]: t for t in doc["tariffs"]}
        missing = [t for t in self.curves if t not in self.indicators]
        if missing:
            raise InputError(jpath, f"has no indicators of tariff {', '.join(missing)} (in {self.path})")
        self.flat_price = doc.get("flat_price", {}).get("value") if isinstance(doc.get("flat_price"), dict) else None
        self.units = Units.of(directory, ("indicators.json",))

    def label(self, tariff):
        return self.indicators[tariff].get("label", tariff)


@_style
def demand_response(demand_response):
    """Per stage, under each tariff (real-time pricing at the scenario's and at the best
    prices, the flat baseline, a learned policy): the expected total demand with the expected
    renewable generation, the expected price, and the expected net load E[D − e] that
    controllable generation supplies (below 0: a renewable surplus). Reads
    DEMAND/load_curves.csv and DEMAND/indicators.json (smg report's demand_response/)."""
    curves = LoadCurves(demand_response)
    units = curves.units
    fig, axes = _figure(nrows=3, ncols=1, figsize=(7.5, 8.8), sharex=True)
    order = [t for t in ("rtp", "rtp_best", "rtp_per_stage_best", "flat", "tou_best", "learned") if t in curves.curves] + \
        sorted(t for t in curves.curves if t not in TARIFF_STYLE)
    legend_lines = 1  # the renewable generation's
    for tariff in order:
        c = curves.curves[tariff]
        style = TARIFF_STYLE.get(tariff, dict(lw=1.4))
        par = curves.indicators[tariff].get("peak_to_average")
        label = curves.label(tariff) + (f"; PAR {par:.3g}" if isinstance(par, (int, float)) else "")
        label = "\n".join(textwrap.wrap(label, 120))  # a long label (a tariff's blocks) on lines of its own
        legend_lines += label.count("\n") + 1
        axes[0].plot(c["t"], c["expected_demand"], label=label, **style)
        axes[1].plot(c["t"], c["expected_price"], **style)
        axes[2].plot(c["t"], [d - e for d, e in zip(c["expected_demand"], c["expected_renewable"])], **style)
    first = curves.curves[order[0]]
    axes[0].plot(first["t"], first["expected_renewable"], color="grey", lw=1.4, ls="--",
                 label="expected renewable generation E[$e^t$]")
    axes[2].axhline(0, color="black", lw=0.8)
    if axes[2].get_ylim()[0] < 0:
        axes[2].text(0.01, 0.03, "below 0: renewable surplus (D < e)", transform=axes[2].transAxes, fontsize=8,
                     color="#555555", va="bottom")
    axes[0].set_ylabel(f"expected total demand E[$D^t$]\n({units.energy})")
    axes[1].set_ylabel(f"expected price E[$P^t$]\n({units.price})")
    axes[2].set_ylabel(f"expected net load E[$D^t - e^t$]\n({units.energy})")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(units.stage_axis())
    axes[-1].set_xticks(first["t"] if len(first["t"]) <= 24 else first["t"][::-(-len(first["t"]) // 24)])
    axes[0].legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, 1.02 + 0.085 * legend_lines),
                   frameon=False)
    axes[0].set_title("Demand response: the load curve, price and net load of each tariff", fontsize=10,
                      pad=16 + 11.5 * legend_lines)
    fig.tight_layout()
    return fig


@_style
def demand_curve(demand_response, solve, price=None):
    """The users' total demand against the price: under a flat price p (a step at every θ_i),
    the flat baseline's point, and the equilibrium (P, D) of every stage game under real-time
    pricing at the scenario's prices (area ∝ reach probability) and, with `price`, at the
    leader's best prices. Reads DEMAND/demand_curve.csv, DEMAND/load_curves.csv,
    DEMAND/indicators.json, SOLVE/stages.csv and PRICE/price.json."""
    path = os.path.join(demand_response, "demand_curve.csv")
    values = read_columns(path, ["price", "total_demand"])
    curves = LoadCurves(demand_response)
    units = curves.units
    table = Stages(solve)
    fig, ax = _figure(figsize=(7.5, 5.0))
    ax.plot(values["price"], values["total_demand"], drawstyle="steps-post", color="tab:orange", lw=1.8,
            label="users' total demand under a flat price p")
    ax.scatter(table.price, table.demand, s=[10 + 150 * p for p in table.probability], color="tab:blue",
               edgecolor="navy", lw=0.4, alpha=0.8, zorder=3,
               label="real-time pricing at the scenario's prices: a stage game (area ∝ Pr)")
    best_prices = []
    if price:
        bpath = os.path.join(price, "price.json")
        best = read_json(bpath, ["best"])["best"]
        stages = best.get("stages") if isinstance(best, dict) else None
        if not isinstance(stages, list):
            raise InputError(bpath, "best has no \"stages\" list (the equilibrium at the best prices)")
        bp = [json_number(bpath, s.get("price") if isinstance(s, dict) else None, f"best.stages[{k}].price")
              for k, s in enumerate(stages)]
        bd = [json_number(bpath, s.get("total_demand"), f"best.stages[{k}].total_demand") for k, s in enumerate(stages)]
        bw = [json_number(bpath, s.get("probability"), f"best.stages[{k}].probability") for k, s in enumerate(stages)]
        best_prices = bp
        ax.scatter(bp, bd, s=[10 + 150 * p for p in bw], marker="D", color="tab:green", edgecolor="darkgreen", lw=0.4,
                   alpha=0.7, zorder=3, label="real-time pricing at the leader's best prices")
    shown = list(table.price)
    if "flat" in curves.curves:
        flat = curves.curves["flat"]
        ax.scatter([flat["expected_price"][0]], [flat["expected_demand"][0]], s=90, marker="s", color="tab:orange",
                   edgecolor="black", zorder=4, label=curves.label("flat"))
        shown.append(flat["expected_price"][0])
    # From a little below the lowest price drawn or where the curve first falls.
    top = values["total_demand"][0]
    falls = next((p for p, d in zip(values["price"], values["total_demand"]) if d < top), values["price"][-1])
    right = values["price"][-1]
    ax.set_xlim(left=max(0.0, 0.9 * min(shown + [falls])), right=right)
    beyond = sum(1 for p in table.price + best_prices if p > right)
    if beyond:
        ax.text(0.99, 0.97, f"{beyond} stage game{'s' if beyond > 1 else ''} priced above {right:.3g}\n"
                "off the axis", transform=ax.transAxes, ha="right", va="top", fontsize=7.5,
                color="#555555")
    ax.set_xlabel(f"price ({units.price})")
    ax.set_ylabel(f"total demand D ({units.energy})")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7.5, loc="lower left")
    ax.set_title("The users' demand against the price", fontsize=10)
    fig.tight_layout()
    return fig


def parse_stage(text):
    parts = text.split(",")
    if len(parts) != 2:
        raise ValueError
    return int(parts[0]), float(parts[1])


@_style
def theta_demand(solve, stage=None):
    """θ_i against the equilibrium demand d_i*(t, e) at one stage game, a point per user (above
    SCATTER_USERS users, the number of users at each (θ bin, d)); `stage` = (t, ω), default
    stage 1 at the level nearest 0. Reads SOLVE/stages.csv, SOLVE/theta.npy and
    SOLVE/demands.npy, at any number of users."""
    import numpy as np
    table = Stages(solve)
    if stage:
        t, w = stage
        matches = [k for k in range(len(table.t)) if table.t[k] == t and table.omega[k] == w]
        if not matches:
            raise InputError(table.path, f"has no stage game t = {t}, ω = {w:g} (asked by --theta-stage); "
                             f"stages are 1..{max(table.stages)}, levels {', '.join(f'{x:g}' for x in table.levels)}")
    else:  # the first stage, at the error level nearest to the forecast
        first = min(table.stages)
        matches = sorted((abs(table.omega[k]), k) for k in range(len(table.t)) if table.t[k] == first)[:1]
        matches = [matches[0][1]]
    k = matches[0]
    theta_path, demands_path = os.path.join(solve, "theta.npy"), os.path.join(solve, "demands.npy")
    theta, demands = read_npy(theta_path), read_npy(demands_path)
    levels = len(table.levels)
    if theta.ndim != 1 or demands.shape != (len(table.stages), levels, theta.shape[0]):
        raise InputError(demands_path, f"has shape {demands.shape}, expected (T, L, n) = ({len(table.stages)}, "
                         f"{levels}, {theta.shape[0] if theta.ndim == 1 else '?'}) from stages.csv and theta.npy")
    theta = np.asarray(theta, dtype=float)
    demand = np.asarray(demands[table.t[k] - 1, table.level_index[k] - 1, :], dtype=float)
    units = Units.of(solve)
    fig, ax = _figure(figsize=(7.5, 4.4))
    n = len(theta)
    if n <= SCATTER_USERS:
        ax.scatter(theta, demand, s=28 if n <= 2000 else 8, color="tab:blue", alpha=0.75 if n <= 2000 else 0.35,
                   edgecolor="navy", lw=0.4)
    else:  # a point per user would be a blot (and a huge SVG): users per (θ bin, demand)
        from matplotlib.colors import LogNorm
        d_values = np.arange(demand.min(), demand.max() + 2) - 0.5
        counts, x_edges, y_edges = np.histogram2d(theta, demand, bins=[80, d_values])
        mesh = ax.pcolormesh(x_edges, y_edges, np.ma.masked_equal(counts.T, 0), cmap="viridis",
                             norm=LogNorm(vmin=1, vmax=max(1, counts.max())))
        fig.colorbar(mesh, ax=ax).set_label("users in the cell (log scale)")
    ax.set_xlabel(f"$\\theta_i$, the user's marginal utility of consumption ({units.price})")
    ax.set_ylabel(f"equilibrium demand $d_i^*(t, e)$\n({units.energy})")
    ax.set_title(f"$\\theta_i$ against equilibrium demand at t = {table.t[k]}, ω = {table.omega[k]:g}\n"
                 f"(e = {table.e[k]:g}, price {table.price[k]:.4g}; {n} users)", fontsize=10)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


@_style
def fip_convergence(fip):
    """ΔV_i^k of every user against FIP's iteration k, the maximum bold. Reads FIP/summary.json
    and FIP/fip_trace.csv."""
    summary_path = os.path.join(fip, "summary.json")
    summary = read_json(summary_path, ["fip"])
    run = summary["fip"]
    if not isinstance(run, dict) or "iterations" not in run or "converged" not in run:
        raise InputError(summary_path, "fip has no \"iterations\"/\"converged\" (was it written by smg solve --solver fip?)")
    path = os.path.join(fip, "fip_trace.csv")
    header, rows = read_csv(path, ["iteration", "max_delta_v"])
    dv_columns = [c for c in header if c.startswith("dv_")]
    if not dv_columns:
        raise InputError(path, "has no per-user columns dv_1..dv_n (FIP ran without recording ΔV_i^k)")
    k = column(path, rows, "iteration")
    fig, ax = _figure(figsize=(7.5, 4.6))
    cmap = _colormap("viridis")
    n = len(dv_columns)
    for j, c in enumerate(dv_columns):
        ax.plot(k, column(path, rows, c), lw=0.7, alpha=0.55, color=cmap(j / max(1, n - 1)),
                label="$\\Delta V_i^k$ of each user $i$ (colour: user index)" if j == 0 else None)
    ax.plot(k, column(path, rows, "max_delta_v"), color="black", lw=2.4, label="$\\max_i \\Delta V_i^k$")
    ax.set_xlabel("iteration $k$")
    ax.set_ylabel(f"value improvement $\\Delta V_i^k$ of a best response\n({Units.of(fip).money})")
    state = "converged" if run["converged"] else "NOT converged"
    ax.set_title(f"FIP convergence: {n} users, {run['iterations']} iterations, {state}", fontsize=10)
    ax.set_xlim(left=min(k), right=max(k))
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def read_pricing(price):
    """PRICE/grid.csv and PRICE/price.json: the axes (sorted), U per (α, β), and the best point
    (its alpha, beta, leader_payoff, on_grid_edge and the whole best object as `doc`)."""
    path = os.path.join(price, "grid.csv")
    _, rows = read_csv(path, ["alpha", "beta", "leader_payoff"])
    alpha, beta, payoff = column(path, rows, "alpha"), column(path, rows, "beta"), column(path, rows, "leader_payoff")
    alphas, betas = sorted(set(alpha)), sorted(set(beta))
    cell = {}
    for k, (a, b, u) in enumerate(zip(alpha, beta, payoff)):
        if (a, b) in cell:
            raise InputError(path, f"line {k + 2}: (α, β) = ({a:g}, {b:g}) appears twice")
        cell[(a, b)] = u
    if len(cell) != len(alphas) * len(betas):
        gap = next((a, b) for a in alphas for b in betas if (a, b) not in cell)
        raise InputError(path, f"is not a full grid: (α, β) = ({gap[0]:g}, {gap[1]:g}) is missing")
    jpath = os.path.join(price, "price.json")
    best = read_json(jpath, ["best"])["best"]
    if not isinstance(best, dict):
        raise InputError(jpath, "best must be an object with alpha, beta, leader_payoff")
    ba = json_number(jpath, best.get("alpha"), "best.alpha")
    bb = json_number(jpath, best.get("beta"), "best.beta")
    if (ba, bb) not in cell:
        raise InputError(jpath, f"best (α, β) = ({ba:g}, {bb:g}) is not a point of {path}")
    bu = json_number(jpath, best.get("leader_payoff"), "best.leader_payoff")
    edge = best.get("on_grid_edge", [])
    if not isinstance(edge, list) or any(e not in EDGE_WORDS for e in edge):
        raise InputError(jpath, f"best.on_grid_edge is {json.dumps(edge)}, must list some of {', '.join(EDGE_WORDS)}")
    return alphas, betas, cell, {"alpha": ba, "beta": bb, "leader_payoff": bu, "on_grid_edge": edge, "doc": best}


def expected_stages(price):
    """E[D^t] and E[P^t] per stage t at the best prices (Σ over the renewable levels of
    Pr(e^t = e)·E[· | e], from price.json's best.stages)."""
    jpath = os.path.join(price, "price.json")
    stages_ = read_pricing(price)[3]["doc"].get("stages")
    if not isinstance(stages_, list) or not stages_:
        raise InputError(jpath, "best.stages is missing or empty; it lists the stage games at the best prices")
    demand, price_ = {}, {}
    for k, row in enumerate(stages_):
        if not isinstance(row, dict):
            raise InputError(jpath, f"best.stages[{k}] must be an object")
        t = json_number(jpath, row.get("t"), f"best.stages[{k}].t")
        p = json_number(jpath, row.get("probability"), f"best.stages[{k}].probability")
        demand[t] = demand.get(t, 0.0) + p * json_number(jpath, row.get("total_demand"), f"best.stages[{k}].total_demand")
        price_[t] = price_.get(t, 0.0) + p * json_number(jpath, row.get("price"), f"best.stages[{k}].price")
    ts = sorted(demand)
    return ts, [demand[t] for t in ts], [price_[t] for t in ts]


def _grid_ticks(ax, alphas, betas, rotate_above):
    """α (rows) and β (columns) tick labels of a grid heat map, at most 12 per axis; the β
    labels turned 45° when there are more than `rotate_above`."""
    step_a, step_b = max(1, -(-len(alphas) // 12)), max(1, -(-len(betas) // 12))
    ax.set_yticks(range(0, len(alphas), step_a), [f"{a:g}" for a in alphas[::step_a]])
    ax.set_xticks(range(0, len(betas), step_b), [f"{b:g}" for b in betas[::step_b]],
                  rotation=45 if len(betas) > rotate_above else 0)


@_style
def value_of_storage(price, compare):
    """What one population is worth to the leader against another on the same grid (e.g. with
    and without batteries): U(PRICE) − U(COMPARE) over the grid with both best points, and the
    expected demand and price per stage at each population's best prices. Reads grid.csv and
    price.json of both folders."""
    alphas, betas, cell, best = read_pricing(price)
    alphas2, betas2, cell2, best2 = read_pricing(compare)
    if (alphas, betas) != (alphas2, betas2):
        raise InputError(os.path.join(compare, "grid.csv"),
                         f"is a {len(alphas2)} × {len(betas2)} grid, not the {len(alphas)} × {len(betas)} grid of "
                         f"{os.path.join(price, 'grid.csv')} (price both on the same grid)")
    name = lambda d: read_json(os.path.join(d, "price.json"), []).get("scenario") or d  # noqa: E731
    # "with" and "without batteries" when COMPARE is PRICE's scenario priced --without-storage.
    options = read_json(os.path.join(compare, "price.json"), []).get("metadata", {}).get("options", {})
    batteries = isinstance(options, dict) and options.get("without_storage") is True
    first, second = ("with batteries", "without batteries") if batteries else ("first", "second")
    short = ("with", "without") if batteries else (first, second)
    units = Units.of(price)
    fig, (map_ax, demand_ax, price_ax) = _figure(ncols=3, figsize=(15.0, 4.8))
    diff = [[cell[(a, b)] - cell2[(a, b)] for b in betas] for a in alphas]
    span = max(abs(v) for row in diff for v in row) or 1.0
    image = map_ax.imshow(diff, origin="lower", cmap="RdBu", vmin=-span, vmax=span, aspect="auto",
                          interpolation="nearest")
    fig.colorbar(image, ax=map_ax).set_label(f"U({short[0]}) − U({short[1]}) ({units.money})")
    _grid_ticks(map_ax, alphas, betas, rotate_above=6)
    map_ax.set_ylabel("α")
    map_ax.set_xlabel("β")
    for b, marker, size, colour in ((best, "o", 15, "black"), (best2, "s", 8, "#ff7f0e")):
        map_ax.plot(betas.index(b["beta"]), alphas.index(b["alpha"]), marker=marker, ms=size, mfc="none",
                    mec=colour, mew=2, ls="none", label=f"best {first if b is best else second}: α = {b['alpha']:g}, "
                    f"β = {b['beta']:g}, U = {b['leader_payoff']:.8g}")
    map_ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, frameon=False)
    map_ax.set_title(f"Leader payoff: U({short[0]}) − U({short[1]})", fontsize=10)
    for directory, style, label in ((price, "-", first), (compare, "--", second)):
        ts, demand, price_ = expected_stages(directory)
        demand_ax.plot(ts, demand, style, marker=".", label=label if batteries else f"{label}: {name(directory)}")
        price_ax.plot(ts, price_, style, marker=".", label=label)
    from matplotlib.ticker import MaxNLocator
    for ax in (demand_ax, price_ax):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    demand_ax.set_xlabel(units.stage_axis())
    demand_ax.set_ylabel(f"E[total demand] ({units.energy})")
    demand_ax.set_title("Expected demand at the best prices", fontsize=10)
    demand_ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False)
    price_ax.set_xlabel(units.stage_axis())
    price_ax.set_ylabel(f"E[price] ({units.price})")
    price_ax.set_title("Expected price at the best prices", fontsize=10)
    price_ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


@_style
def leader_payoff(price):
    """U over the (α, β) grid as a heat map, readable at any grid size: the colour bar always,
    the value in each cell only where it fits, at most 12 tick labels per axis; the best point
    outlined, and said when it lies on the grid's edge (price.json's best.on_grid_edge, where
    the optimum may lie beyond the grid). Reads PRICE/grid.csv and PRICE/price.json."""
    alphas, betas, cell, best = read_pricing(price)
    ba, bb, bu, edge = best["alpha"], best["beta"], best["leader_payoff"], best["on_grid_edge"]
    units = Units.of(price)

    z = [[cell[(a, b)] for b in betas] for a in alphas]
    fig, ax = _figure(figsize=(7.0, 5.6))
    image = ax.imshow(z, origin="lower", cmap="viridis", aspect="auto", interpolation="nearest")
    fig.colorbar(image, ax=ax).set_label(f"leader payoff U ({units.money})")
    _grid_ticks(ax, alphas, betas, rotate_above=8)
    ax.set_ylabel("α (price slope parameter)")
    ax.set_xlabel("β (price intercept parameter)")
    from matplotlib.patches import Rectangle
    ib, ia = betas.index(bb), alphas.index(ba)
    label = f"best: α = {ba:g}, β = {bb:g}, U = {bu:.6g}"
    if edge:
        label += (f"\non the grid's edge ({', '.join(EDGE_WORDS[e].format(a=ba, b=bb) for e in edge)}):"
                  "\nthe leader's best price may lie beyond the grid")
    ax.add_patch(Rectangle((ib - 0.5, ia - 0.5), 1, 1, fill=False, ec="red", lw=2.5 if len(alphas) * len(betas) <= 400
                           else 1.5, label=label, zorder=3))
    legend = ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16 if len(betas) > 8 else -0.12), fontsize=9,
                       frameon=False)
    if edge:
        legend.get_texts()[0].set_color("#c0392b")
    options = read_json(os.path.join(price, "price.json"), []).get("metadata", {}).get("options", {})
    without = " without batteries" if isinstance(options, dict) and options.get("without_storage") is True else ""
    ax.set_title(f"Leader payoff U over the (α, β) grid{without} ({len(alphas)} × {len(betas)} points)", fontsize=10)
    fig.tight_layout()
    _cell_labels(fig, ax, alphas, betas, cell)
    return fig


EDGE_WORDS = {"alpha_min": "the smallest α, {a:g}", "alpha_max": "the largest α, {a:g}",
              "beta_min": "the smallest β, {b:g}", "beta_max": "the largest β, {b:g}"}


def _cell_labels(fig, ax, alphas, betas, cell):
    """The value in every cell of the heat map, at the largest font size (8 down to 5.5 pt) at
    which the widest label fits its cell; none when none does (the colour bar gives them)."""
    from matplotlib.textpath import TextPath
    values = list(cell.values())
    lo, hi = min(values), max(values)
    span = max(abs(lo), abs(hi))
    decimals = 0 if span >= 1000 else 1 if span >= 100 else 2
    text = {key: f"{v:.{decimals}f}" for key, v in cell.items()}
    box = ax.get_position()
    cell_w = box.width * fig.get_figwidth() * 72 / len(betas)  # points
    cell_h = box.height * fig.get_figheight() * 72 / len(alphas)
    widest = max(text.values(), key=len)
    size = next((fs for fs in (8, 7, 6.5, 6, 5.5)
                 if TextPath((0, 0), widest, size=fs).get_extents().width <= 0.86 * cell_w and 1.3 * fs <= cell_h),
                None)
    if size is None:
        return
    for i, a in enumerate(alphas):
        for j, b in enumerate(betas):
            light = hi > lo and (cell[(a, b)] - lo) / (hi - lo) > 0.6
            ax.text(j, i, text[(a, b)], ha="center", va="center", fontsize=size, color="black" if light else "white")


METHOD_LABELS = {
    "history tree (exact)": "best responses over history-dependent strategies (path tree): exact NashConv",
    "history tree (approximate)": "best responses over history-dependent strategies (path tree)",
    "markov MDP (exact)": "Markov best responses (MDP): exact NashConv",
    "markov MDP (approximate)": "Markov best responses (MDP): approximate NashConv (a lower bound)",
}


def iteration_axis(ax, iterations):
    """Log-like x axis when the iterations span decades (symlog, so that iteration 0, the
    uniform start, stays on the axis), else linear."""
    top = max(iterations)
    if top >= 100:
        ax.set_xscale("symlog", linthresh=1, linscale=0.35)
        ax.set_xlim(left=0 if min(iterations) == 0 else min(iterations), right=top * 1.15)
        return True
    ax.set_xlim(left=min(iterations), right=top)
    return False


@_style
def nashconv(learn):
    """NashConv per user (the mean over users) of FP+MDP's averaged policy against iteration
    (LEARN/nashconv.csv), log scale, one line per best-response class (the method column);
    the title gives the final sum over users too."""
    path = os.path.join(learn, "nashconv.csv")
    names = ["iteration", "nashconv_sum_over_users", "nashconv_mean_per_user", "method"]
    _, rows = read_csv(path, names)
    k, v = column(path, rows, "iteration"), column(path, rows, "nashconv_mean_per_user")
    total = column(path, rows, "nashconv_sum_over_users")
    for j, (kk, x, y) in enumerate(zip(k, v, total)):
        if kk < 0 or kk != int(kk):
            raise InputError(path, f"line {j + 2}, column iteration: \"{rows[j]['iteration']}\" is not an iteration ≥ 0")
        for name, z in (("nashconv_mean_per_user", x), ("nashconv_sum_over_users", y)):
            if z < 0:
                raise InputError(path, f"line {j + 2}, column {name}: NashConv {z:g} is negative")
        if not rows[j]["method"]:
            raise InputError(path, f"line {j + 2}, column method: empty (which best responses were used?)")
        if j and kk <= k[j - 1]:
            raise InputError(path, f"line {j + 2}, column iteration: {kk:g} does not follow {k[j - 1]:g} (iterations must increase)")
    fig, ax = _figure(figsize=(7.5, 4.6))
    positive = [x for x in v if x > 0]
    floor = min(positive) / 3 if positive else 1e-12
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    for n, method in enumerate(sorted({r["method"] for r in rows})):
        pts = [(a, b) for a, b, r in zip(k, v, rows) if r["method"] == method]
        colour = colours[n % len(colours)]
        label = METHOD_LABELS.get(method, f"best responses: {method}")
        ax.plot([p[0] for p in pts if p[1] > 0], [p[1] for p in pts if p[1] > 0], lw=1.6, color=colour,
                marker="o" if len(pts) <= 40 else None, ms=3, label=label)
        zeros = [p[0] for p in pts if p[1] == 0]
        if zeros:
            ax.scatter(zeros, [floor] * len(zeros), marker="v", s=22, color=colour, zorder=3,
                       label=f"NashConv = 0 ({len(zeros)} checkpoint{'s' if len(zeros) > 1 else ''}; drawn at the bottom)")
    ax.set_yscale("log")
    logx = iteration_axis(ax, k)
    ax.set_xlabel("FP iteration k" + (" (log scale; 0 = uniform start)" if logx else ""))
    ax.set_ylabel(f"NashConv per user of the averaged policy $\\pi^{{k+1}}$\n(log scale; {Units.of(learn).money})")
    final = f"final NashConv {v[-1]:.4g} per user, {total[-1]:.4g} summed over users, at k = {int(k[-1])}"
    ax.set_title(f"FP + MDP: NashConv per user against iteration\n({final})", fontsize=10)
    ax.grid(True, which="major", alpha=0.35)
    ax.grid(True, which="minor", alpha=0.12)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return fig


def parse_action_states(text):
    """C:T:LEVEL:B,... (1-based class, t and level; b the storage level)."""
    states = []
    for part in text.split(","):
        bits = part.strip().split(":")
        if len(bits) != 4:
            raise ValueError
        states.append(tuple(int(b) for b in bits))
    if not states:
        raise ValueError
    return states


@_style
def action_probabilities(learn, states=None):
    """Small multiples: at each chosen state (class, t, level, b) — `states`, 1-based class of
    identical users, t and level; default the first 3 classes × the first 3 stages at the
    lowest recorded b —
    every action's probability under the averaged policy against iteration
    (LEARN/action_probabilities.csv)."""
    path = os.path.join(learn, "action_probabilities.csv")
    names = ["iteration", "class", "t", "level", "omega", "b", "d", "c", "probability"]
    values = read_columns(path, names)
    for c in ("iteration", "class", "t", "level", "b", "d", "c"):
        lowest = 1 if c in ("class", "t", "level") else 0
        for j, x in enumerate(values[c]):
            if x != int(x) or x < lowest:
                raise InputError(path, f"line {j + 2}, column {c}: {x:g} is not an integer ≥ {lowest}")
        values[c] = [int(x) for x in values[c]]
    for j, x in enumerate(values["probability"]):
        if x < -1e-12 or x > 1 + 1e-9:
            raise InputError(path, f"line {j + 2}, column probability: {x:g} is not a probability in [0, 1]")
    series = {}  # (class, t, level, b) -> {(d, c): {iteration: p}}
    omega = {}
    cols = [values[c] for c in ("class", "t", "level", "b", "d", "c", "iteration", "omega", "probability")]
    for j, (u, t, lv, b, d, cc, it, w, p) in enumerate(zip(*cols)):
        state = (u, t, lv, b)
        action = (d, cc)
        omega[state] = w
        trace = series.setdefault(state, {}).setdefault(action, {})
        if it in trace:
            raise InputError(path, f"line {j + 2}: iteration {it} of class {state[0]}, t {state[1]}, level {state[2]}, "
                             f"b {state[3]}, action (d, c) = {action} appears twice")
        trace[it] = p
    for state, actions in series.items():
        iterations = sorted(next(iter(actions.values())))
        for action, trace in actions.items():
            if sorted(trace) != iterations:
                raise InputError(path, f"class {state[0]}, t {state[1]}, level {state[2]}, b {state[3]}: action {action} "
                                 "is not recorded at the same iterations as the others")
        for it in iterations:
            total = sum(trace[it] for trace in actions.values())
            if abs(total - 1) > 1e-6:
                raise InputError(path, f"class {state[0]}, t {state[1]}, level {state[2]}, b {state[3]}, iteration {it}: "
                                 f"the action probabilities sum to {total:.9g}, not 1")
    if states:
        chosen = [tuple(s) for s in states]
        for s in chosen:
            if s not in series:
                raise InputError(path, f"has no state class {s[0]}, t {s[1]}, level {s[2]}, b {s[3]} (asked by "
                                 "--action-states); recorded: " +
                                 ", ".join(f"{u}:{t}:{lv}:{b}" for u, t, lv, b in sorted(series)[:12]))
    else:  # the first three classes × the first three stages, at the lowest recorded b
        chosen = []
        classes = sorted({s[0] for s in series})[:3]
        for u in classes:
            for t in sorted({s[1] for s in series if s[0] == u})[:3]:
                chosen.append(min(s for s in series if s[0] == u and s[1] == t))
    # One row per class with its states left to right (by t, level, b), so that classes tracked at
    # different stages leave no empty cells; more than 4 states of one class: a plain sequence.
    classes = sorted({s[0] for s in chosen})
    by_class = {u: sorted(s for s in chosen if s[0] == u) for u in classes}
    ncols = max(len(v) for v in by_class.values())
    if ncols <= 4:
        nrows = len(classes)
        place = {s: (classes.index(s[0]), by_class[s[0]].index(s)) for s in chosen}
    else:
        ncols = min(3, len(chosen))
        nrows = (len(chosen) + ncols - 1) // ncols
        place = {s: (n // ncols, n % ncols) for n, s in enumerate(chosen)}
    fig, axes = _figure(nrows=nrows, ncols=ncols, figsize=(max(8.2, 3.8 * ncols + 0.6), 3.9 * nrows + 1.3),
                        squeeze=False, sharey=True)
    for ax in axes.flat:
        ax.set_visible(False)
    palette = _colormap("tab10")
    threshold = 0.1
    for s in chosen:
        r, c = place[s]
        ax = axes[r][c]
        ax.set_visible(True)
        actions = series[s]
        iterations = sorted(next(iter(actions.values())))
        # Iteration 0 is the uniform start: it says nothing about which actions matter.
        later = [i for i in iterations if i > 0] or iterations
        peak = {a: max(actions[a][i] for i in later) for a in actions}
        shown = sorted((a for a in actions if peak[a] >= threshold), key=lambda a: (-actions[a][iterations[-1]], a))[:7]
        rest = [a for a in actions if a not in shown]
        for n, a in enumerate(shown):
            ax.plot(iterations, [actions[a][i] for i in iterations], lw=1.6, color=palette(n % 10),
                    label=f"(d, c) = ({a[0]}, {a[1]}): {actions[a][iterations[-1]]:.3f}")
        if rest:
            ax.plot(iterations, [sum(actions[a][i] for a in rest) for i in iterations], lw=1.2, ls="--", color="grey",
                    label=f"{len(rest)} other action{'s' if len(rest) > 1 else ''} (sum)")
        logx = iteration_axis(ax, iterations)
        ax.set_ylim(-0.03, 1.03)
        ax.grid(True, alpha=0.3)
        ax.set_title(f"class {s[0]}, t = {s[1]}, ω = {omega[s]:g}, b = {s[3]}", fontsize=9)
        # Below the panel: inside it, a legend hides the curves of a state with many actions.
        ax.set_xlabel("FP iteration k" + (" (log scale)" if logx else ""), fontsize=8)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=2, frameon=False,
                  title="final probability", title_fontsize=7)
        if c == 0:
            ax.set_ylabel("probability of the action")
    fig.suptitle("FP + MDP: action probabilities of the averaged policy at chosen states (class, t, ω, b)\n"
                 f"actions (d, c) reaching {threshold:g} after the uniform start;\nthe others summed (dashed)",
                 fontsize=10, fontweight="bold")
    height = 3.9 * nrows + 1.3
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.75 / height))  # room for the three-line title
    return fig


@_style
def storage_profile(learn):
    """Per class with a battery or own generation (LEARN/storage_profile.csv; the first
    STORAGE_PROFILE_CLASSES), two panels (the right one left out when no shown class loses,
    curtails or pays for storage; stages as whole-number ticks, legends below the panels): left, a member's expected state of charge at the
    start of each stage (bold: over the renewable levels; thin: given each level) with the
    expected charge (up) and discharge (down) as bars and the expected renewable energy E[e^t]
    on the right axis; right, the expected energy lost per stage (conversion and standing
    losses), own generation curtailed (stacked, grey), what the lost energy would cost to buy
    at the stage's expected price and the storage costs paid, with the totals over the horizon
    in the title."""
    path = os.path.join(learn, "storage_profile.csv")
    names = ["class", "count", "bmax", "t", "level", "omega", "e", "probability", "soc", "charge", "discharge",
             "lost", "curtailed", "generation", "storage_cost", "price", "loss_value"]
    _, rows = read_csv(path, names)
    cols = {n: column(path, rows, n) for n in names}
    for j, p in enumerate(cols["probability"]):
        if not 0 <= p <= 1 + 1e-9:
            raise InputError(path, f"line {j + 2}, column probability: {p:g} is not a probability")
    for n in ("soc", "charge", "discharge", "lost", "curtailed", "generation", "storage_cost"):
        for j, v in enumerate(cols[n]):
            if v < -1e-9:
                raise InputError(path, f"line {j + 2}, column {n}: {v:g} is negative")
    if not rows:
        raise InputError(path, "has no rows (no class with a battery or own generation)")
    from matplotlib.ticker import MaxNLocator
    units = Units.of(learn)
    classes = sorted({int(c) for c in cols["class"]})
    shown = classes[:STORAGE_PROFILE_CLASSES]
    levels = sorted({w for w in cols["omega"]}, reverse=True)
    colours = level_colours(levels)
    # The right panels (losses, curtailment, costs) are left out when every shown class has none.
    shown_rows = [j for j, k in enumerate(cols["class"]) if int(k) in shown]
    any_losses = any(cols[n][j] > 1e-12 for n in ("lost", "curtailed", "storage_cost", "loss_value")
                     for j in shown_rows)
    # Each panel's legend below it, off the data.
    fig, axes = _figure(nrows=len(shown), ncols=2 if any_losses else 1, figsize=(11, 3.6 * len(shown) + 0.6),
                        squeeze=False, gridspec_kw={"width_ratios": [2.2, 1] if any_losses else [1]})
    for row, c in enumerate(shown):
        idx = [j for j, k in enumerate(cols["class"]) if int(k) == c]
        stage_list = sorted({int(cols["t"][j]) for j in idx})
        by_t = {t: [j for j in idx if int(cols["t"][j]) == t] for t in stage_list}

        def expected(name):
            return [sum(cols["probability"][j] * cols[name][j] for j in by_t[t]) for t in stage_list]

        soc, charge, discharge = expected("soc"), expected("charge"), expected("discharge")
        lost, value, cost = expected("lost"), expected("loss_value"), expected("storage_cost")
        curtailed = expected("curtailed")
        generation, energy = expected("generation"), expected("e")
        bmax, count = int(cols["bmax"][idx[0]]), int(cols["count"][idx[0]])
        ax = axes[row][0]
        ax.bar(stage_list, charge, width=0.8, color="tab:green", alpha=0.55, label="E[charge]")
        ax.bar(stage_list, [-x for x in discharge], width=0.8, color="tab:orange", alpha=0.55, label="−E[discharge]")
        for w in levels:
            pts = [(int(cols["t"][j]), cols["soc"][j]) for j in idx
                   if cols["omega"][j] == w and cols["probability"][j] > 0]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=0.8, color=colours[w], alpha=0.8,
                        label=f"E[SoC | {level_label(w)}]")
        ax.plot(stage_list, soc, lw=2.2, color="black", marker="o", ms=3, label="E[SoC]")
        if any(g > 0 for g in generation):
            ax.plot(stage_list, generation, lw=1.2, color="gold", ls="-.", label="own generation E[g]")
        ax.axhline(0, color="grey", lw=0.6)
        ax.set_xlim(stage_list[0] - 0.6, stage_list[-1] + 0.6)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # stages are whole
        ax.set_ylabel(f"energy per member\n({units.energy})", fontsize=8)
        ax.set_title(f"class {c} ({count} member{'s' if count != 1 else ''}, bmax = {bmax}): "
                     "state of charge and flows per stage", fontsize=9)
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        twin.plot(stage_list, energy, lw=1.0, color="tab:blue", ls="--", alpha=0.7,
                  label="renewables E[e^t] (right)")
        twin.set_ylabel(f"renewable energy E[e^t]\n({units.energy})", color="tab:blue", fontsize=8)
        twin.tick_params(axis="y", labelcolor="tab:blue", labelsize=7)
        handles, labels = ax.get_legend_handles_labels()
        h2, l2 = twin.get_legend_handles_labels()
        ax.legend(handles + h2, labels + l2, fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.2),
                  ncol=4, frameon=False)
        if not any_losses:
            if row == len(shown) - 1:
                ax.set_xlabel(units.stage_axis())
            continue
        ax2 = axes[row][1]
        ax2.bar(stage_list, lost, width=0.8, color="tab:red", alpha=0.6, label="E[energy lost]")
        if any(x > 0 for x in curtailed):
            ax2.bar(stage_list, curtailed, bottom=lost, width=0.8, color="grey", alpha=0.45,
                    label="E[own generation curtailed]")
        ax2.set_ylabel(f"energy ({units.energy})", fontsize=8)
        value_axis = ax2.twinx()
        value_axis.plot(stage_list, value, color="black", lw=1.4, marker=".", label="its value at E[P]")
        value_axis.plot(stage_list, cost, color="tab:purple", lw=1.0, ls=":", label="storage costs paid")
        value_axis.set_ylabel(f"per member ({units.money})", fontsize=8)
        value_axis.tick_params(labelsize=7)
        ax2.set_xlim(stage_list[0] - 0.6, stage_list[-1] + 0.6)
        ax2.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax2.set_title(f"lost {sum(lost):.3g}, worth {sum(value):.3g}; storage costs {sum(cost):.3g}; "
                      f"curtailed {sum(curtailed):.3g}", fontsize=8)
        h, lab = ax2.get_legend_handles_labels()
        h2, l2 = value_axis.get_legend_handles_labels()
        ax2.legend(h + h2, lab + l2, fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                   frameon=False)
        ax2.grid(True, alpha=0.3)
        if row == len(shown) - 1:
            ax.set_xlabel(units.stage_axis())
            ax2.set_xlabel(units.stage_axis())
    more = f" (first {len(shown)} of {len(classes)} classes)" if len(shown) < len(classes) else ""
    fig.suptitle("Batteries under the learned policy: expected state of charge, charge/discharge and the cost of "
                 f"losses per member{more}", fontsize=10, fontweight="bold")
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.3 / fig.get_figheight()))  # 0.3 inch above the panels for the title
    return fig


def _draw(name, args):
    """Figure `name` from the command line's folders."""
    if name == "stages":
        return stages(args.solve, args.price)
    if name == "demand_curve":
        return demand_curve(args.demand_response, args.solve, args.price)
    if name == "theta_demand":
        return theta_demand(args.solve, args.theta_stage)
    if name == "action_probabilities":
        return action_probabilities(args.learn, args.action_states)
    if name == "value_of_storage":
        return value_of_storage(args.price, args.compare_price)
    if name == "compare_leader_payoff":
        return leader_payoff(args.compare_price)
    return globals()[name](getattr(args, SOURCES_OF[name][0]))


def main(argv=None):
    """The command line (see the module's doc); returns the exit status."""
    parser = argparse.ArgumentParser(prog="plots.py", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="directory for the figures (created if needed)")
    parser.add_argument("--solve", help="directory written by smg solve --out (potential maximiser or FIP)")
    parser.add_argument("--fip", help="directory written by smg solve --solver fip --out")
    parser.add_argument("--price", help="directory written by smg price --out")
    parser.add_argument("--compare-price", help="a second smg price --out directory on the same grid "
                        "(value_of_storage: --price against it)")
    parser.add_argument("--learn", help="directory written by smg learn --out (nashconv.csv, action_probabilities.csv)")
    parser.add_argument("--demand-response", help="directory demand_response/ written by smg report")
    parser.add_argument("--formats", default="png", help="comma-separated formats of every figure: "
                        f"{', '.join(FORMATS)} (default png; PNG at {DPI} dpi)")
    parser.add_argument("--action-states", type=str, help="states of the action-probability figure as "
                        "C:T:LEVEL:B,... (1-based class of identical users, t, level; storage level b), e.g. "
                        "1:1:2:0,1:2:2:1 (default: the first 3 classes × the first 3 stages at the lowest recorded b)")
    parser.add_argument("--figures", help="comma-separated figures to draw: " + ",".join(FIGURES))
    parser.add_argument("--theta-stage", type=str, help="stage game of the θ figure as T,OMEGA, e.g. 1,0 "
                        "(default: stage 1 at the level nearest 0)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.theta_stage:
        try:
            args.theta_stage = parse_stage(args.theta_stage)
        except ValueError:
            parser.error(f"--theta-stage \"{args.theta_stage}\" must be T,OMEGA such as 1,0 or 3,-20")
    if args.action_states:
        try:
            args.action_states = parse_action_states(args.action_states)
        except ValueError:
            parser.error(f"--action-states \"{args.action_states}\" must be C:T:LEVEL:B,... such as 1:1:2:0,1:2:2:1")
    formats = [f.strip() for f in args.formats.split(",") if f.strip()]
    if not formats or any(f not in FORMATS for f in formats):
        parser.error(f"--formats \"{args.formats}\" must list some of {', '.join(FORMATS)}")
    if args.figures:
        wanted = [f.strip() for f in args.figures.split(",") if f.strip()]
        unknown = [f for f in wanted if f not in FIGURES]
        if unknown:
            parser.error(f"--figures: {', '.join(unknown)} unknown; known: {', '.join(FIGURES)}")
        for f in wanted:
            for source in SOURCES_OF[f]:
                if not getattr(args, source):
                    parser.error(f"figure {f} needs --{source.replace('_', '-')}")
    else:
        wanted = [f for f in FIGURES if all(getattr(args, source) for source in SOURCES_OF[f])
                  and (f != "storage_profile" or os.path.isfile(os.path.join(args.learn, "storage_profile.csv")))]
        if not wanted:
            parser.error("nothing to draw: give --solve, --fip, --price, --learn or --demand-response")

    try:
        import matplotlib.figure  # noqa: F401
    except ImportError as e:
        print(f"plots.py: error: matplotlib is not available to {sys.executable} ({e}); install Debian's "
              "python3-matplotlib (scripts/setup.sh) and run this script with /usr/bin/python3", file=sys.stderr)
        return 3
    try:
        for name in wanted:
            save(_draw(name, args), args.out, name, formats)
    except InputError as e:
        print(f"plots.py: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
