"""Input and output: Rerun recordings (recording.py) and netCDF datasets (dataset.py)."""
