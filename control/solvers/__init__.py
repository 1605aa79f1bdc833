"""Quadratic-programming back ends (proxsuite dense, OSQP) and the lexicographic cascade built on them."""
