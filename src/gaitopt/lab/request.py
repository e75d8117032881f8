"""One trial the run asks the robot for, and the JSON file a gait engine loads.

The file (``gaitopt robot next`` writes it; :data:`FORMAT` names its version)::

    {
      "format": "gaitopt-trial/1",
      "run": "jupp",                 the run's name
      "trial": 1,                    1-based; the store's trial_index is trial - 1
      "attempt": 1,                  1 + how often this trial was discarded
      "budget_trials": 1000,
      "d_exp_m": 3.0,                walk this far (metres) ...
      "heading_deg": 0.0,            ... along this direction of the tracker's frame
      "seed": 123456789,             for simulators; a real robot ignores it
      "params": {"psi": 1.6, ...},   all 13 gait parameters of Table I, physical units
      "units": {"psi": "Hz", ...},
      "searched": ["psi", ...],      the ones the optimiser changes
      "x": [0.33, ...],              the normalised vector of "searched" (for the record)
      "issued_utc": "2026-12-12T08:00:00Z"
    }

Every value in ``params`` lies inside its range of Table I (``gaitopt params``):
:func:`make_request` refuses to build a request otherwise. The session rounds each to
12 significant digits (``Session.gait``), so the file says 0.3, not 0.30000000000000004.

A run with its own declared parameters (``[[configuration.parameter]]``,
:mod:`gaitopt.space`) sends those instead: ``params`` and ``units`` hold the declared
names (fixed ones too), each value inside its declared range, and a further entry
``"space"`` the declaration itself (``name``, ``unit``, ``low``, ``high``,
``default``, ``log``, ``fixed`` of each parameter).
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitopt.outputs import atomic_write
from gaitopt.params import PARAMETER_BY_NAME, PARAMETERS, GaitParams
from gaitopt.space import ParameterSpace, Values, space_from_json

FORMAT = "gaitopt-trial/1"


@dataclass(frozen=True)
class TrialRequest:
    """A trial to run: the gait in physical units and where it sits in the run.

    ``params`` is the paper's gait (a ``GaitParams``) or, with a declared ``space``,
    its values (``Values``); both give every value by name with ``as_dict()``.
    """

    run: str
    trial: int
    attempt: int
    budget_trials: int
    d_exp_m: float
    heading_deg: float
    seed: int
    params: GaitParams | Values
    searched: tuple[str, ...]
    x: tuple[float, ...]
    issued_utc: str
    space: ParameterSpace | None = None

    def units(self) -> dict[str, str]:
        """The unit of every value of ``params``, by name."""
        if self.space is not None:
            return self.space.units()
        values = self.params.as_dict()
        return {p.name: p.unit for p in PARAMETERS if p.name in values}

    def value_range(self, name: str) -> tuple[float, float]:
        """(low, high) of parameter ``name``, in its unit."""
        p = self.space.parameter(name) if self.space is not None else PARAMETER_BY_NAME[name]
        return p.low, p.high

    @property
    def trial_index(self) -> int:
        """0-based position in the run (the store's ``trial_index``)."""
        return self.trial - 1

    def as_json(self) -> dict[str, Any]:
        out = {
            "format": FORMAT,
            "run": self.run,
            "trial": self.trial,
            "attempt": self.attempt,
            "budget_trials": self.budget_trials,
            "d_exp_m": self.d_exp_m,
            "heading_deg": self.heading_deg,
            "seed": self.seed,
            "params": self.params.as_dict(),
            "units": self.units(),
            "searched": list(self.searched),
            "x": list(self.x),
            "issued_utc": self.issued_utc,
        }
        if self.space is not None:
            out["space"] = dataclasses.asdict(self.space)["parameters"]
        return out


def check_params(params: GaitParams | Values, space: ParameterSpace | None = None) -> None:
    """Raise ``ValueError`` unless every value is finite and inside its range.

    The ranges are Table I's, or the declared ``space``'s.
    """
    if space is not None:
        space.check_values(params.as_dict())
    elif isinstance(params, GaitParams):
        params.validate()
    else:
        raise ValueError("a request of the paper's gait needs its 13 parameters")


def make_request(**fields: Any) -> TrialRequest:
    """A :class:`TrialRequest`, its parameters checked against their ranges."""
    request = TrialRequest(**fields)
    check_params(request.params, request.space)
    return request


def from_json(data: dict[str, Any]) -> TrialRequest:
    """Read a request file's contents back. Raises ValueError for a bad file."""
    if data.get("format") != FORMAT:
        raise ValueError(f"not a {FORMAT} file (format: {data.get('format')!r})")
    params = data["params"]
    space = None
    values: GaitParams | Values
    if "space" in data:
        space = space_from_json({"parameters": data["space"]})
        values = Values(tuple((name, float(params[name])) for name in space.names))
    else:
        unknown = sorted(set(params) - set(PARAMETER_BY_NAME))
        if unknown:
            raise ValueError(f"unknown parameters {unknown}")
        values = GaitParams(**{k: float(v) for k, v in params.items()})
    return make_request(
        run=str(data["run"]),
        trial=int(data["trial"]),
        attempt=int(data["attempt"]),
        budget_trials=int(data["budget_trials"]),
        d_exp_m=float(data["d_exp_m"]),
        heading_deg=float(data["heading_deg"]),
        seed=int(data["seed"]),
        params=values,
        searched=tuple(data["searched"]),
        x=tuple(float(v) for v in data["x"]),
        issued_utc=str(data["issued_utc"]),
        space=space,
    )


def write_json(request: TrialRequest, path: Path | str) -> Path:
    """Write the request file atomically (a reader never sees half a file, a failure
    leaves none); its folder must exist."""
    path = Path(path)
    text = json.dumps(request.as_json(), indent=2) + "\n"
    with atomic_write(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    return path


def read_json(path: Path | str) -> TrialRequest:
    """:func:`from_json` of a file."""
    return from_json(json.loads(Path(path).read_text(encoding="utf-8")))


def retire_request_file(path: Path | str, run: str, pending: tuple[int, int] | None) -> bool:
    """Remove the request file at ``path`` once it is answered, so that nothing watching
    it walks the same gait twice.

    The file is removed when it holds a request of ``run`` other than the one now
    pending (``pending``: its (trial, attempt); None when the run is finished): after
    a record (the trial moved on), a discard (the attempt did) or a void (the run went
    back to an earlier trial). A missing file, one of another run and one that is not
    a request file are left alone.

    Returns:
        True if the file was removed.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("run") != run:
        return False
    if pending is not None and (data.get("trial"), data.get("attempt")) == pending:
        return False
    try:
        path.unlink()
    except FileNotFoundError:
        return False
    return True
