"""Matching: the matches and their file, exact matching, the baselines, registration, splits
and merges, changes. The method registry is one layer up (:mod:`brepmatch.methods`)."""
