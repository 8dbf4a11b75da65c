"""Plots use matplotlib's object API: no module imports pyplot or chooses a backend.

``matplotlib.figure.Figure`` keeps no global state and its ``savefig`` picks the Agg
canvas for a PNG by itself, so no code needs ``matplotlib.use('Agg')`` (which, called in
one place, changes every later plot of the process) or pyplot's figure registry.
"""
import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / 'src'


def test_no_module_imports_pyplot_or_sets_a_backend():
    found = []
    for path in sorted(SRC.glob('*/*/**/*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f'{node.module}.{a.name}' for a in node.names]
            elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                  and node.func.attr == 'use' and isinstance(node.func.value, ast.Name)
                  and node.func.value.id in ('matplotlib', 'mpl')):
                names = ['matplotlib.use']
            found += [f'{path.relative_to(SRC)}:{node.lineno}: {n}' for n in names
                      if n in ('matplotlib.pyplot', 'matplotlib.use')]
    assert not found, found
