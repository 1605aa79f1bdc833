"""Pipelines: the ``talos-wbc`` command (plan, simulate, evaluate, reproduce) and its caches."""
