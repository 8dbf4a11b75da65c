"""ISO 2631-1 frequency weighting and comfort metrics (plain numpy/scipy, no rclpy).

Modules: ``parameters`` (the weighting table), ``weighting`` (analogue sections, exact
response, bilinear SOS, filtering from rest), ``metrics`` (a_w, running r.m.s., MTVV, VDV,
crest factor, ratios), ``figures`` (:class:`SignalFigures`, the one figures type of every
output, :class:`SignalFiguresAccumulator` block by block, :func:`signal_figures` in one call,
:func:`spectrum_figures` of a PSD), ``running`` (:class:`RunningComfort`, the weighted
figures block-wise), ``spectrum`` (a_w from a PSD or line spectrum), ``reaction`` (Annex C
labels), ``absorbed_power`` (vertical, as in Chrono).

The names load their module on first use (PEP 562, :mod:`afv_interfaces.lazy`): a
light submodule (``parameters``, ``reaction``) is imported without scipy.signal.
"""
from afv_interfaces.lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    '.absorbed_power': ('absorbed_power_coefficient', 'absorbed_power_from_spectrum',
                        'absorbed_power_response', 'absorbed_power_sos',
                        'absorbed_power_vertical'),
    '.errors': ('ComfortError',),
    '.figures': ('FIGURE_KEYS', 'SPECTRUM_FIGURE_KEYS', 'SignalFigures',
                 'SignalFiguresAccumulator', 'signal_figures', 'spectrum_figures',
                 'upsampling_factor'),
    '.metrics': ('DEFAULT_TAU', 'MTVV_RATIO_LIMIT', 'VDV_RATIO_LIMIT',
                 'additional_methods_needed', 'crest_factor', 'mtvv', 'mtvv_ratio', 'peak', 'rms',
                 'running_rms', 'vdv', 'vdv_ratio', 'weighted_rms'),
    '.parameters': ('WEIGHTING_NAMES', 'WeightingParameters', 'minimum_sample_rate',
                    'weighting_parameters'),
    '.reaction': ('COMFORT_REACTION_BANDS', 'COMFORT_REACTION_CUT_POINTS', 'comfort_reaction',
                  'comfort_reactions'),
    '.running': ('RunningComfort',),
    '.spectrum': ('weighted_rms_from_spectrum',),
    '.weighting': ('analog_sections', 'analog_zpk', 'apply_weighting',
                   'weighting_response', 'weighting_sos'),
})
