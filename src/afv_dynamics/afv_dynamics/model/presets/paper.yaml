# The seed paper's parameters exactly as printed (Tables 1 and 3).
# Ramamurthy, Vinayagam & Roopchand, "Ergonomic Level Improving of Armoured
# Fighting Vehicle Crew", Def. Sci. J. 2017/2018. SI units.
# NOTE (ERRATA 8): as printed, the suspension units are K = 14483 N/m and
# C = 298188 N s/m, which makes the chassis grossly overdamped. See plausible.yaml.
name: paper
description: Tables 1 and 3 of the seed paper as printed
occupant:                      # Table 1 (4-dof seated human, Abbas et al.)
  masses:
    head: 4.17                 # mh
    upper_torso: 15.0          # mut
    lower_torso: 5.5           # mlt
    thigh_pelvis: 36.0         # mth
  head_neck:         {stiffness: 166990.0, damping: 310.0}   # Kh, Ch
  upper_lower_torso: {stiffness: 10000.0,  damping: 200.0}   # Kut, Cut
  upper_torso_thigh: {stiffness: 144000.0, damping: 909.1}   # Ktth, Ctth
  lower_torso_thigh: {stiffness: 20000.0,  damping: 330.0}   # Klt, Clt
  thigh_seat:        {stiffness: 49340.0,  damping: 2475.0}  # Kth, Cth (cushion)
vehicle:                       # Table 3 (in-plane half vehicle, 7 road-wheel stations)
  chassis_mass: 10000.0        # M
  pitch_inertia: 194000.0      # Iy
  seat:
    mass: 10.0                 # mp
    stiffness: 90000.0         # Kp
    damping: 400.0             # Cp
    x: 0.0                     # Xp, seat centre ahead of the chassis c.g. (m)
  wheels:
    # Signed distance of each wheel centre line ahead of the c.g. (m): the paper's
    # l1..l7 with stations 5-7 behind the c.g. (they enter eqs 6-7 with -l).
    positions: [2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7]
    mass: 575.0                # mw1..mw7, each
    suspension: {stiffness: 14483.0, damping: 298188.0}    # K1..K7, C1..C7 as printed
    track:      {stiffness: 4500000.0, damping: 5793.0}    # Kw1..Kw7, Cw1..Cw7
    # Non-linear model only (--model nonlinear); the linear model ignores them. ASSUMED, not
    # from the paper (which has no stops): clearances measured from static equilibrium, of
    # the order of a tracked vehicle's road-wheel travel (~0.3 m between the stops); stop
    # stiffness ~10x the plausible suspension's at contact, stiffening cubically.
    # Without these keys the suspension has no stops. Optional jounce_damping and
    # rebound_damping under suspension (N s/m) give separate jounce/rebound damping.
    bump_stop:    {clearance: 0.20, stiffness: 3000000.0, cubic_stiffness: 3.0e+9}   # assumed
    rebound_stop: {clearance: 0.10, stiffness: 3000000.0, cubic_stiffness: 3.0e+9}   # assumed
  gravity: 9.81                # g
