"""The PNG of a ride run: seat and head vertical acceleration vs time (matplotlib when drawn)."""
from __future__ import annotations

import numpy as np

from afv_interfaces.errors import user_path
from afv_ride.run.figures import REPORTED


def plot_run(path: str, time: np.ndarray, outputs: dict[str, np.ndarray], title: str) -> None:
    """PNG of seat and head vertical acceleration vs time."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 5.5))
    axes = fig.subplots(len(REPORTED), 1, sharex=True)
    for ax, (label, name) in zip(axes, REPORTED, strict=True):
        ax.plot(time, outputs[name], lw=0.8)
        ax.set_ylabel(f'{label} accel. (m/s²)')
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel('time (s)')
    axes[0].set_title(title)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=110)
