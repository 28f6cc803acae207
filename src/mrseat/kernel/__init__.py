"""The compiled closed loop: the plant, the sensors, the delay, the controllers and the history of one run
as machine code (numba, nopython, ``cache=True``), the C firmware called from inside it.

A study's inner loop is the plant's step, the sensor chain and the controller, 120 000 times a minute of
simulated ride at 2 kHz. In Python each step costs 20-50 us, most of it the interpreter around a few
hundred floating-point operations; compiled, the same operations take about a microsecond. The modules:

- :mod:`.plant`: the plant step (:class:`mrseat.models.plant.Plant`, operation for operation) on arrays, and
  :class:`.plant.CompiledPlant`, the same API as ``Plant`` for callers that step it themselves (the HIL);
- :mod:`.sensors`: the sensor chain (:class:`mrseat.models.sensors.SensorChain`) on arrays, its noise drawn ahead;
- :mod:`.laws`: every controller that has a compiled form, the firmware's C step through a function pointer;
- :mod:`.loop`: the loop of :func:`mrseat.simulate.run_closed_loop` and what builds its arrays.

What is compiled is checked against the Python reference bit for bit (``tests/simulation/test_kernel.py``):
the same arithmetic in the same order, IEEE double precision without contraction or reassociation (numba's
defaults), ``exp``/``log``/``sqrt``/``pow`` from the same C library. Without numba (a platform without its
wheel) every function here runs as Python (:data:`COMPILED` False) and the loop falls back to the reference
path with one warning (:func:`mrseat.simulate.run_closed_loop`).

The first call of a process that finds no cache compiles (about 20-40 s, stated by
``tools/bench/bench_loop.py``); the machine code is then kept in ``__pycache__`` beside these files (or
numba's user cache where that is not writable) and the next process starts at once.
"""
from __future__ import annotations

from ..jit import COMPILED, njit

#: the options every kernel function is compiled with
JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
INLINE = {**JIT, "inline": "always"}

__all__ = ["COMPILED", "INLINE", "JIT", "njit"]
