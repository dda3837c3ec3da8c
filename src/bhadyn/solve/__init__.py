"""Solvers: statics, modes and the transient engine."""
