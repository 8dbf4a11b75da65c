"""Console scripts of afv_seat_opt: stop signals are taken before the node module loads."""
from afv_interfaces.executables import entry


def seat_optimiser_node() -> int:
    return entry('afv_seat_opt.nodes.seat_optimiser_node')
