"""The client: :class:`Client` for a server, :class:`Study` for one study.

Each method's docstring says the request it sends (docs/api.md has the
answers). Tables are DataFrames when pandas is installed (lists of dicts
otherwise, or with ``PLATOONLAB_NO_PANDAS=1``): see :mod:`platoonlab.tables`.
"""

from __future__ import annotations

import os
import ssl
import time
import uuid
from dataclasses import dataclass, field
from typing import Any, Iterable, Iterator, Mapping, Optional, Union

from . import tables
from ._http import Transport
from .errors import Conflict, ConnectionFailed, StudyFailed, WaitTimeout
from .progress import Progress
from .tables import Table

__all__ = [
    "Client",
    "Study",
    "Trajectory",
    "DEFAULT_URL",
    "point_name",
    "sensitivity_rows",
    "plot_tornado",
]

__version__ = "0.1.0"

#: The address ``platoonlab serve`` listens on by default.
DEFAULT_URL = "http://127.0.0.1:8080"

#: Statuses of a study that is still to finish (docs/api.md, Studies).
ACTIVE_STATUSES = frozenset({"accepted", "running"})

MprSpec = Union[str, float, Mapping[str, float], Iterable[float]]


def _mpr_body(mpr: MprSpec) -> Union[dict[str, float], list[float]]:
    """The request's ``mpr``: ``"0:1:0.1"`` (from:to:step, inclusive, as on the
    command line) or ``{"from": 0, "to": 1, "step": 0.1}`` give a range;
    ``"0,0.5,1"``, a number or any sequence of numbers give a list."""
    if isinstance(mpr, str):
        text = mpr.strip()
        try:
            if ":" in text:
                parts = [float(p) for p in text.split(":")]
                if len(parts) != 3:
                    raise ValueError
                return {"from": parts[0], "to": parts[1], "step": parts[2]}
            return [float(p) for p in text.split(",")]
        except ValueError:
            raise ValueError(
                f"mpr {mpr!r} is neither from:to:step (e.g. '0:1:0.1') nor a list "
                "(e.g. '0,0.5,1')"
            ) from None
    if isinstance(mpr, Mapping):
        return {str(k): float(v) for k, v in mpr.items()}
    if isinstance(mpr, (int, float)):
        return [float(mpr)]
    return [float(x) for x in mpr]


SweepSpec = Union[str, Mapping[str, Any]]


def _sweep_body(sweep: Iterable[SweepSpec]) -> list[dict[str, Any]]:
    """The request's ``sweep``: each entry ``{"key", "from", "to", "step"}``,
    ``{"key", "values"}``, or a string as on the command line:
    ``"hv.reaction_time_s.mean=0.8:1.6:0.2"`` (a range, inclusive) or
    ``"icv.comm_delay_steps=0,1,2"`` (a list)."""
    if isinstance(sweep, (str, Mapping)):
        sweep = [sweep]
    out: list[dict[str, Any]] = []
    for entry in sweep:
        if isinstance(entry, Mapping):
            out.append(dict(entry))
            continue
        text = str(entry).strip()
        key, eq, rest = text.partition("=")
        try:
            if not eq or not key:
                raise ValueError
            if ":" in rest:
                parts = [float(p) for p in rest.split(":")]
                if len(parts) != 3:
                    raise ValueError
                out.append({"key": key, "from": parts[0], "to": parts[1], "step": parts[2]})
            else:
                values = [float(p) for p in rest.split(",")]
                out.append(
                    {"key": key, "values": [int(v) if v.is_integer() else v for v in values]}
                )
        except ValueError:
            raise ValueError(
                f"sweep {entry!r} is neither KEY=from:to:step nor KEY=v1,v2,... "
                "(e.g. 'hv.reaction_time_s.mean=0.8:1.6:0.2')"
            ) from None
    return out


