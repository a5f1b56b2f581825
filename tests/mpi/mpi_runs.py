#!/usr/bin/env python3
"""smg under mpirun (docs/parallel.md): the same bytes for 1, 2 and 3 processes as the run
without MPI, and faults that end every process with one message.

Usage: mpi_runs.py SMG MPIEXEC SOURCE_DIR CASE
Cases:
  learn       smg learn on the bundled storage scenarios (FP expected and sampled, OMD, CCE)
  classes     smg learn on 10^4 classes (storage_1m_users_100_classes.toml with classes = 10000)
  shards      smg learn on 300 classes whose processes each hold only their classes (FP sampled and
              expected, OMD; --nashconv markov and none): the folders, policy files included
  price       smg price: G1 grids, warm and cold (rows dealt to the processes); G2 grids (points dealt)
  evaluate    smg evaluate of a learned policy
  evaluate-shards  smg evaluate of a policy of 300 classes whose processes each read only their
              classes' rows (json and table)
  bound-shards  smg learn and smg evaluate with --bound information-relaxation, each process
              bounding only its classes: sampled paths (300 classes) and every path enumerated
              (a small game made to shard by --node-limit 1, one process without a class)
  solve       smg solve (G2, the potential maximiser, users shared out) on the bundled G2
              scenarios and on a generated one of 2·10^6 users of distinct θ, wide ranges D_i
              and a large group of one θ (tied units split across processes); FIP and a
              population with storage (solved whole on every process)
  bad-shard   one process refused memory (SMG_MEMORY_LIMIT_MB for it alone): every process
              ends, exit 1, one message naming the process, nothing written
  sigterm     SIGTERM to mpirun during a learn: every process ends, no output left
  killed      one process killed (SIGKILL) during a learn: the others end, not hang
  resume      --resume of a journal under mpirun -np 2 (learn and price): refused with one
              message, the journal kept as it was, nothing written
Each compares whole output folders byte for byte against the run without mpirun (one
process, no MPI), which is the reference: no expected value comes from a run under MPI.
"""
import filecmp
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SMG, MPIEXEC, SOURCE = sys.argv[1], sys.argv[2], Path(sys.argv[3])
CASE = sys.argv[4]
# CI runs as root on 2 cores: tests only (docs/parallel.md says what to use on a cluster).
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1",
           OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_rmaps_base_oversubscribe="1")
MPIRUN = [MPIEXEC, "--oversubscribe", "--bind-to", "none"]


def fail(message):
    print(f"mpi_runs {CASE}: FAIL: {message}")
    sys.exit(1)


def run(command, **kwargs):
    return subprocess.run(command, env=ENV, capture_output=True, text=True, timeout=300, **kwargs)


def same_folders(a, b):
    """The names and bytes of every file of two folders (the .smg-output manifest included)."""
    left, right = sorted(p.name for p in Path(a).iterdir()), sorted(p.name for p in Path(b).iterdir())
    if left != right:
        fail(f"{a} has {left}, {b} has {right}")
    for name in left:
        if not filecmp.cmp(Path(a) / name, Path(b) / name, shallow=False):
            fail(f"{name} differs between {a} and {b}")


def compare(args, work, ranks=(1, 2, 3), name="run", folders=True):
    """smg ARGS [--out DIR] alone and under mpirun -np R: the same folders and stdout."""
    reference = work / f"{name}-serial"
    out_args = lambda folder: ["--out", str(folder)] if folders else []
    alone = run([SMG, *args, *out_args(reference), "--quiet"])
    if alone.returncode != 0:
        fail(f"smg {' '.join(args)}: exit {alone.returncode}: {alone.stderr}")
    for r in ranks:
        out = work / f"{name}-np{r}"
        p = run([*MPIRUN, "-np", str(r), SMG, *args, *out_args(out), "--quiet"])
        if p.returncode != 0:
            fail(f"mpirun -np {r} smg {' '.join(args)}: exit {p.returncode}: {p.stderr}")
        if folders:
            same_folders(reference, out)
        if p.stdout != alone.stdout:
            fail(f"mpirun -np {r}: stdout differs from the run alone ({len(p.stdout)} against {len(alone.stdout)} characters)")
        if p.stderr.strip():
            fail(f"mpirun -np {r} --quiet wrote to stderr: {p.stderr[:500]}")
    print(f"mpi_runs {CASE}: smg {' '.join(args)}: the same bytes for {', '.join(map(str, ranks))} processes")


