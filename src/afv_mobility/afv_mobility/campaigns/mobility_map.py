"""The mobility map: ride-limiting speed vs roughness, one curve per seat design.

One panel per terrain kind: random roads against the r.m.s. elevation over the ISO 8608
band (m, log, the road classes named under their ticks, inches on the top axis) and
half-round obstacles against their height (m). Up to :data:`MAX_STYLES` designs get a colour
and a marker each. More designs are faceted (a column of panels per value of the design axis
with the fewest values, when that leaves at most :data:`MAX_STYLES` a panel), or else the
best, the median, the worst and the preset's own design are highlighted with the rest in
grey. A limit not reached by the top speed of the scan is a vertex at that speed with an
arrow up from it; one already over at the lowest speed, a vertex there with an arrow down.
The speed where each highlighted curve ends is written at the right of its panel.
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import pyarrow as pa

from afv_interfaces.errors import user_path
from afv_mobility.ride_limits import AT_LOWEST, INCH, NOT_REACHED, VehicleSpec

from .spec import Campaign
from .summary import (
    DESIGN,
    LimitPoint,
    criterion_phrase,
    design_label,
    limit_points,
    speed_text,
    varying_axes,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

MAX_STYLES = 8
MAX_FACETS = 4
COLORS = ('#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2',
          '#17becf')                                # tab10 without its grey and olive
MARKERS = ('o', 's', 'D', 'P', 'X', '*', 'h', 'p')  # no triangles: those read as arrows
GREY = '#b0b0b0'
ARROW_PT = 16.0                                     # arrow length (points)
ROLES = ('best', 'median', 'worst', "preset's seat")


@dataclass(frozen=True)
class Curve:
    """A design drawn in a panel: its style (None: grey, unlabelled) and legend label."""

    design: tuple
    label: str
    style: int | None


def facets(designs: list[tuple]) -> tuple[str | None, list[list[tuple]]]:
    """(the faceting DESIGN column or None, the designs of each facet)."""
    if len(designs) <= MAX_STYLES:
        return None, [designs]
    for name in sorted(varying_axes(designs), key=lambda n: len({d[DESIGN.index(n)]
                                                                  for d in designs})):
        i = DESIGN.index(name)
        values = list(dict.fromkeys(d[i] for d in designs))
        groups = [[d for d in designs if d[i] == v] for v in values]
        if len(groups) <= MAX_FACETS and max(map(len, groups)) <= MAX_STYLES:
            return name, groups
    return None, [designs]


def highlighted(designs: list[tuple], points: list[LimitPoint], campaign: Campaign,
                varying: list[str]) -> list[Curve]:
    """Each design of one panel as a curve: all styled, or best/median/worst/preset's."""
    if len(designs) <= MAX_STYLES:
        return [Curve(d, design_label(d, varying), n) for n, d in enumerate(designs)]
    limits = campaign.limits
    score = {d: sum(p.shown_kmh(limits) for p in points if p.design == d) for d in designs}
    ranked = sorted(designs, key=lambda d: -score[d])
    roles: dict[tuple, list[str]] = {}
    for role, design in zip(ROLES, (ranked[0], ranked[len(ranked) // 2], ranked[-1]),
                            strict=False):
        roles.setdefault(design, []).append(role)
    for design in designs:
        preset = VehicleSpec(preset=design[0], input_mode=design[1]).describe()
        if (preset['seat_stiffness'], preset['seat_damping'], preset['seat_x']) == design[2:]:
            roles.setdefault(design, []).append(ROLES[-1])
    # A role keeps its style in every panel (the best is blue wherever it is drawn).
    return [Curve(d, f'{", ".join(roles[d])}: {design_label(d, varying)}', ROLES.index(
                  roles[d][0])) if d in roles else Curve(d, '', None) for d in designs]


def mobility_map_figure(table: pa.Table, campaign: Campaign) -> Figure | None:
    """The map as a matplotlib Figure; None when the table has no limits."""
    points = limit_points(table)
    if not points or campaign.limits is None:
        return None
    # Deferred: matplotlib takes ~0.3 s to import and only a map needs it.
    from matplotlib.figure import Figure

    kinds = [k for k in ('random', 'obstacle') if any(p.terrain == k for p in points)]
    designs = list(dict.fromkeys(p.design for p in points))
    varying = varying_axes(designs)
    facet_axis, groups = facets(designs)
    # Terrain kinds side by side; with facets, a row per kind and a column per facet.
    shape = (1, len(kinds)) if len(groups) == 1 else (len(kinds), len(groups))
    fig = Figure(figsize=(6.4 * shape[1] + 1.0, 4.4 * shape[0] + 1.0), layout='constrained',
                 dpi=100)
    axes = fig.subplots(*shape, squeeze=False)
    for r, kind in enumerate(kinds):
        for c, group in enumerate(groups):
            ax = axes[0][r] if len(groups) == 1 else axes[r][c]
            here = [p for p in points if p.terrain == kind and p.design in group]
            label_axes = [n for n in varying if n != facet_axis]
            curves = highlighted([d for d in group if any(p.design == d for p in here)],
                                 here, campaign, label_axes)
            _panel(ax, kind, here, curves, campaign)
            title = _panel_title(kind, here[0].criterion, campaign)
            if facet_axis is not None:
                title = f'{design_label(group[0], [facet_axis])}: {title}'
            ax.set_title(title, fontsize=9)
    criteria = '; '.join(f'{criterion_phrase(next(p.criterion for p in points if p.terrain == k))}'
                         f' {"on random roads" if k == "random" else "over obstacles"}'
                         for k in kinds)
    lines = _title(campaign, designs, facet_axis, criteria).splitlines()
    width = int(fig.get_figwidth() * 11)           # characters of 11 pt text a line holds
    fig.suptitle('\n'.join(textwrap.fill(line, width) for line in lines), fontsize=11)
    return fig


def plot_mobility_map(table: pa.Table, path: str | Path, campaign: Campaign) -> bool:
    """Write the map's PNG; False (nothing written) when the table has no limits."""
    fig = mobility_map_figure(table, campaign)
    if fig is None:
        return False
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=100)
    return True


def _title(campaign: Campaign, designs: list[tuple], facet_axis: str | None,
           criteria: str) -> str:
    presets = ', '.join(dict.fromkeys(Path(d[0]).stem for d in designs))
    modes = ', '.join(dict.fromkeys(d[1] for d in designs))
    limits = campaign.limits
    more = '' if len(designs) <= MAX_STYLES or facet_axis else (
        f'\n{len(designs)} seat designs: the best, the median and the worst (by the sum of '
        "the limiting speeds of a panel) and the preset's seat in colour, the others grey")
    return (f'{campaign.name}: ride-limiting speed of each seat design\n'
            f'vehicle preset {presets} (input {modes}); speed scan {limits.lowest_kmh:g}-'
            f'{limits.highest_kmh:g} km/h\ncriteria: {criteria}{more}')


def _panel_title(kind: str, criterion: str, campaign: Campaign) -> str:
    if kind == 'random':
        return f'random roads (ISO 8608, w = 2): {criterion_phrase(criterion)}'
    lowpass = campaign.run.lowpass_hz
    filtered = f', {lowpass:g} Hz low-pass' if lowpass > 0 else ''
    return f'half-round obstacles: {criterion_phrase(criterion)}{filtered}'


def _panel(ax, kind: str, points: list[LimitPoint], curves: list[Curve],
           campaign: Campaign) -> None:
    limits = campaign.limits
    styled = sum(c.style is not None for c in curves)
    ends = []
    # Grey first, so that the highlighted curves are drawn over them.
    for curve in sorted(curves, key=lambda c: c.style is not None):
        mine = sorted((p for p in points if p.design == curve.design),
                      key=lambda p: p.roughness)
        xs = [p.roughness for p in mine]
        ys = [p.shown_kmh(limits) for p in mine]
        if curve.style is None:
            color, kwargs = GREY, {'lw': 0.9, 'marker': '.', 'ms': 3, 'zorder': 1}
        else:
            color = COLORS[curve.style % len(COLORS)]
            kwargs = {'lw': 1.6, 'marker': MARKERS[curve.style % len(MARKERS)], 'ms': 5,
                      'zorder': 3, 'label': curve.label}
        ax.plot(xs, ys, color=color, **kwargs)
        # Dodge the arrows of designs that share a vertex (points, left to right).
        dodge = 0.0 if curve.style is None else (curve.style - (styled - 1) / 2) * 3.0
        for i, point in enumerate(mine):
            nxt = mine[i + 1].outcome if i + 1 < len(mine) else None
            prv = mine[i - 1].outcome if i > 0 else None
            # One arrow per run of such vertices: where the curve leaves the top (or the
            # bottom), i.e. the run's vertex next to a crossing.
            if point.outcome == NOT_REACHED and nxt != NOT_REACHED:
                _arrow(ax, xs[i], ys[i], dodge, +ARROW_PT, color, curve.style is None)
            elif point.outcome == AT_LOWEST and prv != AT_LOWEST:
                _arrow(ax, xs[i], ys[i], dodge, -ARROW_PT, color, curve.style is None)
        if curve.style is not None:
            ends.append((ys[-1], xs[-1], speed_text(mine[-1], limits), color))
    _end_labels(ax, ends, limits)
    ax.axhline(limits.highest_kmh, color='0.4', lw=0.8, ls=':', zorder=0,
               label=f'top of the scan, {limits.highest_kmh:g} km/h')
    # Legend entries for the arrows (an annotation has none of its own).
    ax.plot([], [], ls='none', marker='$\\uparrow$', color='0.3', ms=8,
            label=f'not reached by {limits.highest_kmh:g} km/h')
    if any(p.outcome == AT_LOWEST for p in points):
        ax.plot([], [], ls='none', marker='$\\downarrow$', color='0.3', ms=8,
                label=f'over the limit at {limits.lowest_kmh:g} km/h')
    ax.set_ylim(0, limits.highest_kmh * 1.16)
    ax.set_ylabel('ride-limiting speed (km/h)')
    ax.grid(True, alpha=0.3)
    if kind == 'random':
        _random_axes(ax, points)
    else:
        heights = sorted({p.roughness for p in points})
        ax.set_xticks(heights)
        ax.set_xlabel('half-round obstacle height (m)')
        pad = 0.08 * (heights[-1] - heights[0] or heights[0])
        ax.set_xlim(heights[0] - pad, heights[-1] + pad)
        _inches(ax, 'half-round obstacle height (in)')
    ax.legend(fontsize=7, loc='lower left', framealpha=0.9)


def _arrow(ax, x: float, y: float, dodge_pt: float, length_pt: float, color: str,
           grey: bool) -> None:
    """An arrow from the vertex (x, y) (its tail: joined to the curve) up or down."""
    ax.annotate('', xy=(x, y), xycoords='data', xytext=(dodge_pt, length_pt),
                textcoords='offset points', zorder=1 if grey else 4,
                arrowprops={'arrowstyle': '<|-', 'color': color, 'lw': 1.0 if grey else 1.5,
                            'shrinkA': 0, 'shrinkB': 0, 'mutation_scale': 9})


def _end_labels(ax, ends: list[tuple], limits) -> None:
    """Each highlighted curve's end speed, right of the panel, spread not to overlap."""
    spacing = 0.065 * limits.highest_kmh * 1.16
    placed = []
    for y, x, text, color in sorted(ends):
        at = max(y, placed[-1] + spacing) if placed else y
        placed.append(at)
        ax.annotate(f'{text} km/h', xy=(x, y), xycoords='data', xytext=(1.015, at),
                    textcoords=('axes fraction', 'data'), va='center', fontsize=7,
                    color=color, annotation_clip=False,
                    arrowprops={'arrowstyle': '-', 'color': color, 'lw': 0.6, 'alpha': 0.6,
                                'shrinkA': 1, 'shrinkB': 3})


def _random_axes(ax, points: list[LimitPoint]) -> None:
    ax.set_xscale('log')                          # ISO classes double the r.m.s.
    classes = sorted({(p.roughness, p.road_class) for p in points if p.road_class})
    if classes:
        ax.set_xticks([r for r, _ in classes],
                      [f'{r:.3g}\n{c}' for r, c in classes])
        ax.set_xticks([], minor=True)
        ax.set_xlabel('road r.m.s. elevation (m) and ISO 8608 class (geometric mean)')
    else:
        ax.set_xlabel('road r.m.s. elevation (m)')
    values = sorted({p.roughness for p in points})
    ax.set_xlim(values[0] / 1.3, values[-1] * 1.3)
    _inches(ax, 'road r.m.s. elevation (in)')


def _inches(ax, label: str) -> None:
    from matplotlib.ticker import LogFormatter

    class Plain(LogFormatter):
        # LogFormatter picks which minor ticks to label; the text is plain (0.6, not 6e-01).
        def _num_to_string(self, x, vmin, vmax):
            return f'{x:g}'

    top = ax.secondary_xaxis('top', functions=(lambda m: m / INCH, lambda inch: inch * INCH))
    if ax.get_xscale() == 'log':
        top.xaxis.set_major_formatter(Plain(labelOnlyBase=False))
        top.xaxis.set_minor_formatter(Plain(labelOnlyBase=False))
    top.set_xlabel(label)
