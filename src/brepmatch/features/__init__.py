"""Features: per-entity geometric feature matrices, UV grids, and the pair normalisation."""
