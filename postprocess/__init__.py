"""Post-processing of hearth runs: reading (dumps), analysis, plotting."""
