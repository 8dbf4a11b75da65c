"""What a campaign found: the ride-limiting speed of each seat design on each terrain.

A limit belongs to a vehicle (a *design*: preset, input mode, seat Kp, Cp, Xp) and a terrain,
not to a speed: the table repeats it on every speed row, and :func:`limit_points` keeps one
per design and terrain, in grid order. :func:`summarise` makes the pivot (designs as rows,
terrains as columns), the best design per terrain and the counts of limits not reached by
the top speed of the scan, already over at its lowest speed, and outside the linear model's
validity (when the table has :data:`VALIDITY_COLUMN`; else ``None``: not assessed);
:func:`summary_text` prints it. The mobility map draws the same points.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa

from afv_mobility.ride_limits import AT_LOWEST, CROSSED, INCH, NOT_REACHED, parse_criterion

from .spec import RideLimitSection

#: The columns that make a seat design (a vehicle), in the grid's order.
DESIGN = ('preset', 'input_mode', 'seat_stiffness_n_m', 'seat_damping_n_s_m', 'seat_x_m')
#: A boolean column, True where a limit is outside the linear model's validity (issue 16
#: adds it); absent: the validity was not assessed.
VALIDITY_COLUMN = 'outside_linear_validity'
TERRAIN_KINDS = ('random', 'obstacle')


@dataclass(frozen=True)
class LimitPoint:
    """One design's ride-limiting speed on one terrain."""

    design: tuple                  # the DESIGN values
    terrain: str                   # 'random' or 'obstacle'
    roughness: float               # r.m.s. elevation (m) or obstacle height (m)
    road_class: str | None
    outcome: str                   # CROSSED, NOT_REACHED or AT_LOWEST
    speed_kmh: float | None        # the limiting speed (CROSSED only)
    criterion: str                 # its text, e.g. 'absorbed-power:6'
    outside_validity: bool | None

    @property
    def terrain_key(self) -> tuple:
        return (self.terrain, self.road_class, self.roughness)

    def shown_kmh(self, limits: RideLimitSection) -> float:
        """The speed a plot or a ranking takes (not reached: the scan's top; over the
        limit at the lowest speed: the lowest).
        """
        if self.outcome == CROSSED:
            return self.speed_kmh
        return limits.highest_kmh if self.outcome == NOT_REACHED else limits.lowest_kmh


def limit_points(table: pa.Table) -> list[LimitPoint]:
    """One point per design and terrain with a limit, in grid order."""
    validity = VALIDITY_COLUMN in table.column_names
    seen, points = set(), []
    for row in table.to_pylist():
        if row['limit_outcome'] is None:
            continue
        design = tuple(row[name] for name in DESIGN)
        random = row['terrain'] == 'random'
        roughness = row['rms_elevation_m'] if random else row['obstacle_height_m']
        key = (design, row['terrain'], row['road_class'], roughness)
        if key in seen:
            continue                                  # the same limit on every speed row
        seen.add(key)
        points.append(LimitPoint(design, row['terrain'], roughness, row['road_class'],
                                 row['limit_outcome'], row['ride_limiting_speed_kmh'],
                                 row['limit_criterion'],
                                 bool(row[VALIDITY_COLUMN]) if validity else None))
    return points


def varying_axes(designs: list[tuple]) -> list[str]:
    """The DESIGN columns whose value differs between designs."""
    return [name for i, name in enumerate(DESIGN) if len({d[i] for d in designs}) > 1]


def design_label(design: tuple, varying: list[str]) -> str:
    """``Kp 15000 N/m, Cp 400 N s/m``: the design's varying values, with units."""
    values = dict(zip(DESIGN, design, strict=True))
    text = {'preset': lambda v: f'preset {Path(v).stem}', 'input_mode': lambda v: f'input {v}',
            'seat_stiffness_n_m': lambda v: f'Kp {v:g} N/m',
            'seat_damping_n_s_m': lambda v: f'Cp {v:g} N s/m',
            'seat_x_m': lambda v: f'Xp {v:g} m'}
    return ', '.join(text[name](values[name]) for name in varying) or 'seat as in the preset'


def terrain_label(point: LimitPoint) -> str:
    """A terrain's column heading: the road class, the r.m.s. elevation or the height."""
    if point.terrain == 'obstacle':
        return f'{point.roughness:g} m'
    if point.road_class:
        return point.road_class
    return f'{point.roughness:g} m'


def criterion_phrase(text: str) -> str:
    """``absorbed-power:6`` -> ``average vertical absorbed power 6 W``."""
    criterion = parse_criterion(text)
    return f'{criterion.kind.quantity} {criterion.limit:g} {criterion.unit}'


def speed_text(point: LimitPoint, limits: RideLimitSection) -> str:
    if point.outcome == NOT_REACHED:
        return f'>{limits.highest_kmh:g}'
    if point.outcome == AT_LOWEST:
        return f'<{limits.lowest_kmh:g}'
    return f'{point.speed_kmh:.1f}'


