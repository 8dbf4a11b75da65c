"""The summary comfort figures of one record, and how to compute them in one call."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from . import metrics
from .weighting import apply_weighting


@dataclass(frozen=True)
class ComfortFigures:
    """ISO 2631-1 figures of one acceleration record (SI units).

    Attributes
    ----------
    weighted_rms : float
        a_w, m/s^2.
    vdv : float
        Vibration dose value, m/s^1.75.
    mtvv : float
        Maximum transient vibration value (running r.m.s. maximum), m/s^2.
    crest_factor : float
        peak / weighted_rms (NaN if a_w = 0).
    peak : float
        Peak |a_w|, m/s^2.
    rms : float
        Unweighted r.m.s. of the input, m/s^2.
    duration : float
        Record length T, s.
    """

    weighted_rms: float
    vdv: float
    mtvv: float
    crest_factor: float
    peak: float
    rms: float
    duration: float

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w (ISO 2631-1 Eq. 7)."""
        return metrics.mtvv_ratio(self.mtvv, self.weighted_rms)

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w T^(1/4)) (ISO 2631-1 Eq. 8)."""
        return metrics.vdv_ratio(self.vdv, self.weighted_rms, self.duration)

    @property
    def additional_methods_needed(self) -> bool:
        """MTVV/a_w > 1.5 or VDV/(a_w T^1/4) > 1.75: the basic method is not enough."""
        return metrics.additional_methods_needed(self.mtvv_ratio, self.vdv_ratio)

    def to_dict(self) -> dict[str, float | bool]:
        """The fields, plus ``mtvv_ratio``, ``vdv_ratio`` and ``additional_methods_needed``.

        Keys say what is weighted: ``peak`` -> ``weighted_peak`` (|a_w|), ``rms`` ->
        ``unweighted_rms`` (of the input), so that a reader of the JSON cannot mistake one
        for the other.
        """
        values: dict[str, float | bool] = dataclasses.asdict(self)
        values['weighted_peak'] = values.pop('peak')
        values['unweighted_rms'] = values.pop('rms')
        values.update(mtvv_ratio=self.mtvv_ratio, vdv_ratio=self.vdv_ratio,
                      additional_methods_needed=self.additional_methods_needed)
        return values


def figures_of_weighted(weighted_accel, fs: float, tau: float = metrics.DEFAULT_TAU,
                        unweighted_rms: float | None = None,
                        mtvv_method: str = 'exponential') -> ComfortFigures:
    """:class:`ComfortFigures` of an already weighted signal a_w (1-D, m/s^2).

    ``unweighted_rms`` defaults to the r.m.s. of ``weighted_accel`` itself.
    """
    x = metrics.as_signal(weighted_accel, 'weighted_accel')
    fs = metrics.check_positive(fs, 'fs', 'Hz')
    return ComfortFigures(
        weighted_rms=metrics.rms(x),
        vdv=metrics.vdv(x, fs),
        mtvv=metrics.mtvv(x, fs, tau, mtvv_method),
        crest_factor=metrics.crest_factor(x),
        peak=metrics.peak(x),
        rms=metrics.rms(x) if unweighted_rms is None else float(unweighted_rms),
        duration=x.size / fs,
    )


def comfort_figures(accel, fs: float, weighting: str | None = 'Wk',
                    tau: float = metrics.DEFAULT_TAU,
                    mtvv_method: str = 'exponential') -> ComfortFigures:
    """Weight ``accel`` from rest and return its :class:`ComfortFigures`.

    Parameters
    ----------
    accel : array_like
        Acceleration in m/s^2, 1-D, sampled at ``fs``.
    fs : float
        Sample rate in Hz (>= 500 Hz for Wk and Wd, see ``weighting_sos``).
    weighting : str or None
        Weighting name; ``None`` evaluates the signal unweighted.
    tau : float
        Running r.m.s. integration time for the MTVV, s.
    mtvv_method : {'exponential', 'linear'}
        Running r.m.s. used for the MTVV; exponential matches :class:`RunningComfort`.
    """
    x = metrics.as_signal(accel)
    weighted = x if weighting is None else apply_weighting(weighting, x, fs)
    return figures_of_weighted(weighted, fs, tau, unweighted_rms=metrics.rms(x),
                               mtvv_method=mtvv_method)


