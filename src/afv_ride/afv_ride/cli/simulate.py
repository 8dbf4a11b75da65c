"""`afv-ride simulate` (not implemented yet)."""
from __future__ import annotations


def register(sub) -> None:
    parser = sub.add_parser('simulate', help='(not implemented yet)')
    parser.set_defaults(func=lambda args: (_ for _ in ()).throw(NotImplementedError('simulate')))
