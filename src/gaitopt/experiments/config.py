"""Named configurations, read from TOML files into frozen dataclasses.

A configuration (Sec. VIII) is an optimiser with its settings, a parameter set, the
feedback switches and trial settings, the budget, and the protocol's E, K and R.
Each TOML file under ``configs/`` is a *group* (its file stem: ``fig2``, ``fig3``,
``params``, ``peers``, ``confirm``, ``fair``, ``robust``, ``real``, ...; ``gaitopt configs``
lists them): an optional ``[defaults]`` table merged into each ``[[configuration]]``
table. Users copy a file, edit it and pass its path.

Only data is read: no code runs, nothing is unpickled. Every field is checked,
and a mistake raises :class:`ConfigError` naming the file and the field.

This module is long because a configuration is one concept: its dataclasses, the
reading and checking of each of its TOML fields (each a short function), and its
identity, the stored form that names a run and is read back (and upgraded from
older stores) by :func:`from_identity`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gaitopt import inputs, limits
from gaitopt import params as gait_params
from gaitopt import space as declared
from gaitopt.definition.table import definition_from_table
from gaitopt.definition.trial import (
    PHYSICS_KEY,
    TrialDefinition,
    definition_from_dict,
    upgrade_trial_identity,
)
from gaitopt.names import unknown as unknown_name
from gaitopt.physics import PHYSICS_STEPS_PER_TICK

if TYPE_CHECKING:
    from gaitopt.definition.robot import RobotChoice

Scalar = bool | int | float | str
Settings = tuple[tuple[str, Scalar], ...]

REFERENCE_METHOD = "reference"
"""Pseudo-method: no search, the start gait itself is re-evaluated (Fig. 2's box)."""

LAB_KEY = "lab"
"""The identity entry of a run on a real robot (``gaitopt.lab``, its lab settings).

Such a run is one episode of search trials; it is never re-evaluated, whatever its
protocol's K and R.
"""

START_CHOICES = ("hand-tuned", "random")
DECLARED_START_CHOICES = ("defaults", "random")
"""A declared space starts from its declared defaults (or the optimiser's own start)."""

DECLARED_LABEL = "declared"
"""``parameter_set_label`` of a configuration with ``[[configuration.parameter]]`` tables."""

SIM_ONLY_KEYS = (PHYSICS_KEY, "robot", "world")
"""The trial entries a real robot's run has not: it walks itself, in the real world."""


class ConfigError(ValueError):
    """A configuration file or name that cannot be used; the message says why."""


@dataclass(frozen=True)
class OptimizerSpec:
    """Which optimiser, by registry name, with a preset and extra settings."""

    method: str
    preset: str | None = None
    settings: Settings = ()

    def settings_dict(self) -> dict[str, Scalar]:
        return dict(self.settings)


@dataclass(frozen=True)
class ProblemSpec:
    """A synthetic noisy objective on [0, 1]^n_dims instead of the robot (fast tests)."""

    name: str
    n_dims: int
    settings: Settings = ()

    def settings_dict(self) -> dict[str, Scalar]:
        return dict(self.settings)


@dataclass(frozen=True)
class ProtocolSpec:
    """Sec. VIII: E episodes, the K best of each, each re-evaluated R times."""

    episodes: int = 10
    top_k: int = 10
    reevals: int = 10


@dataclass(frozen=True)
class Configuration:
    """One learning problem, run for ``protocol.episodes`` episodes.

    Attributes:
        name: unique within its group; part of every seed.
        description: free text.
        optimizer: the metaheuristic and its settings.
        budget_trials: trials per episode (1000 in the paper).
        parameter_set: names of the searched parameters, in order.
        parameter_set_label: how the set was written (``P1+a_footpitch``).
        start: ``hand-tuned`` (x0 = the hand-tuned gait) or ``random``; with a
            declared space ``defaults`` (x0 = the declared defaults) or ``random``.
        base: physical values that replace the hand-tuned ones for parameters
            outside the set (and for the start), by name.
        space: the parameters declared in the file (``[[configuration.parameter]]``)
            instead of a set of Table I; ``parameter_set`` then names its searched
            ones. None: the paper's gait.
        trial: the trial's definition: robot, world, objective, distance, limits.
        problem: a synthetic objective; when set, the robot is not used.
        protocol: E, K, R.
        seed: the experiment seed every trial seed derives from.
    """

    name: str
    optimizer: OptimizerSpec
    budget_trials: int = 1000
    parameter_set: tuple[str, ...] = gait_params.P1.names
    parameter_set_label: str = "P1"
    start: str = "hand-tuned"
    base: Settings = ()
    trial: TrialDefinition = TrialDefinition()
    problem: ProblemSpec | None = None
    protocol: ProtocolSpec = ProtocolSpec()
    seed: int = 0
    description: str = ""
    space: declared.ParameterSpace | None = None

    @property
    def n_dims(self) -> int:
        return self.problem.n_dims if self.problem else len(self.parameter_set)

    @property
    def is_reference(self) -> bool:
        return self.optimizer.method == REFERENCE_METHOD

    def identity(self) -> dict[str, Any]:
        """What makes two runs the same run: everything but E and the description.

        E is left out so that an experiment can be extended by more episodes; the
        physics model (``trial.physics_steps_per_tick``) is left out of a synthetic
        problem's run, which simulates nothing. The trial's robot, world and objective
        are in it, so two runs that differ in any of them are two runs. The declared
        space is in it when there is one (and absent otherwise, so that runs stored
        before spaces could be declared keep their identity).
        """
        spec = dataclasses.asdict(self)
        spec["trial"] = self.trial.identity()
        spec.pop("description")
        if spec["space"] is None:
            spec.pop("space")
        spec["protocol"].pop("episodes")
        if self.problem is not None:
            spec["trial"].pop(PHYSICS_KEY)
        return json.loads(json.dumps(spec))

    def identity_hash(self) -> str:
        text = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def with_overrides(
        self,
        *,
        budget_trials: int | None = None,
        episodes: int | None = None,
        top_k: int | None = None,
        reevals: int | None = None,
        seed: int | None = None,
        physics_steps_per_tick: int | None = None,
        robot: RobotChoice | None = None,
    ) -> Configuration:
        """A copy with the command line's options applied (None keeps a value); a
        ``robot`` replaces the trial's (a synthetic problem has none)."""
        protocol = dataclasses.replace(
            self.protocol,
            **{
                k: v
                for k, v in (("episodes", episodes), ("top_k", top_k), ("reevals", reevals))
                if v is not None
            },
        )
        changed = dataclasses.replace(
            self,
            protocol=protocol,
            budget_trials=self.budget_trials if budget_trials is None else budget_trials,
            seed=self.seed if seed is None else seed,
        )
        if physics_steps_per_tick is not None and self.problem is None:
            trial = dataclasses.replace(self.trial, physics_steps_per_tick=physics_steps_per_tick)
            changed = dataclasses.replace(changed, trial=trial)
        if robot is not None and self.problem is None:
            trial = dataclasses.replace(changed.trial, robot=robot)
            changed = dataclasses.replace(changed, trial=trial)
        _check_numbers(changed, "command line")
        return changed


@dataclass(frozen=True)
class Group:
    """The configurations of one TOML file, e.g. all boxes of Fig. 3."""

    name: str
    description: str
    configurations: tuple[Configuration, ...]
    source: str

    def get(self, name: str) -> Configuration:
        for c in self.configurations:
            if c.name == name:
                return c
        known = ", ".join(c.name for c in self.configurations)
        raise ConfigError(f"no configuration {name!r} in {self.name}; known: {known}")


def run_name(config: Configuration, reference: Configuration) -> str:
    """The name a run is stored under: the configuration's, plus what differs.

    ``pgrl2`` as written in its file; ``pgrl2[budget_trials=60]`` with ``--trials 60``.
    The same command thus resumes the same run, and another one never mixes with it.
    """
    changes = []
    for field in ("budget_trials", "seed"):
        if getattr(config, field) != getattr(reference, field):
            changes.append(f"{field}={getattr(config, field)}")
    for field in ("top_k", "reevals"):
        if getattr(config.protocol, field) != getattr(reference.protocol, field):
            changes.append(f"{field}={getattr(config.protocol, field)}")
    steps = config.trial.physics_steps_per_tick
    if steps != reference.trial.physics_steps_per_tick:
        changes.append(f"{PHYSICS_KEY}={steps}")
    if config.trial.robot != reference.trial.robot:
        changes.append(f"robot={config.trial.robot.name}")
    return f"{config.name}[{','.join(changes)}]" if changes else config.name


# --- reading ---------------------------------------------------------------------------

_TOP_KEYS = {"description", "defaults", "configuration"}
_CONFIG_KEYS = {
    "name",
    "description",
    "optimizer",
    "budget_trials",
    "parameters",
    "start",
    "base",
    "trial",
    "problem",
    "protocol",
    "seed",
    "parameter",
}
_DECLARED_KEYS = {f.name for f in dataclasses.fields(declared.DeclaredParameter)}
_PARAMETER_KEYS = {"set", "add", "remove"}
_OPTIMIZER_KEYS = {"method", "preset", "settings"}
_PROBLEM_KEYS = {"name", "n_dims", "settings"}
_PROTOCOL_KEYS = {f.name for f in dataclasses.fields(ProtocolSpec)}


def builtin_dir() -> Path:
    """The folder of the paper's configuration files."""
    return Path(str(resources.files("gaitopt.experiments") / "configs"))


def builtin_groups() -> dict[str, Group]:
    """Every shipped group by name (``fig2``, ``fig3``, ``params``, ``peers``, ``confirm``,
    ``real``, ``real-race-cma``)."""
    return {p.stem: load_file(p) for p in sorted(builtin_dir().glob("*.toml"))}


def resolve(name: str) -> Group:
    """A group (``fig3``), a single configuration (``pgrl2``) or a TOML file path.

    A single configuration comes back as a group of one. Raises ConfigError.
    """
    if not name.strip():
        raise ConfigError("give a configuration name or a TOML file, got ''")
    path = Path(name)
    if name.endswith(".toml") or path.is_file() or (path.exists() and not path.is_dir()):
        return load_file(path)
    groups = builtin_groups()
    if name in groups:
        return groups[name]
    for group in groups.values():
        for config in group.configurations:
            if config.name == name:
                return Group(config.name, config.description, (config,), group.source)
    names = sorted({*groups, *(c.name for g in groups.values() for c in g.configurations)})
    raise ConfigError(unknown_name("configuration or figure", name, names))


MAX_CONFIG_BYTES = inputs.MAX_INPUT_BYTES
"""A configuration file is small text; anything larger is refused unread."""


def load_file(path: Path | str) -> Group:
    """Read one TOML file into a :class:`Group`. Raises ConfigError."""
    path = Path(path)
    try:
        data = inputs.read_toml(path, "configuration file")
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return parse_group(data, name=path.stem, source=str(path))


def parse_group(data: Mapping[str, Any], *, name: str, source: str) -> Group:
    """Build a group from parsed TOML; ``source`` names the file in messages."""
    _no_unknown(data, _TOP_KEYS, source)
    defaults = data.get("defaults", {})
    _expect(defaults, dict, f"{source}: [defaults]")
    entries = data.get("configuration", [])
    _expect(entries, list, f"{source}: [[configuration]]")
    if not entries:
        raise ConfigError(f"{source}: defines no [[configuration]]")
    configs = []
    for i, entry in enumerate(entries):
        _expect(entry, dict, f"{source}: configuration #{i + 1}")
        merged = _merge(defaults, entry)
        where = f"{source}: configuration {merged.get('name', f'#{i + 1}')!r}"
        configs.append(parse_configuration(merged, where))
    seen: set[str] = set()
    for c in configs:
        if c.name in seen:
            raise ConfigError(f"{source}: configuration name {c.name!r} used twice")
        seen.add(c.name)
    description = data.get("description", "")
    _expect(description, str, f"{source}: description")
    return Group(name, description, tuple(configs), source)


def parse_configuration(data: Mapping[str, Any], where: str) -> Configuration:
    """One merged ``[[configuration]]`` table -> :class:`Configuration`."""
    _no_unknown(data, _CONFIG_KEYS, where)
    if "name" not in data or not isinstance(data["name"], str) or not data["name"].strip():
        raise ConfigError(f"{where}: needs a non-empty string 'name'")
    name = data["name"]
    if any(ch in name for ch in "[],\n"):
        raise ConfigError(f"{where}: name may not contain brackets, commas or newlines")
    optimizer = _parse_optimizer(data.get("optimizer"), where)
    problem = _parse_problem(data.get("problem"), where)
    space = None
    if "parameter" in data:
        if problem is not None:
            raise ConfigError(f"{where}: parameter: a synthetic problem has no parameters")
        space = _parse_space(data, where)
        set_names, label, base = space.searched, DECLARED_LABEL, ()
        start = data.get("start", "defaults")
        if start not in DECLARED_START_CHOICES:
            raise ConfigError(
                f"{where}: start must be one of {DECLARED_START_CHOICES} with declared "
                f"parameters, got {start!r}"
            )
    else:
        set_names, label = _parse_parameters(data.get("parameters", {}), where)
        start = data.get("start", "hand-tuned")
        if start not in START_CHOICES:
            hint = " ('defaults' needs [[configuration.parameter]] tables)"
            raise ConfigError(
                f"{where}: start must be one of {START_CHOICES}, got {start!r}"
                + (hint if start == "defaults" else "")
            )
        base = _parse_base(data.get("base", {}), where)
    config = Configuration(
        name=name,
        description=_typed(data, "description", str, "", where),
        optimizer=optimizer,
        budget_trials=_typed(data, "budget_trials", int, 1000, where),
        parameter_set=set_names,
        parameter_set_label=label,
        start=start,
        base=base,
        trial=_parse_trial(data.get("trial", {}), where),
        problem=problem,
        protocol=_parse_protocol(data.get("protocol", {}), where),
        seed=_typed(data, "seed", int, 0, where),
        space=space,
    )
    _check_numbers(config, where)
    return config


def _check_numbers(config: Configuration, where: str) -> None:
    """Every count and the seed inside its range of ``gaitopt.limits``."""
    p = config.protocol
    checks = [
        ("episodes", p.episodes, limits.EPISODES),
        ("top_k", p.top_k, limits.TOP_K),
        ("reevals", p.reevals, limits.REEVALS),
        ("seed", config.seed, limits.SEED),
    ]
    if not config.is_reference:
        checks.insert(0, ("budget_trials", config.budget_trials, limits.TRIALS))
    for label, value, allowed in checks:
        why = allowed.problem(value)
        if why is not None:
            raise ConfigError(f"{where}: {label} {why}")


def _parse_optimizer(table: Any, where: str) -> OptimizerSpec:
    if table is None:
        raise ConfigError(f"{where}: needs an [optimizer] table with a 'method'")
    _expect(table, dict, f"{where}: optimizer")
    _no_unknown(table, _OPTIMIZER_KEYS, f"{where}: optimizer")
    method = table.get("method")
    if not isinstance(method, str) or not method:
        raise ConfigError(f"{where}: optimizer.method must be a non-empty string")
    preset = table.get("preset")
    if preset is not None and not isinstance(preset, str):
        raise ConfigError(f"{where}: optimizer.preset must be a string")
    return OptimizerSpec(
        method, preset, _settings(table.get("settings", {}), f"{where}: optimizer.settings")
    )


def _parse_problem(table: Any, where: str) -> ProblemSpec | None:
    if table is None:
        return None
    _expect(table, dict, f"{where}: problem")
    _no_unknown(table, _PROBLEM_KEYS, f"{where}: problem")
    name = table.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{where}: problem.name must be a non-empty string")
    n_dims = _typed(table, "n_dims", int, 0, f"{where}: problem")
    why = limits.DIMENSIONS.problem(n_dims)
    if why is not None:
        raise ConfigError(f"{where}: problem.n_dims {why}")
    return ProblemSpec(
        name, n_dims, _settings(table.get("settings", {}), f"{where}: problem.settings")
    )


def _parse_parameters(table: Any, where: str) -> tuple[tuple[str, ...], str]:
    _expect(table, dict, f"{where}: parameters")
    _no_unknown(table, _PARAMETER_KEYS, f"{where}: parameters")
    label = table.get("set", "P1")
    try:
        pset = gait_params.parameter_set(label)
        for n in _str_list(table.get("add", []), f"{where}: parameters.add"):
            pset = pset.with_added(n)
        for n in _str_list(table.get("remove", []), f"{where}: parameters.remove"):
            pset = pset.without(n)
    except (KeyError, ValueError) as exc:
        raise ConfigError(f"{where}: parameters: {exc.args[0] if exc.args else exc}") from None
    return pset.names, pset.name


def _parse_space(data: Mapping[str, Any], where: str) -> declared.ParameterSpace:
    """The ``[[configuration.parameter]]`` tables -> a checked :class:`ParameterSpace`."""
    for other in ("parameters", "base"):
        if other in data:
            raise ConfigError(
                f"{where}: {other}: give either [[configuration.parameter]] tables or "
                f"'{other}' (a set of the paper's gait), not both"
            )
    tables = data["parameter"]
    if not isinstance(tables, list) or not tables:
        raise ConfigError(f"{where}: parameter: expected [[configuration.parameter]] tables")
    parameters = []
    for i, table in enumerate(tables):
        label = f"{where}: parameter #{i + 1}"
        _expect(table, dict, label)
        if isinstance(table.get("name"), str):
            label = f"{where}: parameter {table['name']!r}"
        _no_unknown(table, _DECLARED_KEYS, label)
        missing = [k for k in ("name", "unit", "low", "high") if k not in table]
        if "default" not in table and "fixed" not in table:
            missing.append("default")
        if missing:
            raise ConfigError(f"{label}: needs {', '.join(missing)}")
        values: dict[str, Any] = {"name": table["name"], "unit": table["unit"]}
        for key in ("low", "high", "default", "fixed"):
            value = table.get(key, table.get("fixed") if key == "default" else None)
            if value is not None:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise ConfigError(f"{label}: {key} must be a number, got {value!r}")
                value = float(value)
            values[key] = value
        values["log"] = table.get("log", False)
        try:
            parameters.append(declared.DeclaredParameter(**values))
        except ValueError as exc:
            raise ConfigError(f"{label}: {exc}") from None
    try:
        return declared.ParameterSpace(tuple(parameters))
    except ValueError as exc:
        raise ConfigError(f"{where}: parameter: {exc}") from None


def _parse_base(table: Any, where: str) -> Settings:
    _expect(table, dict, f"{where}: base")
    values: dict[str, float] = {}
    for key, value in table.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where}: base.{key} must be a number")
        values[key] = float(value)
    try:
        params = gait_params.with_overrides(gait_params.DEFAULTS, values)
    except (KeyError, ValueError) as exc:
        raise ConfigError(f"{where}: base: {exc.args[0] if exc.args else exc}") from None
    changed = {gait_params.lookup(k).name for k in values}
    return tuple(sorted((k, getattr(params, k)) for k in changed))


