"""rosbag2 MCAP bags written and read with rosbags (no rclpy).

* :class:`BagWriter` writes serialized CDR messages by topic and type, with custom data.
* :func:`read_messages`, :func:`read_series`, :func:`read_imu_series`, :func:`bag_info` read.
* :func:`recover_bag` repairs a bag whose writer was killed.
"""
from afv_ride.bags.errors import (BagError, BagExistsError, BagNotFoundError, BagTopicError,
                                  BagTruncatedError)
from afv_ride.bags.reader import (IMU_TYPE, BagInfo, TopicSummary, bag_info, open_bag, read_custom_data,
                                  read_imu_series, read_messages, read_series)
from afv_ride.bags.recover import RecoveryReport, recover_bag
from afv_ride.bags.writer import CUSTOM_DATA_SIDE_FILE, BagWriter, jazzy_typestore

__all__ = [
    'BagError', 'BagExistsError', 'BagNotFoundError', 'BagTopicError', 'BagTruncatedError',
    'IMU_TYPE', 'BagInfo', 'TopicSummary', 'bag_info', 'open_bag', 'read_custom_data', 'read_imu_series',
    'read_messages', 'read_series', 'RecoveryReport', 'recover_bag', 'CUSTOM_DATA_SIDE_FILE',
    'BagWriter', 'jazzy_typestore',
]
