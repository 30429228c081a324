"""Shared test helpers."""

import os

# Tests must not depend on how many cores the machine has: pin numba to what CI has.
os.environ.setdefault("NUMBA_NUM_THREADS", "2")
