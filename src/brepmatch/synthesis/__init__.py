"""Synthesis: source parts, edits with kernel history, variations and their ground truth."""
