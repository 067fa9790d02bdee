"""A sweep's spec: a base jump config and the factors varied around it, as TOML.

::

    [sweep]
    name = "arm_swing_effect"
    design = "grid"               # "grid": every combination; "lhs": Latin hypercube
    samples = 20                  # lhs only: number of samples over the ranges
    sample_seed = 0               # lhs only
    scenarios = ["AS", "NAS"]     # each sample is run in each scenario
    seeds = [0, 1, 2]             # perturbation.noise.seed of each cell (needs noise)
    reach = false                 # also each cell's planned highest jump and take-off budget

    [base]                        # the jump config every cell starts from
    config = "jump.toml"          # optional file (relative to the spec), then the tables:
    [base.jump]                   # as in a jump config file: [jump], [wbc], [perturbation]
    timeout_after_touchdown_s = 2.0

    [factors]                     # grid: a list of values per factor
    arm_mass_scale = [1.0, 2.0, 3.0]
    controller = ["paper", "armswing"]
    "perturbation.push.impulse_n_s" = [0.0, 5.0]
    "wbc.landing.torso_level.weight" = [10.0, 30.0, 100.0]
    # lhs: a range per factor: height_m = { min = 0.10, max = 0.20 }
    # grid: cases, each a named set of factor values varied together, e.g. a robot and
    # its own target: case = [{ name = "purple", robot = "purple", height_m = 0.15 }, ...]
    # on a log scale: "wbc.com.kp" = { min = 15.0, max = 1500.0, scale = "log" }

A factor is a field of the ``[jump]`` table (``height_m``, ``controller``,
``arm_mass_scale``, ...), ``controller_switches.<switch>``, or a key of the
``[perturbation]`` table written as its path (``perturbation.friction``,
``perturbation.push.impulse_n_s``, ``perturbation.noise.seed``), or a number of the
``[wbc]`` table written as its path, for every phase (``wbc.com.kp``,
``wbc.acceleration_regularisation``, ``wbc.arm_hold.kp_1_s2``) or one controller phase
(``wbc.landing.torso_level.weight``; :mod:`armswing.sweep.wbc_factors`). A Latin-hypercube
range with ``scale = "log"`` is sampled uniformly in log space (``min > 0``): the value of
``u`` in [0, 1) is ``exp(log(min) + u (log(max) - log(min)))``. Every cell's
:class:`~armswing.experiment.config.JumpConfig` is built and checked when the spec is
loaded, so a bad spec is refused before anything runs.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from armswing.errors import ConfigError
from armswing.experiment.config import (
    SCENARIOS,
    TABLES,
    JumpConfig,
    jump_config_from_table,
    load_jump_config,
    wbc_table_to_fields,
)
from armswing.experiment.perturbations import (
    MeasurementNoise,
    ModelMismatch,
    Perturbations,
    PushEvent,
)
from armswing.fslip.params import PlannerSettings
from armswing.planning.registry import check_planner_name
from armswing.sweep.wbc_factors import (
    check_wbc_factor,
    is_wbc_factor,
    wbc_factors,
    with_wbc_setting,
)
from armswing.wbc.profiles import EXTRA_TASKS

DESIGNS = ("grid", "lhs")
SCALES = ("linear", "log")
SPEC_FORMAT = "armswing-sweep/1"
SWEEP_KEYS = ("name", "design", "samples", "sample_seed", "scenarios", "seeds", "reach")
CASE = "case"
"""The grid factor whose values are named sets of factor values (module doc)."""
NOT_FACTORS = ("scenario", "wbc", "perturbation", "controller_switches", "planner_overrides")
"""Fields of ``[jump]`` that are not factors (the scenario has its own key)."""


def known_factors() -> tuple[str, ...]:
    """Every factor name a spec may vary."""
    jump = [f.name for f in fields(JumpConfig) if f.name not in NOT_FACTORS]
    switches = [f"controller_switches.{s}" for s in EXTRA_TASKS]
    model = [f"perturbation.{f.name}" for f in fields(ModelMismatch) if f.name != "body_mass_scale"]
    top = ["perturbation.delay_ticks", "perturbation.delay_s"]
    noise = [f"perturbation.noise.{f.name}" for f in fields(MeasurementNoise)]
    push = [f"perturbation.push.{f.name}" for f in fields(PushEvent)]
    planner = [f"planner.{f.name}" for f in fields(PlannerSettings)]
    return tuple(jump + switches + model + top + noise + push + planner + list(wbc_factors()))


@dataclass(frozen=True)
class Factor:
    """One varied quantity: its values (grid) or its range (lhs), linear or log scale."""

    name: str
    values: tuple[Any, ...] = ()
    low: float = math.nan
    high: float = math.nan
    scale: str = "linear"

    def at(self, u: float) -> float:
        """The range's value at ``u`` in [0, 1): linear, or uniform in log space."""
        if self.scale == "log":
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)

    @property
    def numeric(self) -> bool:
        return not self.values or all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in self.values
        )


