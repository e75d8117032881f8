"""How archive format version 2 writes a row of the trial tables, and reads it back.

Version 1 writes every row as SQLite holds it. Most of a trial's bytes repeat
what the row or its run already say: ``params`` is what the run's parameter set
makes of ``x``, the seed is a hash of the trial's place in the run
(``gaitopt.experiments.seeds``), and the ``outcome`` JSON repeats the row's own
columns (fitness, distance, time, fall, reason, speeds, seed). Version 2 leaves out
what can be rebuilt exactly, and rounds the two wall-clock timings:

- ``params`` (``trials``, ``individuals``, ``extra_reevals``): ``null`` where the
  stored text is exactly what the engine writes for ``x`` in that run
  (``json.dumps(objective.physical(x))``, the objective rebuilt from the run's
  identity), else ``[VALUE]``, the stored value verbatim (a text or null) in a list
  of one: hand-tuned values, robot runs, a run this gaitopt cannot rebuild.
- ``seed`` (``trials``, ``extra_reevals``): ``null`` where it is the seed the
  engine derives for that place (search: episode and trial index; re-evaluation:
  individual and repetition; extra: kind, n, episode, rank, repetition), else
  ``[VALUE]`` verbatim.
- ``outcome`` (``trials``, ``extra_reevals``): the *residual* object, the
  outcome's keys whose value the row's column of that name does not give
  (``wall_s``, ``message``, any key without a column); reading adds back each
  column that is not null and not in the residual (``fell``/``reached`` as JSON
  booleans) and writes the text as the store does (``json.dumps(..., sort_keys=True)``).
  Where that would not give the stored text back byte for byte, ``[TEXT]`` verbatim.
- ``duration_s`` and the outcome's ``wall_s``: rounded to :data:`TIMING_DIGITS`
  decimals (0.1 ms), as Python's ``round`` does; the only values that change.

Every other cell is written as version 1 writes it. Rebuilding never guesses: a
cell is left out only if this gaitopt rebuilds exactly the stored value (checked as
it is written), and reading checks each table's rows against the SHA-256 the writer
recorded of them, so that a gaitopt that maps parameters or derives seeds otherwise
refuses the file rather than importing other values.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from gaitopt.columns import FLAG_COLUMNS, OUTCOME_COLUMNS
from gaitopt.experiments.schema import REEVAL, SEARCH

TIMING_DIGITS = 4
"""Decimals kept of ``duration_s`` and the outcome's ``wall_s`` (seconds): 0.1 ms."""

ENCODED_TABLES = ("trials", "individuals", "extra_reevals")
"""The tables whose rows version 2 writes compactly (those with ``x`` and ``params``)."""

OUTCOME_KEYS = (*OUTCOME_COLUMNS, "seed")
"""Outcome keys that have a column of the same name and meaning in the trial tables."""


class RowError(ValueError):
    """A version 2 row cannot be read back; the message says why."""


class CannotRebuild(ValueError):
    """This run's value cannot be rebuilt for this row."""


class RunRebuild:
    """What the engine stores for a run that a row's other cells determine.

    Args:
        config: the run's configuration (``config.from_identity``).
    """

    def __init__(self, config: Any) -> None:
        from gaitopt.experiments.objectives import make_objective

        self.config = config
        self.objective = make_objective(config)
        self._params: dict[str, str | None] = {}  # PGRL samples a vector 3 times, reevals R

    def params(self, x_text: str) -> str | None:
        """The params text ``Store.record_trial`` writes for the ``x`` text ``x_text``."""
        if x_text not in self._params:
            try:
                x = tuple(float(v) for v in json.loads(x_text))
                if len(x) != self.objective.n_dims:
                    raise CannotRebuild(f"x has {len(x)} values, the run {self.objective.n_dims}")
                params = self.objective.physical(x)
            except (TypeError, ValueError) as exc:  # JSONDecodeError is a ValueError
                raise CannotRebuild(str(exc)) from None
            self._params[x_text] = None if params is None else json.dumps(params)
        return self._params[x_text]

    def seed(self, table: str, row: Mapping[str, Any]) -> int:
        """The seed the engine (``trials``) or ``gaitopt reevaluate`` (``extra_reevals``)
        derives for the row's place (its other cells, by column name)."""
        from gaitopt.experiments import seeds

        base, name = self.config.seed, self.config.name
        try:
            if table == "extra_reevals":
                place = [row[k] for k in ("kind", "at_trials", "episode", "rank", "repetition")]
                return seeds.extra_reeval_seed(base, name, *place)
            if row["phase"] == SEARCH:
                return seeds.trial_seed(base, name, row["episode"], row["trial_index"])
            if row["phase"] == REEVAL:
                return seeds.reeval_seed(base, name, row["individual"], row["repetition"])
        except (KeyError, TypeError, ValueError) as exc:
            raise CannotRebuild(f"no seed for this place ({exc})") from None
        raise CannotRebuild(f"no seed for phase {row['phase']!r}")


