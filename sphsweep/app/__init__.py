"""The Hydra application: the only import of hydra and omegaconf."""
