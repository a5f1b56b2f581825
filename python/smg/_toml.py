"""Scenarios from Python data: a dict mirroring the TOML file (docs/scenario-format.md) is
written as TOML text and read by smg's own reader, so that every check and message is the
file's. numpy arrays and scalars, pandas Series and any sequence become TOML arrays."""

import json
import math
import numbers
import re

from . import _smg

SOURCE = "<dict>"


class _Unwritable(TypeError):
    pass


def _key(name):
    if not isinstance(name, str):
        raise _Unwritable(f"key {name!r} is not a string")
    return json.dumps(name, ensure_ascii=False)


def _string(text):
    # JSON's escapes are TOML's; TOML also wants DEL escaped.
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(value, where):
    """One TOML value (inline)."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # numpy arrays and scalars, pandas Series
        value = value.tolist()
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(v, f'{where}.{k}')}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    raise _Unwritable(f"{where}: a {type(value).__name__} cannot be written as TOML; give a number, a string, "
                      "a list (or numpy array) or a dict")


def _is_table_array(value):
    return isinstance(value, (list, tuple)) and len(value) > 0 and all(isinstance(v, dict) for v in value)


def to_toml(data):
    """TOML text for a dict in the scenario file's structure: top-level dicts become [tables],
    lists of dicts [[arrays of tables]] (the [[users]] groups), the rest key = value."""
    if not isinstance(data, dict):
        raise TypeError(f"a scenario is a dict (as the TOML file's tables), not a {type(data).__name__}")
    lines, tables = [], []
    for name, value in data.items():
        (tables if isinstance(value, dict) or _is_table_array(value) else lines).append((name, value))
    out = [f"{_key(name)} = {_value(value, name)}" for name, value in lines]
    for name, value in tables:
        groups = [value] if isinstance(value, dict) else value
        for i, group in enumerate(groups):
            where = name if isinstance(value, dict) else f"{name}[{i}]"
            out.append(f"[{_key(name)}]" if isinstance(value, dict) else f"[[{_key(name)}]]")
            out.extend(f"{_key(k)} = {_value(v, f'{where}.{k}')}" for k, v in group.items())
    return "\n".join(out) + "\n"


# The reader says "SOURCE:LINE: key: ..."; lines of generated text mean nothing to the caller.
_LINE = re.compile(r"^" + re.escape(SOURCE) + r":\d+(:\d+)?: ")


def scenario_from_dict(data=None, /, **tables):
    """A scenario from a dict mirroring the TOML file (docs/scenario-format.md), or from its
    tables as keyword arguments, or both (keywords win):

        smg.Scenario.from_dict(
            renewables={"forecast": [50, 110], "levels": [10, 0, -10],
                        "transition": [[0.5, 0.5, 0], [0.25, 0.5, 0.25], [0, 0.5, 0.5]]},
            pricing={"alpha": 19, "beta": 20},
            users=[{"theta": np.array([1.0, 1.1, 1.2]), "dmax": 4}])

    Validated by the file reader: smg.Error with its message, naming the key."""
    merged = dict(data or {})
    merged.update(tables)
    try:
        text = to_toml(merged)
    except _Unwritable as e:
        raise TypeError(str(e)) from None
    try:
        from ._scenario import _remember
        return _remember(_smg.parse_scenario(text, SOURCE), text, SOURCE)
    except _smg.Error as e:
        raise _smg.Error(_LINE.sub(SOURCE + ": ", str(e))) from None
