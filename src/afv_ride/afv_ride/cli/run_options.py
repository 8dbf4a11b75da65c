"""The options that define a run (``afv-ride simulate`` and ``ride``), generated from the run's
settings, and the :class:`~afv_ride.run.spec.RunSpec` they describe.
"""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import TypeVar

from afv_dynamics.settings import ModelSettings
from afv_interfaces.specs import SpecError, add_options, fields, given_options
from afv_ride.run.spec import RUN_SETTINGS, RunSpec, RunSpecError
from afv_terrain.run import TerrainSettings

#: The CLI option of each run setting (generated: ``speed_kmh`` -> ``--speed-kmh``): errors
#: name what the user typed.
OPTION_NAMES = {f.name: f.option for cls in RUN_SETTINGS for f in fields(cls)}
#: Terrain settings the CLI does not offer: the run sets them from the model's preset.
DERIVED_TERRAIN = ('wheel_positions_m',)


S = TypeVar('S', TerrainSettings, ModelSettings)


def add_run_options(parser: argparse.ArgumentParser) -> None:
    """The options that define a run (simulate and ride), generated from the run's settings:
    each option's default is the spec's own object.
    """
    add_options(parser, TerrainSettings, skip=DERIVED_TERRAIN)
    add_options(parser, ModelSettings)


def spec_from_args(args: argparse.Namespace, batch: bool = False) -> RunSpec:
    """The run the options describe, validated (:meth:`RunSpec.validate`, errors naming the
    options); ``batch`` for simulate, which holds the whole run in memory.
    """
    parts = [settings_from_args(cls, args) for cls in RUN_SETTINGS]
    terrain_names = {f.name for f in fields(TerrainSettings)}
    spec = RunSpec(*parts, given=given_options(args) & terrain_names)
    spec.validate(OPTION_NAMES, batch=batch)
    return spec


def settings_from_args(cls: type[S], args: argparse.Namespace) -> S:
    """Run settings ``cls`` from the options :func:`add_run_options` made; a refused value is a
    RunSpecError naming the option.
    """
    values = {f.name: getattr(args, f.name) for f in fields(cls) if hasattr(args, f.name)}
    try:
        return cls(**values)
    except SpecError as exc:
        raise RunSpecError(_option_message(str(exc))) from None


def _option_message(message: str) -> str:
    """A settings error naming the option instead of the field (``--speed-kmh: ...``)."""
    name, sep, rest = message.partition(':')
    return f'{OPTION_NAMES[name]}{sep}{rest}' if sep and name in OPTION_NAMES else message


def check_output_file(path: str | None, option: str) -> None:
    """Refuse, before a run, an output file whose directory does not exist (the run would
    otherwise end in an error after all its work).
    """
    if path is None:
        return
    folder = Path(path).parent
    if not folder.is_dir():
        raise RunSpecError(f'{option}: directory {folder} does not exist (for {path})')
