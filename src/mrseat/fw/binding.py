"""cffi binding of the C firmware (extension ``mrseat._firmware``, built by CMake at install).

``ffi`` and ``lib`` are the raw cffi objects; the declarations live in one
place, ``mrseat/_ffi_build.py``, mirroring ``firmware/include/mrs/``. Formats
are read from C here, never copied; :mod:`mrseat.fw.coefficients` checks that its
own copies agree at import.

The classes below are the thin checked layer: they own the C state and
coefficient structs, take coefficient dicts from :mod:`mrseat.fw.coefficients`,
and offer per-sample calls (``update``/``predict``) and batch calls over numpy
int32 arrays (one C call for a whole sequence).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError

try:
    from .._firmware import ffi, lib
except ImportError as exc:  # pragma: no cover - only on a broken install
    raise ImportError(
        "mrseat's C extension is missing; reinstall with: pip install -e '.[test]' "
        f"(it is built by CMake during the install) [{exc}]"
    ) from None

from . import coefficients

FIXED_ABI_VERSION = lib.MRS_FIXED_ABI_VERSION
FORMATS = {
    "POS": lib.MRS_POS_FRAC_BITS, "VEL": lib.MRS_VEL_FRAC_BITS, "ACC": lib.MRS_ACC_FRAC_BITS,
    "FORCE": lib.MRS_FORCE_FRAC_BITS, "CUR": lib.MRS_CUR_FRAC_BITS, "STATE": lib.MRS_STATE_FRAC_BITS,
    "V0": lib.MRS_V0_FRAC_BITS,
}
for _k, _v in FORMATS.items():
    if getattr(coefficients, f"{_k}_FRAC") != _v:  # pragma: no cover - a build/source mismatch
        raise ImportError(f"mrseat.fw.coefficients {_k}_FRAC disagrees with formats.h ({_v}); rebuild")


class FirmwareError(InputError):
    """Bad arguments to a firmware call (caught before C sees them)."""


def _set_coef(dst, v, name: str):
    if not isinstance(v, coefficients.Coef):
        raise FirmwareError(f"{name} must be a Coef, got {type(v).__name__}")
    if not (-(2**31) < v.m < 2**31 and 0 <= v.sh <= 62):
        raise FirmwareError(f"coefficient {name} out of range: {v}")
    dst.m = v.m
    dst.sh = v.sh


def _fill_into(cdata, spec: dict, ctype, path: str = ""):
    for fname, fld in ctype.fields:
        name = path + fname
        if fname not in spec:
            raise FirmwareError(f"coefficient {name!r} missing")
        v = spec[fname]
        t = fld.type
        if t.kind == "struct" and t.cname == "mrs_coef_t":
            _set_coef(getattr(cdata, fname), v, name)
        elif t.kind == "struct":
            _fill_into(getattr(cdata, fname), v, t, name + ".")
        elif t.kind == "pointer" and t.item.cname in ("mrs_anfis_model_t", "mrs_lookup_t"):
            if v is None:
                setattr(cdata, fname, ffi.NULL)
            elif v == "default":
                get = (lib.mrs_anfis_model_default_get if t.item.cname == "mrs_anfis_model_t"
                       else lib.mrs_anfis_lookup_default_get)
                setattr(cdata, fname, get())
            else:
                raise FirmwareError(f"{name}: only the compiled default model or None, got {v!r}")
        elif t.kind == "array":
            arr = getattr(cdata, fname)
            if len(v) != t.length:
                raise FirmwareError(f"{name} needs {t.length} entries, got {len(v)}")
            for i, item in enumerate(v):
                if t.item.kind == "struct" and t.item.cname == "mrs_coef_t":
                    _set_coef(arr[i], item, f"{name}[{i}]")
                elif t.item.kind == "struct":
                    _fill_into(arr[i], item, t.item, f"{name}[{i}].")
                else:
                    try:
                        arr[i] = int(item)
                    except OverflowError:
                        raise FirmwareError(f"{name}[{i}] = {item} does not fit its C type") from None
        else:
            try:
                setattr(cdata, fname, int(v))
            except OverflowError:
                raise FirmwareError(f"{name} = {v} does not fit its C type") from None
    return cdata


def _fill(struct, coeffs: dict):
    """Fill a new C struct (pointer from ffi.new) from a coefdesign dict, checking every field."""
    return _fill_into(struct, coeffs, ffi.typeof(struct[0]))


_STATUS = {0: "ok", 1: "a NULL pointer was passed", 2: "the configuration is invalid"}


def _check(st) -> None:
    if st != lib.MRS_OK:
        raise FirmwareError(f"firmware call failed: {_STATUS.get(int(st), f'status {int(st)}')}")


def _i32(a, name: str, n: int | None = None) -> np.ndarray:
    arr = np.asarray(a)
    if arr.ndim != 1:
        raise FirmwareError(f"{name} must be one-dimensional")
    if arr.dtype != np.int32:
        if not np.issubdtype(arr.dtype, np.integer):
            raise FirmwareError(f"{name} must hold integers (fixed-point values), got {arr.dtype}")
        if arr.size and (arr.min() < -(2**31) or arr.max() > 2**31 - 1):
            raise FirmwareError(f"{name} has values outside int32")
        arr = arr.astype(np.int32)
    if n is not None and len(arr) != n:
        raise FirmwareError(f"{name} has {len(arr)} samples, expected {n}")
    return np.ascontiguousarray(arr)


def _ptr(a):
    return ffi.cast("int32_t *", ffi.from_buffer(a)) if a is not None else ffi.NULL


class _Block:
    """A C block with coefficients and a state, ``mrs_<NAME>_coeffs_t`` and ``mrs_<NAME>_t``, the state cleared
    by ``mrs_<NAME>_reset`` when made and on :meth:`reset`."""

    NAME = ""

    def __init__(self, coeffs: dict):
        self._c = _fill(ffi.new(f"mrs_{self.NAME}_coeffs_t *"), coeffs)
        self._s = ffi.new(f"mrs_{self.NAME}_t *")
        self.reset()

    def reset(self):
        """``mrs_<NAME>_reset``: the block's state cleared."""
        getattr(lib, f"mrs_{self.NAME}_reset")(self._s)


