#!/usr/bin/python3
"""Draws smg's figures from its result files. It never recomputes a result: every number
drawn is read from the files `smg solve/price/learn --out` write (docs/output-format.md); the
only arithmetic is presentation (the forecast ê = e − ω, probability-weighted means over
the error levels of a stage).

Usage (run it with Debian's /usr/bin/python3, which sees python3-matplotlib):

    /usr/bin/python3 python/smg_plots.py --out FIGDIR [--solve DIR] [--fip DIR]
        [--price DIR] [--learn DIR] [--figures NAME,...] [--theta-stage T,OMEGA]
        [--action-states C:T:LEVEL:B,...]

Figures (written to FIGDIR/NAME.png) and the files each one reads:

    stages           SOLVE/stages.csv (and PRICE/price.json: the best prices, dashed)
    renewables       SOLVE/stages.csv
    theta_demand     SOLVE/stages.csv, SOLVE/demands.csv
    fip_convergence  FIP/summary.json, FIP/fip_trace.csv (with the per-user dv_i columns)
    leader_payoff    PRICE/grid.csv, PRICE/price.json
    nashconv         LEARN/nashconv.csv (iteration,nashconv_sum_over_users,nashconv_mean_per_user,
                     method; written by smg learn --out)
    action_probabilities
                     LEARN/action_probabilities.csv (iteration,class,t,level,omega,b,d,c,probability)
    storage_profile  LEARN/storage_profile.csv (per class with a battery or own generation, t and
                     level: expected state of charge, charge, discharge, losses and their value;
                     written by smg learn --out for such scenarios)

Without --figures it draws every figure whose inputs were given (storage_profile only if
LEARN/storage_profile.csv exists). Exit status: 0 on
success, 2 on a missing or malformed input (the message names the file and what is
wrong) or a bad argument, 3 if matplotlib is missing.
"""

import argparse
import csv
import json
import math
import os
import sys
import tempfile

FIGURES = ["stages", "renewables", "theta_demand", "fip_convergence", "leader_payoff", "nashconv",
           "action_probabilities", "storage_profile"]
SOURCE_OF = {"stages": "solve", "renewables": "solve", "theta_demand": "solve", "fip_convergence": "fip",
             "leader_payoff": "price", "nashconv": "learn", "action_probabilities": "learn",
             "storage_profile": "learn"}
STORAGE_PROFILE_CLASSES = 6  # classes drawn in the storage-profile figure (the first ones)
DPI = 110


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


class Stages:
    """stages.csv: one row per stage game (t, ω)."""

    def __init__(self, directory):
        self.path = os.path.join(directory, "stages.csv")
        _, rows = read_csv(self.path, ["t", "omega", "e", "probability", "total_demand", "price", "controllable"])
        self.rows = rows
        self.t = [int(v) if v == int(v) else None for v in column(self.path, rows, "t")]
        for k, t in enumerate(self.t):
            if t is None or t < 1:
                raise InputError(self.path, f"line {k + 2}, column t: \"{rows[k]['t']}\" is not a stage number ≥ 1")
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

def plt():
    import matplotlib.pyplot as pyplot
    return pyplot


def save(fig, out_dir, name):
    """Writes FIGDIR/NAME.png atomically (temporary file, then rename)."""
    target = os.path.join(out_dir, name + ".png")
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".png.tmp", dir=out_dir)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=DPI, metadata={"Software": None})
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    finally:
        plt().close(fig)


def level_label(w):
    return f"ω = {w:+g}" if w != 0 else "ω = 0"


def level_colours(levels):
    """Highest error level blue, zero dark grey, lowest red (levels sorted high to low)."""
    from matplotlib.colors import LinearSegmentedColormap
    cmap = LinearSegmentedColormap.from_list("levels", ["#2166ac", "#4d4d4d", "#b2182b"])
    return {w: cmap(0.5 if len(levels) == 1 else k / (len(levels) - 1)) for k, w in enumerate(levels)}