def scenario_with_classes(work, classes):
    text = (SOURCE / "scenarios/storage_1m_users_100_classes.toml").read_text()
    text, n = re.subn(r"classes = 100\b", f"classes = {classes}", text)
    if n != 1:
        fail("storage_1m_users_100_classes.toml no longer has 'classes = 100'")
    path = work / f"classes_{classes}.toml"
    path.write_text(text)
    return path


def learn_case(work):
    example5 = str(SOURCE / "scenarios/example5_2_users.toml")
    storage = str(SOURCE / "scenarios/storage_1m_users_100_classes.toml")
    compare(["learn", example5, "--iterations", "300"], work, name="example5")
    compare(["learn", example5, "--iterations", "200", "--algorithm", "cce"], work, ranks=(2,), name="cce")
    compare(["learn", storage, "--iterations", "40", "--variant", "expected", "--samples", "64"], work, name="expected")
    compare(["learn", storage, "--iterations", "40", "--seed", "7", "--samples", "64"], work, name="sampled")
    compare(["learn", storage, "--iterations", "30", "--algorithm", "omd", "--samples", "64"], work, name="omd")
    compare(["learn", str(SOURCE / "scenarios/value_of_storage.toml"), "--iterations", "30", "--nashconv", "markov",
             "--averaging", "reach-weighted"], work, name="value_of_storage")


def classes_case(work):
    scenario = str(scenario_with_classes(work, 10_000))
    # Its policy files would be 9 GB: the JSON on stdout (the evaluation, NashConv, traces) is compared.
    compare(["learn", scenario, "--iterations", "3", "--nashconv", "markov", "--checkpoint-every", "3", "--samples",
             "8", "--format", "json"], work, ranks=(2, 3), name="classes", folders=False)


def shards_case(work):
    # Each process holds only its classes (docs/parallel.md, "What each process holds"); rank 0
    # writes the policy files as the others send their classes block by block: every file is
    # compared, policy.json and policy.csv too.
    scenario = str(scenario_with_classes(work, 300))
    compare(["learn", scenario, "--iterations", "12", "--nashconv", "markov", "--samples", "64"], work,
            name="sampled")
    compare(["learn", scenario, "--iterations", "12", "--variant", "expected", "--nashconv", "none", "--samples",
             "64"], work, name="expected")
    compare(["learn", scenario, "--iterations", "8", "--algorithm", "omd", "--nashconv", "markov", "--samples",
             "64"], work, name="omd")


def price_case(work):
    compare(["price", str(SOURCE / "scenarios/storage_1m_users_100_classes.toml"), "--alpha", "400000,600000",
             "--beta", "500000,700000", "--iterations", "20", "--nashconv-tolerance", "1e-1", "--samples", "16"], work,
            ranks=(3,), name="price")
    # The rows after column 0 are dealt to the processes (docs/parallel.md): 3 rows over 2
    # and 3 processes, warm and cold, and a best point off column 0 (β = 1000 is the second
    # column), which its one process hands the others.
    grid = ["price", str(SOURCE / "scenarios/value_of_storage.toml"), "--alpha", "60000,80000,100000", "--beta",
            "6000,1000", "--iterations", "25"]
    compare(grid, work, ranks=(2, 3), name="rows")
    best = json.loads((work / "rows-serial" / "price.json").read_text())["best"]
    if best["beta"] != 1000:
        fail(f"the rows' grid should have its best point in column 1 (β = 1000), has β = {best['beta']}")
    compare([*grid, "--warm-start", "false"], work, ranks=(2, 3), name="rows-cold")
    # The leader against the learned CCE: its rows dealt out as fp's, the points' CCE gaps exchanged.
    compare([*grid, "--algorithm", "cce"], work, ranks=(2, 3), name="rows-cce")
    # With a constraint that excludes the best of all points: every point's checks travel with it.
    compare([*grid, "--revenue-max", "2600000"], work, ranks=(2,), name="rows-constrained")
    if json.loads((work / "rows-constrained-serial" / "price.json").read_text())["constraints"]["binding"] != ["revenue_max"]:
        fail("the constrained rows' grid should name revenue_max as binding")
    # The demand game G2's grid: its points dealt round by round (12 × 11 = 132 points: over 2
    # processes in runs of 2 points, over 3 in runs of 1 with a short last round), and with
    # constraints that exclude the best of all points (its binding constraints and the feasible
    # column come from every process).
    example2 = str(SOURCE / "scenarios/example2_50_users.toml")
    compare(["price", example2, "--alpha", "15:25:12", "--beta", "15:25:11"], work, ranks=(1, 2, 3), name="g2")
    compare(["price", example2, "--alpha", "15:25:11", "--beta", "15:25:11", "--revenue-max", "950"], work,
            ranks=(2, 3), name="g2-constrained")
    constrained = json.loads((work / "g2-constrained-serial" / "price.json").read_text())
    if not constrained.get("constraints", {}).get("binding"):
        fail(f"the constrained G2 grid should name a binding constraint: {constrained.get('constraints')}")


