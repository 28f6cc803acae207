"""The CAN side the HIL and the firmware's twins share: the frames of the one DBC (:mod:`.frames`,
``mrseat/data/mrseat.dbc``) and the AUTOSAR E2E Profile 1 sender (:mod:`.e2e`); the receiver is the
firmware's (``firmware/src/e2e.c``).
"""
