# The report's Table 1 and Algorithm 1 (see sphsweep/core/models.py for each reinterpretation).
name: paper