@dataclass(frozen=True)
class Cell:
    """One jump of a sweep: its index, the factor values, scenario and seed, its config."""

    index: int
    factors: dict[str, Any]
    scenario: str
    seed: int | None
    config: JumpConfig
    reach: bool = False
    """Also record the planned highest jump and the take-off budget (``[sweep] reach``)."""

    @property
    def cell_id(self) -> str:
        """A name of the cell from its full config (the same config, the same id)."""
        text = json.dumps(self.config.to_dict(), sort_keys=True, default=str)
        if self.reach:  # another row: the same jump with its reach and budget
            text += "+reach"
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep spec (see the module docstring)."""

    name: str
    design: str
    factors: tuple[Factor, ...]
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...] | None
    samples: int
    sample_seed: int
    base: JumpConfig
    source: str = "<spec>"
    text: str = ""
    cells: tuple[Cell, ...] = field(default=(), compare=False)
    reach: bool = False

    @property
    def factor_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.factors)

    def digest(self) -> str:
        """What identifies the sweep: its cells' configs in order (a changed spec, or a
        changed base file, gives another digest)."""
        ids = [c.cell_id for c in self.cells]
        head = {"name": self.name, "design": self.design, "factors": self.factor_names}
        text = json.dumps({"head": head, "cells": ids}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()


def _where(source: str, key: str) -> str:
    return f"{source}: '{key}'"


def _case_factor(source: str, value: Any, design: str) -> Factor:
    """The ``case`` factor: a list of tables, each with a distinct ``name`` and known
    factors (not ``case``) as its other keys."""
    where = _where(source, "factors." + CASE)
    if design != "grid" or not isinstance(value, list) or not value:
        raise ConfigError(
            f"{where} must be a non-empty list of tables {{ name = ..., <factor> = ... }} "
            f"in a grid sweep, got {value!r}"
        )
    names: list[str] = []
    for case in value:
        if not isinstance(case, dict) or not isinstance(case.get("name"), str):
            raise ConfigError(f"{where}: each case is a table with a 'name', got {case!r}")
        if case["name"] in names:
            raise ConfigError(f"{where} names the case {case['name']!r} twice")
        names.append(case["name"])
        for key in case:
            known = is_wbc_factor(key) or key in known_factors()
            if key != "name" and (key == CASE or not known):
                raise ConfigError(
                    f"{where}: case {case['name']!r} sets {key!r}, not a factor (see "
                    "'factors.<name>' of the spec's doc)"
                )
    return Factor(CASE, values=tuple(value))


def _flat(combo: dict[str, Any]) -> dict[str, Any]:
    """A combination with its case (if any) replaced by the case's factor values."""
    out = {k: v for k, v in combo.items() if k != CASE}
    if CASE in combo:
        out.update({k: v for k, v in combo[CASE].items() if k != "name"})
    return out


def _labels(combo: dict[str, Any]) -> dict[str, Any]:
    """A combination as a row shows it: a case by its name."""
    return {k: (v["name"] if k == CASE else v) for k, v in combo.items()}


