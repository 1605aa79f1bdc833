"""Formulations: how tasks and contacts become the QPs the solvers take."""
