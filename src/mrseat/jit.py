"""numba, or the decorator that changes nothing: one place that says whether the compiled paths run.

numba is a core dependency (docs/dependencies.md): it compiles the closed loop (:mod:`mrseat.kernel`) and
the identification's force recursions (:mod:`mrseat.models.damper_recursions`). On a platform without its wheel the
same functions run as Python (:data:`COMPILED` False), about 30-50 times slower, and the commands that
depend on them say so in one line (:data:`MISSING`).
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

try:
    from numba import config, njit

    #: whether the compiled paths run as machine code (NUMBA_DISABLE_JIT=1 runs them as Python: the QEMU guest,
    #: whose emulated CPU finds no cached machine code and would compile for minutes)
    COMPILED = not config.DISABLE_JIT
    _WHY = "numba's JIT is disabled (NUMBA_DISABLE_JIT=1)"
except ImportError:  # pragma: no cover - a platform without numba's wheel: the same code runs as Python
    COMPILED = False
    _WHY = "numba is not installed (no wheel for this platform?); install it with: pip install numba"

    def njit(*args, **kwargs):
        """Without numba: the decorator that changes nothing."""
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]
        return lambda f: f

#: the files, besides ``kernel/``, whose functions the compiled paths compile or that compile the kernel's
#: (numba inlines across them); tests/simulation/test_kernel.py checks it against every file that uses njit
KERNEL_FILES = ("models/bouc_wen.py", "models/plant.py", "models/damper_recursions.py", "preview.py")


def _kernel_sources() -> list[str]:
    """Every source file whose functions the compiled paths compile (numba inlines across them); a file listed
    and not there is an error (a moved file would otherwise drop out of the stamp unseen)."""
    here = Path(__file__).resolve().parent
    files = [*(here / "kernel").glob("*.py"), *(here / f for f in KERNEL_FILES)]
    missing = [str(f) for f in files if not f.is_file()]
    if missing:
        raise ImportError(f"mrseat.jit.KERNEL_FILES names files that are not there: {', '.join(missing)}")
    return sorted(str(f) for f in files)


def _kernel_stamp() -> bytes:
    """One hash of all of them, for the cache of each: numba keys a function's cached machine code on its own
    file's stamp only, so a changed callee in another file (the plant step inlined into the loop) would leave
    the caller's stale code in the cache; with this stamp any change to any of them recompiles them all."""
    h = hashlib.sha256()
    for path in _kernel_sources():
        st = os.stat(path)
        h.update(path.encode())
        h.update(f"{st.st_mtime_ns}:{st.st_size}".encode())
    return h.digest()


def _install_kernel_locators() -> bool:
    """Put numba cache locators for the kernel's files ahead of numba's own (same places, the combined stamp)."""
    try:
        from numba.core import caching  # numba on first use (this module decides whether it is used at all)
    except ImportError:  # pragma: no cover
        return False
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    bases = [getattr(caching, n, None) or getattr(caching, "_" + n, None)
             for n in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")]
    if impl is None or not all(bases):  # pragma: no cover - a numba whose caching internals moved
        return False
    sources = set(_kernel_sources())
    made = []
    for base in bases:

        class _Kernel(base):
            def get_source_stamp(self):
                return _kernel_stamp()

            @classmethod
            def from_function(cls, py_func, py_file):
                if str(Path(py_file).resolve()) not in sources:
                    return None
                return super().from_function(py_func, py_file)

        _Kernel.__name__ = f"MrseatKernel{base.__name__.lstrip('_')}"
        made.append(_Kernel)
    impl._locator_classes[:0] = made
    return True


if COMPILED:
    _install_kernel_locators()

#: the line a command prints when it runs its compiled path as Python
MISSING = f"the compiled paths run as Python, about 30-50x slower: {_WHY}"

__all__ = ["COMPILED", "MISSING", "njit"]