class ADRC(_Block):
    """The C ADRC (``adrc.h``): ``update(y, r) -> F``, ``predict(F_applied)``; Q formats as there."""

    NAME = "adrc"

    def update(self, y: int, r: int = 0) -> int:
        """``mrs_adrc_update``: y (Q0.31 m), r (Q0.31 m) -> force demand (Q15.16 N)."""
        return lib.mrs_adrc_update(self._s, self._c, y, r)

    def predict(self, f_applied: int) -> None:
        """``mrs_adrc_predict`` with the applied force (Q15.16 N)."""
        lib.mrs_adrc_predict(self._s, self._c, f_applied)

    @property
    def state(self) -> tuple[int, int, int]:
        """(xi1, xi2, xi3), int32 in their formats (Q0.31 m, then ``xi2_sh``, ``xi3_sh``: adrc.h)."""
        return (self._s.xi1, self._s.xi2, self._s.xi3)

    def run(self, y, f_applied=None, r=None):
        """Batch: returns (F [n] int32 Q15.16 N, xi [n, 3] int32 states in their formats)."""
        y = _i32(y, "y")
        n = len(y)
        fa = None if f_applied is None else _i32(f_applied, "f_applied", n)
        rr = None if r is None else _i32(r, "r", n)
        f = np.empty(n, np.int32)
        xi = np.empty((n, 3), np.int32)
        lib.mrs_adrc_run(self._s, self._c, _ptr(y), _ptr(rr), _ptr(fa), n, _ptr(f), _ptr(xi))
        return f, xi


class PID(_Block):
    """The C PID (``pid.h``)."""

    NAME = "pid"

    def update(self, y: int) -> int:
        """``mrs_pid_update``: y (Q0.31 m) -> force demand (Q15.16 N)."""
        return lib.mrs_pid_update(self._s, self._c, y)

    def commit(self, f_applied: int) -> None:
        """``mrs_pid_commit`` with the applied force (Q15.16 N)."""
        lib.mrs_pid_commit(self._s, self._c, f_applied)

    def run(self, y, f_applied=None):
        """Batch in one C call: returns (F [n] int32 Q15.16 N, [n, 2] int32: the integrator f_i and the filtered
        derivative dq after each commit).
        """
        y = _i32(y, "y")
        n = len(y)
        fa = None if f_applied is None else _i32(f_applied, "f_applied", n)
        f = np.empty(n, np.int32)
        st = np.empty((n, 2), np.int32)
        lib.mrs_pid_run(self._s, self._c, _ptr(y), _ptr(fa), n, _ptr(f), _ptr(st.reshape(-1)))
        return f, st


