# dynamics_node defaults (ros2 run afv_dynamics dynamics_node --ros-args --params-file ...)
/**:                            # any node name and namespace (ROS convention)
  ros__parameters:
    preset: plausible           # paper | plausible | path to a YAML parameter file
    input_mode: full            # full (road displacement + velocity) | paper (printed B)
    seat_x_m: .nan              # seat position Xp ahead of the c.g. (m); NaN = preset value
    seat_stiffness_n_per_m: .nan      # seat suspension Kp (N/m); NaN = preset value
    seat_damping_n_s_per_m: .nan      # seat suspension Cp (N s/m); NaN = preset value
    gap_factor: 1.5             # steps longer than this many nominal periods are gaps
    state_divisor: 10           # state and body accelerations every N samples
    comfort_period_s: 1.0       # comfort and diagnostics period (s of input time)
    idle_reset_s: 2.0           # idle wall time that ends a run (0 = never)
    max_lag_s: 0.05             # real-time runs: warn when outputs lag the wall clock more
    use_optimiser_result: false # take Kp, Cp from /seat_optimiser/result
    exit_when_done: false       # end and exit when the terrain's run is done (launch: true)