def point_name(algorithm: str, mpr: float, sweep: Optional[Mapping[str, Any]] = None) -> str:
    """A point of a study as ``/compare`` names it: ``"SD@0.5"``, with sweep
    values ``"SD@0.5@hv.reaction_time_s.mean=1.2"``."""
    text = f"{algorithm}@{mpr:g}"
    for key, value in (sweep or {}).items():
        text += f"@{key}={value:g}" if isinstance(value, float) else f"@{key}={value}"
    return text


def _algorithms_body(algorithms: Union[str, Iterable[str]]) -> list[str]:
    if isinstance(algorithms, str):
        return [a.strip() for a in algorithms.split(",") if a.strip()]
    return [str(a) for a in algorithms]


class Client:
    """A PlatoonLab study server.

    ``url`` is the server's address (default ``PLATOONLAB_URL`` or
    ``http://127.0.0.1:8080``; a path prefix behind a proxy is kept). ``token``
    (default ``PLATOONLAB_TOKEN``) is sent as ``Authorization: Bearer``.
    ``timeout`` bounds each read of a socket, ``retry_for`` the total time a
    request may spend on retries (``Retry-After`` answers, dropped
    connections) before it raises; ``ssl_context`` verifies an ``https://``
    server (default: the system's certificates). Nothing is sent until a
    method is called.
    """

    def __init__(
        self,
        url: Optional[str] = None,
        token: Optional[str] = None,
        *,
        timeout: float = 60.0,
        retry_for: float = 60.0,
        ssl_context: Optional[ssl.SSLContext] = None,
    ) -> None:
        url = url or os.environ.get("PLATOONLAB_URL") or DEFAULT_URL
        token = token if token is not None else (os.environ.get("PLATOONLAB_TOKEN") or None)
        self._http = Transport(
            url,
            token,
            timeout=timeout,
            retry_for=retry_for,
            user_agent=f"platoonlab-python/{__version__}",
            ssl_context=ssl_context,
        )
        self._openapi: Optional[dict[str, Any]] = None

    @property
    def url(self) -> str:
        """The server's base address."""
        return self._http.base_url

    def __repr__(self) -> str:
        return f"Client({self.url!r})"

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        """Closes the kept-alive connection."""
        self._http.close()

    # -- the server -------------------------------------------------------

    def health(self) -> dict[str, Any]:
        """``GET /healthz``: ``{"status": "ok" | "degraded", "schema_version", ...}``
        (a degraded server's answer is returned, not raised)."""
        return self._http.request("GET", "/healthz", ok=(200, 503)).json()

    def limits(self) -> dict[str, Any]:
        """``GET /api/v1/limits``: every limit of this server, by name
        (``max_study_iterations``, ``max_study_cost``, ...)."""
        return self._http.request("GET", "/api/v1/limits").json()

    def algorithms(self) -> list[dict[str, Any]]:
        """``GET /api/v1/algorithms``: each algorithm as ``{"name",
        "description", "parameters"}``, where ``parameters`` are the model
        parameters of its own (keys ``<name>.*``, e.g. ``sd.time_headway_s``),
        each with key, unit, default, range, kind and description."""
        doc = self._http.request("GET", "/api/v1/algorithms").json()
        params = doc.get("parameters", [])
        out = []
        for a in doc.get("algorithms", []):
            prefix = str(a.get("name", "")).lower() + "."
            own = [p for p in params if str(p.get("key", "")).startswith(prefix)]
            out.append({**a, "parameters": own})
        return out

    def parameters(self) -> Table:
        """``GET /api/v1/algorithms``: every model parameter (key, unit,
        default, min, max, kind, range, description) as a table; their keys
        go into :meth:`submit`'s ``params``."""
        doc = self._http.request("GET", "/api/v1/algorithms").json()
        return tables.to_table([tables.flatten(p) for p in doc.get("parameters", [])])

    def openapi(self) -> dict[str, Any]:
        """``GET /api/v1/openapi.json`` (once per client): the API's
        description, from which the record tables take their column types."""
        if self._openapi is None:
            self._openapi = self._http.request("GET", "/api/v1/openapi.json").json()
        return self._openapi

    # -- studies ----------------------------------------------------------

    def submit(
        self,
        algorithms: Union[str, Iterable[str]],
        mpr: MprSpec,
        iterations: int,
        seed: Optional[int] = None,
        params: Optional[Mapping[str, Any]] = None,
        name: Optional[str] = None,
        *,
        sweep: Optional[Iterable[SweepSpec]] = None,
        idempotency_key: Optional[str] = None,
    ) -> "Study":
        """``POST /api/v1/studies`` with ``{"algorithms", "mpr", "iterations"}``
        and, when given, ``"seed"`` (the server's default is 42), ``"params"``
        (``{"<key>": value}`` as :meth:`parameters` lists) and ``"name"``.

        ``algorithms``: ``["SD", "DB"]`` or ``"SD,DB"``. ``mpr``: ``"0:1:0.1"``
        or ``{"from": 0, "to": 1, "step": 0.1}`` (a range, inclusive), or a list
        ``[0, 0.5, 1]`` (or ``"0,0.5,1"``, or one number). ``iterations`` is per
        (algorithm, MPR) point. ``sweep`` (one or two parameters swept besides
        the MPR): ``["hv.reaction_time_s.mean=0.8:1.6:0.2",
        {"key": "icv.comm_delay_steps", "values": [0, 1, 2]}]``; the points
        are then algorithms x sweep points x MPRs, and :meth:`Study.points`
        has a ``sweep.<key>`` column per swept key.

        The request carries an ``Idempotency-Key`` (a new random one unless
        ``idempotency_key`` is given) that its retries reuse: a submit retried
        after a dropped connection or a ``503`` returns the study the first
        attempt made, never a second one. Raises :class:`ValidationError`
        (400, naming each bad field), :class:`AdmissionError` (422, the
        predicted cost and the limit), :class:`QuotaError` (429).
        """
        body: dict[str, Any] = {
            "algorithms": _algorithms_body(algorithms),
            "mpr": _mpr_body(mpr),
            "iterations": iterations,
        }
        if seed is not None:
            body["seed"] = seed
        if params:
            body["params"] = dict(params)
        if name is not None:
            body["name"] = name
        if sweep is not None:
            body["sweep"] = _sweep_body(sweep)
        return self._create(body, idempotency_key)

    def submit_sensitivity(
        self,
        algorithm: str = "SD",
        mpr: float = 0.5,
        iterations: int = 1000,
        seed: Optional[int] = None,
        keys: Optional[Union[str, Iterable[str]]] = None,
        params: Optional[Mapping[str, Any]] = None,
        name: Optional[str] = None,
        *,
        idempotency_key: Optional[str] = None,
    ) -> "Study":
        """``POST /api/v1/studies`` with ``{"kind": "sensitivity", "algorithm",
        "mpr", "iterations"}`` and, when given, ``"seed"``, ``"keys"`` (a list
        of numeric parameters' keys, ``"a,b"``, or ``"all"``; the server's
        default is the seven keys of ``platoonlab sensitivity``), ``"params"``
        (the base configuration's overrides) and ``"name"``: each key moved
        down and up around its base value on the same platoons. Read the
        result with :meth:`Study.sensitivity`. Errors as :meth:`submit`."""
        body: dict[str, Any] = {
            "kind": "sensitivity",
            "algorithm": algorithm,
            "mpr": float(mpr),
            "iterations": iterations,
        }
        if seed is not None:
            body["seed"] = seed
        if keys is not None:
            if isinstance(keys, str):
                body["keys"] = "all" if keys == "all" else [k for k in keys.split(",") if k]
            else:
                body["keys"] = [str(k) for k in keys]
        if params:
            body["params"] = dict(params)
        if name is not None:
            body["name"] = name
        return self._create(body, idempotency_key)

    def _create(self, body: dict[str, Any], idempotency_key: Optional[str]) -> "Study":
        key = idempotency_key or f"platoonlab-py-{uuid.uuid4()}"
        resp = self._http.request(
            "POST",
            "/api/v1/studies",
            body=body,
            headers={"Idempotency-Key": key},
            ok=(200, 201),
        )
        study = Study(self, resp.json())
        study.idempotency_key = key
        study.replayed = resp.headers.get("idempotent-replayed") == "true"
        return study

    def study(self, study_id: int) -> "Study":
        """``GET /api/v1/studies/{id}``: the study (:class:`NotFound` if none)."""
        return Study(self, self._http.request("GET", f"/api/v1/studies/{int(study_id)}").json())

    def studies(
        self,
        owner: Optional[str] = None,
        status: Optional[str] = None,
        *,
        page_size: Optional[int] = None,
    ) -> Iterator["Study"]:
        """``GET /api/v1/studies?owner=&status=&limit=``, newest first, then
        each page's ``next`` link until there is none: every matching study,
        fetched a page (``page_size``, 1-100, the server's default 20) at a
        time as the iteration goes."""
        path: Optional[str] = "/api/v1/studies"
        query: Optional[dict[str, Any]] = {"owner": owner, "status": status, "limit": page_size}
        while path:
            page = self._http.request("GET", path, query=query).json()
            for s in page.get("studies", []):
                yield Study(self, s)
            path, query = page.get("next"), None


