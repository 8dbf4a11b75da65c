"""`afv-ride seat-opt` (not implemented yet)."""
from __future__ import annotations


def register(sub) -> None:
    parser = sub.add_parser('seat-opt', help='(not implemented yet)')
    parser.set_defaults(func=lambda args: (_ for _ in ()).throw(NotImplementedError('seat-opt')))
