"""smg price --out DIR keeps a journal of the storage game's grid search (DIR.smg-journal);
an interrupted run continued with --resume ends with the bytes of a run never stopped
(docs/output-format.md "Journal")."""

import filecmp
import random
import signal
import subprocess
import time
from pathlib import Path

from conftest import ROOT, SMG

SCENARIO = ROOT / "scenarios" / "value_of_storage.toml"
GRID = ["--alpha", "60000,80000,100000", "--beta", "6000,1000,11000", "--iterations", "40"]


def price(out, *extra):
    return [str(SMG), "price", str(SCENARIO), *GRID, "--out", str(out), "--quiet", *extra]


def same_folders(a, b):
    names = sorted(p.name for p in Path(a).iterdir())
    assert names == sorted(p.name for p in Path(b).iterdir())
    for name in names:
        assert filecmp.cmp(Path(a) / name, Path(b) / name, shallow=False), name


def interrupt_after_journal(command, journal, delay):
    """Starts `command`, waits for its journal, then `delay` seconds, then SIGINT. True when the
    signal stopped it (exit 130), False when it had finished first."""
    # A resumed run finds its journal at once: give it the time to start (its signal handlers,
    # the note that names the journal) on a loaded machine, as a new run gets by writing one.
    startup = 0.5 if journal.exists() else 0.1
    run = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not journal.exists() and run.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(startup + delay)  # the journal is in place before the note that names it
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=120)
    if run.returncode == 0:
        return False
    assert run.returncode == 130, err
    assert "run the same command with --resume to continue" in err, err
    return True


def test_an_interrupted_price_resumes_to_the_bytes_of_a_run_never_stopped(tmp_path):
    whole = tmp_path / "whole"
    done = subprocess.run(price(whole), cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "whole.smg-journal").exists()  # a finished run keeps none
    rng = random.Random(24)
    interrupted = 0
    for attempt in range(2):
        out = tmp_path / f"run{attempt}"
        journal = tmp_path / f"run{attempt}.smg-journal"
        # Interrupted at a random moment after its first saved step, resumed and interrupted
        # again, then resumed to the end.
        if interrupt_after_journal(price(out), journal, rng.uniform(0, 2)):
            interrupted += 1
            assert journal.exists() and not out.exists()
            interrupt_after_journal(price(out, "--resume"), journal, rng.uniform(0, 1))
        command = price(out, "--resume") if journal.exists() else price(out)
        finished = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
        assert finished.returncode == 0, finished.stderr
        assert finished.stdout == done.stdout
        same_folders(whole, out)
        assert not journal.exists()
    assert interrupted >= 1


def test_a_journal_is_never_overwritten_or_resumed_by_another_run(tmp_path):
    out, journal = tmp_path / "out", tmp_path / "out.smg-journal"
    assert interrupt_after_journal(price(out), journal, 0)
    kept = journal.read_bytes()
    # A new run in its way is refused, the journal untouched.
    again = subprocess.run(price(out), cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 1 and "add --resume to continue it" in again.stderr, again.stderr
    # Another run's options: refused, saying it belongs to another run.
    other_grid = [str(SMG), "price", str(SCENARIO), *GRID[:-1], "41", "--out", str(out), "--quiet", "--resume"]
    other = subprocess.run(other_grid, cwd=ROOT, capture_output=True, text=True)
    assert other.returncode == 1 and "belongs to another run" in other.stderr, other.stderr
    assert journal.read_bytes() == kept
    # A file that is not a journal.
    strange = tmp_path / "strange.smg-journal"
    strange.write_text("my notes\n")
    bad = subprocess.run(price(tmp_path / "strange", "--resume"), cwd=ROOT, capture_output=True, text=True)
    assert bad.returncode == 1 and "is not a journal of smg price" in bad.stderr, bad.stderr
    assert strange.read_text() == "my notes\n"
    # --resume without --out, or on a run that keeps no journal (the demand game G2): usage errors.
    no_out = subprocess.run([str(SMG), "price", str(SCENARIO), "--resume"], cwd=ROOT, capture_output=True, text=True)
    assert no_out.returncode == 2 and "--resume: needs --out DIR" in no_out.stderr, no_out.stderr
    g2 = subprocess.run([str(SMG), "price", str(ROOT / "scenarios" / "example2_50_users.toml"), "--out",
                         str(tmp_path / "g2"), "--resume"], cwd=ROOT, capture_output=True, text=True)
    assert g2.returncode == 2 and "keeps no journal" in g2.stderr, g2.stderr
    # Nothing to resume.
    missing = subprocess.run(price(tmp_path / "none", "--resume"), cwd=ROOT, capture_output=True, text=True)
    assert missing.returncode == 1 and "there is no journal to resume" in missing.stderr, missing.stderr
