"""The physics: the dampers (:mod:`.bouc_wen`, :mod:`.spencer`, the compiled force recursions of the
identification :mod:`.damper_recursions`), the seat as built and the seated person (:mod:`.seat`,
:mod:`.person`), the floor inputs (:mod:`.tractor`, :mod:`.road`, :mod:`.floor_record`), the sensors
(:mod:`.sensors`) and the step-wise plant (:mod:`.plant`).
"""
