"""The model: validated configuration, units, the mesh and the reference data."""
