"""Choices and defaults of a comparison (light: ``afv-ride compare``'s parser reads them
without the bag reader or scipy; :mod:`.comparison` uses the same objects).
"""
from __future__ import annotations

#: How the two records' stamps are taken (``compare_signals(stamps=...)``), the first the
#: default.
STAMP_MODES = ('auto', 'absolute', 'start')
#: The ISO 2631-1 weighting of the figures, and the order of B's sensor high-pass.
DEFAULT_WEIGHTING = 'Wk'
DEFAULT_HIGHPASS_ORDER = 1
