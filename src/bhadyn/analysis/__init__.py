"""Analysis of results: trajectory metrics, motion-state classification, run summaries."""
