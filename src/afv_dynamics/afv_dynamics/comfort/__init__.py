"""ISO 2631-1 frequency weighting and comfort metrics (plain numpy/scipy, no rclpy).

Modules: ``parameters`` (the weighting table), ``weighting`` (analogue sections, exact
response, bilinear SOS, filtering from rest), ``metrics`` (a_w, running r.m.s., MTVV, VDV,
crest factor, ratios), ``figures`` (:class:`SignalFigures`, the one figures type of every
output, :class:`SignalFiguresAccumulator` block by block, :func:`signal_figures` in one call,
:func:`spectrum_figures` of a PSD), ``running`` (:class:`RunningComfort`, the weighted
figures block-wise), ``spectrum`` (a_w from a PSD or line spectrum), ``reaction`` (Annex C
labels), ``absorbed_power`` (vertical, as in Chrono).
"""
from .absorbed_power import (
    absorbed_power_coefficient,
    absorbed_power_from_spectrum,
    absorbed_power_response,
    absorbed_power_sos,
    absorbed_power_vertical,
)
from .errors import ComfortError
from .figures import (
    FIGURE_KEYS,
    SPECTRUM_FIGURE_KEYS,
    SignalFigures,
    SignalFiguresAccumulator,
    signal_figures,
    spectrum_figures,
    upsampling_factor,
)
from .metrics import (
    DEFAULT_TAU,
    MTVV_RATIO_LIMIT,
    VDV_RATIO_LIMIT,
    additional_methods_needed,
    crest_factor,
    mtvv,
    mtvv_ratio,
    peak,
    rms,
    running_rms,
    vdv,
    vdv_ratio,
    weighted_rms,
)
from .parameters import WEIGHTING_NAMES, WeightingParameters, weighting_parameters
from .reaction import (
    COMFORT_REACTION_BANDS,
    COMFORT_REACTION_CUT_POINTS,
    comfort_reaction,
    comfort_reactions,
)
from .running import RunningComfort
from .spectrum import weighted_rms_from_spectrum
from .weighting import (
    analog_sections,
    analog_zpk,
    apply_weighting,
    initial_state,
    minimum_sample_rate,
    weighting_response,
    weighting_sos,
)

__all__ = [
    'COMFORT_REACTION_BANDS', 'COMFORT_REACTION_CUT_POINTS', 'DEFAULT_TAU', 'FIGURE_KEYS',
    'MTVV_RATIO_LIMIT', 'SPECTRUM_FIGURE_KEYS', 'VDV_RATIO_LIMIT', 'WEIGHTING_NAMES',
    'ComfortError', 'RunningComfort', 'SignalFigures', 'SignalFiguresAccumulator',
    'WeightingParameters',
    'absorbed_power_coefficient', 'absorbed_power_from_spectrum', 'absorbed_power_response',
    'absorbed_power_sos', 'absorbed_power_vertical',
    'additional_methods_needed', 'analog_sections', 'analog_zpk', 'apply_weighting',
    'comfort_reaction', 'comfort_reactions', 'crest_factor', 'initial_state',
    'minimum_sample_rate', 'mtvv', 'mtvv_ratio', 'peak', 'rms', 'running_rms',
    'signal_figures', 'spectrum_figures', 'upsampling_factor', 'vdv', 'vdv_ratio',
    'weighted_rms', 'weighted_rms_from_spectrum', 'weighting_parameters', 'weighting_response',
    'weighting_sos',
]
