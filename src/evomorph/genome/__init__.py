"""CPPN-NEAT genotypes (neat-python): body and brain CPPNs, their operators and decoders."""

from evomorph.genome.body_cppn import body_choices, body_output_names, body_space, develop_body
from evomorph.genome.brain_cppn import brain_space, develop_brain
from evomorph.genome.cppn import ACTIVATIONS, Cppn
from evomorph.genome.operators import CppnOperators, CppnSpace, neat_random, random_state_for

__all__ = [
    "ACTIVATIONS",
    "Cppn",
    "CppnOperators",
    "CppnSpace",
    "body_choices",
    "body_output_names",
    "body_space",
    "brain_space",
    "develop_body",
    "develop_brain",
    "neat_random",
    "random_state_for",
]
