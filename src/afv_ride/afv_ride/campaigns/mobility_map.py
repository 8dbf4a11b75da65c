"""The mobility map: ride-limiting speed vs roughness, one curve per seat design.

Random roads on one panel (x: r.m.s. elevation over the ISO 8608 band, in mm, with the
inches NRMM names its courses by on the top axis), obstacles on another (x: height). A
design whose criterion is never reached up to the scan's top speed is drawn at that speed
with an up triangle; one already over the limit at the lowest speed, at it with a down
triangle.
"""
from __future__ import annotations

import pyarrow as pa

from afv_ride.ride_limits import INCH

DESIGN = ('preset', 'input_mode', 'seat_stiffness_n_m', 'seat_damping_n_s_m', 'seat_x_m')


def design_label(row: dict, varying: list[str]) -> str:
    parts = []
    for name in varying:
        value = row[name]
        text = {'preset': f'{value}', 'input_mode': f'input {value}',
                'seat_stiffness_n_m': f'Kp {value:g} N/m',
                'seat_damping_n_s_m': f'Cp {value:g} N s/m',
                'seat_x_m': f'Xp {value:g} m'}[name]
        parts.append(text)
    return ', '.join(parts) or 'seat as in the preset'


def limit_curves(table: pa.Table) -> dict[str, dict[tuple, list[tuple[float, dict]]]]:
    """{terrain: {design: [(roughness, row), ...] sorted}} of the rows with a limit."""
    rows = [r for r in table.to_pylist() if r['limit_outcome'] is not None]
    seen, curves = set(), {'random': {}, 'obstacle': {}}
    for row in rows:
        design = tuple(row[name] for name in DESIGN)
        roughness = (row['rms_elevation_m'] if row['terrain'] == 'random'
                     else row['obstacle_height_m'])
        if (row['terrain'], design, roughness) in seen:
            continue                                  # one point per speed-free limit
        seen.add((row['terrain'], design, roughness))
        curves[row['terrain']].setdefault(design, []).append((roughness, row))
    for per_design in curves.values():
        for points in per_design.values():
            points.sort(key=lambda item: item[0])
    return {terrain: c for terrain, c in curves.items() if c}


def plot_mobility_map(table: pa.Table, path: str, title: str, lowest_kmh: float,
                      highest_kmh: float) -> bool:
    """Write the PNG; False (nothing written) when the table has no limits."""
    curves = limit_curves(table)
    if not curves:
        return False
    # Deferred: matplotlib takes ~0.3 s to import and only a PNG needs it.
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    designs = sorted({d for c in curves.values() for d in c})
    varying = [name for i, name in enumerate(DESIGN) if len({d[i] for d in designs}) > 1]
    fig, axes = plt.subplots(1, len(curves), figsize=(7.5 * len(curves), 5.0), squeeze=False)
    for ax, (terrain, per_design) in zip(axes[0], curves.items(), strict=True):
        scale = 1e3 if terrain == 'random' else 1.0
        for n, design in enumerate(designs):
            points = per_design.get(design)
            if not points:
                continue
            color = f'C{n % 10}'
            row0 = points[0][1]
            label = design_label(dict(zip(DESIGN, design, strict=True)), varying)
            xs = [x * scale for x, _ in points]
            ys = [r['ride_limiting_speed_kmh'] for _, r in points]
            ax.plot(xs, [float('nan') if y is None else y for y in ys], 'o-', color=color,
                    lw=1.3, ms=4, label=label)
            for x, (_, r) in zip(xs, points, strict=True):
                if r['limit_outcome'] == 'not_reached':
                    ax.plot([x], [highest_kmh], '^', color=color, ms=7, mfc='none')
                elif r['limit_outcome'] == 'exceeded_at_lowest':
                    ax.plot([x], [lowest_kmh], 'v', color=color, ms=7, mfc='none')
            criterion = row0['limit_criterion']
        if terrain == 'random':
            ax.set_xscale('log')                        # ISO classes double the r.m.s.
            ax.set_xlabel('road r.m.s. elevation (mm)')
            top = ax.secondary_xaxis('top', functions=(lambda mm: mm / 1e3 / INCH,
                                                       lambda inch: inch * INCH * 1e3))
            top.set_xlabel('r.m.s. elevation (in)')
        else:
            ax.set_xlabel('half-round obstacle height (m)')
        ax.set_ylabel('ride-limiting speed (km/h)')
        ax.set_title(f'{terrain} terrain, {criterion}  (^: not reached by {highest_kmh:g} '
                     f'km/h; v: over the limit at {lowest_kmh:g} km/h)', fontsize=9)
        ax.set_ylim(0, highest_kmh * 1.05)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True