def draw_stages(args, out_dir):
    stages = Stages(args.solve)
    best = None
    if args.price:
        path = os.path.join(args.price, "price.json")
        doc = read_json(path, ["best"])
        b = doc["best"]
        if not isinstance(b, dict) or "stages" not in b or not isinstance(b["stages"], list):
            raise InputError(path, "best has no \"stages\" list (the equilibrium at the best prices)")
        best = b
    summary_path = os.path.join(args.solve, "summary.json")
    pricing = read_json(summary_path, ["pricing"])["pricing"] if os.path.isfile(summary_path) else None

    colours = level_colours(stages.levels)
    fig, axes = plt().subplots(3, 1, figsize=(7.5, 8.6), sharex=True)
    panels = [("demand", stages.demand, "total_demand", "total demand $D^t$\n(energy units)"),
              ("price", stages.price, "price", "price $P(D^t, e^t)$\n(money per energy unit)"),
              ("controllable", stages.controllable, "controllable",
               "controllable generation\n$e_C^t = D^t - e^t$ (energy units)")]
    prices = f" (α = {pricing['alpha']:g}, β = {pricing['beta']:g})" if isinstance(pricing, dict) and "alpha" in pricing else ""
    for ax, (_, values, key, ylabel) in zip(axes, panels):
        for w in stages.levels:
            ts, vs = stages.by_level(values, w)
            ax.plot(ts, vs, marker="o", ms=3.5, lw=1, color=colours[w], alpha=0.8, label=f"at {level_label(w)}")
        ts, ev = stages.expected(values)
        ax.plot(ts, ev, color="black", lw=2.4, marker="s", ms=5, label="expected" + prices)
        if best is not None:
            bpath = os.path.join(args.price, "price.json")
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
    axes[-1].set_xlabel("stage t")
    axes[-1].set_xticks(stages.stages)
    axes[0].legend(fontsize=8, loc="best", ncol=2)
    axes[0].set_title("Equilibrium per stage: demand, price and controllable generation\n"
                      "(thin: each renewable error level; bold: expectation over the levels)", fontsize=10)
    fig.tight_layout()
    save(fig, out_dir, "stages")


def draw_renewables(args, out_dir):
    stages = Stages(args.solve)
    forecast = {}
    for t, w, e, k in zip(stages.t, stages.omega, stages.e, range(len(stages.t))):
        f = e - w
        if t in forecast and abs(forecast[t] - f) > 1e-9 * max(1.0, abs(f)):
            raise InputError(stages.path, f"line {k + 2}: e − ω = {f:g} differs from {forecast[t]:g} at another level of stage {t}")
        forecast.setdefault(t, f)
    ts = stages.stages
    fc = [forecast[t] for t in ts]
    lo = [forecast[t] + min(stages.levels) for t in ts]
    hi = [forecast[t] + max(stages.levels) for t in ts]
    colours = level_colours(stages.levels)
    fig, ax = plt().subplots(figsize=(7.5, 5.2))
    ax.fill_between(ts, lo, hi, color="tab:orange", alpha=0.22, step=None,
                    label=f"forecast + error levels ω ∈ {{{', '.join(f'{w:+g}' if w else '0' for w in stages.levels)}}}")
    for w in stages.levels:
        lt, le = stages.by_level(stages.e, w)
        _, lp = stages.by_level(stages.probability, w)
        ax.scatter(lt, le, s=[12 + 160 * p for p in lp], color=colours[w], edgecolor="black", lw=0.4, zorder=3,
                   label=f"$e = \\hat e + \\omega$ at {level_label(w)} (area ∝ Pr)")
    ax.plot(ts, fc, color="tab:orange", lw=2.4, marker="o", ms=4, label="forecast $\\hat e^t$", zorder=4)
    et, ee = stages.expected(stages.e)
    ax.plot(et, ee, color="black", lw=1.4, ls="--", label="expected E[$e^t$] (reach probabilities from $p^1$)", zorder=4)
    ax.set_xlabel("stage t")
    ax.set_ylabel("renewable generation $e^t$ (energy units)")
    ax.set_xticks(ts)
    ax.set_title("Renewable generation: forecast and forecast-error levels", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    fig.tight_layout()
    save(fig, out_dir, "renewables")


def parse_stage(text):
    parts = text.split(",")
    if len(parts) != 2:
        raise ValueError
    return int(parts[0]), float(parts[1])


def draw_theta_demand(args, out_dir):
    stages = Stages(args.solve)
    if args.theta_stage:
        t, w = args.theta_stage
        matches = [k for k in range(len(stages.t)) if stages.t[k] == t and stages.omega[k] == w]
        if not matches:
            raise InputError(stages.path, f"has no stage game t = {t}, ω = {w:g} (asked by --theta-stage); "
                             f"stages are 1..{max(stages.stages)}, levels {', '.join(f'{x:g}' for x in stages.levels)}")
    else:  # the first stage, at the error level nearest to the forecast
        first = min(stages.stages)
        matches = sorted((abs(stages.omega[k]), k) for k in range(len(stages.t)) if stages.t[k] == first)[:1]
        matches = [matches[0][1]]
    k = matches[0]
    row = stages.rows[k]
    name = f"t{row['t']}_omega{row['omega']}"
    path = os.path.join(args.solve, "demands.csv")
    _, rows = read_csv(path, ["user", "theta", name])
    theta = column(path, rows, "theta")
    demand = column(path, rows, name)
    fig, ax = plt().subplots(figsize=(7.5, 4.4))
    ax.scatter(theta, demand, s=28 if len(theta) <= 2000 else 6, color="tab:blue", alpha=0.75 if len(theta) <= 2000 else 0.3,
               edgecolor="navy", lw=0.4)
    ax.set_xlabel("$\\theta_i$ (user's marginal utility of consumption)")
    ax.set_ylabel("equilibrium demand $d_i^*(t, e)$ (energy units)")
    ax.set_title(f"$\\theta_i$ against equilibrium demand at t = {stages.t[k]}, ω = {stages.omega[k]:g} "
                 f"(e = {stages.e[k]:g}, price {stages.price[k]:.4g}); {len(theta)} users", fontsize=10)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, out_dir, "theta_demand")


