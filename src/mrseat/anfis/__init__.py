"""The ANFIS inverse of the MR damper (paper Sect. 3): desired force -> coil current.

- :mod:`.model` -- first-order Sugeno ANFIS with Gaussian membership functions (evaluation, files)
- :mod:`.inverse` -- the inverse that works in the loop: its envelope inputs and its use by the controllers

How the networks are made: :mod:`mrseat.training` (data sets, the hybrid fit, training in the loop,
validation). The C code generator is :mod:`mrseat.gen.anfis`.
"""
from .model import ANFIS, load, save  # noqa: F401
