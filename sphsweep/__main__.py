"""python -m sphsweep: hands over to the Hydra app."""

from .app.main import main

if __name__ == "__main__":
    main()
