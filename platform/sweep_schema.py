"""The schema of sweep files (`sweeps/<name>.yaml`): every key each kind of sweep may hold, with its type.

Three kinds: a grid (`kind: grid`, Table 6.1's rows of cells), an Optuna search (`kind: optuna`) and a sweep of
another experiment family (`family: encoders`, Chapter 3's figures). An unknown key, a missing required key or
a value of the wrong type is one `ConfigError` line, `<file>: <key>: ...`, before any job is composed.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from platform.build import ConfigError
from typing import Any

SCALAR = (str, int, float, bool)
NUMBER = (int, float)


@dataclasses.dataclass(frozen=True)
class Field:
    """A key's type: a Python type (or tuple of them), `list`/`dict` of another Field, or a `Record`."""

    kind: Any
    required: bool = False
    items: Field | Record | None = None  # for lists and for the values of dicts
    choices: tuple = ()


@dataclasses.dataclass(frozen=True)
class Record:
    """A mapping with a fixed set of keys."""

    fields: dict[str, Field]
    required: bool = False


def required(kind, **options) -> Field:
    return Field(kind, required=True, **options)


def list_of(items, *, required: bool = False) -> Field:
    return Field(list, required=required, items=items)


STRINGS = Field(str)
CELL = Record({"row": required(str), "value": required(SCALAR)})  # one cell of a grid: its row's label and value

# A row is a label with either one varied parameter (`base`, `param`, `values`: a cell per value) or any
# `overrides` (one cell). The form decides the row's cells and their overrides (`row_cells`).
ROW = Record(
    {
        "label": required(str),
        "base": list_of(STRINGS),
        "param": Field(str),
        "values": list_of(Field(SCALAR)),
        "overrides": list_of(STRINGS),
        "seeds": Field(int),  # this row's seeds, instead of the sweep's (a `seeds=` override sets all)
        "comparable": Field(bool),  # false: shown in the table with a * and left out of the figures
        "figure": Field(str),
        "note": Field(str),  # shown beside the row in the report's tables
    }
)
VARIED = ("base", "param", "values")

GRID = Record(
    {
        "name": required(str),
        "kind": Field(str, choices=("grid",)),  # the default
        "budget": required(str),
        "seeds": required(int),
        "metric": required(str, choices=("eval/success", "eval/success_final")),
        "thesis_table": Field(str),
        "records": list_of(STRINGS),  # folders of committed run records (`<run key>.json`) the report also reads
        "rows": list_of(ROW, required=True),
        "tables": list_of(
            Record(  # the keys of the table kinds of platform/report/tables.py
                {
                    "kind": required(str, choices=("saturation", "iqm", "peers", "failure_rate")),
                    "title": Field(str),
                    "thesis": Field(dict),  # failure_rate: the thesis's share of failed runs, by row label
                    "rows": list_of(STRINGS),  # the rows (by label, or label prefix ending in ": ") it shows
                    "episodes": list_of(Field(int)),
                    "final": list_of(STRINGS),  # eval metrics, without `eval/`, averaged at the last episode
                    "metric": Field(str),
                    "peers": list_of(
                        Record(
                            {
                                "label": required(str),
                                "after": Field(str),  # the row it is shown after (default: at the end)
                                "curves": required(str),  # a folder of per-seed curves: seed<k>.json
                                "note": Field(str),
                            }
                        )
                    ),
                }
            )
        ),
        "findings": list_of(
            Record(
                {
                    "id": required(str),
                    "claim": required(str),
                    "kind": required(str, choices=("greater", "not_greater", "equivalent")),
                    "a": CELL,
                    "b": CELL,
                    "cells": list_of(CELL),
                }
            )
        ),
    }
)

OPTUNA = Record(
    {
        "name": required(str),
        "kind": required(str, choices=("optuna",)),
        "budget": required(str),
        "base": list_of(STRINGS, required=True),
        "metric": required(str),  # any logged metric
        "direction": Field(str, choices=("maximize", "minimize")),
        "n_trials": required(int),
        "sampler": Field(str),
        "pruner": Field(str),
        "pruner_startup_trials": Field(int),
        "storage": Field(str),
        "seed": Field(int),
        "space": Field(
            dict,
            required=True,
            items=Record(
                {
                    "type": required(str, choices=("float", "int", "categorical")),
                    "low": Field(NUMBER),
                    "high": Field(NUMBER),
                    "log": Field(bool),
                    "choices": list_of(Field(SCALAR)),
                }
            ),
        ),
    }
)


