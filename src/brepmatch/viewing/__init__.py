"""Seeing matches: the browser viewer (with review mode) and static renders."""
