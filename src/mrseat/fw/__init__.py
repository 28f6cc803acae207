"""The firmware from Python, and what makes its numbers: the integer arithmetic (:mod:`.fixedpoint`), the
shared tables (:mod:`.tables`), the physical parameters turned into Q-format coefficients
(:mod:`.coefficients`), the cffi binding of the C (:mod:`.binding`), the bit-exact integer twins of every C
module (:mod:`.twins`) and the STM32G474 image run in the loop (:mod:`.pil`).
"""
