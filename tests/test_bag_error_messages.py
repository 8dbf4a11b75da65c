"""Bag errors tell the user the command to type, not a Python call."""
import pytest
from afv_data.bags import BagTruncatedError, BagWriter, bag_info, read_custom_data
from afv_data.bags.messages import imu_bytes


def _killed_bag(tmp_path):
    """A bag whose writer never closed it: no metadata.yaml, no MCAP footer."""
    bag = tmp_path / 'my bag'
    writer = BagWriter(bag, chunk_size_bytes=4096)
    writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
    for i in range(200):
        writer.write('/daq/seat/imu', 1000 + i, imu_bytes(1000 + i, float(i), 'crew_seat'))
    writer.flush()
    return bag          # never closed


@pytest.mark.parametrize('read', [bag_info, read_custom_data])
def test_truncated_bag_error_names_the_recover_command(tmp_path, read):
    bag = _killed_bag(tmp_path)
    with pytest.raises(BagTruncatedError) as error:
        read(bag)
    text = str(error.value)
    assert f"afv-ride daq recover '{bag}'" in text        # quoted: the path has a space
    assert 'recover_bag(' not in text and '\n' not in text