def upgrade_identity(identity: dict[str, Any]) -> dict[str, Any]:
    """A stored run identity as this gaitopt reads it (returned as is when current).

    The trial entry of a run stored before the trial definition becomes today's
    (:func:`gaitopt.definition.trial.upgrade_trial_identity`: the nominal world or
    none, Jupp as built, Sec. VI's fitness); a simulated run stored before
    ``trial.physics_steps_per_tick`` existed gains the 6 steps per tick (a 2.008 ms
    timestep) it was simulated with, so that it is replayed and resumed with its own
    model and never mixed with trials of today's default. A robot run (``lab``) has
    no robot, world or physics entry; a synthetic problem simulates nothing and has
    no physics entry.
    """
    trial = identity.get("trial")
    if not isinstance(trial, dict):
        return identity
    robot_run = LAB_KEY in identity
    simulated = not robot_run and identity.get("problem") is None
    try:
        upgraded = upgrade_trial_identity(trial, simulated=simulated)
    except (KeyError, TypeError, ValueError):
        return identity  # not one of ours: from_identity says so
    if robot_run:
        for key in SIM_ONLY_KEYS:
            upgraded.pop(key, None)
    if upgraded == trial:
        return identity
    return {**identity, "trial": upgraded}


RESOLVED_KEY = "resolved_optimizer_settings"
"""The identity entry of the optimiser's settings with its preset resolved (the engine's)."""