@dataclass
class Trajectory:
    """One iteration recomputed by the server (:meth:`Study.trajectory`).

    ``samples`` (every car at every step: t, car, type, x, v, a, a_des, gap,
    crash) and ``crashes`` (as recorded) are the answer's tables;
    ``document`` holds its other members (``algorithm``, ``mpr``,
    ``iteration``, ``layout``, ``dt_s``, ``steps``, ``stream_seed``, ``cars``),
    also read as ``trajectory["layout"]``.
    """

    document: dict[str, Any]
    samples: Table = field(repr=False)
    crashes: Table = field(repr=False)

    def __getitem__(self, key: str) -> Any:
        return self.document[key]


class Study:
    """A study on the server, as its last fetched resource says.

    ``id``, ``status``, ``progress`` (0-100), ``iterations_done``,
    ``iterations_total``, ``error`` and ``name`` are read from that resource;
    :meth:`refresh` fetches it again, ``study["config"]`` reads any member.
    """

    def __init__(self, client: Client, resource: Mapping[str, Any]) -> None:
        self._client = client
        self._http = client._http
        self.resource: dict[str, Any] = dict(resource)
        self._etag: Optional[str] = None
        self._summary: Optional[tuple[str, dict[str, Any]]] = None
        #: The ``Idempotency-Key`` the submit sent (None for a fetched study).
        self.idempotency_key: Optional[str] = None
        #: True when the server answered the submit with an earlier study.
        self.replayed = False

    def __getitem__(self, key: str) -> Any:
        return self.resource[key]

    def __repr__(self) -> str:
        return f"<Study {self.id} {self.name!r} {self.status} {self.progress}%>"

    @property
    def id(self) -> int:
        return int(self.resource["id"])

    @property
    def name(self) -> str:
        return str(self.resource.get("name", ""))

    @property
    def status(self) -> str:
        """``accepted``, ``running``, ``successful``, ``failed`` or ``dismissed``."""
        return str(self.resource.get("status", ""))

    @property
    def kind(self) -> str:
        """``"sensitivity"`` for a sensitivity study, ``"grid"`` otherwise (the
        resource of a grid study has no ``kind``)."""
        return str(self.resource.get("kind", "grid"))

    @property
    def progress(self) -> int:
        return int(self.resource.get("progress", 0))

    @property
    def iterations_done(self) -> int:
        return int(self.resource.get("iterations_done", 0))

    @property
    def iterations_total(self) -> int:
        return int(self.resource.get("iterations_total", 0))

    @property
    def error(self) -> Optional[str]:
        return self.resource.get("error")

    @property
    def finished(self) -> bool:
        """True once the study will change no more."""
        return self.status not in ACTIVE_STATUSES

    def _path(self, tail: str = "") -> str:
        return f"/api/v1/studies/{self.id}{tail}"

    # -- following it -------------------------------------------------------

    def refresh(self) -> "Study":
        """``GET /api/v1/studies/{id}`` (with ``If-None-Match``: a ``304``
        leaves it as it was); returns the study itself."""
        headers = {"If-None-Match": self._etag} if self._etag else None
        resp = self._http.request("GET", self._path(), headers=headers, ok=(200, 304))
        if resp.status == 200:
            self.resource = resp.json()
            self._etag = resp.headers.get("etag")
        return self

    def wait(
        self,
        progress: bool = True,
        *,
        timeout: Optional[float] = None,
        poll_interval: float = 2.0,
    ) -> "Study":
        """Polls :meth:`refresh` (every 0.2 s at first, then less often, up to
        ``poll_interval``) until the study finishes, and returns it.

        With ``progress``, shows a bar (``tqdm`` when installed; a line on a
        terminal or in a notebook otherwise). Raises :class:`StudyFailed`
        with the server's ``error`` when the study ends ``failed`` (or
        ``dismissed``), :class:`WaitTimeout` after ``timeout`` seconds. A
        server that cannot be reached (restarting: it resumes its studies) is
        polled on for the client's ``retry_for`` seconds before
        :class:`ConnectionFailed` is raised.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        bar = Progress(f"study {self.id}", self.iterations_total) if progress else None
        pause = 0.2
        unreachable_since: Optional[float] = None
        try:
            while True:
                try:
                    self.refresh()
                    unreachable_since = None
                except ConnectionFailed:
                    # A server restarting (an upgrade, a crash) resumes its
                    # studies: keep polling for up to retry_for seconds.
                    now = time.monotonic()
                    unreachable_since = unreachable_since or now
                    if now - unreachable_since > self._http.retry_for:
                        raise
                    time.sleep(min(pause, 1.0))
                    continue
                if bar is not None:
                    bar.update(self.iterations_done, self.status)
                if self.finished:
                    break
                if deadline is not None and time.monotonic() + pause > deadline:
                    raise WaitTimeout(
                        f"study {self.id} is still {self.status} ({self.progress}%) "
                        f"after {timeout} s"
                    )
                time.sleep(pause)
                pause = min(pause * 1.5, poll_interval)
        finally:
            if bar is not None:
                bar.close()
        if self.status != "successful":
            raise StudyFailed(self, self.status, self.error)
        return self

    def cancel(self, purge: bool = False) -> "Study":
        """``DELETE /api/v1/studies/{id}`` (``?purge=true`` also deletes its
        records): the study becomes ``dismissed`` within one chunk, keeping
        what was computed. A finished study raises :class:`Conflict` (unless
        it is already ``dismissed``, or ``purge``), another owner's
        :class:`AuthError`. Returns the study itself."""
        query = {"purge": True} if purge else None
        try:
            resp = self._http.request("DELETE", self._path(), query=query)
        except Conflict:
            # A retried cancel whose first attempt got through finds it dismissed.
            self.refresh()
            if self.status == "dismissed":
                return self
            raise
        self.resource = resp.json()
        self._summary = None
        return self

    # -- results ------------------------------------------------------------

    def summary(self) -> dict[str, Any]:
        """``GET /api/v1/studies/{id}/summary``: the summary document
        (``platoonlab.summary/1``, docs/summary.md), equal to ``platoonlab
        run --json`` once the study is successful, ``"partial": true`` before.
        Asked again, it is sent with ``If-None-Match`` and a ``304`` reuses
        the document already read."""
        headers = {"If-None-Match": self._summary[0]} if self._summary else None
        resp = self._http.request("GET", self._path("/summary"), headers=headers, ok=(200, 304))
        if resp.status == 304 and self._summary:
            return self._summary[1]
        doc = resp.json()
        etag = resp.headers.get("etag")
        self._summary = (etag, doc) if etag else None
        return doc

    def points(self, summary: Optional[Mapping[str, Any]] = None) -> Table:
        """The summary's points (:meth:`summary`, or the one given), one row
        per (algorithm, MPR) point in the study's order, every member a
        column by :func:`platoonlab.tables.flatten`: ``crash_rate``,
        ``crash_rate_ci95.lo``/``.hi``, ``any_crash_probability``,
        ``energy_loss_per_crash_kj.mean``, ``min_ttc_s.p5``, ... and whatever
        a newer server adds. Lists of objects (``by_car``) are
        :meth:`point_table`'s."""
        doc = summary if summary is not None else self.summary()
        return tables.to_table([tables.flatten(p) for p in doc.get("points", [])])

    def point_table(self, member: str, summary: Optional[Mapping[str, Any]] = None) -> Table:
        """A list of objects of each point as one table (``"by_car"``: one
        row per point and car with its crashes, probability and ``ci95.lo``/
        ``.hi``), each row led by its point: ``point`` (its index in the
        summary), and the point's ``algorithm``, ``mpr``, other text members
        and members named ``sweep*``."""
        doc = summary if summary is not None else self.summary()
        rows = []
        for index, p in enumerate(doc.get("points", [])):
            key: dict[str, Any] = {"point": index}
            for k, v in p.items():
                if k == "mpr" or isinstance(v, str):
                    key[k] = v
                elif str(k).startswith("sweep"):
                    key.update(tables.flatten({k: v}))
            for item in p.get(member) or []:
                if isinstance(item, Mapping):
                    rows.append({**key, **tables.flatten(item)})
        return tables.to_table(rows)

    def by_car(self, summary: Optional[Mapping[str, Any]] = None) -> Table:
        """``point_table("by_car")``: crashes by car position per point."""
        return self.point_table("by_car", summary)

    def _record_query(
        self, algorithm: Optional[str], mpr: Optional[float], filters: Mapping[str, Any]
    ) -> dict[str, Any]:
        return {"algorithm": algorithm, "mpr": mpr, **filters}

    def _csv(self, kind: str, schema: str, query: dict[str, Any]) -> Table:
        types = tables.column_types(self._client.openapi(), schema)
        query = {**query, "format": "csv"}
        return self._http.stream(
            "GET", self._path(f"/{kind}"), lambda text: tables.read_csv(text, types), query=query
        )

    def iterations(
        self, algorithm: Optional[str] = None, mpr: Optional[float] = None, **filters: Any
    ) -> Table:
        """``GET /api/v1/studies/{id}/iterations?algorithm=&mpr=&format=csv``:
        every per-iteration record (of one algorithm and/or MPR when given;
        other query filters a server knows pass as keyword arguments), streamed
        as CSV into a table in (algorithm, MPR, iteration) order, each column
        typed as the server's OpenAPI schema ``Iteration`` says."""
        return self._csv("iterations", "Iteration", self._record_query(algorithm, mpr, filters))

    def crashes(
        self, algorithm: Optional[str] = None, mpr: Optional[float] = None, **filters: Any
    ) -> Table:
        """``GET /api/v1/studies/{id}/crashes?algorithm=&mpr=&format=csv``:
        every recorded crash, as :meth:`iterations` (schema ``Crash``)."""
        return self._csv("crashes", "Crash", self._record_query(algorithm, mpr, filters))

    def records(
        self,
        kind: str = "iterations",
        algorithm: Optional[str] = None,
        mpr: Optional[float] = None,
        *,
        page_size: int = 1000,
        **filters: Any,
    ) -> Iterator[dict[str, Any]]:
        """``GET /api/v1/studies/{id}/<kind>?algorithm=&mpr=&limit=`` (``kind``
        ``iterations`` or ``crashes``), then each page's ``next`` link: the
        records as JSON objects, one page (1-1000) at a time, as the
        iteration goes."""
        path: Optional[str] = self._path(f"/{kind}")
        query: Optional[dict[str, Any]] = {
            **self._record_query(algorithm, mpr, filters),
            "limit": page_size,
        }
        while path:
            page = self._http.request("GET", path, query=query).json()
            yield from page.get(kind, [])
            path, query = page.get("next"), None

    def trajectory(self, algorithm: str, mpr: float, iteration: int) -> Trajectory:
        """``GET /api/v1/studies/{id}/trajectory?algorithm=&mpr=&iteration=``:
        one iteration simulated again (as ``platoonlab trace``), every car at
        every step. A ``503`` (every trajectory worker busy) is retried after
        its ``Retry-After``."""
        doc = self._http.request(
            "GET",
            self._path("/trajectory"),
            query={"algorithm": algorithm, "mpr": mpr, "iteration": iteration},
        ).json()
        samples = tables.to_table(doc.get("samples", []))
        # An iteration without a crash still has the table's columns.
        crash_columns = tables.required_members(self._client.openapi(), "Crash")
        crashes = tables.to_table(doc.get("crashes", []), crash_columns)
        meta = {k: v for k, v in doc.items() if k not in ("samples", "crashes")}
        return Trajectory(meta, samples, crashes)

    def compare(self, a: str, b: str, metric: str = "crash_rate") -> dict[str, Any]:
        """``GET /api/v1/studies/{id}/compare?a=&b=&metric=``: the paired
        difference a - b of two points of the study (``"SD@0.5"``, with sweep
        values ``"SD@0.5@hv.reaction_time_s.mean=1.2"``; :func:`point_name`
        builds them) over the iterations both have: ``{"difference", "ci95",
        "p", "n", ...}``. ``metric``: ``crash_rate``,
        ``any_crash_probability``, ``mean_crashes_per_iteration``,
        ``mean_energy_loss_per_iteration_kj`` or ``energy_loss_per_crash_kj``."""
        return self._http.request(
            "GET", self._path("/compare"), query={"a": a, "b": b, "metric": metric}
        ).json()

    def differences(
        self,
        baseline: str,
        metric: str = "crash_rate",
        algorithm: Optional[str] = None,
        mpr: Optional[float] = None,
        **sweep: Any,
    ) -> dict[str, Any]:
        """``GET /api/v1/studies/{id}/differences?baseline=&metric=``: every
        point's paired difference to one ``baseline`` point (named as for
        :meth:`compare`) in one request: ``{"baseline", "metric", "points":
        [{"point", "algorithm", "mpr", "sweep", "n", "difference", "ci95",
        "p"}, ...]}``, each entry what :meth:`compare` answers for that point
        and the baseline. ``algorithm``, ``mpr`` and ``sweep.KEY=value``
        keywords (``**{"sweep.hv.reaction_time_s.mean": 1.2}``) keep only the
        points they name."""
        query = {"baseline": baseline, "metric": metric}
        query.update(self._record_query(algorithm, mpr, sweep))
        return self._http.request("GET", self._path("/differences"), query=query).json()

    def sensitivity(self) -> dict[str, Any]:
        """``GET /api/v1/studies/{id}/sensitivity``: a sensitivity study's
        document (``platoonlab.sensitivity/1``, as ``platoonlab sensitivity``
        writes it), ``"partial": true`` while it runs; :class:`NotFound` for a
        study that is not a sensitivity study."""
        return self._http.request("GET", self._path("/sensitivity")).json()

    def sensitivity_table(self, document: Optional[Mapping[str, Any]] = None) -> Table:
        """The sensitivity document (:meth:`sensitivity`, or the one given) as
        a table, one row per key and side that moved: ``key``, ``unit``,
        ``base``, ``side`` (``down``/``up``), ``value``, and per metric
        (``crash_rate``, ``mean_energy_loss_per_iteration_kj``) its
        ``.difference``, ``.ci95.lo``/``.hi``, ``.p`` and ``.n``."""
        return sensitivity_rows(document if document is not None else self.sensitivity())

    def claims_document(self) -> dict[str, Any]:
        """``GET /api/v1/studies/{id}/claims``: the paper's claims checked on
        the study (``platoonlab.claims/1``); :class:`Conflict` unless it is
        successful; the moment before they are stored (``503``) is waited out."""
        return self._http.request("GET", self._path("/claims")).json()

    def claims(self) -> Table:
        """The claims (:meth:`claims_document`) as a table, one row per claim:
        ``id``, ``text``, ``source``, ``metric``, ``verdict``,
        ``evidence.summary``, ``readings.<reading>.verdict``, ... (every
        member, flattened; lists kept as values)."""
        doc = self.claims_document()
        return tables.to_table(
            [tables.flatten(c, keep_object_lists=True) for c in doc.get("claims", [])]
        )



