"""The job results pickle (multiprocessing, concurrent.futures): smg.PriceResult (both games,
with a refinement and with the exact search), smg.LearnResult and smg.Evaluation come back equal
in every public attribute, the results inside them too (the equilibrium's Solution, Policy and
Evaluation), with the same frames, indicators and saved files; and a pickle loaded by a fresh
interpreter is the same result."""

import math
import pickle
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from conftest import BUILD, ROOT

import smg

EXAMPLE2 = ROOT / "scenarios" / "example2_50_users.toml"
EXAMPLE3 = ROOT / "scenarios" / "example3_3_users.toml"
LEADER = ("\n[pricing.grid]\nalpha = { from = 0.5, to = 1.5, count = 2 }\nbeta = { from = 1, to = 2, count = 2 }\n"
          "[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 1\n")
# Methods without arguments whose answers are part of a result, beside its properties.
CALLS = ("to_frame", "stages_frame", "nashconv_frame", "indicators", "brief_report", "__repr__")


def public(obj):
    """(name, value) of every public property of `obj` and the answers of its CALLS."""
    for name in sorted(dir(type(obj))):
        if not name.startswith("_") and isinstance(getattr(type(obj), name), property):
            yield name, getattr(obj, name)
    for name in CALLS:
        if callable(getattr(obj, name, None)) and (name == "__repr__" or not name.startswith("_")):
            try:
                yield name + "()", getattr(obj, name)()
            except Exception as error:  # e.g. to_frame() of an exact search, which has no grid: the same error
                yield name + "()", ("raises", type(error).__name__, str(error))


def assert_same(a, b, path="result"):
    """a and b are equal: numbers to the bit (NaN equal to NaN), arrays in dtype, shape and values,
    frames by DataFrame.equals, smg objects in every public property, recursively."""
    assert type(a) is type(b), f"{path}: {type(a)} vs {type(b)}"
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, path
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"), path
    elif isinstance(a, pd.DataFrame):
        assert a.equals(b) and list(a.columns) == list(b.columns), path
    elif isinstance(a, dict):
        assert list(a) == list(b), path
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{k}]")
    elif isinstance(a, float):
        assert (math.isnan(a) and math.isnan(b)) or a == b, f"{path}: {a!r} vs {b!r}"
    elif type(a).__module__.startswith("smg"):
        if isinstance(a, smg.Scenario):
            assert a.source_sha256 == b.source_sha256 and a.pricing == b.pricing, path
            return
        names = 0
        for (name, x), (other, y) in zip(public(a), public(b), strict=True):
            assert name == other
            assert_same(x, y, f"{path}.{name}")
            names += 1
        assert names > 0, f"{path}: no public attributes compared"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