class AbsMotion(_Block):
    """The C absolute-motion estimator (``absmotion.h``)."""

    NAME = "absmotion"

    def update(self, v_rel: int, a_floor: int) -> tuple[int, int]:
        """One sample; returns (zs Q0.31 m, vs Q4.27 m/s)."""
        lib.mrs_absmotion_update(self._s, self._c, v_rel, a_floor)
        return self._s.zs, self._s.vs

    def run(self, v_rel, a_floor):
        """Batch in one C call: the states [n, 3] int32 (v0, vs Q4.27 m/s, zs Q0.31 m) after each sample."""
        v = _i32(v_rel, "v_rel")
        a = _i32(a_floor, "a_floor", len(v))
        st = np.empty((len(v), 3), np.int32)
        lib.mrs_absmotion_run(self._s, self._c, _ptr(v), _ptr(a), len(v), _ptr(st.reshape(-1)))
        return st


class Controller:
    """The whole C controller (``controller.h``) with a configuration from
    :func:`mrseat.fw.coefficients.controller_config`.

    ``step(...)`` takes one sensor sample in the Q formats of ``formats.h`` and
    returns ``(current, f_demand, f_desired, faults, state)``; ``run(...)`` does
    a whole array of samples in one C call. The seat acceleration is part of the
    sample; the force goes to ``mrs_controller_monitor`` before the sample (every
    sample unless told otherwise: a seat wired straight to the ECU); ``monitor()``
    alone is what a FORCE frame at the monitor rate does.
    """

    def __init__(self, cfg: dict):
        self._cfg = _fill(ffi.new("mrs_controller_cfg_t *"), cfg)
        self._c = ffi.new("mrs_controller_t *")
        _check(lib.mrs_controller_init(self._c, self._cfg))
        self._in = ffi.new("mrs_sensors_t *")
        self._mon = ffi.new("mrs_monitor_t *")
        self._out = ffi.new("mrs_output_t *")

    def reset(self):
        """``mrs_controller_reset``: every module's state cleared."""
        _check(lib.mrs_controller_reset(self._c))

    def memory(self) -> np.ndarray:
        """The ``mrs_controller_t`` itself as a writable byte array (no copy), for a caller that steps it
        through ``mrs_controller_step_flat`` (the compiled loop); valid while this object lives."""
        return np.frombuffer(ffi.buffer(self._c), np.uint8)

    def monitor(self, force: int, weight: int = 0) -> None:
        """A new plausibility-only reading (Q15.16 N): checked, held until the next one; with it the weight
        adjustment's setting [kg] (0: not known)."""
        try:
            self._mon.force = force
            self._mon.weight = weight
        except OverflowError as exc:
            raise FirmwareError(f"monitor value does not fit its fixed-point field: {exc}") from None
        _check(lib.mrs_controller_monitor(self._c, self._mon))

    def monitor_struct(self, monitor) -> None:
        """New readings from an ``mrs_monitor_t *`` (as a usable FORCE frame leaves them in mrs_canio_t)."""
        _check(lib.mrs_controller_monitor(self._c, monitor))

    def step(self, x_rel: int, v_rel: int, a_seat: int, a_floor: int, force: int,
             sample_age: int = 0, cmd_age: int = 0, enable: bool = True, monitor: bool = True, weight: int = 0):
        """One sample in the Q formats of ``formats.h`` (the force and the weight setting [kg] first to the
        monitor unless ``monitor`` is False); returns ``(current Q15.16 A, f_demand, f_desired Q15.16 N, faults, state)``.
        """
        i = self._in
        try:
            i.x_rel, i.v_rel, i.a_floor, i.a_seat = x_rel, v_rel, a_floor, a_seat
            i.sample_age, i.cmd_age, i.enable = sample_age, cmd_age, enable
        except OverflowError as exc:
            raise FirmwareError(f"sensor value does not fit its fixed-point field: {exc}") from None
        if monitor:
            self.monitor(force, weight)
        _check(lib.mrs_controller_step(self._c, i, self._out))
        o = self._out
        return o.current, o.f_demand, o.f_desired, o.faults, o.state

    @property
    def supervisor(self):
        """The C supervisor's state (``mrs_supervisor_t``: state, faults, counters), read-only."""
        return self._c.sup

    def step_struct(self, sensors):
        """One step from an ``mrs_sensors_t *`` (as mrs_canio_sample fills it)."""
        _check(lib.mrs_controller_step(self._c, sensors, self._out))
        o = self._out
        return o.current, o.f_demand, o.f_desired, o.faults, o.state

    def run(self, x_rel, v_rel, a_seat, a_floor, force, sample_age=None, cmd_age=None, enable=None, monitor=None,
            weight=None):
        """Batch over arrays; returns a dict of int arrays (current, f_demand, f_desired, faults, state).
        ``monitor``: per sample, whether the force is a new reading (None: every sample); ``weight``: the weight
        setting [kg] sent with it (None: 0, not known)."""
        cols = [_i32(a, n) for a, n in ((x_rel, "x_rel"), (v_rel, "v_rel"), (a_seat, "a_seat"),
                                        (a_floor, "a_floor"), (force, "force"))]
        n = len(cols[0])
        for c_ in cols[1:]:
            if len(c_) != n:
                raise FirmwareError("all sensor arrays need the same length")
        ins = ffi.new("mrs_sensors_t[]", n)
        sa = np.zeros(n, int) if sample_age is None else np.asarray(sample_age)
        ca = np.zeros(n, int) if cmd_age is None else np.asarray(cmd_age)
        en = np.ones(n, bool) if enable is None else np.asarray(enable, bool)
        mons = ffi.new("mrs_monitor_t[]", n)
        wt = np.zeros(n, int) if weight is None else np.asarray(weight)
        for k in range(n):
            s = ins[k]
            s.x_rel, s.v_rel, s.a_floor, s.a_seat = int(cols[0][k]), int(cols[1][k]), int(cols[3][k]), int(cols[2][k])
            s.sample_age, s.cmd_age, s.enable = int(sa[k]), int(ca[k]), bool(en[k])
            mons[k].force, mons[k].weight = int(cols[4][k]), int(wt[k])
        new = ffi.NULL
        if monitor is not None:
            flags = np.asarray(monitor, bool)
            if len(flags) != n:
                raise FirmwareError("the monitor flags need the sensor arrays' length")
            new = ffi.new("uint8_t[]", [int(b) for b in flags])
        outs = ffi.new("mrs_output_t[]", n)
        _check(lib.mrs_controller_run(self._c, ins, mons, new, n, outs))
        return {f: np.array([getattr(outs[k], f) for k in range(n)], np.int64)
                for f in ("current", "f_demand", "f_desired", "faults", "state")}


