"""The AFV Ride graph contract (see docs/ARCHITECTURE.md)."""
