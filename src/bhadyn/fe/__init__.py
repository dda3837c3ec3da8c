"""Finite elements: the beam element and the assembled system."""