def from_identity(
    identity: Mapping[str, Any], *, episodes: int = 1, robot: bool = False
) -> Configuration:
    """Rebuild the configuration a simulated or synthetic run was stored with.

    ``identity``: as :meth:`gaitopt.experiments.store.Store.runs` reads it (upgraded by
    :func:`upgrade_identity`); the resolved optimiser settings are not part of the
    configuration and are ignored. ``episodes``: E, which the identity leaves out.
    ``robot``: a real robot's run (``gaitopt robot``): its lab entry is ignored, and it
    has no ``trial.physics_steps_per_tick``, robot or world (a robot walks itself), so
    the rebuilt configuration gets the defaults, left out of the comparison.

    Raises:
        ConfigError: the identity does not rebuild exactly (a robot run where ``robot``
            is False, or one written by another gaitopt version).
    """
    if LAB_KEY in identity and not robot:
        raise ConfigError("a real robot's run cannot be rebuilt as a simulated one")
    ident = {
        k: v
        for k, v in upgrade_identity(dict(identity)).items()
        if k not in (RESOLVED_KEY, LAB_KEY)
    }
    if robot and isinstance(ident.get("trial"), dict):
        ident["trial"] = {k: v for k, v in ident["trial"].items() if k not in SIM_ONLY_KEYS}

    def pairs(value: Any) -> Settings:
        return tuple((str(k), v) for k, v in value)

    try:
        opt, trial, protocol = ident["optimizer"], dict(ident["trial"]), ident["protocol"]
        problem = ident.get("problem")
        trial.setdefault(PHYSICS_KEY, PHYSICS_STEPS_PER_TICK)
        config = Configuration(
            name=ident["name"],
            optimizer=OptimizerSpec(opt["method"], opt["preset"], pairs(opt["settings"])),
            budget_trials=int(ident["budget_trials"]),
            parameter_set=tuple(ident["parameter_set"]),
            parameter_set_label=ident["parameter_set_label"],
            start=ident["start"],
            base=pairs(ident["base"]),
            trial=definition_from_dict(trial),
            problem=None
            if problem is None
            else ProblemSpec(problem["name"], int(problem["n_dims"]), pairs(problem["settings"])),
            protocol=ProtocolSpec(episodes, int(protocol["top_k"]), int(protocol["reevals"])),
            seed=int(ident["seed"]),
            space=None if "space" not in ident else declared.space_from_json(ident["space"]),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"the stored run cannot be read back ({exc!r})") from None
    rebuilt = config.identity()
    if robot:
        for key in SIM_ONLY_KEYS:
            rebuilt["trial"].pop(key, None)
    if rebuilt != ident:
        changed = ", ".join(_differences(ident, rebuilt)) or "?"
        raise ConfigError(
            f"the stored run was written by another gaitopt version (differs in: {changed})"
        )
    return config