def _factor_from(source: str, name: str, value: Any, design: str) -> Factor:
    if name == CASE:
        return _case_factor(source, value, design)
    if is_wbc_factor(name):
        check_wbc_factor(source, name)
    elif name not in known_factors():
        others = [f for f in known_factors() if not is_wbc_factor(f)]
        raise ConfigError(
            f"{source}: unknown factor 'factors.{name}'; factors are the [jump] fields, "
            "controller_switches.<switch>, perturbation.<key>, planner.<setting> and the "
            "[wbc] numbers as wbc.<setting> or wbc.<phase>.<setting> (wbc.com.kp, "
            f"wbc.landing.torso_level.weight): {others}"
        )
    if name == "planner":  # the planners by name, each value one of the registry's
        for v in value if isinstance(value, list) else [value]:
            check_planner_name(v, f"{_where(source, 'factors.planner')} value")
    if design == "grid":
        if not isinstance(value, list):
            raise ConfigError(
                f"{_where(source, 'factors.' + name)} must be a list of values for a grid "
                f"sweep, got {value!r}"
            )
        if not value:
            raise ConfigError(f"{_where(source, 'factors.' + name)} is an empty list")
        kinds = {type(v).__name__ if not isinstance(v, int | float) else "number" for v in value}
        if isinstance(value[0], bool):
            kinds = {type(v).__name__ for v in value}
        if len(kinds) != 1:
            raise ConfigError(
                f"{_where(source, 'factors.' + name)} mixes value types {sorted(kinds)}"
            )
        seen: list[Any] = []
        for v in value:
            if v in seen:
                raise ConfigError(f"{_where(source, 'factors.' + name)} lists {v!r} twice")
            seen.append(v)
        return Factor(name, values=tuple(value))
    if not (isinstance(value, dict) and {"min", "max"} <= set(value) <= {"min", "max", "scale"}):
        raise ConfigError(
            f"{_where(source, 'factors.' + name)} must be a range {{ min = ..., max = ... }} "
            f'(optionally scale = "log") for a Latin-hypercube sweep, got {value!r}'
        )
    low, high = value["min"], value["max"]
    scale = value.get("scale", "linear")
    if scale not in SCALES:
        raise ConfigError(
            f"{_where(source, 'factors.' + name + '.scale')} must be one of {list(SCALES)}, "
            f"got {scale!r}"
        )
    for bound in (low, high):
        if (
            isinstance(bound, bool)
            or not isinstance(bound, int | float)
            or not math.isfinite(bound)
        ):
            raise ConfigError(
                f"{_where(source, 'factors.' + name)} bounds must be finite numbers, got {value!r}"
            )
    if not low < high:
        raise ConfigError(
            f"{_where(source, 'factors.' + name)} is an empty range: min {low} must be below max "
            f"{high}"
        )
    if scale == "log" and not low > 0:
        raise ConfigError(
            f"{_where(source, 'factors.' + name)} is on a log scale: min must be > 0, got {low}"
        )
    return Factor(name, low=float(low), high=float(high), scale=scale)


def latin_hypercube(n_samples: int, n_factors: int, seed: int) -> np.ndarray:
    """(n_samples, n_factors) points in [0, 1): each factor's range cut in ``n_samples``
    equal strata, one point per stratum, the strata shuffled per factor (seeded)."""
    rng = np.random.default_rng(seed)
    out = np.empty((n_samples, n_factors))
    for j in range(n_factors):
        out[:, j] = (rng.permutation(n_samples) + rng.random(n_samples)) / n_samples
    return out


def _base_tables(base: JumpConfig) -> dict[str, Any]:
    """The base config as the tables a cell's config is built from."""
    jump = {f.name: getattr(base, f.name) for f in fields(JumpConfig)}
    jump["controller_switches"] = dict(base.controller_switches)
    jump["perturbation"] = base.perturbation.to_dict()
    jump["planner_overrides"] = dict(base.planner_overrides)
    return jump


def cell_config(
    base: JumpConfig, factors: dict[str, Any], scenario: str, seed: int | None
) -> JumpConfig:
    """The config of one cell: the base with the factor values, scenario and seed set."""
    table = _base_tables(base)
    table["scenario"] = scenario
    perturbation = table["perturbation"]
    if seed is not None:
        perturbation["noise"]["seed"] = seed
    for name, value in factors.items():
        head, _, rest = name.partition(".")
        if head == "wbc":
            table["wbc"] = with_wbc_setting(table["wbc"], name, value)
        elif head == "controller_switches":
            table["controller_switches"] = {**table["controller_switches"], rest: value}
        elif head == "planner" and rest:
            table["planner_overrides"] = {**table["planner_overrides"], rest: value}
        elif head == "perturbation":
            sub, _, key = rest.partition(".")
            if key:
                perturbation[sub][key] = list(value) if isinstance(value, tuple) else value
            elif sub in perturbation["model"]:
                perturbation["model"][sub] = value
            else:
                perturbation[sub] = value
        elif _is_float_field(name) and isinstance(value, int) and not isinstance(value, bool):
            table[name] = float(value)
        else:
            table[name] = value
    table["perturbation"] = Perturbations.from_table(perturbation)
    return JumpConfig(**table)


