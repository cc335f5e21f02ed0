"""Documents into tables, driven by the documents themselves.

No field is named here: a summary point's members become columns by one rule
(:func:`flatten`), and a CSV's columns get their types from the server's
OpenAPI document (``components.schemas``), so that fields a newer server adds
(sweep values, new safety measures) arrive as columns without a new release of
this package.

A *table* is a :class:`pandas.DataFrame` when pandas is installed and
``PLATOONLAB_NO_PANDAS`` is not set (to ``1``), otherwise a list of dicts, one
per row, every row with the same keys in the same order.
"""

from __future__ import annotations

import csv
import os
import re
from typing import IO, TYPE_CHECKING, Any, Iterable, Mapping, Optional, Sequence, Union

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = ["Table", "have_pandas", "flatten", "to_table", "read_csv", "column_types", "required_members"]

#: What the table-returning methods return (see the module's description).
Table = Union["pandas.DataFrame", list[dict[str, Any]]]

# A member holding a confidence interval as [lo, hi]: crash_rate_ci95, ci95.
_CI = re.compile(r"(^|_)ci\d*$")


def pandas_module() -> Any:
    """The pandas module, or ``None`` when it is missing or hidden by
    ``PLATOONLAB_NO_PANDAS=1``."""
    if os.environ.get("PLATOONLAB_NO_PANDAS", "").strip() not in ("", "0"):
        return None
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def have_pandas() -> bool:
    """True when the table-returning methods return DataFrames."""
    return pandas_module() is not None


def _scalar(v: Any) -> bool:
    return v is None or isinstance(v, (str, int, float, bool))


def flatten(
    doc: Mapping[str, Any], *, prefix: str = "", keep_object_lists: bool = False
) -> dict[str, Any]:
    """One row of columns from a JSON object, by these rules:

    * a scalar member is a column of its name;
    * an object member's members are columns ``name.member`` (recursively:
      ``energy_loss_per_crash_kj.mean``, ``min_ttc_s.p5``, ``readings.crash_rate.verdict``);
    * a confidence interval, a member named ``ci95`` or ``..._ci95`` (any
      ``ciNN``) holding two numbers, is two columns ``name.lo`` and ``name.hi``;
    * another list of scalars is one column holding the list
      (``energy_histogram.edges_kj``);
    * a list of objects (``by_car``) is left out, as a table of its own
      (:meth:`Study.point_table`), unless ``keep_object_lists``.
    """
    out: dict[str, Any] = {}
    for key, value in doc.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, prefix=name + ".", keep_object_lists=keep_object_lists))
        elif isinstance(value, list):
            if _CI.search(str(key)) and len(value) == 2 and all(_scalar(x) for x in value):
                out[name + ".lo"], out[name + ".hi"] = value
            elif all(_scalar(x) for x in value):
                out[name] = value
            elif keep_object_lists:
                out[name] = value
        else:
            out[name] = value
    return out


def _uniform(rows: Iterable[Mapping[str, Any]]) -> tuple[list[dict[str, Any]], list[str]]:
    """Rows with every key of any row (in first-seen order; missing: None)."""
    rows = [dict(r) for r in rows]
    columns: dict[str, None] = {}
    for r in rows:
        for k in r:
            columns.setdefault(k, None)
    names = list(columns)
    return [{k: r.get(k) for k in names} for r in rows], names


def to_table(rows: Iterable[Mapping[str, Any]], columns: Optional[Sequence[str]] = None) -> Table:
    """A table of ``rows`` (dicts); ``columns`` names them when there may be
    no row at all."""
    uniform, names = _uniform(rows)
    if not names and columns:
        names = list(columns)
    pd = pandas_module()
    if pd is None:
        return uniform
    if not uniform:
        return pd.DataFrame({k: pd.Series(dtype="object") for k in names})
    return pd.DataFrame.from_records(uniform, columns=names)


def column_types(openapi: Optional[Mapping[str, Any]], schema: str) -> dict[str, str]:
    """``{column: type}`` of a record schema of the server's OpenAPI document
    (``components.schemas.<schema>.properties``): ``integer``, ``number``,
    ``string`` or ``boolean``, with a ``?`` when the value may be null."""
    if not openapi:
        return {}
    try:
        props = openapi["components"]["schemas"][schema]["properties"]
    except (KeyError, TypeError):
        return {}
    out: dict[str, str] = {}
    for name, spec in props.items():
        if not isinstance(spec, Mapping):
            continue
        t = spec.get("type")
        types = [t] if isinstance(t, str) else list(t or [])
        nullable = "null" in types
        main = [x for x in types if x != "null"]
        if len(main) == 1 and main[0] in ("integer", "number", "string", "boolean"):
            out[name] = main[0] + ("?" if nullable else "")
    return out


def required_members(openapi: Optional[Mapping[str, Any]], schema: str) -> list[str]:
    """The ``required`` members of a schema of the OpenAPI document (the
    columns of a record table that may have no row)."""
    try:
        return [str(x) for x in openapi["components"]["schemas"][schema]["required"]]  # type: ignore[index]
    except (KeyError, TypeError):
        return []


def _infer(cell: str) -> Any:
    """A CSV cell of a column the schema does not know."""
    if cell == "":
        return None
    if cell in ("true", "false"):
        return cell == "true"
    try:
        return int(cell)
    except ValueError:
        pass
    try:
        return float(cell)
    except ValueError:
        return cell


def _converter(kind: Optional[str]) -> Any:
    base = (kind or "").rstrip("?")
    if base == "integer":
        return lambda c: None if c == "" else int(c)
    if base == "number":
        return lambda c: None if c == "" else float(c)
    if base == "boolean":
        return lambda c: None if c == "" else c == "true"
    if base == "string":
        return lambda c: c
    return _infer


_PANDAS_DTYPE = {
    "integer": "int64",
    "integer?": "Int64",
    "number": "float64",
    "number?": "float64",
    "string": "object",
    "string?": "object",
    "boolean": "bool",
    "boolean?": "boolean",
}


def read_csv(text: IO[str], types: Mapping[str, str]) -> Table:
    """A table from the server's CSV (a header row, then one row per record;
    an empty field is a null), each column typed by ``types``
    (:func:`column_types`); a column the schema does not name is inferred."""
    header_line = text.readline()
    header = next(csv.reader([header_line]), []) if header_line else []
    pd = pandas_module()
    if pd is None:
        convert = [_converter(types.get(name)) for name in header]
        rows = []
        for cells in csv.reader(text):
            if not cells:
                continue
            rows.append({name: f(c) for name, f, c in zip(header, convert, cells)})
        if not rows:
            return []
        return rows
    dtype = {n: _PANDAS_DTYPE[types[n]] for n in header if types.get(n) in _PANDAS_DTYPE}
    return pd.read_csv(
        text,
        header=None,
        names=header,
        dtype=dtype,
        keep_default_na=False,
        na_values={n: [""] for n in header if types.get(n, "").rstrip("?") != "string"},
        true_values=["true"],
        false_values=["false"],
        engine="c",
        float_precision="round_trip",  # the default parser is off by an ulp
    )
