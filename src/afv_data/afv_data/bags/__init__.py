"""rosbag2 MCAP bags written and read with rosbags (no rclpy).

* :class:`BagWriter` writes serialized CDR messages by topic and type, with custom data.
* :func:`read_messages`, :func:`read_series`, :func:`read_imu_series`, :func:`bag_info` read,
  also bags that ``ros2 bag record`` wrote (split over several files, metadata versions
  4 to 9); every message or an error that says how many were read of how many.
* :func:`recover_bag` repairs a bag whose writer was killed; a split bag is re-indexed
  (``metadata.yaml`` rebuilt, like ``ros2 bag reindex``).
* :mod:`afv_data.bags.testing` writes bags the way rosbag2 does, for tests.
* :func:`require_complete` refuses a bag marked as partial (an interrupted import).

The names load their module on first use (PEP 562, :mod:`afv_interfaces.lazy`): a
light submodule (``errors``) is imported without rosbags and mcap.
"""
from afv_interfaces.lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    '.completeness': ('BagIncompleteError', 'Completeness', 'bag_completeness',
                      'require_complete'),
    '.errors': ('BagError', 'BagExistsError', 'BagNotFoundError', 'BagTopicError',
                'BagTruncatedError'),
    '.reader': ('IMU_TYPE', 'BagInfo', 'BagReader', 'TopicSummary', 'bag_info', 'open_bag',
                'read_custom_data', 'read_imu_series', 'read_messages', 'read_series',
                'storage_files'),
    '.recover': ('RecoveryReport', 'recover_bag'),
    '.writer': ('CUSTOM_DATA_SIDE_FILE', 'BagWriter', 'jazzy_typestore'),
})
