"""smg.estimate_chain from a CSV file or from a series in memory. A series is written as CSV
text (timestamps with their UTC offsets, values as exact decimal text, missing values blank)
and read by smg's own CSV reader, so that every check and message is the file's; the row a
message names is line (row index + 2) of that text, the header being line 1."""

import os

import numpy as np

from . import _smg

_TIME, _VALUE = "time", "value"


def _stamps(timestamps):
    """ISO-8601 text with a UTC offset for each timestamp. Timezone-aware stamps keep their offset;
    naive ones (and numpy datetime64) are taken as local time at offset +00:00; strings are kept."""
    import pandas as pd
    if isinstance(timestamps, (pd.Index, pd.Series, np.ndarray)) and pd.api.types.is_datetime64_any_dtype(timestamps):
        index = pd.DatetimeIndex(timestamps)
        local = (index.tz_localize(None) if index.tz is not None else index).values
        text = [t.replace("T", " ") for t in np.datetime_as_string(local, unit="s").tolist()]
        if index.tz is None:
            return [t + "+00:00" for t in text]
        # Offsets are few (standard and daylight time): format each once.
        minutes = ((local - index.tz_convert("UTC").tz_localize(None).values) // np.timedelta64(1, "m")).astype(int)
        offsets, which = np.unique(minutes, return_inverse=True)
        suffix = [f"{'-' if m < 0 else '+'}{abs(m) // 60:02d}:{abs(m) % 60:02d}" for m in offsets.tolist()]
        return [t + suffix[k] for t, k in zip(text, which.tolist())]
    out = []
    for t in timestamps:  # strings as they are, datetime objects with their offset
        if isinstance(t, str):
            out.append(t)
        else:
            text = t.isoformat(sep=" ")
            out.append(text if t.utcoffset() is not None else text + "+00:00")
    return out


def series_csv(timestamps, values):
    """The CSV text smg reads for a series (header "time,value")."""
    values = np.asarray(values, dtype=float)
    stamps = _stamps(timestamps)
    if len(stamps) != len(values):
        raise _smg.Error(f"the series has {len(stamps)} timestamps but {len(values)} values; give one value per "
                         "timestamp")
    rows = [f"{_TIME},{_VALUE}"]
    rows.extend(f"{t},{'' if v != v else repr(v)}" for t, v in zip(stamps, values.tolist()))
    return "\n".join(rows) + "\n"


def estimate_chain(data, /, *, time_column=None, value_column=None, source=None, **settings):
    """The renewable chain estimated from a measured power series (app/chain_estimate.hpp),
    as `smg chain estimate` does → smg.ChainEstimate. `data` is one of

        a CSV file path             with time_column= and value_column= (the header's names);
        a pandas Series             indexed by its timestamps;
        a pandas DataFrame          with value_column= and time_column= (or a DatetimeIndex);
        (timestamps, values)        a pair of sequences or numpy arrays.

    Values are mean power in W over each interval (blank/NaN: missing). Timestamps keep their UTC
    offset; naive ones are taken as local time at +00:00. `source` names an in-memory series in
    messages (default "<series>"). The settings are keywords named as smg chain estimate's flags
    (docs/renewable-chain.md); `from` is from_= as it is a Python word."""
    if isinstance(data, (str, os.PathLike)):
        if time_column is None or value_column is None:
            raise TypeError("estimate_chain(path) needs time_column= and value_column=, the CSV header's names")
        return _smg._estimate_chain_file(data, time_column=time_column, value_column=value_column, **settings)
    import pandas as pd
    if isinstance(data, pd.DataFrame):
        if value_column is None:
            raise TypeError("estimate_chain(DataFrame) needs value_column= (and time_column= unless the index holds "
                            "the timestamps)")
        stamps = data.index if time_column is None else data[time_column]
        timestamps, values = stamps, data[value_column]
    elif isinstance(data, pd.Series):
        timestamps, values = data.index, data
    elif isinstance(data, tuple) and len(data) == 2:
        timestamps, values = data
    else:
        raise TypeError("estimate_chain: data must be a CSV path, a pandas Series or DataFrame, or a pair "
                        f"(timestamps, values), not a {type(data).__name__}")
    return _smg._estimate_chain_text(series_csv(timestamps, values), source or "<series>", time_column=_TIME,
                                     value_column=_VALUE, **settings)


estimate_chain.__doc__ = ("estimate_chain(data, /, *, time_column=None, value_column=None, source=None, "
                          + _smg._estimate_chain_settings + ")\n\n" + estimate_chain.__doc__)
