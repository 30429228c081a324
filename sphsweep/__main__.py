"""python -m sphsweep: hands over to the Hydra app."""

from .app.main import cli

if __name__ == "__main__":
    cli()