def _differences(old: Any, new: Any, prefix: str = "") -> list[str]:
    """Dotted names of the keys where two nested dicts differ."""
    if isinstance(old, dict) and isinstance(new, dict):
        return [
            name
            for key in sorted(set(old) | set(new))
            for name in _differences(old.get(key), new.get(key), f"{prefix}{key}.")
        ]
    return [] if old == new else [prefix.rstrip(".")]


def _parse_trial(table: Any, where: str) -> TrialDefinition:
    try:
        return definition_from_table(table)
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _parse_protocol(table: Any, where: str) -> ProtocolSpec:
    _expect(table, dict, f"{where}: protocol")
    _no_unknown(table, _PROTOCOL_KEYS, f"{where}: protocol")
    return ProtocolSpec(
        **{
            k: _typed(table, k, int, getattr(ProtocolSpec(), k), f"{where}: protocol")
            for k in _PROTOCOL_KEYS
        }
    )


# --- small checks ------------------------------------------------------------------------


def _merge(defaults: Mapping[str, Any], entry: Mapping[str, Any]) -> dict[str, Any]:
    """``entry`` over ``defaults``; tables merge key by key, everything else replaces."""
    merged = dict(defaults)
    for key, value in entry.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def _no_unknown(table: Mapping[str, Any], known: set[str], where: str) -> None:
    unknown = sorted(set(table) - known)
    if unknown:
        raise ConfigError(f"{where}: {unknown_name('field', unknown[0], sorted(known))}")


def _expect(value: Any, kind: type, where: str) -> None:
    if not isinstance(value, kind):
        raise ConfigError(f"{where}: expected a {'table' if kind is dict else kind.__name__}")


def _typed(table: Mapping[str, Any], key: str, kind: type, default: Any, where: str) -> Any:
    value = table.get(key, default)
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise ConfigError(f"{where}: {key} must be an integer, got {value!r}")
    if kind is str and not isinstance(value, str):
        raise ConfigError(f"{where}: {key} must be a string, got {value!r}")
    return value


def _scalar(value: Any, where: str) -> Scalar:
    if not isinstance(value, bool | int | float | str):
        raise ConfigError(f"{where}: must be a number, a string or true/false")
    return value


def _settings(table: Any, where: str) -> Settings:
    _expect(table, dict, where)
    return tuple(sorted((k, _scalar(v, f"{where}.{k}")) for k, v in table.items()))


def _str_list(value: Any, where: str) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{where}: expected a list of parameter names")
    return value
