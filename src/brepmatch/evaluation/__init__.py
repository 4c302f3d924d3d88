"""Evaluation: metrics against ground truth, the harness behind `brepmatch evaluate`, reports."""