def family_record(family: str, own: dict[str, Field | Record]) -> Record:
    """A family's sweep file: the keys every family's sweep has alike (its name and title; workers, overrides and
    records, read by platform/families/jobs.py and reports.py), then the family's `own`."""
    shared = {
        "name": required(str),
        "family": required(str, choices=(family,)),
        "title": Field(str),
        "workers": Field(int),
        "overrides": list_of(STRINGS),
        "records": list_of(STRINGS),
    }
    return Record({**shared, **own})


ENCODERS = family_record(
    "encoders",
    {
        "figure": Field(str),
        "budget": required(str),
        "repetitions": required(int),
        "d_z": list_of(Field(int), required=True),
        "architectures": list_of(STRINGS, required=True),
        "panels": list_of(
            Record({"label": required(str), "overrides": list_of(STRINGS, required=True)}), required=True
        ),
        "findings": list_of(
            Record(  # the keys of the finding kinds of platform/families/encoders.py
                {
                    "id": required(str),
                    "claim": required(str),
                    "kind": required(str),
                    "architecture": Field(str),
                    "architectures": list_of(STRINGS),
                    "panel": Field(str),
                    "low": Field(NUMBER),
                    "about": Field(NUMBER),
                    "tolerance": Field(NUMBER),
                    "margin": Field(NUMBER),
                    "d_z_below": Field(int),
                    "faster": list_of(STRINGS),
                    "unchanged": list_of(STRINGS),
                    "metric": Field(str),
                    "above": Field(NUMBER),
                    "below": Field(NUMBER),
                    "lower": Field(str),
                    "higher": Field(str),
                    "d_z_min": Field(int),
                }
            )
        ),
        "findings_of": Field(str),  # another sweep's findings, judged on this one's runs
    },
)


CURIOSITY = family_record(
    "curiosity",
    {
        "seeds": required(int),
        "learners": list_of(STRINGS, required=True),
        "episode_steps": Field(int),
        "rows": list_of(
            Record({"label": required(str), "panel": Field(str), "overrides": list_of(STRINGS, required=True)}),
            required=True,
        ),
        "findings": list_of(
            Record(  # the keys of the finding kinds of platform/families/curiosity_report.py
                {
                    "id": required(str),
                    "claim": required(str),
                    "kind": required(
                        str,
                        choices=(
                            "increases",
                            "decreases",
                            "not_reduced",
                            "decreases_not_vanishing",
                            "fast_high_entropy",
                            "less_stable",
                        ),
                    ),
                    "row": Field(str),
                    "rows": list_of(STRINGS),
                    "learner": Field(str),
                    "metric": Field(str),
                    "tolerance": Field(NUMBER),
                    "floor": Field(NUMBER),
                    "action_dim": Field(int),
                }
            )
        ),
    },
)
BINOCULAR = family_record(
    "binocular",
    {
        "seeds": required(int),
        "findings": list_of(
            Record(  # the keys of the finding kinds of platform/families/binocular_report.py
                {
                    "id": required(str),
                    "claim": required(str),
                    "kind": required(str, choices=("sub_pixel_end", "within_iterations", "flat_untrained")),
                    "measure": required(str),
                    "threshold": required(NUMBER),
                    "joints": list_of(STRINGS),
                    "iterations": Field(int),
                }
            )
        ),
    },
)

BINOCULAR_OFFLINE = family_record(
    "binocular_offline",
    {
        "seeds": required(int),
        "joints": list_of(STRINGS, required=True),
        "sigmas": list_of(Field(NUMBER), required=True),
        "findings": list_of(
            Record(  # the keys of the finding kinds of platform/families/binocular_offline_report.py
                {
                    "id": required(str),
                    "claim": required(str),
                    "kind": required(str, choices=("v_centred", "sharper_as_sigma_falls", "fine_sharper_coarse_wider")),
                    "share": required(NUMBER),
                    "losses": list_of(STRINGS),
                    "loss": Field(str),
                    "tolerance": Field(NUMBER),
                    "depth": Field(NUMBER),
                    "at": Field(NUMBER),
                    "max_correlation": Field(NUMBER),
                }
            )
        ),
    },
)
FAMILY_SCHEMAS = {
    "encoders": ENCODERS,
    "curiosity": CURIOSITY,
    "binocular": BINOCULAR,
    "binocular_offline": BINOCULAR_OFFLINE,
}


