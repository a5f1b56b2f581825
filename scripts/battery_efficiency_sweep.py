#!/usr/bin/python3
"""How the learned storage behaviour and the users' values change with the batteries'
round-trip efficiency (issue 10; docs/storage-game.md, "Round-trip efficiency").

For each round-trip efficiency r, the household scenario is copied with η_c = η_d = √r for
every battery (all other keys unchanged), learned with `smg learn` (same iterations and
seed), and the table row is read from the files it writes: per battery class the energy
charged and delivered per day, the losses and their value, the evening discharge, and
every class's value V (learn.json) and the leader's payoff. Nothing is recomputed but sums
over the renewable levels weighted by their probabilities.

    /usr/bin/python3 scripts/battery_efficiency_sweep.py [--smg build/smg]
        [--scenario scenarios/pvdaq_hourly_households.toml] [--iterations 1000]
"""

import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--smg", default="build/smg")
    parser.add_argument("--scenario", default="scenarios/pvdaq_hourly_households.toml")
    parser.add_argument("--iterations", type=int, default=1000)
    parser.add_argument("--efficiencies", default="1,0.95,0.9,0.85,0.8,0.75,0.7")
    args = parser.parse_args(argv)
    text = open(args.scenario, encoding="utf-8").read()
    if not re.search(r"^(charge|discharge)_efficiency = ", text, re.M):
        sys.exit(f"{args.scenario}: no charge_efficiency / discharge_efficiency keys to vary")
    rows = []
    with tempfile.TemporaryDirectory(prefix="smg-sweep-") as tmp:
        for r in [float(x) for x in args.efficiencies.split(",")]:
            eta = math.sqrt(r)
            varied = re.sub(r"^(charge|discharge)_efficiency = .*$", lambda m: f"{m.group(1)}_efficiency = {eta!r}",
                            text, flags=re.M)
            scenario = os.path.join(tmp, f"r{r}.toml")
            out = os.path.join(tmp, f"r{r}")
            with open(scenario, "w", encoding="utf-8") as f:
                f.write(varied)
            subprocess.run([args.smg, "learn", scenario, "--iterations", str(args.iterations), "--checkpoint-every",
                            str(args.iterations), "--quiet", "--out", out], check=True, stdout=subprocess.DEVNULL)
            learned = json.load(open(os.path.join(out, "learn.json"), encoding="utf-8"))
            with open(os.path.join(out, "storage_profile.csv"), encoding="utf-8") as f:
                profile = list(csv.DictReader(f))
            battery = {}
            for p in profile:
                if int(p["bmax"]) == 0:
                    continue
                c = int(p["class"])
                s = battery.setdefault(c, {"charge": 0.0, "discharge": 0.0, "lost": 0.0, "loss_value": 0.0,
                                           "evening": 0.0, "peak_soc": {}})
                w = float(p["probability"])
                for k in ("charge", "discharge", "lost", "loss_value"):
                    s[k] += w * float(p[k])
                if int(p["t"]) >= 18:
                    s["evening"] += w * float(p["discharge"])
                s["peak_soc"][int(p["t"])] = s["peak_soc"].get(int(p["t"]), 0.0) + w * float(p["soc"])
            nashconv = learned["nashconv"][-1]
            rows.append((r, battery, learned["values"], learned["evaluation"].get("leader_payoff"),
                         nashconv["mean_per_user"], nashconv["method"]))
    classes = sorted(rows[0][1])
    head = ["round trip"]
    for c in classes:
        head += [f"class {c}: charged / delivered per day", f"class {c}: lost (value)", f"class {c}: peak E[SoC]"]
    head += [f"V class {k + 1}" for k in range(len(rows[0][2]))] + ["leader U", "NashConv per user"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r, battery, values, leader, nc, method in rows:
        cells = [f"{100 * r:.0f} %"]
        for c in classes:
            s = battery[c]
            cells += [f"{s['charge']:.2f} / {s['discharge']:.2f}", f"{s['lost']:.2f} ({s['loss_value']:.3f})",
                      f"{max(s['peak_soc'].values()):.2f}"]
        cells += [f"{v:.4f}" for v in values] + [f"{leader:.1f}" if leader is not None else "–", f"{nc:.2g}"]
        print("| " + " | ".join(cells) + " |")
    print(f"\n(energy in scenario units, per member and day; NashConv: {rows[-1][5]})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
