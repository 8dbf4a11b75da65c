"""What a ride run is and its offline simulation (no rclpy).

:mod:`.spec` (:class:`~.spec.RunSpec`: model + road + speed, checked whole),
:mod:`.offline` (the batch run of the model core), :mod:`.figures` (the comfort figures
reported for a run) and :mod:`.plot` (its PNG). Shared by ``afv-ride simulate`` (offline)
and ``afv-ride ride`` (the live ROS graph), so both report the same figures. Nothing is
imported here: ``afv-ride --help`` loads only the modules its parsers need.
"""