def evaluate_case(work):
    storage = str(SOURCE / "scenarios/storage_1m_users_100_classes.toml")
    learned = work / "learned"
    p = run([SMG, "learn", storage, "--iterations", "20", "--out", str(learned), "--quiet"])
    if p.returncode != 0:
        fail(p.stderr)
    for method in ("montecarlo",):
        compare(["evaluate", storage, "--policy", str(learned / "policy.json"), "--method", method, "--nashconv",
                 "markov", "--samples", "300", "--format", "json"], work, ranks=(2, 3), name=f"evaluate-{method}",
                folders=False)


def evaluate_shards_case(work):
    # Each process reads and evaluates only its classes' rows of the policy (Monte Carlo or the
    # lattice, NashConv by the Markov MDP or none: docs/parallel.md; with a bound: bound-shards).
    scenario = str(scenario_with_classes(work, 300))
    learned = work / "learned"
    p = run([SMG, "learn", scenario, "--iterations", "12", "--nashconv", "none", "--samples", "64", "--out",
             str(learned), "--quiet"])
    if p.returncode != 0:
        fail(p.stderr)
    policy = str(learned / "policy.json")
    compare(["evaluate", scenario, "--policy", policy, "--samples", "128", "--format", "json"], work,
            name="evaluate-auto", folders=False)
    compare(["evaluate", scenario, "--policy", policy, "--method", "montecarlo", "--nashconv", "none", "--samples",
             "128"], work, name="evaluate-table", folders=False)


def bound_shards_case(work):
    # The information-relaxation bound on each process's classes (docs/parallel.md, "What each
    # process holds"): the same paths on every process, the sums over classes in class order.
    scenario = str(scenario_with_classes(work, 300))
    compare(["learn", scenario, "--iterations", "4", "--nashconv", "markov", "--samples", "64", "--bound",
             "information-relaxation", "--bound-samples", "16"], work, name="learn-bound")
    policy = str(work / "learn-bound-serial" / "policy.json")
    compare(["evaluate", scenario, "--policy", policy, "--samples", "64", "--nashconv", "markov", "--bound",
             "information-relaxation", "--bound-samples", "16", "--format", "json"], work, name="evaluate-bound",
            folders=False)
    compare(["evaluate", scenario, "--policy", policy, "--method", "montecarlo", "--nashconv", "none", "--samples",
             "64", "--bound", "information-relaxation", "--bound-samples", "24", "--bound-penalty", "none"], work,
            name="evaluate-bound-table", folders=False)
    # Every path enumerated: example 5's 2 classes, sharded below the path tree's size by
    # --node-limit 1 (over 3 processes one holds no class).
    example5 = str(SOURCE / "scenarios/example5_2_users.toml")
    compare(["learn", example5, "--iterations", "10", "--node-limit", "1", "--bound", "information-relaxation"], work,
            name="learn-bound-enumerated")
    learned = json.loads((work / "learn-bound-enumerated-serial" / "learn.json").read_text())
    if learned.get("nashconv_bound", {}).get("exact") is not True:
        fail(f"example 5's bound should enumerate every path: {learned.get('nashconv_bound')}")


