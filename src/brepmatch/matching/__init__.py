"""Matching: the matcher interface, the matches file, and the matching methods."""