def draw_fip_convergence(args, out_dir):
    summary_path = os.path.join(args.fip, "summary.json")
    summary = read_json(summary_path, ["fip"])
    fip = summary["fip"]
    if not isinstance(fip, dict) or "iterations" not in fip or "converged" not in fip:
        raise InputError(summary_path, "fip has no \"iterations\"/\"converged\" (was it written by smg solve --solver fip?)")
    path = os.path.join(args.fip, "fip_trace.csv")
    header, rows = read_csv(path, ["iteration", "max_delta_v"])
    dv_columns = [c for c in header if c.startswith("dv_")]
    if not dv_columns:
        raise InputError(path, "has no per-user columns dv_1..dv_n (FIP ran without recording ΔV_i^k)")
    k = column(path, rows, "iteration")
    fig, ax = plt().subplots(figsize=(7.5, 4.6))
    cmap = plt().get_cmap("viridis")
    n = len(dv_columns)
    for j, c in enumerate(dv_columns):
        ax.plot(k, column(path, rows, c), lw=0.7, alpha=0.55, color=cmap(j / max(1, n - 1)),
                label="$\\Delta V_i^k$ of each user $i$ (colour: user index)" if j == 0 else None)
    ax.plot(k, column(path, rows, "max_delta_v"), color="black", lw=2.4, label="$\\max_i \\Delta V_i^k$")
    ax.set_xlabel("iteration $k$")
    ax.set_ylabel("value improvement $\\Delta V_i^k$ of a best response")
    state = "converged" if fip["converged"] else "NOT converged"
    ax.set_title(f"FIP convergence: {n} users, {fip['iterations']} iterations, {state}", fontsize=10)
    ax.set_xlim(left=min(k), right=max(k))
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, out_dir, "fip_convergence")