def files(directory):
    return {p.relative_to(directory).as_posix(): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def g1_scenario(tmp_path_factory):
    """Example 5 (utility tables and batteries: the storage game G1) with leader costs and a 2 x 2 grid."""
    path = tmp_path_factory.mktemp("g1") / "example5_leader.toml"
    path.write_text((ROOT / "scenarios" / "example5_2_users.toml").read_text(encoding="utf-8") + LEADER,
                    encoding="utf-8")
    return smg.load_scenario(path)


def results(g1_scenario):
    example2, example3 = smg.load_scenario(EXAMPLE2), smg.load_scenario(EXAMPLE3)
    learning = smg.learn(example3, iterations=40, seed=2, bound="information-relaxation", bound_samples=50)
    return {
        "price G2": smg.price(example2, alpha=[19, 20, 21], beta=[20, 21], refine="nelder-mead",
                              refine_max_evaluations=8, price_cap=1e6),
        "price G2 exact": smg.price(example2, search="exact", exact_max_boxes=40),
        "price G1": smg.price(g1_scenario, iterations=300, refine="nelder-mead", refine_max_evaluations=3),
        "learn": learning,
        "learn cce": smg.learn(example3, iterations=40, algorithm="cce", checkpoint_every=10),
        "evaluate": smg.evaluate(example3, learning.policy, method="montecarlo", samples=400, seed=3),
        "evaluation of learn": learning.evaluation,
        "policy of learn": learning.policy,
    }


@pytest.fixture(scope="module")
def computed(g1_scenario):
    return results(g1_scenario)


@pytest.mark.parametrize("name", ["price G2", "price G2 exact", "price G1", "learn", "learn cce", "evaluate",
                                  "evaluation of learn", "policy of learn"])
def test_a_result_pickles_into_an_equal_one(computed, name, tmp_path):
    result = computed[name]
    back = pickle.loads(pickle.dumps(result))
    assert back is not result
    assert_same(result, back, name)
    if hasattr(result, "save"):
        result.save(tmp_path / "a")
        back.save(tmp_path / "b")
        assert files(tmp_path / "a") == files(tmp_path / "b")  # every file, byte for byte
    if name.startswith("price"):  # the results inside: the equilibrium (and the refined one)
        assert_same(result.equilibrium, back.equilibrium, "equilibrium")
        if result.refinement is not None:
            assert_same(result.refinement, back.refinement, "refinement")
        # and the equilibrium alone (a Solution, or a dict with a Policy and an Evaluation)
        assert_same(result.equilibrium, pickle.loads(pickle.dumps(result.equilibrium)), "equilibrium alone")


def test_a_pickle_loads_in_a_fresh_interpreter_into_the_same_result(computed, tmp_path):
    """Each result pickled here is loaded by another Python (its scenario read again from its text),
    pickled there and sent back: the bytes of that pickle load into a result equal to this one."""
    for name in ("price G2", "price G1", "learn", "evaluate"):
        result = computed[name]
        (tmp_path / "in.pickle").write_bytes(pickle.dumps(result))
        script = ("import pickle, sys; sys.path.insert(0, sys.argv[1]); import smg; "
                  "r = pickle.loads(open(sys.argv[2], 'rb').read()); "
                  "open(sys.argv[3], 'wb').write(pickle.dumps(r)); print(type(r).__name__)")
        done = subprocess.run([sys.executable, "-c", script, str(BUILD / "python"), str(tmp_path / "in.pickle"),
                               str(tmp_path / "out.pickle")], capture_output=True, text=True, cwd=ROOT)
        assert done.returncode == 0, done.stderr
        assert done.stdout.strip() == type(result).__name__
        assert_same(result, pickle.loads((tmp_path / "out.pickle").read_bytes()), name)


def test_bytes_of_another_kind_are_refused():
    scenario = smg.load_scenario(EXAMPLE3)
    _, scenario_state, packet, _ = smg.learn(scenario, iterations=5).evaluation.__getstate__()
    blank = smg.LearnResult.__new__(smg.LearnResult)
    with pytest.raises(smg.Error, match="not a packed smg LearnResult"):
        blank.__setstate__((1, scenario_state, packet))


def test_a_price_without_batteries_pickles_whole_and_in_its_parts(g1_scenario):
    """Their scenario is the priced copy without batteries, whose text has them: it pickles as that
    copy (not as the game with batteries), so the policy and evaluation load alone too."""
    result = smg.price(g1_scenario, iterations=100, without_storage=True)
    copy = result.equilibrium["policy"].scenario
    assert g1_scenario.has_storage and not copy.has_storage
    assert copy.source_sha256 == g1_scenario.source_sha256
    back = pickle.loads(pickle.dumps(copy))
    assert not back.has_storage
    assert list(back.bmax) == [0] * back.users and list(back.cmax) == list(g1_scenario.cmax)
    assert list(back.initial_storage) == [0] * back.users
    assert pickle.loads(pickle.dumps(g1_scenario)).has_storage  # the original keeps its batteries
    again = smg.Scenario.from_dict(copy.to_dict())  # to_dict writes the copy, not the text
    assert not again.has_storage and list(again.cmax) == list(g1_scenario.cmax)
    assert again.users == g1_scenario.users and list(again.dmax) == list(g1_scenario.dmax)
    for name in ("policy", "evaluation"):
        assert_same(result.equilibrium[name], pickle.loads(pickle.dumps(result.equilibrium[name])), name)
    back = pickle.loads(pickle.dumps(result))
    assert_same(result, back, "price without storage")
    assert_same(result.equilibrium["evaluation"], back.equilibrium["evaluation"], "its evaluation")
