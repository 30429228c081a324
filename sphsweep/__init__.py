"""sphsweep: a fast, accurate 2D SPH fluid simulator with a Hydra sweep pipeline."""

__version__ = "0.1.0"
