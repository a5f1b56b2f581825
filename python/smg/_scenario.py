"""Scenarios as data: Scenario.to_dict (the file's tables, round-tripping through from_dict),
pickling (for multiprocessing and concurrent.futures) and the what-if copies with_battery and
with_population. A scenario is kept as the TOML text it was read from, found by its SHA-256
(Scenario.source_sha256): the same text always makes the same scenario, bit for bit."""

import hashlib
import tomllib
from pathlib import Path

from . import _smg

_TEXTS = {}  # SHA-256 (hex) → (TOML text, source) of every scenario read in this process


def _remember(scenario, text, source):
    if hashlib.sha256(text.encode()).hexdigest() == scenario.source_sha256:
        _TEXTS[scenario.source_sha256] = (text, source)
    return scenario


def load_scenario(path):
    """A scenario file (TOML, docs/scenario-format.md) → smg.Scenario; smg.Error names the file, line and key."""
    scenario = _smg.load_scenario(path)
    try:
        _remember(scenario, Path(path).read_text(encoding="utf-8"), scenario.source)
    except (OSError, UnicodeDecodeError):
        pass  # read by the library, not by Python: to_dict and pickle say so when asked
    return scenario


def parse_scenario(text, source="<string>"):
    """The same from TOML text; `source` names it in messages ("<string>:8: renewables.levels: ...")."""
    return _remember(_smg.parse_scenario(text, source), text, source)


def _text(scenario):
    try:
        return _TEXTS[scenario.source_sha256]
    except KeyError:
        raise TypeError(f"scenario {scenario.name!r} was not read from TOML text in this process (it was built by a "
                        "job, e.g. a priced copy); to_dict and pickle need the text") from None


def _pricing_changes(scenario):
    """The price-rule parameters with_pricing (or a priced copy) changed from the text's."""
    original = _smg.parse_scenario(*_text(scenario)).pricing
    return {k: v for k, v in scenario.pricing.items() if v != original[k]}


def _storage_taken(scenario):
    """Whether `scenario` is its text's scenario without the batteries (Scenario.without_storage,
    e.g. the PriceResult.scenario of smg.price(..., without_storage=True))."""
    return not scenario.has_storage and _smg.parse_scenario(*_text(scenario)).has_storage


def to_dict(self):
    """The scenario as a dict mirroring its TOML file (docs/scenario-format.md): tables as dicts,
    [[users]] a list of dicts, with the current price rule. Scenario.from_dict(s.to_dict()) makes
    the same scenario. A copy without the batteries (Scenario.without_storage) has the text's
    battery keys of every group taken out (bmax = 0; own generation and cmax stay)."""
    text, _ = _text(self)
    document = tomllib.loads(text)
    changes = _pricing_changes(self)
    if changes:
        document.setdefault("pricing", {}).update(changes)
    if _storage_taken(self):
        for group in document.get("users", []):
            if group.get("bmax", 0) > 0 and "cmax" not in group and "dmax" in group:
                group["cmax"] = group["dmax"] + group["bmax"]  # the default it had, which without_storage keeps
            for key in _STORAGE_KEYS:
                group.pop(key, None)
    return document


# The [[users]] keys of a battery (docs/scenario-format.md), which Scenario.without_storage takes
# away (own generation stays).
_STORAGE_KEYS = ("bmax", "initial_storage", "charge_efficiency", "discharge_efficiency", "standing_loss",
                 "charge_limit", "discharge_limit", "throughput_cost", "holding_cost")


def _restore(text, source, pricing, without_storage=False):
    scenario = parse_scenario(text, source)
    if pricing:
        scenario = scenario.with_pricing(**pricing)
    return scenario.without_storage() if without_storage else scenario


def _reduce(self):
    text, source = _text(self)
    return _restore, (text, source, _pricing_changes(self), _storage_taken(self))


def _with_group(self, group, changes, what):
    document = self.to_dict()
    users = document.get("users", [])
    if not -len(users) <= group < len(users):
        raise IndexError(f"{what}: group={group} is not one of the scenario's {len(users)} [[users]] groups")
    users[group] = {**users[group], **{k: v for k, v in changes.items() if v is not None}}
    return _smg_from_dict(document)


def with_battery(self, group=0, *, bmax=None, cmax=None, initial_storage=None, battery=None):
    """A copy in which [[users]] group `group` (0-based, in file order) has another battery:
    bmax, cmax, initial_storage (docs/scenario-format.md); `battery` a dict of the group's other
    storage keys (e.g. physics). Validated as the file would be. Keys left None are kept."""
    return _with_group(self, group, {"bmax": bmax, "cmax": cmax, "initial_storage": initial_storage, **(battery or {})},
                       "with_battery")


def with_population(self, group=0, *, count=None, theta=None, counts=None, dmin=None, dmax=None):
    """A copy in which [[users]] group `group` (0-based) has another population: count, theta
    (numbers, an array or a distribution dict), counts (a histogram's), dmin, dmax."""
    return _with_group(self, group, {"count": count, "theta": theta, "counts": counts, "dmin": dmin, "dmax": dmax},
                       "with_population")


def _smg_from_dict(document):
    from ._toml import scenario_from_dict
    return scenario_from_dict(document)


def attach():
    _smg.Scenario.to_dict = to_dict
    _smg.Scenario.__reduce__ = _reduce
    _smg.Scenario.with_battery = with_battery
    _smg.Scenario.with_population = with_population