#: receiver outcomes beyond mrs_e2e_status_t: the form errors of canio.h
RX_FORM_ERRORS = {"WRONG_DLC": lib.MRS_RX_WRONG_DLC, "EXTENDED": lib.MRS_RX_EXTENDED, "REMOTE": lib.MRS_RX_REMOTE,
                  "UNKNOWN_ID": lib.MRS_RX_UNKNOWN_ID}


class Ecu:
    """The C ECU (``ecu.h``): frames in, the period's CURRENT frame out, STATUS when due.

    ``Ecu(controller_cfg, ecu_cfg)`` takes :func:`mrseat.fw.coefficients.controller_config`'s and
    :func:`mrseat.fw.coefficients.ecu_config`'s dicts. Per period: :meth:`rx` for each frame received (any form:
    ``extended``/``remote`` flags, ``data`` of any length; the C side checks it), then :meth:`period`
    (sample, controller step, CURRENT frame) and, when it says so, :meth:`status`. This is the one ECU: the
    HIL's ECU node and the offline frames path both drive it.
    """

    def __init__(self, controller_cfg: dict, ecu_cfg: dict):
        self._cfg = _fill(ffi.new("mrs_controller_cfg_t *"), controller_cfg)
        self._ecfg = ffi.new("mrs_ecu_cfg_t *")
        _fill_into(ffi.addressof(self._ecfg, "can"), ecu_cfg["can"], ffi.typeof("mrs_canio_cfg_t"))
        self._ecfg.status_every = int(ecu_cfg["status_every"])
        self._ecfg.ctrl = self._cfg
        self._e = ffi.new("mrs_ecu_t *")
        _check(lib.mrs_ecu_init(self._e, self._ecfg))
        self._frame = ffi.new("mrs_can_frame_t *")
        self._tx = ffi.new("mrs_ecu_tx_t *")
        self._buf = ffi.new("uint8_t[8]")

    def rx(self, frame_id: int, data: bytes, extended: bool = False, remote: bool = False) -> int:
        """One received frame; returns its outcome (mrs_e2e_status_t, or a form error :data:`RX_FORM_ERRORS`).
        More than 8 bytes cannot be a classical CAN frame: the first 8 count, the length says 8+."""
        f = self._frame
        data = bytes(data)
        f.id = (int(frame_id) & 0x1FFFFFFF) | (lib.MRS_CAN_EFF_FLAG if extended else 0) | \
            (lib.MRS_CAN_RTR_FLAG if remote else 0)
        f.dlc = min(len(data), 15)
        ffi.memmove(f.data, data[:8].ljust(8, b"\0"), 8)
        return int(lib.mrs_ecu_rx(self._e, f))

    def period(self) -> tuple[bytes, bool]:
        """End of the period: (the CURRENT frame, whether a STATUS frame is due)."""
        _check(lib.mrs_ecu_period(self._e, self._tx))
        return bytes(ffi.buffer(self._tx.current, 8)), bool(self._tx.status_due)

    def status(self) -> bytes:
        """The STATUS frame of the last period."""
        _check(lib.mrs_ecu_status(self._e, self._buf))
        return bytes(ffi.buffer(self._buf, 8))

    @property
    def c_ecu(self):
        """The ``mrs_ecu_t *`` itself (cffi), for C code that steps this ECU (the frames twin, ``twin.h``); valid
        while this object lives."""
        return self._e

    @property
    def out(self):
        """This period's ``mrs_output_t`` (current Q15.16 A, f_demand and f_desired Q15.16 N, faults, state)."""
        return self._e.out

    @property
    def io(self):
        """The CAN side's ``mrs_canio_t`` (outcomes, state machines, form errors)."""
        return self._e.io


