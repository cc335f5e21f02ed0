"""PlatoonLab's Python client: studies on a ``platoonlab serve`` server from a
script or a notebook.

>>> import platoonlab
>>> study = platoonlab.Client("http://127.0.0.1:8080").submit(
...     algorithms=["SD", "DB", "SMC"], mpr="0:1:0.1", iterations=1000).wait()
>>> study.points()            # one row per (algorithm, MPR) point, with the CIs

docs/python.md is the guide; every method's docstring says what it sends.
"""

from .client import (
    DEFAULT_URL,
    Client,
    Study,
    Trajectory,
    __version__,
    plot_tornado,
    point_name,
    sensitivity_rows,
)
from .errors import (
    AdmissionError,
    ApiError,
    AuthError,
    Conflict,
    ConnectionFailed,
    NotFound,
    PlatoonLabError,
    QuotaError,
    ServerError,
    ServiceUnavailable,
    StudyFailed,
    ValidationError,
    WaitTimeout,
)
from .tables import Table, have_pandas

__all__ = [
    "Client",
    "Study",
    "Trajectory",
    "Table",
    "DEFAULT_URL",
    "have_pandas",
    "point_name",
    "sensitivity_rows",
    "plot_tornado",
    "__version__",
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
]
