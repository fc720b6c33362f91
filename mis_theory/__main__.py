"""``python -m mis_theory`` (the same as the ``mis-theory`` executable)."""

from mis_theory.cli import console

if __name__ == "__main__":  # not on import (pytest --doctest-modules imports it)
    console()
