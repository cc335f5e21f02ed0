"""The one HTTP path of the package: standard library only (http.client).

Every request goes through :meth:`Transport.request`, which

* sends ``Authorization: Bearer <token>`` when there is a token, and
  ``Accept-Encoding: gzip`` (the server compresses JSON and CSV of 1 KiB or
  more at level 1), and decompresses the answer;
* keeps one kept-alive connection (the server closes idle ones after 2 s; a
  request that finds its reused connection closed is sent again on a new one);
* retries an answer with ``Retry-After`` (``503``; ``429`` when the server sends
  one) after the time it names, and a dropped connection (reset, closed
  before the answer) a few times, both within ``retry_for`` seconds in all,
  with the same headers and body: a submit keeps its ``Idempotency-Key``, so a
  retried submit never makes two studies;
* turns a problem+json answer into an exception of :mod:`platoonlab.errors`,
  and a refused connection into :class:`~platoonlab.errors.ConnectionFailed`
  naming the URL.
"""

from __future__ import annotations

import email.utils
import gzip
import http.client
import io
import json
import socket
import ssl
import threading
import time
import urllib.parse
import zlib
from dataclasses import dataclass, field
from typing import IO, Any, Callable, Mapping, Optional, TypeVar

from .errors import ApiError, ConnectionFailed, error_from_problem

T = TypeVar("T")

# Failures after which the request can be sent again: the connection went away
# before a whole answer arrived.
_DROPPED = (
    http.client.RemoteDisconnected,
    http.client.IncompleteRead,
    http.client.BadStatusLine,
    ConnectionResetError,
    ConnectionAbortedError,
    BrokenPipeError,
    EOFError,
    zlib.error,
)

_MAX_DROPS = 4  # dropped connections retried per request (within retry_for)


@dataclass
class Response:
    """A whole answer: status, headers (names in lower case) and body bytes."""

    status: int
    headers: dict[str, str]
    body: bytes
    url: str

    def json(self) -> Any:
        """The body parsed as JSON."""
        return json.loads(self.body)


@dataclass
class _Attempt:
    """State of one logical request across its retries."""

    deadline: float
    drops: int = 0
    waited: float = 0.0
    history: list[str] = field(default_factory=list)


def _retry_after_s(value: Optional[str]) -> Optional[float]:
    """Seconds named by a ``Retry-After`` header (delta-seconds or a date)."""
    if value is None:
        return None
    value = value.strip()
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())


def _problem_of(body: bytes, status: int, reason: str) -> dict[str, Any]:
    """The problem document of an error answer; a body that is not one (a
    proxy's HTML page) becomes a problem with its text as the detail."""
    try:
        doc = json.loads(body)
        if isinstance(doc, dict):
            return doc
    except ValueError:
        pass
    text = body.decode("utf-8", "replace").strip()
    return {"title": reason, "status": status, "detail": text[:500]}


