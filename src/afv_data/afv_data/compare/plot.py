"""PNG like the paper's Fig. 8: the aligned time histories of A and B, and their PSDs."""
from __future__ import annotations

from pathlib import Path

from afv_data.compare.result import ComparisonResult
from afv_interfaces.errors import user_path


def save_comparison_png(result: ComparisonResult, path: str | Path, label_a: str = 'A',
                        label_b: str = 'B') -> Path:
    """Write a two-panel PNG: time histories overlaid (after alignment) and PSD overlay."""
    # Deferred: matplotlib takes ~0.3 s to import and only a PNG needs it.
    from matplotlib.figure import Figure

    path = Path(path)
    figure = Figure(figsize=(9.0, 7.0), layout='constrained')
    history, spectrum = figure.subplots(2, 1)
    shift = f', A shifted by {result.lag_s * 1e3:+.2f} ms' if result.aligned else ''
    history.plot(result.time, result.accel_b, lw=1.0, label=f'{label_b}: {result.b.source}')
    history.plot(result.time, result.accel_a, lw=1.0, alpha=0.8,
                 label=f'{label_a}: {result.a.source}')
    history.set(xlabel='time (s, B)', ylabel='seat acceleration (m/s$^2$)',
                title=f'Seat acceleration{shift}; {result.weighting} a_w ratio A/B '
                      f'{result.weighted_rms_ratio:.3f}, correlation {result.correlation:.3f}')
    history.grid(True, alpha=0.3)
    history.legend(loc='upper right', fontsize=8)
    spectra = result.spectra
    keep = spectra.frequency_hz > 0.0
    spectrum.loglog(spectra.frequency_hz[keep], spectra.b[keep], lw=1.0, label=label_b)
    spectrum.loglog(spectra.frequency_hz[keep], spectra.a[keep], lw=1.0, alpha=0.8, label=label_a)
    spectrum.set(xlabel='frequency (Hz)', ylabel='PSD ((m/s$^2$)$^2$/Hz)',
                 title=f'Welch PSD at {result.rate_hz:g} Hz')
    spectrum.grid(True, which='both', alpha=0.3)
    spectrum.legend(loc='upper right', fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    with user_path(path, 'write the plot'):
        figure.savefig(path, dpi=110)
    return path