def schema_of(sweep: dict) -> Record:
    if "family" in sweep:
        if sweep["family"] not in FAMILY_SCHEMAS:
            raise ConfigError(f"family: expected one of {', '.join(FAMILY_SCHEMAS)}, got {sweep['family']!r}")
        return FAMILY_SCHEMAS[sweep["family"]]
    return OPTUNA if sweep.get("kind") == "optuna" else GRID


def _type_name(kind) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(k.__name__ for k in kinds)


def _is(value, kind) -> bool:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if isinstance(value, bool) and bool not in kinds:
        return False  # YAML's true/false is no number
    return isinstance(value, kinds)


def _check(value, spec: Field | Record, key: str) -> None:
    if isinstance(spec, Record):
        if not isinstance(value, dict):
            raise ConfigError(f"{key}: expected a mapping with keys {', '.join(spec.fields)}, got {value!r}")
        check_record(value, spec, key)
        return
    if not _is(value, spec.kind):
        raise ConfigError(f"{key}: expected {_type_name(spec.kind)}, got {type(value).__name__} {value!r}")
    if spec.choices and value not in spec.choices:
        raise ConfigError(f"{key}: expected one of {', '.join(map(str, spec.choices))}, got {value!r}")
    if spec.items is not None and isinstance(value, list):
        for index, item in enumerate(value):
            _check(item, spec.items, f"{key}[{index}]")
    elif spec.items is not None:
        for name, item in value.items():
            _check(item, spec.items, f"{key}.{name}")


def check_record(values: dict, record: Record, prefix: str = "") -> None:
    dotted = f"{prefix}." if prefix else ""
    for key, value in values.items():
        if key not in record.fields:
            raise ConfigError(f"{dotted}{key}: unknown key (known: {', '.join(record.fields)})")
        _check(value, record.fields[key], f"{dotted}{key}")
    for key, spec in record.fields.items():
        if spec.required and key not in values:
            raise ConfigError(f"{dotted}{key}: missing")


def check_row_form(row: dict, key: str) -> None:
    """A row has `overrides` or all of `base`, `param` and `values`, not both forms."""
    varied = [name for name in VARIED if name in row]
    if "overrides" in row and varied:
        raise ConfigError(f"{key}: has overrides and {', '.join(varied)}: give a row one form or the other")
    if "overrides" not in row and len(varied) < len(VARIED):
        missing = ", ".join(name for name in VARIED if name not in row)
        raise ConfigError(f"{key}: {missing} missing (or give the row `overrides` instead)")


def check_sweep(sweep, path: Path) -> None:
    """Raise one ConfigError line `<file>: <key>: ...` if `sweep` (a parsed sweep file) breaks its schema."""
    if not isinstance(sweep, dict):
        raise ConfigError(f"{path}: expected a mapping of sweep keys, got {type(sweep).__name__}")
    try:
        schema = schema_of(sweep)
        check_record(sweep, schema)
        if schema is GRID:
            for index, row in enumerate(sweep["rows"]):
                check_row_form(row, f"rows[{index}]")
    except ConfigError as error:
        raise ConfigError(f"{path}: {error}") from None


NO_VALUE = ""  # the param and value of a row given as overrides: it varies nothing


def row_cells(row: dict) -> list[tuple[str, object, list[str]]]:
    """A row's cells as (param, value, the overrides that make the cell): one per value of its varied parameter
    (`base` then `param=value`), or its `overrides` as its one cell, with NO_VALUE as param and value."""
    if "overrides" in row:
        return [(NO_VALUE, NO_VALUE, list(row["overrides"]))]
    base = row.get("base", [])  # a checked sweep has one; a table built for given scores needs none
    return [(row["param"], value, [*base, f"{row['param']}={value}"]) for value in row["values"]]