def rebuilders(identities: Mapping[str, str]) -> dict[str, RunRebuild | None]:
    """For each run (name -> its stored identity text), what rebuilds its cells.

    None for a run whose identity does not turn into a configuration of this
    gaitopt (a robot run, a declared space the simulator cannot walk, another
    version's identity): its params and seeds are written verbatim.
    """
    return {run: _rebuilder(text) for run, text in identities.items()}


def _rebuilder(identity_text: str) -> RunRebuild | None:
    from gaitopt.experiments import config as cfg

    try:
        identity = json.loads(identity_text)
        if not isinstance(identity, dict):
            return None
        return RunRebuild(cfg.from_identity(cfg.upgrade_identity(identity)))
    except (cfg.ConfigError, json.JSONDecodeError, TypeError):
        return None


def as_archived(columns: Sequence[str], row: Sequence[Any]) -> tuple[Any, ...]:
    """``row`` as version 2 writes it and an import stores it: the timings rounded.

    ``duration_s`` (a float) to :data:`TIMING_DIGITS` decimals; the outcome's
    ``wall_s`` too where the outcome is the store's own JSON (a sorted object, as
    ``json.dumps(..., sort_keys=True)`` writes it). Idempotent; other cells as given.
    """
    out = list(row)
    if "duration_s" in columns:
        i = columns.index("duration_s")
        if type(out[i]) is float:
            out[i] = round(out[i], TIMING_DIGITS)
    if "outcome" in columns:
        i = columns.index("outcome")
        values = _canonical_object(out[i])
        if values is not None and type(values.get("wall_s")) is float:
            values["wall_s"] = round(values["wall_s"], TIMING_DIGITS)
            out[i] = _outcome_text(values)
    return tuple(out)


def _canonical_object(text: Any) -> dict[str, Any] | None:
    """The JSON object ``text`` holds, if the store's ``json.dumps`` writes it so; else None."""
    if not isinstance(text, str):
        return None
    try:
        values = json.loads(text)
    except json.JSONDecodeError:
        return None
    if not isinstance(values, dict) or _outcome_text(values) != text:
        return None
    return values


def _outcome_text(values: Mapping[str, Any]) -> str:
    """The outcome's text as ``Store.record_trial`` writes it."""
    return json.dumps(values, sort_keys=True)


def _from_column(key: str, value: Any) -> Any:
    """The outcome's value for ``key`` that the column holding ``value`` stands for."""
    return bool(value) if key in FLAG_COLUMNS else value


def _same(a: Any, b: Any) -> bool:
    """Same JSON text (1 and 1.0, 0 and False, 0.0 and -0.0 differ)."""
    return type(a) is type(b) and repr(a) == repr(b)


