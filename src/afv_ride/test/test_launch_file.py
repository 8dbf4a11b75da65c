"""ride.launch.xml names only what the packages declare (launch is not installable here).

Each <node> is checked against the package it names: the executable is one of its console
scripts, the node class behind it is built with the launch file's parameters (its parameter
files and <param> values) and must take the node name given and declare every parameter set.
"""
import importlib
import importlib.metadata
import inspect
import pkgutil
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

SRC = Path(__file__).resolve().parents[2]
LAUNCH = SRC / 'afv_ride' / 'launch' / 'ride.launch.xml'
FIND_SHARE = re.compile(r'^\$\(find-pkg-share (\w+)\)/(.+)$')


EVAL = re.compile(r"^\$\(eval '(.*)'\)$")


def _substitute(text: str, args: dict) -> str:
    """Launch's $(var NAME) and a whole-value $(eval 'EXPR') (a Python expression, as
    launch's PythonExpression evaluates it; a backslash-quote is a quote inside it).
    """
    text = re.sub(r'\$\(var (\w+)\)', lambda m: args[m.group(1)], text)
    found = EVAL.match(text)
    if found:
        text = str(eval(found.group(1).replace("\\'", "'")))     # noqa: S307 (our own file)
    return text


def _nodes(**arguments):
    """Each node as launch would start it with the launch ``arguments`` given (name:=value)."""
    root = ET.parse(LAUNCH).getroot()
    args = {a.get('name'): a.get('default') for a in root.iter('arg')}
    args.update(arguments)
    for let in root.iter('let'):
        args[let.get('name')] = _substitute(let.get('value'), args)
    for node in root.iter('node'):
        files, values = [], {}
        for param in node.iter('param'):
            if param.get('from'):
                package, rest = FIND_SHARE.match(param.get('from')).groups()
                files.append(SRC / package / rest)          # share/<pkg>/X is <pkg>/X here
            else:
                values[param.get('name')] = yaml.safe_load(_substitute(param.get('value'),
                                                                       args))
        yield node.get('pkg'), node.get('exec'), node.get('name'), files, values


@pytest.mark.parametrize('mode', ['realtime', 'fast'])
def test_fast_mode_puts_dynamics_and_recorder_on_sim_time(mode):
    values = {name: v for _, _, name, _, v in _nodes(mode=mode)}
    assert values['terrain']['mode'] == mode
    for name in ('dynamics', 'recorder'):
        assert values[name]['use_sim_time'] is (mode == 'fast'), (name, values[name])


def test_every_node_ends_with_the_run():
    """The terrain's run ends the launch: each node exits with it (exit_when_done)."""
    assert {name: v.get('exit_when_done') for _, _, name, _, v in _nodes()} == {
        'terrain': True, 'dynamics': True, 'recorder': True}


def test_a_namespace_argument_namespaces_every_node():
    root = ET.parse(LAUNCH).getroot()
    assert '/' in {a.get('default') for a in root.iter('arg') if a.get('name') == 'namespace'}
    group, = root.iter('group')
    first = list(group)[0]
    assert (first.tag, first.get('namespace')) == ('push_ros_namespace', '$(var namespace)')
    assert {n.get('name') for n in group.iter('node')} == {n.get('name') for n in
                                                           root.iter('node')}


def _node_class(package: str, executable: str):
    nodes = importlib.import_module(f'{package}.nodes')
    for info in pkgutil.iter_modules(nodes.__path__):
        module = importlib.import_module(f'{package}.nodes.{info.name}')
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if getattr(cls, 'executable', None) == executable and cls.__module__ == module.__name__:
                return cls
    raise AssertionError(f'{package} has no node class for executable {executable!r}')


def _file_parameters(path: Path, node_name: str) -> dict:
    tree = yaml.safe_load(path.read_text())
    params = {}
    for key in ('/**', node_name, f'/{node_name}'):          # the keys launch applies
        params.update((tree.get(key) or {}).get('ros__parameters', {}))
    assert params, f'{path}: no ros__parameters for {node_name!r} or /**'
    return params


def test_launch_file_uses_the_node_names_of_the_contract():
    from afv_interfaces import names
    launched = [name for _, _, name, _, _ in _nodes()]
    assert launched and set(launched) <= set(names.NODE_NAMES), launched
    assert 'push_ros_namespace' in LAUNCH.read_text()       # how to namespace the graph


def test_every_file_the_launch_file_names_is_installed():
    setup = (SRC / 'afv_ride' / 'setup.py').read_text()
    assert "glob('launch/*.launch.xml')" in setup
    for package, executable, _, files, _ in _nodes():
        scripts = {ep.name for ep in importlib.metadata.entry_points(group='console_scripts')
                   if ep.module.startswith(f'{package}.')}
        assert executable in scripts, (package, executable, scripts)
        for path in files:
            assert path.is_file(), path
            assert "glob('config/*.yaml')" in (SRC / package / 'setup.py').read_text()


@pytest.mark.ros
@pytest.mark.parametrize('package, executable, name, files, values', list(_nodes()),
                         ids=lambda v: v if isinstance(v, str) else '')
def test_launched_node_takes_its_name_and_declares_every_parameter(tmp_path, package,
                                                                   executable, name, files,
                                                                   values):
    import rclpy
    from rclpy.context import Context

    from afv_interfaces.testing import domain_id, require_localhost_discovery
    params = {}
    for path in files:
        params.update(_file_parameters(path, name))
    params.update(values)
    # As launch passes them: the parameter files, then each <param> as -p (rcl's own parser).
    ros_args = ['--ros-args']
    for path in files:
        ros_args += ['--params-file', str(path)]
    for key, value in values.items():
        ros_args += ['-p', f'{key}:={yaml.safe_dump(value, default_flow_style=True).strip()}']
    if 'bag_path' in params:                      # never write into the work tree
        params['bag_path'] = str(tmp_path / 'bag')
        ros_args += ['-p', f"bag_path:={params['bag_path']}"]
    cls = _node_class(package, executable)
    require_localhost_discovery()
    ctx = Context()
    rclpy.init(args=ros_args, context=ctx, domain_id=domain_id())
    try:
        node = cls(context=ctx)
        try:
            assert node.get_name() == name
            undeclared = sorted(k for k in params if not node.has_parameter(k))
            assert not undeclared, f'{executable}: launch sets undeclared {undeclared}'
            for key, value in params.items():
                got = node.get_parameter(key).value
                got = list(got) if isinstance(got, (tuple, list)) else got
                assert got == value or (got != got and value != value), (key, got, value)
        finally:
            close = getattr(node, 'close', None)
            if close:
                close()
            node.destroy_node()
    finally:
        ctx.try_shutdown()
