"""The firmware's generated C, from the package's data: ``python -m mrseat.gen [--out DIR] [--check]``.

Every generator renders its files as text (no timestamps: regeneration is byte-identical) with a banner
naming the generator, its version, the command and a hash of its input, and a format guard the C checks at
compile time with an ``#error`` (``MRS_TABLES_FORMAT``, ``MRS_ANFIS_MODEL_FORMAT``,
``MRS_ANFIS_LOOKUP_FORMAT``, ``MRS_FRAMES_API``, ``MRS_CONFIG_LAYOUT``; tests/house checks each has one).
They read their inputs from the installed package (``importlib.resources``), so they run from a wheel too,
into the folder given with ``--out`` (default: the checkout's ``firmware/generated``, refused outside a
checkout: :mod:`mrseat.gen.contract`).

======================  ======================================  ======================================
generator               writes                                  from
======================  ======================================  ======================================
:mod:`.tables`          ``mrs_tables.[ch]``                     :mod:`mrseat.fw.tables`
:mod:`.dbc`             ``mrs_frames.[ch]``                     ``mrseat/data/mrseat.dbc``
:mod:`.anfis` (rules)   ``mrs_anfis_model.[ch]``                ``mrseat/data/anfis_paper.npz``
:mod:`.anfis` (lookup)  ``mrs_anfis_lookup.[ch]``               ``mrseat/data/anfis_loop.npz``
:mod:`.config`          ``mrs_config_default.[ch]``             the shipped chain (``fw-sky-adapt``)
======================  ======================================  ======================================

A checkout also generates its test vectors and the frame tables of docs/hil.md (``python -m
tools.regenerate``, which runs these first).
"""
from __future__ import annotations


def firmware_generators() -> tuple:
    """``(name, render)`` of every firmware generator, in the order they are written."""
    # inside: each generator loads the numerical package; `import mrseat.gen` alone loads none of it
    from . import anfis, config, dbc, tables

    return (("tables", tables.render), ("dbc", dbc.render), ("anfis-rules", anfis.default_rules),
            ("anfis-lookup", anfis.default_lookup), ("config", config.render))