SENSITIVITY_METRICS = ("crash_rate", "mean_energy_loss_per_iteration_kj")


def sensitivity_rows(document: Mapping[str, Any]) -> Table:
    """A ``platoonlab.sensitivity/1`` document as a table (see
    :meth:`Study.sensitivity_table`)."""
    out = []
    for p in document.get("parameters", []):
        for side in ("down", "up"):
            moved = p.get(side)
            if not isinstance(moved, Mapping):
                continue
            row: dict[str, Any] = {
                "key": p.get("key"),
                "unit": p.get("unit"),
                "base": p.get("base"),
                "side": side,
                "value": moved.get("value"),
            }
            for metric in SENSITIVITY_METRICS:
                e = moved.get(metric) or {}
                ci = e.get("ci95") or [None, None]
                row[f"{metric}.difference"] = e.get("difference")
                row[f"{metric}.ci95.lo"] = ci[0]
                row[f"{metric}.ci95.hi"] = ci[1]
                row[f"{metric}.p"] = e.get("p")
                row[f"{metric}.n"] = e.get("n")
            out.append(row)
    return tables.to_table(out)


def plot_tornado(document: Mapping[str, Any], metric: str = "crash_rate", ax: Any = None) -> Any:
    """A tornado chart of a sensitivity document with matplotlib: per key a
    bar from the base to the down change (blue) and one to the up change
    (red) of ``metric``, the largest on top, the 95 % CIs as lines. Draws on
    ``ax`` (a new figure's when None) and returns it."""
    if metric not in SENSITIVITY_METRICS:
        raise ValueError(f"metric {metric!r}: one of {', '.join(SENSITIVITY_METRICS)}")
    import matplotlib.pyplot as plt  # only here: the client does not need it

    bars = []
    for p in document.get("parameters", []):
        sides = {}
        lo, hi = 0.0, 0.0
        for side in ("down", "up"):
            moved = p.get(side)
            if isinstance(moved, Mapping) and (moved.get(metric) or {}).get("difference") is not None:
                e = moved[metric]
                sides[side] = e["difference"]
                lo, hi = min(lo, e["ci95"][0]), max(hi, e["ci95"][1])
        size = max([abs(v) for v in sides.values()] or [0.0])
        bars.append((size, str(p.get("key")), sides, lo, hi))
    bars.sort(key=lambda b: -b[0])
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 0.45 * max(len(bars), 1) + 1))
    for i, (_, key, sides, lo, hi) in enumerate(reversed(bars)):
        for side, colour in (("down", "#4c78a8"), ("up", "#e45756")):
            if side in sides:
                ax.barh(i, sides[side], color=colour, height=0.6, label=side if i == 0 else None)
        ax.hlines(i - 0.35, lo, hi, color="#333", linewidth=1)
    ax.set_yticks(range(len(bars)))
    ax.set_yticklabels([b[1] for b in reversed(bars)])
    ax.axvline(0, color="black", linewidth=0.8)
    ax.set_xlabel(f"change of {metric} against the base")
    ax.set_title(
        f"{document.get('algorithm')} at MPR {document.get('mpr')}: sensitivity"
        + (" (partial)" if document.get("partial") else "")
    )
    return ax