class RowCodec:
    """Writes and reads the rows of one of :data:`ENCODED_TABLES` in version 2.

    Args:
        table: its name.
        columns: its columns, in the store's order.
        rebuild: per run, what rebuilds its cells (:func:`rebuilders`).

    Raises:
        RowError: the table lacks ``run``, ``x`` or ``params``.
    """

    def __init__(
        self, table: str, columns: Sequence[str], rebuild: Mapping[str, RunRebuild | None]
    ) -> None:
        missing = [c for c in ("run", "x", "params") if c not in columns]
        if missing:
            raise RowError(f"table {table!r} without its column(s) {', '.join(missing)}")
        self.table = table
        self.columns = tuple(columns)
        self._rebuild = rebuild
        self._run = self.columns.index("run")
        self._x = self.columns.index("x")
        self._params = self.columns.index("params")
        self._seed = self.columns.index("seed") if "seed" in self.columns else None
        self._outcome = self.columns.index("outcome") if "outcome" in self.columns else None
        self._keys = tuple((k, self.columns.index(k)) for k in OUTCOME_KEYS if k in self.columns)

    def encode(self, row: Sequence[Any]) -> list[Any]:
        """The cells version 2 writes for a row as :func:`as_archived` gives it."""
        cells = list(row)
        if self._seed is not None:
            cells[self._seed] = None if self._rebuilds_seed(row) else [row[self._seed]]
        cells[self._params] = None if self._rebuilds_params(row) else [row[self._params]]
        if self._outcome is not None:
            residual = self._residual(row)
            cells[self._outcome] = [row[self._outcome]] if residual is None else residual
        return cells

    def decode(self, cells: Sequence[Any]) -> tuple[Any, ...]:
        """The row an import stores for version 2 cells.

        Raises:
            RowError: a cell is not of version 2's form, or a value the file says is
                rebuilt cannot be rebuilt for this run.
        """
        if len(cells) != len(self.columns):
            raise RowError("a row with the wrong columns")
        row = list(cells)
        if self._seed is not None:
            seed = cells[self._seed]
            if seed is None:
                row[self._seed] = self._rebuilt_seed(cells)
            elif _is_verbatim(seed) and isinstance(seed[0], int):
                row[self._seed] = seed[0]
            else:
                raise RowError("seed neither null (rebuilt) nor [integer] (verbatim)")
        params = cells[self._params]
        if params is None:
            row[self._params] = self._rebuilt_params(cells)
        elif _is_verbatim(params) and (params[0] is None or isinstance(params[0], str)):
            row[self._params] = params[0]
        else:
            raise RowError("params neither null (rebuilt) nor [text] (verbatim)")
        if self._outcome is not None:
            outcome = cells[self._outcome]
            if isinstance(outcome, dict):
                row[self._outcome] = self._outcome_from(outcome, row)
            elif _is_verbatim(outcome) and isinstance(outcome[0], str):
                row[self._outcome] = outcome[0]
            else:
                raise RowError("outcome neither a residual object nor [text] (verbatim)")
        return tuple(row)

    def _run_rebuild(self, row: Sequence[Any], what: str) -> RunRebuild:
        rebuild = self._rebuild.get(row[self._run])
        if rebuild is None:
            raise RowError(f"{what} of run {row[self._run]!r} cannot be rebuilt by this gaitopt")
        return rebuild

    def _rebuilt_params(self, row: Sequence[Any]) -> str | None:
        rebuild = self._run_rebuild(row, "params")
        if not isinstance(row[self._x], str):
            raise RowError("x is not a JSON text")
        try:
            return rebuild.params(row[self._x])
        except CannotRebuild as exc:
            raise RowError(f"params of run {row[self._run]!r} cannot be rebuilt ({exc})") from None

    def _rebuilt_seed(self, row: Sequence[Any]) -> int:
        rebuild = self._run_rebuild(row, "seeds")
        try:
            return rebuild.seed(self.table, dict(zip(self.columns, row, strict=True)))
        except CannotRebuild as exc:
            raise RowError(f"seed of run {row[self._run]!r} cannot be rebuilt ({exc})") from None

    def _rebuilds_params(self, row: Sequence[Any]) -> bool:
        """Whether the row's params are exactly what its run makes of its x."""
        try:
            return self._rebuilt_params(row) == row[self._params]
        except RowError:
            return False

    def _rebuilds_seed(self, row: Sequence[Any]) -> bool:
        """Whether the row's seed is exactly the one its place derives."""
        seed = row[self._seed]  # type: ignore[index]
        try:
            return type(seed) is int and self._rebuilt_seed(row) == seed
        except RowError:
            return False

    def _residual(self, row: Sequence[Any]) -> dict[str, Any] | None:
        """The outcome's keys the columns do not give; None if that cannot be exact."""
        values = _canonical_object(row[self._outcome])  # type: ignore[index]
        if values is None:
            return None
        residual = dict(values)
        for key, i in self._keys:
            if row[i] is not None and key in residual:
                if _same(residual[key], _from_column(key, row[i])):
                    del residual[key]
        if self._outcome_from(residual, row) != row[self._outcome]:  # type: ignore[index]
            return None  # e.g. a column the outcome does not have
        return residual

    def _outcome_from(self, residual: Mapping[str, Any], row: Sequence[Any]) -> str:
        """The outcome text of a residual and the row's (decoded) columns."""
        values = dict(residual)
        for key, i in self._keys:
            if key not in values and row[i] is not None:
                values[key] = _from_column(key, row[i])
        return _outcome_text(values)


def _is_verbatim(cell: Any) -> bool:
    return isinstance(cell, list) and len(cell) == 1
