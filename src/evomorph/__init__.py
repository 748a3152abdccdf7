"""evomorph: evolve modular robots (body and brain), simulate them in MuJoCo, compare bodies."""

__version__ = "0.1.0"
