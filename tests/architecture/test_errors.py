"""Every exception the project defines derives from the one base, AfvRideError."""
from __future__ import annotations

import importlib
import importlib.util
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

from afv_interfaces.errors import AfvRideError, InputError, check_positive

#: Every package of the project (a folder of src/ with a package.xml).
PACKAGES = tuple(sorted(manifest.parent.name for manifest in
                        (Path(__file__).resolve().parents[2] / 'src').glob('*/package.xml')))
#: Not errors of the project: a stop by signal is an interrupt (Ctrl-C semantics), and a
#: warning is a warning.
NOT_ERRORS = {'afv_data.daq.errors.ImportInterrupted', 'afv_data.daq.errors.DaqWarning'}


def project_exception_classes() -> dict[str, type]:
    found: dict[str, type] = {}
    for package_name in PACKAGES:
        try:
            package = importlib.import_module(package_name)
        except ImportError as exc:   # pragma: no cover - a package not installed
            pytest.skip(f'{package_name} not importable: {exc}')
        for info in pkgutil.walk_packages(package.__path__, f'{package_name}.'):
            try:
                module = importlib.import_module(info.name)
            except ImportError:      # a ROS module under Python 3.12 (no rclpy there)
                continue
            for name, cls in inspect.getmembers(module, inspect.isclass):
                if cls.__module__ == info.name and issubclass(cls, BaseException):
                    found[f'{info.name}.{name}'] = cls
    return found


def test_every_project_exception_derives_from_the_base():
    classes = project_exception_classes()
    assert len(classes) >= 20, sorted(classes)   # the walk found the packages' errors
    strays = sorted(name for name, cls in classes.items()
                    if name not in NOT_ERRORS and not issubclass(cls, AfvRideError))
    assert strays == []


#: The contract package's classes, which every area may derive from.
CONTRACT = {'afv_interfaces.errors.AfvRideError', 'afv_interfaces.errors.InputError',
            'afv_interfaces.specs.SpecError'}


def _name(cls: type) -> str:
    return f'{cls.__module__}.{cls.__qualname__}'


def test_each_error_has_one_project_base_from_its_own_package_or_the_contract():
    """No cross-area inheritance: an error of the terrain is not also a profile, sampling
    and spec error, a ride-limit error is not a terrain one. Builtin bases (ValueError,
    RuntimeError) beside the one project base are fine.
    """
    wrong = []
    for name, cls in project_exception_classes().items():
        if name in NOT_ERRORS or cls is AfvRideError:
            continue
        bases = [base for base in cls.__bases__ if issubclass(base, AfvRideError)]
        package = name.partition('.')[0]
        if len(bases) != 1 or not (_name(bases[0]) in CONTRACT
                                   or _name(bases[0]).partition('.')[0] == package):
            wrong.append(f'{name}({", ".join(_name(base) for base in bases)})')
    assert wrong == []


def test_the_architecture_table_names_every_error_class():
    """docs/ARCHITECTURE.md's table of the errors per area is the inventory: no class missing
    from it, none listed that is gone.
    """
    text = (Path(__file__).resolve().parents[2] / 'docs' / 'ARCHITECTURE.md').read_text()
    table = text.partition('| area (package) | classes callers catch (base) |')[2]
    table = table.partition('\n\n')[0]
    named = set(re.findall(r'`(\w+(?:Error|Cancelled))`', table)) - {'ValueError',
                                                                     'RuntimeError'}
    walked = {name.rpartition('.')[2] for name in project_exception_classes()
              if name not in NOT_ERRORS}
    assert walked - named == set(), 'a class the table does not list'
    if importlib.util.find_spec('rclpy') is not None:    # else the walk skipped ROS modules
        assert named - walked == set(), 'listed, but no such class'


def test_input_errors_stay_value_errors():
    # numpy-style callers and the CLI's one-line handler catch ValueError.
    assert issubclass(InputError, ValueError)
    assert issubclass(InputError, AfvRideError)


class _AreaError(InputError):
    pass


@pytest.mark.parametrize('value', [0, -1.0, float('nan'), float('inf'), 'fast', None, True])
def test_check_positive_refuses_what_is_not_a_finite_number_above_zero(value):
    with pytest.raises(_AreaError) as error:
        check_positive(value, 'speed_kmh', error=_AreaError, source='run.yaml', unit='km/h')
    assert str(error.value) == (f'run.yaml: speed_kmh: expected a finite number > 0 km/h, '
                                f'got {value!r}')


def test_check_positive_returns_a_float():
    assert check_positive('2.5', 'height_m') == 2.5
    assert type(check_positive(3, 'height_m')) is float
