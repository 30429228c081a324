"""Benchmarks: five drivers, each `python -m sphsweep.bench.<name>`, and the yardstick they share.

- `speed` (`make bench-speed`): particle-steps per second of the wcsph dam break, with the naive
  loop measured in the same run; prints JSON lines (and appends them to --out);
- `accuracy` (`make accuracy`): resolution ladders of the validation scenes, both models, into
  outputs/accuracy;
- `work_precision` (`make bench`): run time against error over the solver variants, a scaling run
  and the naive yardstick, into outputs/bench;
- `neighbour_list` (`make bench-neighbours`): the core's stencil walk against a per-step neighbour
  list for the verlet step's two pair passes (the design measurement of issue 14);
- `threads`: the step's parts (grid build, scan, kick, re-sort) and the whole step on 1 and 2
  threads, and where the fluid sits in the particle arrays (issue 16's thread scaling);
- `naive`: the report's loop in dense O(N²) numpy, the yardstick of `speed` and `work_precision`.

The full benchmarks are not part of the test suite, but the default test run smoke-tests the
`accuracy` and `work_precision` drivers on tiny ladders (`--quick`; tests/pipeline/test_accuracy.py,
test_work_precision.py); `speed`, `neighbour_list` and `threads` are not run by the tests. The stability map is no driver here:
`make stress` runs +experiment=stability and the gather draws the map.
"""
