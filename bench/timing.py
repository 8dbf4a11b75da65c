"""Timing helper shared by the benches (run as scripts: bench/ is on sys.path)."""
from __future__ import annotations

import time

import numpy as np


def best_time(fn, repeats: int, budget: float = 1.0):
    """Min wall time over ``repeats`` runs (fewer, at least one, once ``budget`` s is spent)."""
    best, out, spent = np.inf, None, 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        elapsed = time.perf_counter() - t0
        best, spent = min(best, elapsed), spent + elapsed
        if spent > budget:
            break
    return best, out
