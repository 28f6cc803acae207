"""cffi binding of the C firmware (extension ``mrseat._firmware``, built by CMake at install).

``ffi`` and ``lib`` are the raw cffi objects; the declarations live in one
place, ``mrseat/_ffi_build.py``, mirroring ``firmware/include/mrs/``. Sizes and
format constants are read from C here (``FIXED_ABI_VERSION``), never copied.
"""
from __future__ import annotations

try:
    from ._firmware import ffi, lib
except ImportError as exc:  # pragma: no cover - only on a broken install
    raise ImportError(
        "mrseat's C extension is missing; reinstall with: pip install -e '.[test]' "
        f"(it is built by CMake during the install) [{exc}]"
    ) from None

FIXED_ABI_VERSION = lib.MRS_FIXED_ABI_VERSION
