"""CAN hardware-in-the-loop (docs/hil.md).

- :mod:`mrseat.hil.nodes` -- the plant node (behind the damper driver) and the ECU node (the C ECU)
- :mod:`mrseat.hil.runner` -- lock-step and real-time runs over one python-can bus, a node on its own
- :mod:`mrseat.hil.faults` -- seeded fault injection on a sender's bus
- :mod:`mrseat.hil.busload` -- bus load of a frame schedule with worst-case bit stuffing

What the HIL shares with the offline loop lives below it in the package: the frames from the one DBC
(:mod:`mrseat.can.frames`, ``mrseat/data/mrseat.dbc``), the E2E sender (:mod:`mrseat.can.e2e`), the damper driver
(:mod:`mrseat.actuator.driver`); the receiver is the firmware's (``firmware/src/e2e.c``). The QEMU guest that
proves the SocketCAN path is a tool of the checkout (``python -m tools.guest``).
"""
