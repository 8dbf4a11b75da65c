# dynamics_node defaults (ros2 run afv_dynamics dynamics_node --ros-args --params-file ...)
/**:                            # any node name and namespace (ROS convention)
  ros__parameters:
    preset: plausible           # paper | plausible | path to a YAML parameter file
    input_mode: full            # full (road displacement + velocity) | paper (printed B)
    # Seat overrides: left out (not set), the preset's value; NaN is refused.
    # seat_x_m: 0.9                  # seat position Xp ahead of the c.g. (m)
    # seat_stiffness_n_per_m: 20000.0  # seat suspension Kp (N/m)
    # seat_damping_n_s_per_m: 1000.0   # seat suspension Cp (N s/m)
    gap_factor: 1.5             # steps longer than this many nominal periods are gaps
    state_divisor: 10           # state and body accelerations every N samples
    comfort_period_s: 1.0       # comfort and diagnostics period (s of input time)
    idle_reset_s: 2.0           # idle wall time that ends a run (0 = never)
    max_lag_s: 0.05             # real-time runs: warn when outputs lag the wall clock more
    use_optimiser_result: false # take Kp, Cp from /seat_optimiser/result
    exit_when_done: false       # end and exit when the terrain's run is done (launch: true)
