"""Approach and closing: move the hand in until contact and close every finger chain
(`simulate`), with the collision and distance queries (`collision`, the one use of FCL)."""
