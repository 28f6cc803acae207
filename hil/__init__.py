"""CAN hardware-in-the-loop: frames, bus figures, nodes (ships as ``mrseat.hil``)."""
