#!/usr/bin/env python3
"""Writes the value-of-storage scenarios (docs/value-of-storage.md): the study's Example 5
continued at the scale of a city district, on the hourly PVDAQ chain.

    scripts/value_of_storage_scenarios.py --smg build/smg [--households 100000] [--classes 20]

writes scenarios/value_of_storage.toml (half of the classes with a battery) and
scenarios/value_of_storage_no_batteries.toml (the same households without batteries). The
renewable chain is `smg chain estimate` on data/pvdaq (as scenarios/pvdaq_hourly_1m_users.toml)
with the energy scaled to one PV array per household; prices and leader costs are Example 2
+ 4's rescaled from 50 users to n as in that scenario.
"""

import argparse
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Diminishing returns: the j-th unit consumed in an hour is worth θ·w_j (docs/model.md 5.4).
UNIT_WEIGHTS = [1.0, 0.85, 0.7, 0.55, 0.4, 0.3, 0.2, 0.1]
DMAX, BMAX = 4, 4  # buy up to 4 units an hour; a battery holds 4 units
CMAX = DMAX + BMAX  # consume what is bought plus a full battery (docs/model.md 3.5 needs cmax ≥ dmax + bmax)


def chain_table(smg: str, scale: float) -> str:
    command = [
        smg, "chain", "estimate", "--csv", str(ROOT / "data/pvdaq/pvdaq_system50_ac_power.csv"),
        "--time-column", "measured_on", "--value-column", "ac_power_2", "--layout", "day-hours",
        "--from", "2012-01-01", "--to", "2012-06-30", "--days", "7", "--per-stage", "--initial", "empirical",
        "--empty-rows", "stay", "--nonnegative", "--scale", f"{scale:g}",
        "--round-levels", f"{max(1.0, scale / 100):g}", "--format", "toml",
    ]
    text = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return text.replace(str(ROOT) + "/", "")


def utility(theta: float) -> str:
    values, total = [0.0], 0.0
    for w in UNIT_WEIGHTS[:CMAX]:
        total += theta * w
        values.append(round(total, 6))
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def scenario(smg: str, households: int, classes: int, batteries: bool) -> str:
    n = households
    per_user = n / 50  # Example 2 + 4 are for 50 users
    gamma2 = 0.3 * n  # as if 0.3 units of other supply per household were always there
    half = classes // 2
    thetas = [0.8 + 0.8 * k / max(1, half - 1) for k in range(half)]  # 0.8 .. 1.6 in each half
    counts = [n // classes + (1 if k < n % classes else 0) for k in range(classes)]
    name = (f"Value of storage: {n:,} households in {classes} classes, "
            + ("half with a battery" if batteries else "no batteries") + ", hourly PVDAQ chain")
    out = [
        "# The value of storage for the aggregator (docs/value-of-storage.md), written by",
        f"#   scripts/value_of_storage_scenarios.py --households {n} --classes {classes}",
        "# The hourly PVDAQ chain (one PV array per household), a concave utility table per class",
        f"# (unit values theta * {UNIT_WEIGHTS}), D = 0..{DMAX}, C = 0..{CMAX}; "
        + (f"classes {half + 1}..{classes} have a battery of {BMAX} units, classes 1..{half} none."
           if batteries else f"no battery anywhere: the same classes as value_of_storage.toml with bmax = 0."),
        "# Prices: Example 2's rescaled from 50 users to n (alpha, beta x n/50), gamma2 = 0.3 n and gamma1 =",
        "# n gamma2 (see pvdaq_hourly_1m_users.toml); leader: Example 4's unit cost and penalty (x 50/n), the",
        "# target r0 = 0.6 n (an hour's mean controllable generation is about 0.8 units per household).",
        f'name = "{name}"',
        "",
        chain_table(smg, n).rstrip(),
        "",
        "[pricing]",
        f"alpha = {19 * per_user:g}",
        f"beta = {20 * per_user:g}",
        f"gamma1 = {n * gamma2:g}",
        f"gamma2 = {gamma2:g}",
        "",
        "[pricing.grid]   # 11 x 11 around the leader's best prices (docs/value-of-storage.md)",
        f"alpha = {{ from = {0.6 * n:g}, to = {1.0 * n:g}, count = 11 }}",
        f"beta = {{ from = {0.01 * n:g}, to = {0.21 * n:g}, count = 11 }}",
        "",
        "[leader]",
        "unit_cost = 1",
        f"penalty = {0.1 / per_user:g}",
        f"target = {0.6 * n:g}   # 0.6 units of controllable generation per household and hour",
        "",
        "[units]          # the chain is kWh of PV (one array per household); money is not named",
        'energy = "kWh"',
        'stage_length = "1 h"',
    ]
    for k in range(classes):
        battery = batteries and k >= half
        theta = thetas[k % half]
        out += [
            "",
            "[[users]]" + f"   # class {k + 1}: theta = {theta:g}" + (", battery" if battery else ""),
            f"count = {counts[k]}",
            f"utility = {utility(theta)}",
            "dmin = 0",
            f"dmax = {DMAX}",
            f"bmax = {BMAX if battery else 0}",
            f"cmax = {CMAX}",
        ]
    return "\n".join(out) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smg", default=str(ROOT / "build/smg"), help="the smg binary (for smg chain estimate)")
    parser.add_argument("--households", type=int, default=100_000)
    parser.add_argument("--classes", type=int, default=20, help="an even number: half of them get a battery")
    parser.add_argument("--out", default=str(ROOT / "scenarios"), help="directory of the two scenario files")
    args = parser.parse_args()
    if args.classes < 2 or args.classes % 2:
        parser.error("--classes must be an even number >= 2")
    out = pathlib.Path(args.out)
    for batteries, file in ((True, "value_of_storage.toml"), (False, "value_of_storage_no_batteries.toml")):
        (out / file).write_text(scenario(args.smg, args.households, args.classes, batteries))
        print(out / file)


if __name__ == "__main__":
    main()
