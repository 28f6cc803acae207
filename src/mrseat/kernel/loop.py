"""The closed loop compiled: :func:`mrseat.simulate.run_closed_loop`'s loop as one machine-code function.

Per period k: the sensors read the plant's sample (:mod:`.sensors`), the controller computes its command
(:mod:`.laws`), the actuation delay hands on the command that acts (whole periods through a ring of
commands, then a fraction of a period with the previous one, as :class:`mrseat.actuator.delay.ActuationDelay`
does), the plant steps (:mod:`.plant`) and the history row k is written: the truth at the end of the
period and the command that acted over it (the channels of :data:`HISTORY`). No Python object crosses the
loop.
"""
from __future__ import annotations

import numpy as np

from . import INLINE, JIT, njit
from ..errors import InputError
from ..models.plant import Plant
from .laws import (C_CLIPPED, C_CURRENT, C_DEMAND, C_DESIRED, C_DIRECT, C_FAULTS, C_FORCE, C_HAS_FORCE, NCMD, CompiledForm,
                   control, fw_step)
from .plant import (NOUT, O_CLIP, P_NODES, S_I, O_A1, O_AFLOOR, O_ASEAT, O_ASURF, O_CURRENT, O_ED, O_EIN, O_FORCE, O_T, O_VREL,
                    O_XREL, O_Z0, disc_array, output, plant_arrays, plant_step, state_array)
from .sensors import read, sensor_arrays

#: the history's channels in row order (mrseat.simulate.HISTORY_CHANNELS, and the seat surface's acceleration)
HISTORY = ("t", "z0", "x_rel", "v_rel", "a1", "a_seat", "a_floor", "force", "current", "demand", "desired",
           "e_damper", "e_in", "a_surface", "clipped", "faults")


class FirmwareStatusError(InputError):
    """The firmware's step refused a sample inside the compiled loop."""


@njit(**INLINE)  # inlined: a call passing eight arrays costs their reference counts, each period
def _step_cmd(st, prm, elem, masses, disc, zl, c, dt, sample, out, work):
    plant_step(st, prm, elem, masses, disc, zl, c[C_CURRENT], dt, c[C_FORCE], c[C_HAS_FORCE] != 0.0,
               c[C_DIRECT] != 0.0, sample, out, work)


@njit(**JIT)
def run_loop(n, dt, periods, frac, st, prm, elem, masses, d_full, d_frac, d_rest, zl, sp, ss, noise, cp, cs,
             fw_fn, fw_ctrl, hist):
    """The loop over ``n`` periods of ``dt`` [s] (module docstring); returns (periods done, C status)."""
    out = np.zeros(NOUT)
    r = np.zeros(NOUT)
    cmd = np.zeros(NCMD)
    fw_in = np.zeros(8, np.int32)
    fw_out = np.zeros(8, np.int32)
    tw_in = np.zeros(8)
    tw_out = np.zeros(8)
    ring = np.zeros((periods + 1, NCMD))
    for j in range(periods + 1):
        ring[j, C_DEMAND] = np.nan
        ring[j, C_DESIRED] = np.nan
    prev = np.zeros(NCMD)
    prev[C_DEMAND] = np.nan
    prev[C_DESIRED] = np.nan
    ns = 2 * int(prm[P_NODES])
    work = np.zeros(2 * ns)
    output(st, prm, elem, masses, zl, st[ns + S_I], 0.0, False, 1.0, out, work)
    head = 0
    rest = dt - frac
    for k in range(n):
        read(sp, ss, noise, k, out, r)
        status = control(cp, cs, r, cmd, fw_fn, fw_ctrl, fw_in, fw_out, tw_in, tw_out)
        if status != 0:
            return k, status
        if periods > 0:  # the command issued now acts `periods` periods later
            for j in range(NCMD):
                ring[(head + periods) % (periods + 1), j] = cmd[j]
            act = ring[head % (periods + 1)]
            head += 1
        else:
            act = cmd
        if frac > 0.0:
            _step_cmd(st, prm, elem, masses, d_frac, zl, prev, frac, False, out, work)
            _step_cmd(st, prm, elem, masses, d_rest, zl, act, rest, True, out, work)
        else:
            _step_cmd(st, prm, elem, masses, d_full, zl, act, dt, True, out, work)
        for j in range(NCMD):
            prev[j] = act[j]
        clip = int(r[O_CLIP]) | int(cmd[C_CLIPPED])  # the reading's and the frames' (of the command issued)
        hist[0, k] = out[O_T]
        hist[1, k] = out[O_Z0]
        hist[2, k] = out[O_XREL]
        hist[3, k] = out[O_VREL]
        hist[4, k] = out[O_A1]
        hist[5, k] = out[O_ASEAT]
        hist[6, k] = out[O_AFLOOR]
        hist[7, k] = out[O_FORCE]
        hist[8, k] = out[O_CURRENT]
        hist[9, k] = act[C_DEMAND]
        hist[10, k] = act[C_DESIRED]
        hist[11, k] = out[O_ED]
        hist[12, k] = out[O_EIN]
        hist[13, k] = out[O_ASURF]
        hist[14, k] = clip
        hist[15, k] = act[C_FAULTS]
    return n, 0


def run(plant: Plant, chain, form: CompiledForm, n: int, dt: float, periods: int, frac: float) -> dict:
    """``n`` periods of the compiled loop from the reference ``plant``'s present state (t = 0) with the sensor
    ``chain`` and the controller's compiled ``form``; returns the history (:data:`HISTORY`)."""
    prm, elem, masses, zl = plant_arrays(plant)
    st = state_array(plant)
    d_full = disc_array(plant, dt)
    d_frac = disc_array(plant, frac) if frac > 0 else d_full
    d_rest = disc_array(plant, dt - frac) if frac > 0 else d_full
    sp, ss, noise = sensor_arrays(chain, n)
    hist = np.empty((len(HISTORY), n))
    done, status = run_loop(n, float(dt), int(periods), float(frac), st, prm, elem, masses, d_full, d_frac, d_rest,
                            zl, sp, ss, noise, form.cp, form.cs, fw_step(form.fw_address), form.fw_ctrl, hist)
    if form.after is not None:
        form.after()
    if status:
        raise FirmwareStatusError(f"the firmware refused the sample of period {done} (status {status})")
    out = {name: hist[i] for i, name in enumerate(HISTORY)}
    out["clipped"] = out["clipped"].astype(np.int64)
    out["faults"] = out["faults"].astype(np.int64)
    return out
