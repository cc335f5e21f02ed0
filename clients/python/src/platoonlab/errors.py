"""Exceptions: every problem+json answer of the server becomes one of these.

The server answers every error as ``application/problem+json`` (RFC 9457,
docs/api.md "Errors"): ``title``, ``status``, ``detail`` and, for a bad
request, ``errors`` (each bad field with its message, which names the value and
the valid range); a ``422`` for cost also carries ``limits`` (the prediction and
the server's limit). :func:`error_from_problem` maps a status to a class:

======  ==========================================================
400     :class:`ValidationError`
401/403 :class:`AuthError`
404     :class:`NotFound`
409     :class:`Conflict` (also a reused ``Idempotency-Key``, 422)
422     :class:`AdmissionError` (a study beyond a cost limit)
429     :class:`QuotaError`
503     :class:`ServiceUnavailable` (after the retries ran out)
other   :class:`ApiError` (5xx: :class:`ServerError`)
======  ==========================================================
"""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence

__all__ = [
    "PlatoonLabError",
    "ConnectionFailed",
    "ApiError",
    "ValidationError",
    "AdmissionError",
    "QuotaError",
    "AuthError",
    "NotFound",
    "Conflict",
    "ServerError",
    "ServiceUnavailable",
    "StudyFailed",
    "WaitTimeout",
    "error_from_problem",
]


class PlatoonLabError(Exception):
    """The base of every exception this package raises."""


class ConnectionFailed(PlatoonLabError, ConnectionError):
    """The server could not be reached (refused, reset, no answer).

    ``url`` is the address that was tried, ``method`` the request's method.
    """

    def __init__(self, method: str, url: str, reason: str) -> None:
        self.method = method
        self.url = url
        self.reason = reason
        super().__init__(f"{method} {url}: {reason}")


class ApiError(PlatoonLabError):
    """An error answer of the server (any 4xx or 5xx).

    Attributes: ``status`` (the HTTP status), ``title`` and ``detail`` (the
    server's words), ``errors`` (a list of ``{"field", "message"}``),
    ``problem`` (the whole problem document, so that members added by later
    servers are not lost), ``method`` and ``url`` of the request, and
    ``request_id`` (the ``X-Request-Id`` the server logged it under).
    """

    def __init__(
        self,
        status: int,
        problem: Mapping[str, Any],
        *,
        method: str = "",
        url: str = "",
        request_id: Optional[str] = None,
    ) -> None:
        self.status = status
        self.problem: dict[str, Any] = dict(problem)
        self.title: str = str(problem.get("title", ""))
        self.detail: str = str(problem.get("detail", ""))
        errors = problem.get("errors")
        self.errors: list[dict[str, Any]] = (
            [dict(e) for e in errors if isinstance(e, Mapping)]
            if isinstance(errors, list)
            else []
        )
        self.method = method
        self.url = url
        self.request_id = request_id or problem.get("request_id")
        super().__init__(self._message())

    @property
    def field(self) -> Optional[str]:
        """The first offending field (``mpr.step``, ``params.<key>``, ...)."""
        return str(self.errors[0].get("field")) if self.errors else None

    @property
    def fields(self) -> list[str]:
        """Every offending field, in the server's order."""
        return [str(e.get("field")) for e in self.errors]

    def _message(self) -> str:
        head = f"{self.status} {self.title}".strip()
        text = f"{head}: {self.detail}" if self.detail else head
        extra = [
            f"{e.get('field')}: {e.get('message')}" for e in self.errors[1:]
        ]
        if extra:
            text += " (also " + "; ".join(extra) + ")"
        if self.method and self.url:
            text += f" [{self.method} {self.url}]"
        return text


class ValidationError(ApiError):
    """400: the request has invalid fields; ``errors`` lists each of them with
    the value and the valid range, ``field`` is the first."""


class AdmissionError(ApiError):
    """422: the study is well formed but beyond a limit of the server's cost
    model. ``limits`` lists each exceeded limit as the server gives it
    (``limit``, ``parameters``, ``predicted``, ``allowed``); ``limit``,
    ``parameters``, ``predicted`` and ``allowed`` are those of the first."""

    def __init__(self, status: int, problem: Mapping[str, Any], **kw: Any) -> None:
        super().__init__(status, problem, **kw)
        limits = problem.get("limits")
        self.limits: list[dict[str, Any]] = (
            [dict(x) for x in limits if isinstance(x, Mapping)]
            if isinstance(limits, list)
            else []
        )
        first = self.limits[0] if self.limits else {}
        self.limit: Optional[str] = first.get("limit")
        self.parameters: Optional[str] = first.get("parameters")
        self.predicted: Optional[float] = first.get("predicted")
        self.allowed: Optional[float] = first.get("allowed")


class QuotaError(ApiError):
    """429: a quota of the user (iterations per study, active studies); the
    ``detail`` names the quota and the figures. Raised at once when the
    server gives no ``Retry-After``; otherwise after the retries ran out."""


class AuthError(ApiError):
    """401 (no or a wrong token: pass ``token=`` or set ``PLATOONLAB_TOKEN``)
    or 403 (only a study's owner or an admin may cancel it)."""


class NotFound(ApiError):
    """404: no such study (or path)."""


class Conflict(ApiError):
    """409 (e.g. cancelling a finished study, the claims of one that is not
    successful), and the 422 of an ``Idempotency-Key`` that was used for a
    different request."""


class ServerError(ApiError):
    """5xx: the server failed; ``request_id`` names its log line."""


class ServiceUnavailable(ServerError):
    """503 still answered when the bounded retry time ran out (storage fault,
    shutdown, every trajectory worker busy, too many connections)."""


class StudyFailed(PlatoonLabError):
    """:meth:`Study.wait` found the study ``failed`` (or ``dismissed``).

    ``study`` is the :class:`~platoonlab.Study`, ``status`` its status and
    ``error`` the server's story of the failure (``None`` for a cancel).
    """

    def __init__(self, study: Any, status: str, error: Optional[str]) -> None:
        self.study = study
        self.status = status
        self.error = error
        what = f"study {getattr(study, 'id', '?')} is {status}"
        super().__init__(f"{what}: {error}" if error else what)


class WaitTimeout(PlatoonLabError, TimeoutError):
    """:meth:`Study.wait` ran out of its ``timeout``; the study goes on."""


def error_from_problem(
    status: int,
    problem: Mapping[str, Any],
    *,
    method: str = "",
    url: str = "",
    request_id: Optional[str] = None,
) -> ApiError:
    """The exception for an error answer with ``status`` and its parsed body."""
    kw: dict[str, Any] = {"method": method, "url": url, "request_id": request_id}
    cls: type[ApiError]
    if status == 400:
        cls = ValidationError
    elif status in (401, 403):
        cls = AuthError
    elif status == 404:
        cls = NotFound
    elif status == 409:
        cls = Conflict
    elif status == 422:
        limits: Sequence[Any] = problem.get("limits") or []
        if limits:
            cls = AdmissionError
        elif "Idempotency-Key" in str(problem.get("detail", "")):
            cls = Conflict
        else:
            cls = AdmissionError
    elif status == 429:
        cls = QuotaError
    elif status == 503:
        cls = ServiceUnavailable
    elif status >= 500:
        cls = ServerError
    else:
        cls = ApiError
    return cls(status, problem, **kw)
