"""`afv-ride freqresp` (not implemented yet)."""
from __future__ import annotations


def register(sub) -> None:
    parser = sub.add_parser('freqresp', help='(not implemented yet)')
    parser.set_defaults(func=lambda args: (_ for _ in ()).throw(NotImplementedError('freqresp')))
