"""The numerical core of sphsweep: numpy + numba only (no Hydra, Rerun or xarray; a test holds that)."""
