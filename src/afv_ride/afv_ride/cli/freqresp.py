"""``afv-ride freqresp``: transfer functions from a wheel's road input to a dof."""
from __future__ import annotations

import argparse

import numpy as np

from afv_interfaces.errors import user_path
from afv_ride.cli.common import CliError, Subparsers, add_json_flag, emit_json

QUANTITIES = ('displacement', 'velocity', 'acceleration')


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'freqresp', help='frequency response (Bode) from road input at a wheel to a dof',
        description='Transfer functions of the 14-dof model: 7 wheel inputs x 14 dof (98 in '
                    'all, the paper\'s z<state><wheel>). Magnitude in dB and phase per unit '
                    'road displacement at the wheel, its road velocity included. Repeat '
                    '--input/--output for several pairs (the paper\'s Figs 6-7: '
                    '--output head --input wheel_1 --input wheel_3 --input wheel_5 '
                    '--input wheel_7).')
    from afv_dynamics.settings import ModelSettings
    from afv_interfaces.specs import add_options
    add_options(parser, ModelSettings, names=('preset', 'input_mode'))     # as simulate's
    parser.add_argument('--input', action='append', default=None, metavar='wheel_N',
                        help='road input at this wheel (wheel_1 .. wheel_7; repeatable)')
    parser.add_argument('--output', action='append', default=None, metavar='DOF[.quantity]',
                        help='dof (head, upper_torso, lower_torso, thigh_pelvis, seat, '
                             'chassis_bounce, chassis_pitch, wheel_1..7, floor, seat_travel), '
                             'optionally .displacement (default), .velocity or .acceleration')
    parser.add_argument('--fmin-hz', type=float, default=0.1, help='lowest frequency (Hz)')
    parser.add_argument('--fmax-hz', type=float, default=100.0, help='highest frequency (Hz)')
    parser.add_argument('--points', type=int, default=400, help='log-spaced frequencies')
    parser.add_argument('--png', help='save a Bode plot of the chosen pairs to this PNG')
    add_json_flag(parser)
    parser.set_defaults(func=run)


def _output_name(text: str) -> str:
    return text if text.rsplit('.', 1)[-1] in QUANTITIES else f'{text}.displacement'


def run(args: argparse.Namespace) -> int:
    from afv_dynamics.model import build_model, load_preset
    from afv_dynamics.model.freqresp import magnitude_db, phase_deg, wheel_frequency_response

    inputs = args.input or ['wheel_1']
    outputs = [_output_name(o) for o in (args.output or ['head'])]
    wheels = []
    for name in inputs:
        if name not in {f'wheel_{i}' for i in range(1, 8)}:
            raise CliError(f'--input: expected wheel_1 .. wheel_7, got {name!r}')
        wheels.append(int(name.split('_')[1]) - 1)
    if not (0 < args.fmin_hz < args.fmax_hz) or args.points < 2:
        raise CliError(f'frequency grid: expected 0 < --fmin-hz < --fmax-hz and --points >= 2, '
                       f'got {args.fmin_hz}, {args.fmax_hz}, {args.points}')
    model = build_model(load_preset(args.preset), input_mode=args.input_mode)
    try:
        model.output_indices(outputs)
    except KeyError as exc:
        raise CliError(f'--output: {exc.args[0]}') from None
    freq = np.geomspace(args.fmin_hz, args.fmax_hz, args.points)
    h = wheel_frequency_response(model, freq, outputs)
    pairs = []
    for oi, out in enumerate(outputs):
        for wi, wheel in enumerate(wheels):
            resp = h[:, oi, wheel]
            pairs.append({'input': inputs[wi], 'output': out,
                          'magnitude_db': magnitude_db(resp), 'phase_deg': phase_deg(resp)})
    if args.png:
        _plot(args.png, freq, pairs, model.params.name)
    if args.json:
        emit_json({'preset': model.params.name, 'input_mode': args.input_mode,
                   'frequency_hz': freq, 'pairs': pairs, 'png': args.png})
        return 0
    for pair in pairs:
        k = int(np.argmax(pair['magnitude_db']))
        print(f"{pair['output']} / {pair['input']} road displacement: peak "
              f"{pair['magnitude_db'][k]:.2f} dB at {freq[k]:.3f} Hz; at {freq[0]:.3g} Hz "
              f"{pair['magnitude_db'][0]:.2f} dB")
    if args.png:
        print(f'plot: {args.png}')
    return 0


def _plot(path: str, freq: np.ndarray, pairs: list[dict], preset: str) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 6))
    (mag, pha) = fig.subplots(2, 1, sharex=True)
    for pair in pairs:
        label = f"{pair['output']} / {pair['input']}"
        mag.semilogx(freq, pair['magnitude_db'], label=label)
        pha.semilogx(freq, pair['phase_deg'], label=label)
    mag.set_ylabel('magnitude (dB)')
    pha.set_ylabel('phase (deg)')
    pha.set_xlabel('frequency (Hz)')
    mag.set_title(f'Frequency response, preset {preset}')
    for ax in (mag, pha):
        ax.grid(True, which='both', alpha=0.3)
    mag.legend(fontsize=8)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=110)