def generated_g2(work, users):
    """A G2 scenario of `users` users: distinct θ (uniform draws), a group with wide ranges D_i
    (the search on m) and a quarter of the users at one θ (ties at τ split across processes)."""
    quarter = users // 4
    path = work / f"g2_{users}.toml"
    path.write_text(f"""name = "generated G2"
[renewables]
forecast = [{users}, {3 * users}, {2 * users}]
levels = [{users // 5}, 0, -{users // 5}]
transition = [[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.3, 0.6]]
[pricing]
alpha = {2 * users}
beta = {users}
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 1
penalty = 1e-6
target = 0
[[users]]
count = {users - 2 * quarter}
dmax = 4
theta = {{ distribution = "uniform", low = 0.5, high = 1.5, seed = 11 }}
[[users]]
count = {quarter}
dmin = 1
dmax = 40
theta = {{ distribution = "normal", mean = 1.0, sd = 0.3, seed = 12 }}
[[users]]
count = {quarter}
dmax = 3
theta = 1.05
""")
    return path


def solve_case(work):
    compare(["solve", str(SOURCE / "scenarios/example2_50_users.toml")], work, name="example2")
    compare(["solve", str(SOURCE / "scenarios/example2_50_users.toml"), "--format", "json"], work, ranks=(2, 3),
            name="example2-json", folders=False)
    # Solved whole on every process: FIP, and storage (the lift reads the whole profile).
    compare(["solve", str(SOURCE / "scenarios/example2_50_users.toml"), "--solver", "fip"], work, ranks=(2, 3),
            name="example2-fip")
    compare(["solve", str(SOURCE / "scenarios/example3_3_users.toml")], work, ranks=(3,), name="example3-storage")
    compare(["solve", str(SOURCE / "scenarios/synthetic_1m.toml")], work, name="synthetic_1m")
    compare(["solve", str(generated_g2(work, 2_000_000))], work, name="generated")


def bad_shard_case(work):
    """Process 1 alone has too little memory (MPMD: its own environment): FP refuses it there."""
    scenario = str(scenario_with_classes(work, 2_000))
    out = work / "bad"
    args = ["learn", scenario, "--iterations", "20", "--out", str(out), "--quiet"]
    p = run([*MPIRUN, "-np", "1", SMG, *args, ":", "-np", "1", "-x", "SMG_MEMORY_LIMIT_MB=1", SMG, *args])
    if p.returncode != 1:
        fail(f"exit {p.returncode}, expected 1 (bad input): {p.stderr}")
    said = [line for line in p.stderr.splitlines() if line.startswith("smg: error:")]
    if len(said) != 1 or "process 1 of 2" not in said[0] or "SMG_MEMORY_LIMIT_MB" not in said[0]:
        fail(f"expected one message from process 1 naming the limit, got: {p.stderr}")
    if out.exists():
        fail(f"{out} was written")
    # An error every process meets (a bad flag value) is said once.
    p = run([*MPIRUN, "-np", "3", SMG, "learn", scenario, "--iterations", "0", "--out", str(out)])
    said = [line for line in p.stderr.splitlines() if line.startswith("smg: error:")]
    if p.returncode != 2 or len(said) != 1 or "process" in said[0]:
        fail(f"a bad flag under mpirun: exit {p.returncode}, expected 2 and one message: {p.stderr}")
    # The others, ended by rank 0's MPI_Abort while they wait to speak, say nothing of a signal.
    if "interrupted" in p.stderr:
        fail(f"a bad flag under mpirun: a process reported an interrupt besides the one message: {p.stderr}")
    print(f"mpi_runs {CASE}: one process's refusal ends both with exit 1 and one message; a shared error is said once")


