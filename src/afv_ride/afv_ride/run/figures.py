"""The figures reported for a ride run: seat and head comfort (no rclpy).

The same for ``afv-ride simulate`` and ``afv-ride ride`` (whose end-of-run figures,
:mod:`afv_data.end_of_run`, read back from the bag, have the same keys).
"""
from __future__ import annotations

from typing import Any

import numpy as np

#: (label, model output) of each reported series: the seat and head vertical accelerations.
REPORTED = (('seat', 'seat.acceleration'), ('head', 'head.acceleration'))


def run_figures(outputs: dict[str, np.ndarray], sample_rate_hz: float) -> dict[str, Any]:
    """``{'seat': {...}, 'head': {...}}``: the :class:`~afv_dynamics.comfort.SignalFigures`
    (``to_dict()``, Wk) of the named vertical acceleration series.
    """
    from afv_dynamics.comfort import signal_figures  # scipy.signal: when figures are made
    return {label: signal_figures(outputs[name], sample_rate_hz, 'Wk').to_dict()
            for label, name in REPORTED}
