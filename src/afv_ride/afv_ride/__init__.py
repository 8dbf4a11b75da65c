"""AFV Ride bring-up: CLI, composed graph, bags, DAQ, comparison."""