def draw_leader_payoff(args, out_dir):
    path = os.path.join(args.price, "grid.csv")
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
    jpath = os.path.join(args.price, "price.json")
    best = read_json(jpath, ["best"])["best"]
    if not isinstance(best, dict):
        raise InputError(jpath, "best must be an object with alpha, beta, leader_payoff")
    ba = json_number(jpath, best.get("alpha"), "best.alpha")
    bb = json_number(jpath, best.get("beta"), "best.beta")
    if (ba, bb) not in cell:
        raise InputError(jpath, f"best (α, β) = ({ba:g}, {bb:g}) is not a point of {path}")
    bu = json_number(jpath, best.get("leader_payoff"), "best.leader_payoff")

    z = [[cell[(a, b)] for b in betas] for a in alphas]
    fig, ax = plt().subplots(figsize=(7.0, 5.4))
    image = ax.imshow(z, origin="lower", cmap="viridis", aspect="auto", interpolation="nearest")
    bar = fig.colorbar(image, ax=ax)
    bar.set_label("leader payoff U (money units)")
    step_a, step_b = max(1, len(alphas) // 12), max(1, len(betas) // 12)
    ax.set_yticks(range(0, len(alphas), step_a), [f"{a:g}" for a in alphas[::step_a]])
    ax.set_xticks(range(0, len(betas), step_b), [f"{b:g}" for b in betas[::step_b]])
    ax.set_ylabel("α (price slope parameter)")
    ax.set_xlabel("β (price intercept parameter)")
    if len(alphas) * len(betas) <= 100:
        lo, hi = min(payoff), max(payoff)
        for i, a in enumerate(alphas):
            for j, b in enumerate(betas):
                light = hi > lo and (cell[(a, b)] - lo) / (hi - lo) > 0.6
                ax.text(j, i, f"{cell[(a, b)]:.2f}", ha="center", va="center", fontsize=8,
                        color="black" if light else "white")
    from matplotlib.patches import Rectangle
    ax.add_patch(Rectangle((betas.index(bb) - 0.5, alphas.index(ba) - 0.5), 1, 1, fill=False, ec="red", lw=3,
                           label=f"best: α = {ba:g}, β = {bb:g}, U = {bu:.6g}"))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=9, frameon=False)
    ax.set_title(f"Leader payoff U over the (α, β) grid ({len(alphas)} × {len(betas)} points)", fontsize=10)
    fig.tight_layout()
    save(fig, out_dir, "leader_payoff")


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


def draw_nashconv(args, out_dir):
    """NashConv per user (the mean over users) of FP+MDP's averaged policy against iteration
    (LEARN/nashconv.csv), log scale, one line per best-response class (the method column);
    the title gives the final sum over users too."""
    path = os.path.join(args.learn, "nashconv.csv")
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
    fig, ax = plt().subplots(figsize=(7.5, 4.6))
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
    ax.set_ylabel("NashConv per user of the averaged policy $\\pi^{k+1}$ (log scale)")
    final = f"final NashConv {v[-1]:.4g} per user, {total[-1]:.4g} summed over users, at k = {int(k[-1])}"
    ax.set_title(f"FP + MDP: NashConv per user against iteration\n({final})", fontsize=10)
    ax.grid(True, which="major", alpha=0.35)
    ax.grid(True, which="minor", alpha=0.12)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    save(fig, out_dir, "nashconv")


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


