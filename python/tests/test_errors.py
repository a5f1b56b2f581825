"""Bad input raises smg.Error (a ValueError) with smg's message; a job setting out of range is
an smg.SettingsError naming its keyword as `field=`; unknown keywords and wrong types are
TypeErrors."""

import json
import re

import numpy as np
import pytest

from conftest import ROOT, smg

EXAMPLE = {
    "renewables": {"forecast": [50, 110], "levels": [10, 0, -10],
                   "transition": [["1/2", "1/2", 0], [0.25, 0.5, 0.25], [0, 0.5, 0.5]]},
    "pricing": {"alpha": 19, "beta": 20, "gamma1": 1, "gamma2": 1},
    "users": [{"theta": [1.0, 1.1, 1.2], "dmax": 4}],
}


def test_error_types():
    assert issubclass(smg.Error, ValueError)
    assert issubclass(smg.SettingsError, smg.Error)
    assert not issubclass(smg.InternalError, ValueError)


def test_a_bad_scenario_file_names_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((ROOT / "scenarios" / "example2_50_users.toml").read_text().replace("dmax = 4", "dmax = -4"))
    with pytest.raises(smg.Error, match=r"bad\.toml:\d+: users\[0\]\.(dmin|dmax): .*dmin ≤ dmax"):
        smg.load_scenario(bad)
    with pytest.raises(smg.Error, match=r"no such file|cannot open"):
        smg.load_scenario(tmp_path / "missing.toml")
    with pytest.raises(smg.Error, match=r"^<string>:\d+: renewables\.transitions: unknown key \(did you mean "
                                        r"'transition'\?\)"):
        smg.parse_scenario((ROOT / "scenarios" / "example2_50_users.toml").read_text().replace("transition =",
                                                                                       "transitions ="))


def test_a_groups_storage_limit_names_its_file_and_line_in_every_job(tmp_path):
    """The storage game's limits on a [[users]] group name the file and the group's line in
    every job that builds the game (learn, evaluate, load_policy, price, run_report), as on the
    command line; the demand game's lift (cmax ≥ dmax + bmax) in solve too."""
    text = ((ROOT / "scenarios" / "example2_50_users.toml").read_text().split("[[users]]")[0]
            + "[[users]]\ntheta = 2\ndmax = 5\nbmax = 300000000\ncmax = 6\n")
    line = text[:text.index("[[users]]")].count("\n") + 1
    path = tmp_path / "big.toml"
    path.write_text(text)
    (tmp_path / "p.json").write_text("{}")
    scenario = smg.load_scenario(path)
    place = rf"^{re.escape(str(path))}:{line}: users\[0\]"
    states = place + r": user 1 has \d+ stages × \d+ renewable levels × 300000001 storage levels"
    for job in (lambda: smg.learn(scenario, iterations=2), lambda: smg.evaluate(scenario, tmp_path / "p.json"),
                lambda: smg.load_policy(scenario, tmp_path / "p.json"),
                lambda: smg.price(scenario, alpha=[19, 20], beta=[20]), lambda: smg.run_report(scenario)):
        with pytest.raises(smg.Error, match=states):
            job()
    with pytest.raises(smg.Error, match=place + r"\.cmax: user 1 has cmax = 6 < dmax \+ bmax"):
        smg.solve(scenario)


def test_a_bad_dict_gets_the_file_readers_message_without_lines():
    bad = json.loads(json.dumps(EXAMPLE))
    bad["renewables"]["transition"][1] = [0.25, 0.5, 0.5]
    with pytest.raises(smg.Error) as e:
        smg.Scenario.from_dict(bad)
    assert str(e.value) == "<dict>: renewables.transition[1]: sums to 1.25, must sum to 1 (±1e-9)"
    with pytest.raises(smg.Error, match=r"^<dict>: users\[0\]\.thetas: unknown key \(did you mean 'theta'\?\)"):
        smg.Scenario.from_dict(EXAMPLE, users=[{"thetas": [1.0], "dmax": 4}])
    with pytest.raises(smg.Error, match=r"^<dict>: pricing\.alpha: value nan is not allowed"):
        smg.Scenario.from_dict(EXAMPLE, pricing={"alpha": np.nan, "beta": 20, "gamma1": 1, "gamma2": 1})
    with pytest.raises(TypeError, match=r"users\[0\]\.theta: a set cannot be written as TOML"):
        smg.Scenario.from_dict(EXAMPLE, users=[{"theta": {1.0}, "dmax": 4}])


