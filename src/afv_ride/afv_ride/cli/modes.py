"""``afv-ride modes``: natural frequencies, damping ratios and dominant dof."""
from __future__ import annotations

import argparse

from afv_ride.cli.common import Subparsers, add_json_flag, emit_json, print_table

#: Table 4 labels of the paper -> our dof names (natural frequency "of each mass").
TABLE4_DOF = {'mh': 'head', 'mut': 'upper_torso', 'mlt': 'lower_torso', 'mth': 'thigh_pelvis',
              'mp': 'seat', 'M': 'chassis_bounce', **{f'mw{i}': f'wheel_{i}' for i in range(1, 8)}}
PAPER_TABLE4_HZ = {'mh': 3.9955, 'mut': 2.8060, 'mlt': 2.1361, 'mth': 2.2460, 'mp': 1.4021,
                   'M': 1.2357, 'mw1': 0.7318, 'mw2': 0.0391, 'mw3': 0.6227, 'mw4': 3.6079,
                   'mw5': 0.6227, 'mw6': 3.6079, 'mw7': 0.6227}
CHASSIS_REFERENCE_HZ = 1.2449   # Balamurugan (2000), the paper's validation reference


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'modes', help='modal analysis beside the paper\'s Table 4',
        description='Eigen-analysis of the 28-state model: every mode\'s natural frequency, '
                    'damping ratio and dominant degree of freedom (largest share of modal '
                    'kinetic energy), printed beside the paper\'s Table 4 and the 1.2449 Hz '
                    'chassis reference. Table 4 is not reproducible (ERRATA 9); nothing is '
                    'tuned to it.')
    from afv_dynamics.settings import ModelSettings
    from afv_interfaces.specs import add_options
    add_options(parser, ModelSettings, names=('preset', 'seat_x_m'))     # as simulate's
    parser.add_argument('--undamped', action='store_true',
                        help='list the undamped modes (K v = w² M v) instead of those of A')
    add_json_flag(parser)
    parser.set_defaults(func=run)


def _paper_value(dof: str) -> float | None:
    for label, name in TABLE4_DOF.items():
        if name == dof:
            return PAPER_TABLE4_HZ[label]
    return None


def run(args: argparse.Namespace) -> int:
    from afv_dynamics.model import build_model, load_preset
    from afv_dynamics.model.modal import damped_modes, undamped_modes

    params = load_preset(args.preset).with_seat(x=args.seat_x_m, labels={'seat_x': '--seat-x-m'})
    model = build_model(params)
    modes = undamped_modes(model) if args.undamped else damped_modes(model)
    listing = [{**m.to_dict(), 'paper_table4_hz': _paper_value(m.dominant_dof)} for m in modes]
    if args.json:
        emit_json(listing)
        return 0
    kind = 'undamped (K, M)' if args.undamped else 'damped (eigenvalues of A)'
    print(f'preset {params.name}: {params.description}')
    print(f'{len(modes)} {kind} modes; Table 4 of the paper beside the dominant mass')
    rows = [[f"{m['frequency_hz']:.4f}", f"{m['damping_ratio']:.3f}", m['kind'],
             m['dominant_dof'], f"{m['energy_share']:.2f}",
             '' if m['paper_table4_hz'] is None else f"{m['paper_table4_hz']:.4f}"]
            for m in listing]
    print_table(rows, ['f_n Hz', 'zeta', 'kind', 'dominant dof', 'KE share', 'Table 4 Hz'])
    chassis = [m for m in listing if m['dominant_dof'] == 'chassis_bounce']
    if chassis:
        print(f"chassis bounce: {chassis[0]['frequency_hz']:.4f} Hz here; paper Table 4 "
              f"{PAPER_TABLE4_HZ['M']} Hz; reference (Balamurugan 2000) {CHASSIS_REFERENCE_HZ} Hz")
    print('Table 4 does not follow from the printed model (ERRATA 9): e.g. a 575 kg wheel on '
          'a 4.5 MN/m track pad has its wheel-hop mode near 14 Hz, not 0.0391 Hz.')
    return 0


