"""Tables as plain rows, whichever form the client returned."""

from __future__ import annotations

import math
import sys
from typing import Any


def plain(v: Any) -> Any:
    """A cell as a Python value: numpy scalars unwrapped, NaN and NA as None."""
    if v is None:
        return None
    if hasattr(v, "item") and not isinstance(v, (list, dict, str)):
        try:
            v = v.item()
        except (ValueError, AttributeError):
            pass
    pandas = sys.modules.get("pandas")  # never imported here: see PLATOONLAB_NO_PANDAS
    if pandas is not None and v is pandas.NA:
        return None
    if isinstance(v, float) and math.isnan(v):
        return None
    return v


def rows(table: Any) -> list[dict[str, Any]]:
    """The rows of a DataFrame or a list of dicts, as dicts of plain values."""
    if isinstance(table, list):
        return [{k: plain(v) for k, v in r.items()} for r in table]
    return [{k: plain(v) for k, v in r.items()} for r in table.to_dict("records")]


def columns(table: Any) -> list[str]:
    if isinstance(table, list):
        return list(table[0]) if table else []
    return [str(c) for c in table.columns]