def test_settings_errors_name_the_keyword(storage_scenario, g2_scenario):
    with pytest.raises(smg.SettingsError) as e:
        smg.learn(storage_scenario, iterations=0)
    assert str(e.value) == "iterations=: value 0 is not allowed, must be ≥ 1"
    assert e.value.field == "iterations"
    # Other fields a message mentions are keywords too.
    with pytest.raises(smg.SettingsError) as e:
        smg.learn(storage_scenario, nashconv="tree", node_limit=3)
    assert str(e.value).startswith("nashconv=: tree: the path tree has more than node_limit = 3 nodes")
    assert str(e.value).endswith('use nashconv="markov"')
    with pytest.raises(smg.SettingsError, match=r"^seed=: value -1 is not allowed, must be ≥ 0$"):
        smg.learn(storage_scenario, seed=-1)
    with pytest.raises(smg.SettingsError, match=r"^tolerance=: "):
        smg.solve(g2_scenario, solver="fip", tolerance=-1)
    with pytest.raises(smg.SettingsError, match=r"^alpha=: value -1 is not allowed"):
        smg.price(g2_scenario, alpha=np.array([19.0, -1.0]))
    with pytest.raises(smg.SettingsError, match=r"^samples=: "):
        smg.evaluate(storage_scenario, smg.learn(storage_scenario, iterations=2).policy, samples=1)
    # A Python reserved word takes a trailing underscore, in the keyword and in the message.
    with pytest.raises(smg.SettingsError, match=r'^from_=: "2012-13-01" is not a date'):
        smg.estimate_chain(ROOT / "data" / "pvdaq" / "pvdaq_system50_ac_power.csv", time_column="measured_on",
                           value_column="ac_power_2", from_="2012-13-01")


def test_unknown_keywords_and_wrong_types_are_type_errors(storage_scenario):
    with pytest.raises(TypeError, match=r"learn\(\) got an unexpected keyword argument 'iteration' \(did you mean "
                                        r"'iterations'\?\)"):
        smg.learn(storage_scenario, iteration=5)
    with pytest.raises(TypeError, match=r"^iterations=: is str, must be an integer$"):
        smg.learn(storage_scenario, iterations="5")
    with pytest.raises(TypeError, match=r"^alpha=: is a string"):
        smg.price(storage_scenario, alpha="19,20")
    with pytest.raises(TypeError, match=r"progress: must be a callable"):
        smg.learn(storage_scenario, iterations=2, progress=3)


def test_jobs_that_do_not_apply_say_why(utility_scenario, storage_scenario, g2_scenario, tmp_path):
    with pytest.raises(smg.Error, match="utility"):
        smg.solve(utility_scenario)
    with pytest.raises(smg.Error, match=r"leader: is missing"):
        smg.price(storage_scenario)
    # A policy of one game is not one of another.
    policy = smg.learn(storage_scenario, iterations=2).policy
    with pytest.raises(smg.Error, match=r"^policy: users: is 3, but the scenario has 50 users"):
        smg.evaluate(g2_scenario, policy)
    broken = tmp_path / "policy.json"
    policy.save(broken)
    broken.write_text(broken.read_text().replace('"p": ', '"p": -', 1))
    with pytest.raises(smg.Error, match=r"policy\.json: policy\[0\]\.states\[0\]\.actions\[0\]\.p: is -?[0-9.e-]+, must be a "
                                        r"finite probability"):
        smg.load_policy(storage_scenario, broken)


def test_a_bad_series_is_named_by_its_row():
    import pandas as pd
    index = pd.date_range("2012-01-01", periods=4, freq="15min", tz="-07:00")
    stamps = index[[0, 1, 1, 3]]
    with pytest.raises(smg.Error, match=r"^<series>:4: timestamp \"2012-01-01 00:15:00-07:00\" repeats the one on "
                                        r"line 3"):
        smg.estimate_chain(pd.Series([1.0, 2.0, 3.0, 4.0], index=stamps))
    with pytest.raises(smg.Error, match=r"3 timestamps but 2 values"):
        smg.estimate_chain((index[:3], [1.0, 2.0]))
