"""Console scripts of afv_dynamics: stop signals are taken before the node module loads."""
from afv_interfaces.executables import entry


def dynamics_node() -> int:
    return entry('afv_dynamics.nodes.dynamics_node')
