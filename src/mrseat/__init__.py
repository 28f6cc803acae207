"""mrseat: controller of a magnetorheological (MR) seat damper for agricultural tractors.

Subpackages and modules, one idea each:

- :mod:`mrseat.models.bouc_wen` -- Bouc-Wen MR damper model (paper Eq. 1, Table 2)
- :mod:`mrseat.models.seat` -- 2-DOF human-seat model (paper Eq. 14, Table 4)
- :mod:`mrseat.models.plant` -- the step-wise plant (seat + damper + base excitation)
- :mod:`mrseat.models.road` -- ISO 8608 road, ISO 5007 floor, sweep and bump inputs
- :mod:`mrseat.metrics` -- ISO 2631-1 comfort metrics and suspension metrics
- :mod:`mrseat.controllers` -- float reference controllers behind one interface
- :mod:`mrseat.simulate` -- the offline closed loop and the comparison report
- :mod:`mrseat.fw.fixedpoint` -- integer model of the firmware arithmetic
- :mod:`mrseat.fw.binding` -- cffi binding of the C firmware
- :mod:`mrseat.hil` -- CAN hardware-in-the-loop
- :mod:`mrseat.gen` -- the firmware's generated C (``python -m mrseat.gen --out DIR``)
"""
__version__ = "0.1.0"
