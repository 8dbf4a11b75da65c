rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    cutoff_hz: '100.0'
    filter: Butterworth low-pass, order 4, cutoff 100 Hz, zero-phase 
      (scipy.signal.sosfiltfilt)
    filter_order: '4'
    frame_id: crew_seat
    header_lines: '9'
    importer: afv_ride.daq.importer
    location: crew seat (under the seat, stud mounted)
    offset_method: mean of the whole record
    offset_removed_m_s2: '-0.00023044875236875176'
    original_rate_hz: '100000.0'
    publish_rate_hz: '1000.0'
    published_units: m/s^2
    recording_start_ns: '1704067200000000000'
    recording_start_source: given
    resample: scipy.signal.resample_poly up=1 down=100
    sample_count: '300000'
    sensitivity_mv_per_g: ''
    sensor: SYNTHETIC piezo accelerometer model
    source_file: 
      /work/main/bags/synthetic_paper_track/synthetic_seat_accel_100kHz.txt
    source_size_bytes: '6453049'
    topic: /daq/seat/imu
    units: m/s2
    warnings: '[]'
  duration:
    nanoseconds: 2999000000
  files:
  - duration:
      nanoseconds: 2999000000
    message_count: 3000
    path: bag.mcap
    starting_time:
      nanoseconds_since_epoch: 1704067200000000000
  message_count: 3000
  relative_file_paths:
  - bag.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1704067200000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 3000
    topic_metadata:
      name: /daq/seat/imu
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/Imu
      type_description_hash: 
        RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b
  version: 9
