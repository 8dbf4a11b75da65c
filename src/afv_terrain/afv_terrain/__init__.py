"""AFV terrain: road profiles sampled under the road wheels, and the terrain node."""
