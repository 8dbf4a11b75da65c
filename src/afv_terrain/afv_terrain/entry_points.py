"""Console scripts of afv_terrain: stop signals are taken before the node module loads."""
from afv_interfaces.executables import entry


def terrain_node() -> int:
    return entry('afv_terrain.nodes.terrain_node')
