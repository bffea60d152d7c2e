"""Benchmarks; each writes its results under ``out/bench/`` (``--out-dir benchmarks``: the checked-in tables)."""
