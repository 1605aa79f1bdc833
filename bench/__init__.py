"""Speed benchmarks: ``python -m bench`` runs every ``bench/bench_*.py`` module's ``main()``.

Each module prints its own table: medians of several runs, ratios, peak memory.
"""
