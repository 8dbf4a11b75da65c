# recorder_node parameters (ros2 run afv_ride recorder_node --ros-args --params-file ...).
# bag_path has no default here: the node's own is bags/runs/ride_<UTC time>; launch sets it.
/**:                            # any node name and namespace (ROS convention)
  ros__parameters:
    topics: []                  # empty: every topic discovered (not /rosout, /parameter_events)
    discovery_period_s: 0.5     # graph polling and chunk flush period (s, steady clock)
    run_metadata: '{}'          # JSON object kept in the bag's custom data
    chunk_compression: zstd     # MCAP chunks: zstd (about 9x smaller) or none
    exit_when_done: false       # end once the terrain's run is recorded to its end (launch: true)