def long_learn(work, out):
    scenario = str(scenario_with_classes(work, 2_000))
    return subprocess.Popen([*MPIRUN, "-np", "2", SMG, "learn", scenario, "--iterations", "100000", "--nashconv",
                             "none", "--out", str(out), "--quiet"], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def ranks_of(launcher):
    """The smg processes started by mpirun (its children, or their children through orted)."""
    found = subprocess.run(["pgrep", "-f", "-s", str(launcher.pid), f"^{re.escape(SMG)} learn"],  # its session
                           capture_output=True, text=True).stdout.split()
    return [int(pid) for pid in found]


def wait_for_ranks(launcher, count):
    for _ in range(200):
        pids = ranks_of(launcher)
        if len(pids) >= count:
            time.sleep(1.5)  # inside the learning loop
            return pids
        time.sleep(0.1)
    launcher.kill()
    fail(f"mpirun did not start {count} smg processes")


def ended(launcher, seconds):
    try:
        launcher.communicate(timeout=seconds)
        return True
    except subprocess.TimeoutExpired:
        os.killpg(launcher.pid, signal.SIGKILL)
        launcher.communicate()
        return False


def sigterm_case(work):
    out = work / "interrupted"
    launcher = long_learn(work, out)
    wait_for_ranks(launcher, 2)
    launcher.send_signal(signal.SIGTERM)
    if not ended(launcher, 30):
        fail("mpirun and its processes did not end within 30 s of SIGTERM")
    if launcher.returncode == 0:
        fail("an interrupted run exited 0")
    left = [p.name for p in work.iterdir() if "interrupted" in p.name]  # also .interrupted.PID.N.tmp
    if left:
        fail(f"partial output left: {left}")
    if ranks_of(launcher):
        fail("smg processes outlived mpirun")
    print(f"mpi_runs {CASE}: SIGTERM ends every process (exit {launcher.returncode}), nothing written")


def killed_case(work):
    out = work / "killed"
    launcher = long_learn(work, out)
    pids = wait_for_ranks(launcher, 2)
    os.kill(max(pids), signal.SIGKILL)
    if not ended(launcher, 60):
        fail("the other process hung after one was killed (60 s)")
    if launcher.returncode == 0:
        fail("a run with a killed process exited 0")
    if out.exists():
        fail(f"{out} was written")
    print(f"mpi_runs {CASE}: a killed process ends the run (exit {launcher.returncode}), no hang")


def interrupted_with_journal(args, out):
    """smg ARGS --out OUT alone, interrupted (SIGINT) once its journal OUT.smg-journal is written."""
    journal = Path(f"{out}.smg-journal")
    p = subprocess.Popen([SMG, *args, "--out", str(out), "--quiet"], env=ENV, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    for _ in range(1200):
        if journal.exists() or p.poll() is not None:
            break
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    if not journal.exists() or "--resume" not in err:
        fail(f"smg {' '.join(args)} left no journal to resume (exit {p.returncode}): {err}")
    return journal


def resume_case(work):
    """A journal holds one process's whole state; several processes each hold a part, so
    --resume under mpirun is refused (exit 1, one message), and the journal is left as it was."""
    scenario = str(scenario_with_classes(work, 2_000))
    for name, args in [("learn", ["learn", scenario, "--iterations", "100000", "--nashconv", "none"]),
                       ("price", ["price", str(SOURCE / "scenarios/value_of_storage.toml"), "--alpha", "70000:90000:3",
                                  "--beta", "1000:2000:3"])]:
        out = work / f"resumed-{name}"
        journal = interrupted_with_journal(args, out)
        kept = journal.read_bytes()
        p = run([*MPIRUN, "-np", "2", SMG, *args, "--out", str(out), "--resume", "--quiet"])
        said = [line for line in p.stderr.splitlines() if line.startswith("smg: error:")]
        if p.returncode != 1 or len(said) != 1 or "a run of 2 processes cannot resume a journal" not in said[0]:
            fail(f"mpirun -np 2 smg {name} --resume: exit {p.returncode}, expected 1 and one refusal: {p.stderr}")
        if journal.read_bytes() != kept or out.exists():
            fail(f"mpirun -np 2 smg {name} --resume changed the journal or wrote {out}")
    print(f"mpi_runs {CASE}: --resume under mpirun is refused with one message, the journal kept (learn, price)")


CASES = {"solve": solve_case, "learn": learn_case, "classes": classes_case, "shards": shards_case,
         "price": price_case, "evaluate": evaluate_case, "evaluate-shards": evaluate_shards_case,
         "bound-shards": bound_shards_case, "bad-shard": bad_shard_case, "sigterm": sigterm_case,
         "killed": killed_case, "resume": resume_case}

if __name__ == "__main__":
    with tempfile.TemporaryDirectory(prefix="smg-mpi-") as folder:
        CASES[CASE](Path(folder))
