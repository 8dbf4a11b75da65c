"""Names vulture (the lint step's unused-code check) cannot see used: true false positives.

Each is used by a framework, by reflection or by name, never by a call vulture can follow.
Anything else it reports is dead: remove it, do not list it here.
"""
# ruff: noqa
_ = object()

# pytest: hooks, marks and fixtures requested by argument name
pytest_make_collect_report, pytest_configure, pytest_collection_modifyitems
pytest_runtest_makereport, pytestmark, no_work, lossy_dynamics, one_blas_thread

# entry points (setup.cfg console_scripts) and a module's lazy attributes (PEP 562)
afv_ride, live_view, seat_optimiser_node, terrain_node, __getattr__, __dir__

# overrides called by the library: pymoo Problem/Callback, matplotlib's LogFormatter,
# foxglove's server listener; the context-manager protocol's arguments
_._evaluate, _.notify, _._num_to_string, vmin, vmax, _.on_subscribe, _.on_unsubscribe
exc_type, tb

# attributes a library reads: ruamel.yaml's dumper, argparse's subparsers, solve_ivp's
# events, a ROS ParameterDescriptor; a spec class's cached fields; a node's timer kept alive
_.default_flow_style, _.required, _.terminal, _.additional_constraints, _._afv_fields
_._housekeeping_timer

# dataclass / settings fields, read by asdict(), to_dict() or a node's declared parameters
energy_share, eigenvalue_real, eigenvalue_imag, contact_passes, _.contact_passes
road_length_m
occupant_mass_bounds_kg, seat_mass_bounds_kg, cushion_damping_bounds_n_s_per_m
cushion_stiffness_bounds_n_per_m, rms_band_0011_283, damping_n_s_per_m

# a method that must exist for a test of type hints (tests/architecture/test_type_hints.py)
_._private

# NOT false positives: dead (daq/ascii_file.py iter_raw_blocks and iter_values; bags/testing.py
# messages_on), in modules another engineer was refactoring (issue 18: scan_file,
# write_rosbag2_bag) while this check came in; delete them there, then drop this line.
iter_raw_blocks, iter_values, _.messages_on
