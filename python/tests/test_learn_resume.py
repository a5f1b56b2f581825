"""smg learn --out DIR keeps a journal of its checkpoints (DIR.smg-journal); an interrupted run
continued with --resume ends with the bytes of a run never stopped, for fp (sampled, expected),
omd and cce (docs/output-format.md "Journal")."""

import random
import subprocess

import pytest

from conftest import ROOT, SMG
from test_resume import interrupt_after_journal, same_folders

SCENARIO = ROOT / "scenarios" / "value_of_storage.toml"
# Runs of 2-3 s (NashConv of the Markov MDP every 50 iterations), so that an interrupt lands.
SOLVERS = {
    "fp-sampled": ["--algorithm", "fp", "--variant", "sampled", "--iterations", "10000"],
    "fp-expected": ["--algorithm", "fp", "--variant", "expected", "--iterations", "10000"],
    "omd": ["--algorithm", "omd", "--iterations", "2000"],
    "cce": ["--algorithm", "cce", "--iterations", "4000"],
}


def learn(out, solver, *extra):
    return [str(SMG), "learn", str(SCENARIO), *SOLVERS[solver], "--checkpoint-every", "50", "--nashconv", "markov",
            "--out", str(out), "--quiet", *extra]


@pytest.mark.parametrize("solver", sorted(SOLVERS))
def test_an_interrupted_learn_resumes_to_the_bytes_of_a_run_never_stopped(tmp_path, solver):
    whole = tmp_path / "whole"
    done = subprocess.run(learn(whole, solver), cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "whole.smg-journal").exists()  # a finished run keeps none
    rng = random.Random(f"learn-{solver}")
    interrupted = 0
    for attempt in range(2):
        out = tmp_path / f"run{attempt}"
        journal = tmp_path / f"run{attempt}.smg-journal"
        # Interrupted at a random moment after its first saved checkpoint, resumed and
        # interrupted again, then resumed to the end.
        if interrupt_after_journal(learn(out, solver), journal, rng.uniform(0, 1.5)):
            interrupted += 1
            assert journal.exists() and not out.exists()
            interrupt_after_journal(learn(out, solver, "--resume"), journal, rng.uniform(0, 1))
        command = learn(out, solver, "--resume") if journal.exists() else learn(out, solver)
        finished = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
        assert finished.returncode == 0, finished.stderr
        assert finished.stdout == done.stdout
        same_folders(whole, out)
        assert not journal.exists()
    assert interrupted >= 1


def test_a_learn_journal_is_never_overwritten_or_resumed_by_another_run(tmp_path):
    out, journal = tmp_path / "out", tmp_path / "out.smg-journal"
    assert interrupt_after_journal(learn(out, "fp-sampled"), journal, 0)
    kept = journal.read_bytes()
    assert kept.startswith(b"smg learn journal 1\n")
    # A new run in its way is refused, the journal untouched.
    again = subprocess.run(learn(out, "fp-sampled"), cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 1 and "add --resume to continue it" in again.stderr, again.stderr
    # Another run's options: refused, saying which option differs.
    other = subprocess.run(learn(out, "fp-sampled", "--resume", "--seed", "5"), cwd=ROOT, capture_output=True,
                           text=True)
    assert other.returncode == 1 and "belongs to another run (seed" in other.stderr, other.stderr
    omd = [*learn(out, "omd", "--resume")]
    omd[omd.index("2000")] = "10000"  # only the algorithm differs
    other = subprocess.run(omd, cwd=ROOT, capture_output=True, text=True)
    assert other.returncode == 1 and 'belongs to another run (algorithm "fp" (this run: "omd"))' in other.stderr, \
        other.stderr
    assert journal.read_bytes() == kept
    # A journal of smg price is not one of smg learn.
    price = tmp_path / "price.smg-journal"
    price.write_bytes(b"smg price journal 1\n{}\n")
    bad = subprocess.run(learn(tmp_path / "price", "fp-sampled", "--resume"), cwd=ROOT, capture_output=True,
                         text=True)
    assert bad.returncode == 1 and "is not a journal of smg learn" in bad.stderr, bad.stderr
    # --resume without --out: a usage error.
    no_out = subprocess.run([str(SMG), "learn", str(SCENARIO), "--resume"], cwd=ROOT, capture_output=True, text=True)
    assert no_out.returncode == 2 and "--resume: needs --out DIR" in no_out.stderr, no_out.stderr
    # Nothing to resume.
    missing = subprocess.run(learn(tmp_path / "none", "fp-sampled", "--resume"), cwd=ROOT, capture_output=True,
                             text=True)
    assert missing.returncode == 1 and "there is no journal to resume" in missing.stderr, missing.stderr
    # The interrupted run resumes to its end.
    finished = subprocess.run(learn(out, "fp-sampled", "--resume"), cwd=ROOT, capture_output=True, text=True)
    assert finished.returncode == 0, finished.stderr
    assert not journal.exists()
