# A 1000-case campaign: 10 seat designs x 10 terrains x 10 speeds (docs/campaigns/README.md).
#   afv-ride sweep docs/campaigns/mobility-1000.yaml --out /tmp/mobility-1000
name: mobility-1000
axes:
  speed_kmh: [8, 16, 24, 32, 40, 48, 56, 64, 72, 80]
  road_class: [B, C, D, E, F, G]          # ISO 8608, at the class geometric mean
  rms_elevation_m: [0.0254]               # an NRMM-style course: 1 in r.m.s.
  obstacle_height_m: [0.1, 0.2, 0.3]      # half-rounds
  preset: [plausible]
  input_mode: [full]
  seat_stiffness: [15000, 30000, 60000, 120000, 240000]   # Kp, N/m
  seat_damping: [400, 1600]                                # Cp, N s/m
limits:                                   # ride-limiting speeds (NRMM): 6 W and 2.5 g
  random_terrain: absorbed-power:6
  obstacle: peak-g:2.5
  lowest_kmh: 2
  highest_kmh: 100
  step_kmh: 4
run:
  batch_size: 20
