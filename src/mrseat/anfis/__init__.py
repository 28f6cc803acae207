"""ANFIS inverse model of the MR damper (paper Sect. 3): desired force -> coil current.

- :mod:`.data` -- the paper's training and checking sets from the Bouc-Wen plant
- :mod:`.model` -- first-order Sugeno ANFIS with Gaussian membership functions
- :mod:`.train` -- hybrid learning (regularised least squares + adaptive gradient steps)
- :mod:`.validate` -- the paper's Fig. 7 validation flow

The C code generator is :mod:`mrseat.gen.anfis`.
"""
from .model import ANFIS, load, save  # noqa: F401
