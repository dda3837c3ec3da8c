"""Jobs that write folders: a run, a parameter study, a calibration, similarity."""
