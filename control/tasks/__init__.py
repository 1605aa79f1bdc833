"""Whole-body tasks: each turns one pinocchio evaluation into linear rows on the velocity or the acceleration."""
