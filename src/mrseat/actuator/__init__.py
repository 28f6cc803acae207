"""The actuator path, from a controller's command to the fluid: the command itself (:mod:`.command`), the
actuation delay (:mod:`.delay`) and the damper's current driver (:mod:`.driver`).
"""
