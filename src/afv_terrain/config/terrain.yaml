# Defaults of the terrain node (afv_terrain.nodes.terrain_node); load with
#   terrain_node --ros-args --params-file config/terrain.yaml
# Units: SI except speed_kmh. See the node's module docstring for the modes and for what a
# parameter change does while running (it restarts the stream).
/**:                            # every node of the file: also under a namespace
  ros__parameters:
    profile: paper-track        # paper-track | sinusoid | bump | iso8608 | csv
    speed_kmh: 40.0             # V = 11.11 m/s (paper section 2.2)
    amplitude_m: 0.15           # A' (m): paper-track swings 0..A', sinusoid +/-A; bump height
    wavelength_m: 4.0           # lambda (m); bump length
    road_class: C               # ISO 8608 class A..H (geometric-mean Gd(n0))
    road_seed: 0                # ISO 8608 random phases: same seed, same road
    road_length_m: 1000.0       # ISO 8608 road length (m), periodic beyond
    csv_path: ''                # CSV profile: distance (m), elevation (m), optional header
    sample_rate_hz: 1000.0
    duration_s: 6.0             # 0 = whole pass of a bounded profile, endless for sinusoid
    mode: realtime              # realtime | fast (throttled, publishes /clock)
    wheel_positions_m: [2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7]  # x of wheels 1..7 (m), front first
    start_delay_s: 0.5          # steady-clock wait so subscribers can match
    min_subscribers: 0
    realtime_batch: 1           # realtime: samples per tick; 1 = each sample when due (latency)
    fast_batch: 50              # samples per tick in fast mode
    fast_period_s: 0.02         # fast-mode tick without acknowledging consumers: 2500 samples/s
    flow_window: 1000           # fast: samples ahead of the slowest acknowledging consumer
    exit_when_done: false
