"""The node's request parameters without ROS: on-set checks and the core request."""
import json

import pytest

from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.request_parameters import DEFAULTS, check_value, request_from_values


@pytest.mark.parametrize('tree, names', [
    ({'metod': 'comfort'}, ["'metod' (did you mean 'method'?)"]),
    ({'method': 'comfort', 'static_sag_limt': 0.05, 'zzz': 1},
     ["'static_sag_limt' (did you mean 'static_sag_limit'?)", "'zzz'"]),
    ({'request_json': '{}'}, ["'request_json'"]),                  # no nesting
])
def test_request_json_refuses_unknown_keys_naming_them(tree, names):
    with pytest.raises(SeatOptError, match='request_json: unknown key') as err:
        check_value('request_json', json.dumps(tree))
    for name in names:
        assert name in str(err.value)
    # and the request is not built from it either (the optimise service answers 'invalid')
    with pytest.raises(SeatOptError, match='unknown key'):
        request_from_values({**DEFAULTS, 'request_json': json.dumps(tree)})


def test_request_json_with_known_keys_overrides_them():
    text = json.dumps({'method': 'comfort', 'travel_limit': 0.02, 'static_sag_limit': 0.0})
    check_value('request_json', text)
    req = request_from_values({**DEFAULTS, 'request_json': text})
    assert req['method'] == 'comfort'
    assert (req['travel_limit'], req['static_sag_limit']) == (0.02, 0.0)


def test_static_sag_limit_parameter():
    assert DEFAULTS['static_sag_limit'] == 0.075
    check_value('static_sag_limit', 0.0)                     # 0 disables
    for bad in (-0.01, float('nan'), float('inf')):
        with pytest.raises(SeatOptError, match='static_sag_limit'):
            check_value('static_sag_limit', bad)
    req = request_from_values({**DEFAULTS, 'method': 'comfort', 'static_sag_limit': 0.1})
    assert req['static_sag_limit'] == 0.1
