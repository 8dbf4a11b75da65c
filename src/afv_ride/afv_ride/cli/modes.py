"""`afv-ride modes` (not implemented yet)."""
from __future__ import annotations


def register(sub) -> None:
    parser = sub.add_parser('modes', help='(not implemented yet)')
    parser.set_defaults(func=lambda args: (_ for _ in ()).throw(NotImplementedError('modes')))
