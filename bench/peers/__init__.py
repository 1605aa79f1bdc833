"""Whole-body solvers of other projects, each run in an environment of its own beside the project's (``bench/bench_peer.py``)."""
