"""Training the ANFIS inverse (the network and the inverse the controllers use are :mod:`mrseat.anfis`):
data sets (:mod:`.data`), the hybrid fit (:mod:`.train`), training in the closed loop (:mod:`.loop`) and
the validation figures (:mod:`.validate`).
"""
