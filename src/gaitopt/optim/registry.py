"""Names -> optimisers: the one factory the experiment engine and the CLI call.

>>> opt = create("pgrl", n_dims=8, budget=1000, seed=1, preset="pgrl2", eta_min=0.2)

Methods and their presets (``presets()``):

========== ====================================================================
pgrl       pgrl (plain Kohl & Stone), pgrl-ss, pgrl-as, pgrl-ss-as, pgrl1,
           pgrl2 (default)
pso        pso1, pso2 (default)
race-cma   race-cma (default), race-cma-plain (no fall model), race-cma-norace,
           race-cma2 (the successor: wider first step, slower mean, radial falls),
           race-cma3 (race-cma2 with mirrored candidates),
           race-cma4 (race-cma3 with the fall model read nearer the mean early),
           race-cma5 (race-cma4 with a wider first step, narrowed where it falls),
           race-cma6 (race-cma5 with candidates clipped onto the box's walls),
           race-cma7 (race-cma6 with a shorter race below 800 trials)
random     -
cmaes      - (peers extra)
optuna-tpe - (peers extra)
optuna-gp  - (peers extra, needs torch)
nevergrad  - (peers extra)
========== ====================================================================

``**settings`` override fields of the preset's settings dataclass (paper names:
``eta_max``, ``eta_min``, ``g``, ``B``, ``eps``, ``nu``, ``M``, ``J``, ``w``,
``c1``, ``c2``, ``tau`` ...). Unknown methods, presets or settings raise
ValueError listing the known ones.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from gaitopt.names import unknown as unknown_name
from gaitopt.optim import peers, pgrl, pso, race_cma, random_search
from gaitopt.optim.base import Optimizer, check_positive_int, check_unit_vector


@dataclasses.dataclass(frozen=True)
class _Method:
    settings_cls: type
    presets: dict[str, Any]
    default_preset: str | None
    build: Callable[..., Optimizer]
    uses_x0: bool
    description: str


def _build_pgrl(n_dims: int, budget: int, seed: int, x0: np.ndarray | None, st: Any) -> Optimizer:
    return pgrl.PGRL(n_dims, budget=budget, seed=seed, x0=x0, settings=st)


def _build_pso(n_dims: int, budget: int, seed: int, x0: np.ndarray | None, st: Any) -> Optimizer:
    return pso.PSO(n_dims, seed=seed, settings=st, x0=x0 if st.start_spread > 0.0 else None)


def _build_race_cma(
    n_dims: int, budget: int, seed: int, x0: np.ndarray | None, st: Any
) -> Optimizer:
    return race_cma.RaceCMA(n_dims, budget=budget, seed=seed, x0=x0, settings=st)


def _build_random(n_dims: int, budget: int, seed: int, x0: np.ndarray | None, st: Any) -> Optimizer:
    return random_search.RandomSearch(
        n_dims, seed=seed, settings=st, x0=x0 if st.start_spread > 0.0 else None
    )


def _peer(cls: type[peers.PeerOptimizer]) -> Callable[..., Optimizer]:
    def build(n_dims: int, budget: int, seed: int, x0: np.ndarray | None, st: Any) -> Optimizer:
        return cls(n_dims, budget=budget, seed=seed, x0=x0, settings=st)

    return build


_METHODS: dict[str, _Method] = {
    "pgrl": _Method(
        pgrl.PGRLSettings,
        pgrl.PRESETS,
        pgrl.DEFAULT_PRESET,
        _build_pgrl,
        True,
        "PGRL with sequential sampling and adaptive step size (Kohl & Stone; Sec. VII-A)",
    ),
    "pso": _Method(
        pso.PSOSettings,
        pso.PRESETS,
        pso.DEFAULT_PRESET,
        _build_pso,
        False,
        "particle swarm with restart (Kennedy & Eberhart; Sec. VII-B)",
    ),
    "race-cma": _Method(
        race_cma.RaceCMASettings,
        race_cma.PRESETS,
        race_cma.DEFAULT_PRESET,
        _build_race_cma,
        True,
        "gaitopt's own: CMA-ES from x0, fall-aware estimates, a final race (noise-aware)",
    ),
    "random": _Method(
        random_search.RandomSearchSettings,
        {},
        None,
        _build_random,
        False,
        "uniform random search, three samples per vector",
    ),
    "cmaes": _Method(
        peers.CMAESSettings, {}, None, _peer(peers.CMAES), True, "pycma CMA-ES [peers]"
    ),
    "optuna-tpe": _Method(
        peers.OptunaSettings, {}, None, _peer(peers.OptunaTPE), True, "Optuna TPE [peers]"
    ),
    "optuna-gp": _Method(
        peers.OptunaSettings,
        {},
        None,
        _peer(peers.OptunaGP),
        True,
        "Optuna Gaussian-process sampler [peers, torch]",
    ),
    "nevergrad": _Method(
        peers.NevergradSettings, {}, None, _peer(peers.Nevergrad), True, "Nevergrad NGOpt [peers]"
    ),
}


OWN_RULES: dict[str, str] = {
    "pgrl": "its current policy x_pi (the vector it steps from)",
    "pso": "its global best p^g (the best personal best by its 3-trial mean, across restarts)",
    "race-cma": "its raced incumbent (the best fall-aware estimate among the race's survivors)",
    "random": "the best 3-trial mean of its vectors",
    "cmaes": "pycma's distribution mean (xfavorite)",
    "optuna-tpe": "Optuna's best trial (by its 3-trial mean)",
    "optuna-gp": "Optuna's best trial (by its 3-trial mean)",
    "nevergrad": "Nevergrad's provide_recommendation()",
}
"""Each method's own recommendation, in words: what its algorithm hands over
(:func:`gaitopt.optim.base.own_recommendation`)."""

OWN_NOT_RECOMMEND = ("pgrl", "pso")
"""The methods whose own output is not their ``recommend()`` (which, for them, is the
best 3-trial mean of every vector they tried): they have ``own_recommendation()``."""


def own_is_recommend(method: str) -> bool:
    """Whether ``method``'s own output is its ``recommend()`` (so that a re-evaluation of
    its recommendation is one of its own output). Unknown names: False."""
    return method in _METHODS and method not in OWN_NOT_RECOMMEND


def methods() -> list[str]:
    """The method names :func:`create` knows."""
    return list(_METHODS)


def presets(method: str | None = None) -> dict[str, list[str]] | list[str]:
    """Preset names: of one method (a list), or of all (method -> list)."""
    if method is None:
        return {name: list(m.presets) for name, m in _METHODS.items()}
    return list(_method(method).presets)


def describe(method: str) -> str:
    """One line on what ``method`` is."""
    return _method(method).description


def setting_names(method: str) -> list[str]:
    """The settings ``method`` accepts as keyword arguments of :func:`create`."""
    return [f.name for f in dataclasses.fields(_method(method).settings_cls)]


def _method(method: str) -> _Method:
    if method not in _METHODS:
        raise ValueError(unknown_name("method", method, _METHODS))
    return _METHODS[method]


def make_settings(method: str, preset: str | None = None, **settings: Any) -> Any:
    """The settings dataclass of ``method``: its preset (or default) with overrides."""
    m = _method(method)
    if preset is None:
        base = m.presets[m.default_preset] if m.default_preset else m.settings_cls()
    elif preset in m.presets:
        base = m.presets[preset]
    else:
        raise ValueError(
            unknown_name("preset", preset, m.presets, suffix=f" for method {method!r}")
        )
    known_fields = setting_names(method)
    unknown = sorted(set(settings) - set(known_fields))
    if len(unknown) == 1:
        raise ValueError(
            unknown_name("setting", unknown[0], known_fields, suffix=f" for method {method!r}")
        )
    if unknown:
        raise ValueError(
            f"unknown settings {', '.join(unknown)} for method {method!r}; "
            f"known: {', '.join(known_fields)}"
        )
    return dataclasses.replace(base, **settings)


def create(
    method: str,
    *,
    n_dims: int,
    budget: int,
    seed: int,
    x0: np.ndarray | None = None,
    preset: str | None = None,
    **settings: Any,
) -> Optimizer:
    """Build the optimiser ``method`` for ``n_dims`` dimensions and a ``budget`` of trials.

    Args:
        method: one of :func:`methods`.
        n_dims: N, the optimiser searches [0, 1]^N.
        budget: S, the episode's number of trials (PGRL's step schedule uses it;
            the caller still counts and stops the trials).
        seed: seeds the optimiser's own generator (and the peer library's).
        x0: start vector, shape (N,), in [0, 1] (the hand-tuned gait): PGRL's
            first policy, CMA-ES's mean, Optuna's first trial, Nevergrad's init;
            PSO's and random search's centre where their ``start_spread`` is > 0
            (they ignore it otherwise, as in the paper).
        preset: a preset of ``method`` (:func:`presets`); None = the default.
        **settings: overrides of the settings' fields.

    Raises:
        ValueError: unknown method, preset or setting, or a bad value.
        peers.MissingExtraError: a peer whose library is not installed.
    """
    m = _method(method)
    n_dims = check_positive_int(n_dims, "n_dims")
    budget = check_positive_int(budget, "budget")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    x0 = check_unit_vector(x0, n_dims)
    st = make_settings(method, preset, **settings)
    return m.build(n_dims, budget, int(seed), x0, st)