class Transport:
    """HTTP to one server: ``base_url`` like ``http://127.0.0.1:8080`` or
    ``https://lab.example/platoonlab`` (a path prefix is kept in front of every
    API path, and of the ``next`` links the server sends)."""

    def __init__(
        self,
        base_url: str,
        token: Optional[str],
        *,
        timeout: float,
        retry_for: float,
        user_agent: str,
        ssl_context: Optional[ssl.SSLContext] = None,
    ) -> None:
        parts = urllib.parse.urlsplit(base_url)
        if parts.scheme not in ("http", "https") or not parts.hostname:
            raise ValueError(
                f"url {base_url!r} is not an http:// or https:// address "
                "(e.g. http://127.0.0.1:8080)"
            )
        self.scheme = parts.scheme
        self.host = parts.hostname
        self.port = parts.port or (443 if parts.scheme == "https" else 80)
        self.prefix = parts.path.rstrip("/")
        netloc = parts.netloc.rsplit("@", 1)[-1]
        self.base_url = f"{parts.scheme}://{netloc}{self.prefix}"
        self.token = token
        self.timeout = timeout
        self.retry_for = retry_for
        self.user_agent = user_agent
        self.ssl_context = ssl_context
        self._lock = threading.Lock()
        self._conn: Optional[http.client.HTTPConnection] = None

    # -- addresses --------------------------------------------------------

    def target(self, path: str, query: Optional[Mapping[str, Any]] = None) -> str:
        """The request target for an API path (``/api/v1/...``) or a ``next``
        link, with the prefix and the query (``None`` values left out)."""
        if path.startswith(("http://", "https://")):
            parts = urllib.parse.urlsplit(path)
            path = parts.path + (f"?{parts.query}" if parts.query else "")
            if self.prefix and path.startswith(self.prefix + "/"):
                path = path[len(self.prefix) :]
        target = self.prefix + path
        if query:
            items = [(k, _query_value(v)) for k, v in query.items() if v is not None]
            if items:
                sep = "&" if "?" in target else "?"
                target += sep + urllib.parse.urlencode(items)
        return target

    def url_of(self, target: str) -> str:
        """The absolute URL of a request target (for messages)."""
        netloc = self.base_url.split("://", 1)[1].split("/", 1)[0]
        return f"{self.scheme}://{netloc}{target}"

    # -- connections ------------------------------------------------------

    def _new_connection(self) -> http.client.HTTPConnection:
        if self.scheme == "https":
            return http.client.HTTPSConnection(
                self.host, self.port, timeout=self.timeout, context=self.ssl_context
            )
        return http.client.HTTPConnection(self.host, self.port, timeout=self.timeout)

    def close(self) -> None:
        """Closes the kept-alive connection (a later request opens another)."""
        with self._lock:
            if self._conn is not None:
                self._conn.close()
                self._conn = None

    def _headers(self, extra: Optional[Mapping[str, str]], body: Optional[bytes]) -> dict[str, str]:
        h = {
            "Accept": "application/json, application/problem+json, text/csv",
            "Accept-Encoding": "gzip",
            "User-Agent": self.user_agent,
        }
        if self.token:
            h["Authorization"] = f"Bearer {self.token}"
        if body is not None:
            h["Content-Type"] = "application/json"
        if extra:
            h.update(extra)
        return h

    # -- requests ---------------------------------------------------------

    def request(
        self,
        method: str,
        path: str,
        *,
        query: Optional[Mapping[str, Any]] = None,
        body: Any = None,
        headers: Optional[Mapping[str, str]] = None,
        ok: tuple[int, ...] = (200,),
    ) -> Response:
        """Sends one request (with its retries) and returns the whole answer.

        ``body`` is sent as JSON. An answer whose status is not in ``ok`` is
        raised as the :mod:`~platoonlab.errors` exception of its status.
        """
        target = self.target(path, query)
        data = None if body is None else json.dumps(body, default=_json_default).encode("utf-8")
        hdrs = self._headers(headers, data)

        def once(conn: http.client.HTTPConnection) -> Response:
            conn.request(method, target, body=data, headers=hdrs)
            resp = conn.getresponse()
            raw = resp.read()
            if resp.getheader("Content-Encoding", "").lower() == "gzip":
                raw = gzip.decompress(raw)
            if resp.will_close:
                conn.close()
            return Response(
                resp.status,
                {k.lower(): v for k, v in resp.getheaders()},
                raw,
                self.url_of(target),
            )

        return self._with_retries(method, target, ok, once, shared=True)

    def stream(
        self,
        method: str,
        path: str,
        consume: Callable[[IO[str]], T],
        *,
        query: Optional[Mapping[str, Any]] = None,
    ) -> T:
        """Sends a GET on a connection of its own and hands the answer's text
        (decompressed, UTF-8) to ``consume`` while it arrives; a connection
        dropped before ``consume`` returned sends the request again (within the
        retries), and ``consume`` starts over."""
        target = self.target(path, query)
        hdrs = self._headers(None, None)
        holder: dict[str, T] = {}

        def once(conn: http.client.HTTPConnection) -> Response:
            conn.request(method, target, headers=hdrs)
            resp = conn.getresponse()
            headers = {k.lower(): v for k, v in resp.getheaders()}
            if resp.status != 200:
                return Response(resp.status, headers, resp.read(), self.url_of(target))
            source: IO[bytes] = resp  # type: ignore[assignment]
            if headers.get("content-encoding", "").lower() == "gzip":
                source = gzip.GzipFile(fileobj=resp)  # type: ignore[arg-type]
            text = io.TextIOWrapper(source, encoding="utf-8", newline="")
            holder["value"] = consume(text)
            return Response(200, headers, b"", self.url_of(target))

        self._with_retries(method, target, (200,), once, shared=False)
        return holder["value"]

    def _with_retries(
        self,
        method: str,
        target: str,
        ok: tuple[int, ...],
        once: Callable[[http.client.HTTPConnection], Response],
        *,
        shared: bool,
    ) -> Response:
        attempt = _Attempt(deadline=time.monotonic() + self.retry_for)
        url = self.url_of(target)
        while True:
            try:
                resp = self._send(once, shared)
            except ConnectionRefusedError as e:
                raise ConnectionFailed(
                    method,
                    url,
                    f"connection refused ({e.strerror or e}): is `platoonlab serve` "
                    "listening there?",
                ) from None
            except socket.gaierror as e:
                raise ConnectionFailed(method, url, f"unknown host {self.host!r} ({e})") from None
            except ssl.SSLCertVerificationError as e:
                raise ConnectionFailed(method, url, f"TLS: {e.verify_message or e}") from None
            except _DROPPED + (socket.timeout, OSError) as e:  # type: ignore[misc]
                attempt.drops += 1
                reason = f"{type(e).__name__}: {e}" if str(e) else type(e).__name__
                attempt.history.append(reason)
                pause = min(2.0, 0.1 * 2 ** (attempt.drops - 1))
                if attempt.drops > _MAX_DROPS or time.monotonic() + pause > attempt.deadline:
                    raise ConnectionFailed(
                        method,
                        url,
                        f"the connection failed {attempt.drops} times ({'; '.join(attempt.history)})",
                    ) from None
                time.sleep(pause)
                continue
            if resp.status in ok:
                return resp
            wait = _retry_after_s(resp.headers.get("retry-after"))
            if (
                resp.status in (429, 503)
                and wait is not None
                and time.monotonic() + wait <= attempt.deadline
            ):
                attempt.waited += wait
                time.sleep(max(wait, 0.05))
                continue
            raise self._error(resp, method)

    def _send(
        self, once: Callable[[http.client.HTTPConnection], Response], shared: bool
    ) -> Response:
        if not shared:
            conn = self._new_connection()
            try:
                return once(conn)
            finally:
                conn.close()
        with self._lock:
            reused = self._conn is not None
            if self._conn is None:
                self._conn = self._new_connection()
            try:
                return once(self._conn)
            except _DROPPED + (OSError,) as e:  # type: ignore[misc]
                self._conn.close()
                self._conn = None
                if not reused or isinstance(e, (ConnectionRefusedError, socket.timeout)):
                    raise
            # A kept-alive connection the server had closed while idle: the
            # request did not reach it; once more on a new connection.
            self._conn = self._new_connection()
            try:
                return once(self._conn)
            except BaseException:
                self._conn.close()
                self._conn = None
                raise

    def _error(self, resp: Response, method: str) -> ApiError:
        reason = http.client.responses.get(resp.status, "")
        problem = _problem_of(resp.body, resp.status, reason)
        return error_from_problem(
            resp.status,
            problem,
            method=method,
            url=resp.url,
            request_id=resp.headers.get("x-request-id"),
        )


def _query_value(v: Any) -> str:
    """A query value as the server reads it (booleans as true/false, numbers
    the shortest way that reads back)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return float.__repr__(float(v))  # also for numpy's float64
    return str(v)


def _json_default(v: Any) -> Any:
    """numpy scalars and arrays in a request body, as plain numbers and lists."""
    if hasattr(v, "tolist"):
        return v.tolist()
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"{type(v).__name__} {v!r} cannot be sent as JSON")