def _is_float_field(name: str) -> bool:
    return any(f.name == name and f.type == "float" for f in fields(JumpConfig))


def _expand(spec: SweepSpec) -> tuple[Cell, ...]:
    if spec.design == "grid":
        grids = np.meshgrid(*[np.arange(len(f.values)) for f in spec.factors], indexing="ij")
        combos = [
            {f.name: f.values[int(g.ravel()[k])] for f, g in zip(spec.factors, grids, strict=True)}
            for k in range(grids[0].size if grids else 1)
        ]
    else:
        unit = latin_hypercube(spec.samples, len(spec.factors), spec.sample_seed)
        combos = [
            {
                f.name: (round(v) if _integer_factor(f.name) else v)
                for f, v in zip(spec.factors, f_low_high(spec.factors, row), strict=True)
            }
            for row in unit
        ]
    cells: list[Cell] = []
    seeds: tuple[int | None, ...] = spec.seeds if spec.seeds is not None else (None,)
    for combo in combos:
        for scenario in spec.scenarios:
            for seed in seeds:
                try:
                    config = cell_config(spec.base, _flat(combo), scenario, seed)
                except ConfigError as e:
                    raise ConfigError(f"{spec.source}: cell {_labels(combo)}: {e}") from None
                cells.append(Cell(len(cells), _labels(combo), scenario, seed, config, spec.reach))
    ids = [c.cell_id for c in cells]
    if len(set(ids)) != len(ids):
        raise ConfigError(
            f"{spec.source}: some cells have the same config (a factor or seed that changes "
            "nothing); every cell must be a different jump"
        )
    return tuple(cells)


def seeds_sweep_spec(
    name: str,
    base: JumpConfig,
    seeds: tuple[int, ...],
    factors: tuple[Factor, ...] = (),
    scenarios: tuple[str, ...] = SCENARIOS,
) -> SweepSpec:
    """A grid sweep built in code of ``base`` over noise seeds (and ``factors``, if any):
    one cell per factor combination, scenario and seed.

    Raises:
        ConfigError: No seed, a seed twice or below 0, or ``base`` has no measurement noise.
    """
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0:
        raise ConfigError(f"{name}: seeds must be distinct integers >= 0, got {list(seeds)}")
    if not base.perturbation.noise.enabled:
        raise ConfigError(
            f"{name}: the seeds vary the noise seed, but the config has no measurement noise"
        )
    spec = SweepSpec(
        name=name,
        design="grid",
        factors=factors,
        scenarios=tuple(scenarios),
        seeds=tuple(seeds),
        samples=0,
        sample_seed=0,
        base=base,
        source=f"<{name}>",
    )
    return SweepSpec(**{**spec.__dict__, "cells": _expand(spec)})


def f_low_high(factors: tuple[Factor, ...], unit_row: np.ndarray) -> list[float]:
    """Each factor's value at its point of ``unit_row`` (:meth:`Factor.at`)."""
    return [f.at(float(u)) for f, u in zip(factors, unit_row, strict=True)]


def _integer_factor(name: str) -> bool:
    return name in ("perturbation.delay_ticks", "perturbation.noise.seed")


def load_sweep_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec; every cell's config is built (and so checked) here."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"sweep spec '{path}' does not exist: expected a TOML file")
    text = path.read_text()
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"sweep spec '{path}' is not valid TOML: {e}") from None
    return sweep_spec_from_table(raw, str(path), path.parent, text)


