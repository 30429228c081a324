"""Benchmarks: speed, and (later) work-precision and stability drivers. Never run by the test suite."""