def summarise(table: pa.Table, limits: RideLimitSection) -> dict | None:
    """The pivot, the best designs, the counts (a JSON-ready dict); None: no limits."""
    points = limit_points(table)
    if not points:
        return None
    designs = list(dict.fromkeys(p.design for p in points))
    terrains = list(dict.fromkeys(p.terrain_key for p in points))
    first = {p.terrain_key: p for p in reversed(points)}
    varying = varying_axes(designs)
    cell = {(p.design, p.terrain_key): p for p in points}
    columns = [{'terrain': key[0], 'road_class': key[1],
                'rms_elevation_m': key[2] if key[0] == 'random' else None,
                'rms_elevation_in': key[2] / INCH if key[0] == 'random' else None,
                'obstacle_height_m': key[2] if key[0] == 'obstacle' else None,
                'label': terrain_label(first[key]), 'criterion': first[key].criterion}
               for key in terrains]
    rows = []
    for design in designs:
        values = dict(zip(DESIGN, design, strict=True))
        rows.append({'design': {name: values[name] for name in DESIGN},
                     'label': design_label(design, varying),
                     'limits': [_cell(cell.get((design, key)), limits) for key in terrains]})
    best = []
    for column, key in zip(columns, terrains, strict=True):
        here = [cell[(d, key)] for d in designs if (d, key) in cell]
        top = max(p.shown_kmh(limits) for p in here)
        winners = [p for p in here if p.shown_kmh(limits) == top]
        best.append({'terrain': column['label'], 'kind': column['terrain'],
                     'designs': [design_label(p.design, varying) for p in winners],
                     'outcome': winners[0].outcome,
                     'ride_limiting_speed_kmh': winners[0].speed_kmh})
    validity = [p.outside_validity for p in points]
    counts = {'limits': len(points), 'designs': len(designs), 'terrains': len(terrains),
              'crossed': sum(p.outcome == CROSSED for p in points),
              'not_reached': sum(p.outcome == NOT_REACHED for p in points),
              'exceeded_at_lowest': sum(p.outcome == AT_LOWEST for p in points),
              'outside_linear_validity': (None if any(v is None for v in validity)
                                          else sum(validity))}
    criteria = {kind: criterion_phrase(next(p.criterion for p in points if p.terrain == kind))
                for kind in TERRAIN_KINDS if any(p.terrain == kind for p in points)}
    return {'criteria': criteria, 'lowest_kmh': limits.lowest_kmh,
            'highest_kmh': limits.highest_kmh, 'terrains': columns, 'designs': rows,
            'best': best, 'counts': counts}


def _cell(point: LimitPoint | None, limits: RideLimitSection) -> dict | None:
    if point is None:
        return None
    return {'outcome': point.outcome, 'ride_limiting_speed_kmh': point.speed_kmh,
            'text': speed_text(point, limits)}


def summary_text(summary: dict) -> list[str]:
    """The summary as terminal lines: the pivot (km/h), the best designs, the counts."""
    columns, rows = summary['terrains'], summary['designs']
    high, low = summary['highest_kmh'], summary['lowest_kmh']
    width = max(len('seat design'), *(len(r['label']) for r in rows))
    cells = [[c['text'] if c else '-' for c in r['limits']] for r in rows]
    widths = [max(6, len(col['label']), *(len(r[i]) for r in cells))
              for i, col in enumerate(columns)]
    kinds = [col['terrain'] for col in columns]
    headings = {'random': ('random roads', 'roads'),
                'obstacle': ('half-round obstacles', 'obstacles', 'obst.')}
    columns_are = {'random': ' (columns: ISO 8608 class at its geometric mean, or r.m.s. '
                             'elevation)', 'obstacle': ' (columns: height)'}
    lines = [f'ride-limiting speed (km/h; >{high:g}: not reached by the top of the scan, '
             f'<{low:g}: over the limit at its lowest speed)']
    for kind, phrase in summary['criteria'].items():
        lines.append(f'  {headings[kind][0]}: {phrase}{columns_are[kind]}')
    groups, line = [], ' ' * width
    for kind in TERRAIN_KINDS:
        span = [w for w, k in zip(widths, kinds, strict=True) if k == kind]
        if span:
            room = sum(span) + 2 * (len(span) - 1)
            fits = [h for h in headings[kind] if len(h) <= room] or [headings[kind][-1]]
            groups.append(fits[0][:room].ljust(room))
    lines.append(line + '  ' + ' | '.join(groups))
    lines.append(_row('seat design', [c['label'] for c in columns], width, widths, kinds))
    for row, texts in zip(rows, cells, strict=True):
        lines.append(_row(row['label'], texts, width, widths, kinds))
    lines.append('best design per terrain:')
    for best in summary['best']:
        names = best['designs']
        if len(names) == 1:
            who = names[0]
        elif len(names) == len(rows):
            who = 'both designs' if len(names) == 2 else f'all {len(names)} designs'
        else:
            who = (f'{len(names)} designs tie: {"; ".join(names[:2])}'
                   f'{"; ..." if len(names) > 2 else ""}')
        if best['outcome'] == NOT_REACHED:
            speed = f'not reached by {high:g} km/h'
        elif best['outcome'] == AT_LOWEST:
            speed = f'over the limit at {low:g} km/h'
        else:
            speed = f'{best["ride_limiting_speed_kmh"]:.1f} km/h'
        where = ('obstacle ' if best['kind'] == 'obstacle' else
                 'class ' if len(best['terrain']) == 1 else 'r.m.s. ') + best['terrain']
        lines.append(f'  {where}: {speed}, {who}')
    counts = summary['counts']
    validity = counts['outside_linear_validity']
    lines.append(f"limits: {counts['limits']} ({counts['designs']} design(s) x "
                 f"{counts['terrains']} terrain(s)): {counts['crossed']} crossed, "
                 f"{counts['not_reached']} not reached by {high:g} km/h, "
                 f"{counts['exceeded_at_lowest']} already over at {low:g} km/h, "
                 'outside the linear model\'s validity: '
                 f"{'not assessed' if validity is None else validity}")
    return lines


def _row(label: str, texts: list[str], width: int, widths: list[int], kinds: list[str]) -> str:
    parts, previous = [label.ljust(width)], None
    for text, w, kind in zip(texts, widths, kinds, strict=True):
        parts.append((' | ' if previous not in (None, kind) else '  ') + text.rjust(w))
        previous = kind
    return ''.join(parts)