def sweep_spec_from_table(
    raw: dict[str, Any], source: str = "<spec>", base_dir: Path | None = None, text: str = ""
) -> SweepSpec:
    """A :class:`SweepSpec` from the parsed TOML (see the module docstring)."""
    unknown = sorted(set(raw) - {"sweep", "base", "factors"})
    if unknown:
        raise ConfigError(
            f"{source}: unknown table(s) {unknown}; a sweep spec has [sweep], [base], [factors]"
        )
    sweep = raw.get("sweep", {})
    for key in sweep:
        if key not in SWEEP_KEYS:
            raise ConfigError(
                f"{source}: unknown key 'sweep.{key}'; known keys are {list(SWEEP_KEYS)}"
            )
    name = sweep.get("name", Path(source).stem)
    design = sweep.get("design", "grid")
    if design not in DESIGNS:
        raise ConfigError(
            f"{_where(source, 'sweep.design')} must be one of {list(DESIGNS)}, got {design!r}"
        )
    scenarios = sweep.get("scenarios", list(SCENARIOS))
    if (
        not isinstance(scenarios, list)
        or not scenarios
        or any(s not in SCENARIOS for s in scenarios)
        or len(set(scenarios)) != len(scenarios)
    ):
        raise ConfigError(
            f"{_where(source, 'sweep.scenarios')} must list some of {list(SCENARIOS)} once each, "
            f"got {scenarios!r}"
        )
    seeds = sweep.get("seeds")
    if seeds is not None and (
        not isinstance(seeds, list)
        or not seeds
        or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds)
        or len(set(seeds)) != len(seeds)
    ):
        raise ConfigError(
            f"{_where(source, 'sweep.seeds')} must be a list of distinct integers >= 0, got {seeds!r}"
        )
    samples = sweep.get("samples", 0)
    sample_seed = sweep.get("sample_seed", 0)
    for key, value in (("samples", samples), ("sample_seed", sample_seed)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(
                f"{_where(source, 'sweep.' + key)} must be an integer >= 0, got {value!r}"
            )
    reach = sweep.get("reach", False)
    if not isinstance(reach, bool):
        raise ConfigError(f"{_where(source, 'sweep.reach')} must be true or false, got {reach!r}")
    if design == "lhs" and samples < 1:
        raise ConfigError(
            f"{_where(source, 'sweep.samples')} must be >= 1 for a Latin-hypercube sweep"
        )
    base = _base_config(raw.get("base", {}), source, base_dir)
    if seeds is not None and not base.perturbation.noise.enabled:
        raise ConfigError(
            f"{_where(source, 'sweep.seeds')} varies the noise seed, but the base config has no "
            "measurement noise ([base.perturbation.noise]): the cells would be identical"
        )
    factors_table = raw.get("factors", {})
    if not isinstance(factors_table, dict):
        raise ConfigError(f"{source}: 'factors' must be a table [factors]")
    factors = tuple(_factor_from(source, k, v, design) for k, v in factors_table.items())
    if design == "lhs":
        for f in factors:
            if f.name in ("controller", "robot", "planner", CASE) or f.name.startswith(
                "controller_switches."
            ):
                raise ConfigError(
                    f"{_where(source, 'factors.' + f.name)} is not a number: a Latin-hypercube "
                    "sweep varies numbers; use a grid"
                )
    spec = SweepSpec(
        name=str(name),
        design=design,
        factors=factors,
        scenarios=tuple(scenarios),
        seeds=tuple(seeds) if seeds is not None else None,
        samples=samples,
        sample_seed=sample_seed,
        base=base,
        source=source,
        text=text,
        reach=reach,
    )
    return SweepSpec(**{**spec.__dict__, "cells": _expand(spec)})


def _base_config(table: Any, source: str, base_dir: Path | None) -> JumpConfig:
    if not isinstance(table, dict):
        raise ConfigError(f"{source}: 'base' must be a table [base]")
    unknown = sorted(set(table) - {"config", *TABLES})
    if unknown:
        raise ConfigError(
            f"{source}: unknown key(s) {['base.' + k for k in unknown]}; [base] holds 'config' "
            f"and the tables {list(TABLES)} of a jump config"
        )
    start = JumpConfig()
    if "config" in table:
        file = Path(table["config"])
        if not file.is_absolute() and base_dir is not None:
            file = base_dir / file
        start = load_jump_config(file)
    fields_table = {
        f.name: getattr(start, f.name)
        for f in fields(JumpConfig)
        if f.name != "perturbation" and getattr(start, f.name) is not None
    }
    fields_table.update(table.get("jump", {}))
    fields_table.update(wbc_table_to_fields(table.get("wbc", {}), source))
    if "perturbation" in table:
        fields_table["perturbation"] = Perturbations.from_table(table["perturbation"], source)
    else:
        fields_table["perturbation"] = start.perturbation
    if "planner" in table:
        fields_table["planner_overrides"] = {**start.planner_overrides, **dict(table["planner"])}
    return jump_config_from_table(fields_table, source)


__all__ = [
    "DESIGNS",
    "SCALES",
    "Cell",
    "Factor",
    "SweepSpec",
    "cell_config",
    "known_factors",
    "latin_hypercube",
    "load_sweep_spec",
    "seeds_sweep_spec",
    "sweep_spec_from_table",
]