class E2EReceiver:
    """The C E2E Profile 1 receiver and state machine for one Data ID (``e2e.h``), for a node that is not
    the ECU (the HIL's damper driver): ``check(frame or None) -> (outcome, usable)``, usable when the
    outcome is OK or OK_SOME_LOST and the state machine is VALID."""

    def __init__(self, data_id: int, can_cfg: dict):
        self.data_id = int(data_id)
        self._rc = _fill(ffi.new("mrs_e2e_rx_cfg_t *"), can_cfg["rx"])
        self._sc = _fill(ffi.new("mrs_e2e_sm_cfg_t *"), can_cfg["sm"])
        if not (lib.mrs_e2e_rx_cfg_ok(self._rc) and lib.mrs_e2e_sm_cfg_ok(self._sc)):
            raise FirmwareError(f"E2E configuration refused: {can_cfg}")
        self._r = ffi.new("mrs_e2e_rx_t *")
        self._sm = ffi.new("mrs_e2e_sm_t *")
        lib.mrs_e2e_rx_init(self._r, self._rc)
        lib.mrs_e2e_sm_init(self._sm)

    def check(self, frame: bytes | None, form_error: bool = False) -> tuple[int, bool]:
        """This check's outcome and whether its data may be used. ``None``: no frame (a check without new
        data); ``form_error``: a frame of the wrong form arrived (an error for the state machine)."""
        if form_error:
            lib.mrs_e2e_rx_no_data(self._r)
            lib.mrs_e2e_sm_check(self._sm, self._sc, lib.MRS_E2E_SM_CLASS_ERROR)
            return lib.MRS_E2E_WRONG_CRC, False
        if frame is None:
            st = lib.mrs_e2e_rx_no_data(self._r)
        else:
            st = lib.mrs_e2e_p01_check(self._r, self._rc, ffi.from_buffer(bytes(frame)), len(frame), self.data_id, True)
        state = lib.mrs_e2e_sm_check(self._sm, self._sc, lib.mrs_e2e_sm_class(st, False))
        return int(st), (st in (lib.MRS_E2E_OK, lib.MRS_E2E_OK_SOME_LOST)) and state == lib.MRS_E2E_SM_VALID

    @property
    def c_parts(self):
        """``(mrs_e2e_rx_t *, mrs_e2e_rx_cfg_t *, mrs_e2e_sm_t *, mrs_e2e_sm_cfg_t *)`` (cffi), for C code that
        checks frames with this receiver (the frames twin, ``twin.h``); valid while this object lives."""
        return self._r, self._rc, self._sm, self._sc

    @property
    def lost(self) -> int:
        """Frames counted as lost so far (counter jumps within the allowed delta), saturating at 65 535."""
        return int(self._r.lost)

    @property
    def state(self) -> int:
        """The state machine's state (mrs_e2e_sm_state_t)."""
        return int(self._sm.state)


def anfis_default_eval(inputs) -> np.ndarray:
    """Evaluate the compiled default ANFIS model (firmware tables) on rows of 5 inputs in their Q formats."""
    arr = np.asarray(inputs, dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != 5:
        raise FirmwareError("inputs must be an (N, 5) array")
    m = lib.mrs_anfis_model_default_get()
    buf = ffi.new("int32_t[5]")
    out = np.empty(len(arr), np.int64)
    for k, row in enumerate(arr):
        for j in range(5):
            buf[j] = int(row[j])
        out[k] = lib.mrs_anfis_eval(m, buf)
    return out


ANFIS_MODEL_FORMAT = lib.MRS_ANFIS_MODEL_FORMAT
