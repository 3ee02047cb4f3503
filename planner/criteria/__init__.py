"""Criteria: every criterion of every primitive task, with its value and verdict."""