def draw_action_probabilities(args, out_dir):
    """Small multiples: at each chosen state (class, t, level, b), every action's probability
    under the averaged policy against iteration (LEARN/action_probabilities.csv)."""
    path = os.path.join(args.learn, "action_probabilities.csv")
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
    if args.action_states:
        chosen = args.action_states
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
    classes = sorted({s[0] for s in chosen})
    stages = sorted({s[1] for s in chosen})
    grid = {}
    for s in chosen:
        grid.setdefault((classes.index(s[0]), stages.index(s[1])), s)
    if len(grid) == len(chosen):
        nrows, ncols = len(classes), len(stages)
        place = {s: rc for rc, s in grid.items()}
    else:  # not a class × stage grid: a plain sequence of panels
        ncols = min(3, len(chosen))
        nrows = (len(chosen) + ncols - 1) // ncols
        place = {s: (n // ncols, n % ncols) for n, s in enumerate(chosen)}
    fig, axes = plt().subplots(nrows, ncols, figsize=(max(8.2, 3.6 * ncols + 0.6), 2.9 * nrows + 1.3), squeeze=False, sharey=True)
    for ax in axes.flat:
        ax.set_visible(False)
    palette = plt().get_cmap("tab10")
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
        ax.legend(fontsize=7, loc="best", framealpha=0.85, title="final probability", title_fontsize=7)
        if r == nrows - 1 or place.get((r + 1, c)) is None:
            ax.set_xlabel("FP iteration k" + (" (log scale)" if logx else ""))
        if c == 0:
            ax.set_ylabel("probability of the action")
    fig.suptitle("FP + MDP: action probabilities of the averaged policy at chosen states (class, t, ω, b)\n"
                 f"actions (d, c) reaching {threshold:g} after the uniform start;\nthe others summed (dashed)",
                 fontsize=10, fontweight="bold")
    fig.tight_layout()
    save(fig, out_dir, "action_probabilities")


def draw_storage_profile(args, out_dir):
    """Per class with a battery or own generation (LEARN/storage_profile.csv), two panels:
    left, a member's expected state of charge at the start of each stage (bold: over the
    renewable levels; thin: given each level) with the expected charge (up) and discharge
    (down) as bars and the expected renewable energy E[e^t] on the right axis; right, the
    expected energy lost per stage (conversion and standing losses), own generation curtailed
    (stacked, grey), what the lost energy would cost to buy at the stage's expected price and the
    storage costs paid, with the totals over the horizon in the title."""
    path = os.path.join(args.learn, "storage_profile.csv")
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
    classes = sorted({int(c) for c in cols["class"]})
    shown = classes[:STORAGE_PROFILE_CLASSES]
    levels = sorted({w for w in cols["omega"]}, reverse=True)
    colours = level_colours(levels)
    fig, axes = plt().subplots(len(shown), 2, figsize=(11, 2.9 * len(shown) + 0.6), squeeze=False,
                               gridspec_kw={"width_ratios": [2.2, 1]})
    for row, c in enumerate(shown):
        idx = [j for j, k in enumerate(cols["class"]) if int(k) == c]
        stages = sorted({int(cols["t"][j]) for j in idx})
        by_t = {t: [j for j in idx if int(cols["t"][j]) == t] for t in stages}

        def expected(name):
            return [sum(cols["probability"][j] * cols[name][j] for j in by_t[t]) for t in stages]

        soc, charge, discharge = expected("soc"), expected("charge"), expected("discharge")
        lost, value, cost = expected("lost"), expected("loss_value"), expected("storage_cost")
        curtailed = expected("curtailed")
        generation, energy = expected("generation"), expected("e")
        bmax, count = int(cols["bmax"][idx[0]]), int(cols["count"][idx[0]])
        ax = axes[row][0]
        ax.bar(stages, charge, width=0.8, color="tab:green", alpha=0.55, label="E[charge]")
        ax.bar(stages, [-x for x in discharge], width=0.8, color="tab:orange", alpha=0.55, label="−E[discharge]")
        for w in levels:
            pts = [(int(cols["t"][j]), cols["soc"][j]) for j in idx
                   if cols["omega"][j] == w and cols["probability"][j] > 0]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=0.8, color=colours[w], alpha=0.8,
                        label=f"E[SoC | {level_label(w)}]")
        ax.plot(stages, soc, lw=2.2, color="black", marker="o", ms=3, label="E[SoC]")
        if any(g > 0 for g in generation):
            ax.plot(stages, generation, lw=1.2, color="gold", ls="-.", label="own generation E[g]")
        ax.axhline(0, color="grey", lw=0.6)
        ax.set_xlim(stages[0] - 0.6, stages[-1] + 0.6)
        ax.set_ylabel("energy units")
        ax.set_title(f"class {c} ({count} member{'s' if count != 1 else ''}, bmax = {bmax}): "
                     "state of charge and flows per stage", fontsize=9)
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        twin.plot(stages, energy, lw=1.0, color="tab:blue", ls="--", alpha=0.7, label="renewables E[e^t] (right)")
        twin.set_ylabel("renewable energy E[e^t]", color="tab:blue", fontsize=8)
        twin.tick_params(axis="y", labelcolor="tab:blue", labelsize=7)
        handles, labels = ax.get_legend_handles_labels()
        h2, l2 = twin.get_legend_handles_labels()
        ax.legend(handles + h2, labels + l2, fontsize=6.5, loc="upper left", ncol=2)
        ax2 = axes[row][1]
        ax2.bar(stages, lost, width=0.8, color="tab:red", alpha=0.6, label="E[energy lost]")
        if any(x > 0 for x in curtailed):
            ax2.bar(stages, curtailed, bottom=lost, width=0.8, color="grey", alpha=0.45,
                    label="E[own generation curtailed]")
        ax2.set_ylabel("energy (units)", fontsize=8)
        value_axis = ax2.twinx()
        value_axis.plot(stages, value, color="black", lw=1.4, marker=".", label="its value at E[P]")
        value_axis.plot(stages, cost, color="tab:purple", lw=1.0, ls=":", label="storage costs paid")
        value_axis.set_ylabel("money per member", fontsize=8)
        value_axis.tick_params(labelsize=7)
        ax2.set_xlim(stages[0] - 0.6, stages[-1] + 0.6)
        ax2.set_title(f"lost {sum(lost):.3g} units, worth {sum(value):.3g}; storage costs {sum(cost):.3g}; "
                      f"curtailed {sum(curtailed):.3g}", fontsize=8)
        h, lab = ax2.get_legend_handles_labels()
        h2, l2 = value_axis.get_legend_handles_labels()
        ax2.legend(h + h2, lab + l2, fontsize=6.5, loc="upper left")
        ax2.grid(True, alpha=0.3)
        if row == len(shown) - 1:
            ax.set_xlabel("stage t")
            ax2.set_xlabel("stage t")
    more = f" (first {len(shown)} of {len(classes)} classes)" if len(shown) < len(classes) else ""
    fig.suptitle("Batteries under the learned policy: expected state of charge, charge/discharge and the cost of "
                 f"losses per member{more}", fontsize=10, fontweight="bold")
    fig.tight_layout()
    save(fig, out_dir, "storage_profile")


DRAW = {"stages": draw_stages, "renewables": draw_renewables, "theta_demand": draw_theta_demand,
        "fip_convergence": draw_fip_convergence, "leader_payoff": draw_leader_payoff, "nashconv": draw_nashconv,
        "action_probabilities": draw_action_probabilities, "storage_profile": draw_storage_profile}


def main(argv):
    parser = argparse.ArgumentParser(prog="smg_plots.py", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="directory for the PNG files (created if needed)")
    parser.add_argument("--solve", help="directory written by smg solve --out (potential maximiser or FIP)")
    parser.add_argument("--fip", help="directory written by smg solve --solver fip --out")
    parser.add_argument("--price", help="directory written by smg price --out")
    parser.add_argument("--learn", help="directory written by smg learn --out (nashconv.csv, action_probabilities.csv)")
    parser.add_argument("--action-states", type=str, help="states of the action-probability figure as "
                        "C:T:LEVEL:B,... (1-based class of identical users, t, level; storage level b), e.g. "
                        "1:1:2:0,1:2:2:1 (default: the first 3 classes × the first 3 stages at the lowest recorded b)")
    parser.add_argument("--figures", help="comma-separated figures to draw: " + ",".join(FIGURES))
    parser.add_argument("--theta-stage", type=str, help="stage game of the θ figure as T,OMEGA, e.g. 1,0 "
                        "(default: stage 1 at the level nearest 0)")
    args = parser.parse_args(argv)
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
    if args.figures:
        wanted = [f.strip() for f in args.figures.split(",") if f.strip()]
        unknown = [f for f in wanted if f not in FIGURES]
        if unknown:
            parser.error(f"--figures: {', '.join(unknown)} unknown; known: {', '.join(FIGURES)}")
        for f in wanted:
            if not getattr(args, SOURCE_OF[f]):
                parser.error(f"figure {f} needs --{SOURCE_OF[f]}")
    else:
        wanted = [f for f in FIGURES if getattr(args, SOURCE_OF[f])
                  and (f != "storage_profile" or os.path.isfile(os.path.join(args.learn, "storage_profile.csv")))]
        if not wanted:
            parser.error("nothing to draw: give --solve, --fip, --price or --learn")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot  # noqa: F401
    except ImportError as e:
        print(f"smg_plots.py: error: matplotlib is not available to {sys.executable} ({e}); install Debian's "
              "python3-matplotlib (scripts/setup.sh) and run this script with /usr/bin/python3", file=sys.stderr)
        return 3
    matplotlib.rcParams.update({"font.size": 9, "axes.titleweight": "bold", "svg.hashsalt": "smg"})

    os.makedirs(args.out, exist_ok=True)
    try:
        for name in wanted:
            DRAW[name](args, args.out)
    except InputError as e:
        print(f"smg_plots.py: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
