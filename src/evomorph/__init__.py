"""evomorph: evolve modular robots' bodies and brains, simulate them in MuJoCo, compare morphologies."""

__version__ = "0.1.0"
