"""Sampling: approach poses around the object (thesis algorithm 1, line 2)."""
