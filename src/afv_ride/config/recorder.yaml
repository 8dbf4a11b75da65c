# recorder_node parameters (ros2 run afv_ride recorder_node --ros-args --params-file ...).
/**:                            # any node name and namespace (ROS convention)
  ros__parameters:
    bag_path: ''                # '': a fresh bags/runs/ride_<UTC time>[_<namespace>] (launch sets one)
    topics: []                  # empty: the graph of the node's namespace (in /: every topic
                                # but /rosout, /parameter_events); see README "namespaces"
    discovery_period_s: 0.5     # graph polling and chunk flush period (s, steady clock)
    run_metadata: '{}'          # JSON object kept in the bag's custom data
    chunk_compression: zstd     # MCAP chunks: zstd (about 9x smaller) or none
    exit_when_done: false       # end once the terrain's run is recorded to its end (launch: true)
