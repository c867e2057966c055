"""Benchmarks (``make bench``). Every module here defines ``run() -> list[dict]``; each dict is
one measured figure with at least ``name``, ``value``, ``unit``, ``goal`` and ``command`` (the
command that reproduces it). Timings are measured here, never asserted in tests."""
