"""CAN hardware-in-the-loop (ships as ``mrseat.hil``).

- :mod:`.frames` -- the frames, from the one DBC file ``mrseat.dbc`` (cantools)
- :mod:`.e2e` -- end-to-end protection (CRC-8 + alive counter), the receiver's outcomes
- :mod:`.busload` -- bus load of a frame schedule with worst-case bit stuffing

The C side of E2E is ``firmware/src/e2e.c``. The plant and ECU nodes and the
runner (issue 4) are not written yet.
"""
