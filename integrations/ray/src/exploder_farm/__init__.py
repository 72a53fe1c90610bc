"""Exploder on a Ray cluster: renders, exports and wedges split into frame chunks."""

__version__ = "0.1.0"
