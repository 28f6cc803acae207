"""The checkout the package runs from, when it runs from one (an editable install of a clone).

The checkout is the folder above ``src/`` when it holds ``firmware/CMakeLists.txt`` and ``pyproject.toml``. An
installed wheel has none: what needs the firmware's sources (the generators' default folder, building the
STM32G474 image) then asks for a folder instead (:class:`NoCheckout`).
"""
from __future__ import annotations

from pathlib import Path

from .errors import MrseatError


class NoCheckout(MrseatError):
    """No checkout of the project around the installed package: give the folder."""


def checkout() -> Path:
    """The checkout's root folder; raises :class:`NoCheckout` for an installed wheel."""
    root = Path(__file__).resolve().parents[2]  # src/mrseat/checkout.py -> the checkout
    if (root / "firmware" / "CMakeLists.txt").is_file() and (root / "pyproject.toml").is_file():
        return root
    raise NoCheckout("mrseat is not running from a checkout (no firmware/ beside src/)")
