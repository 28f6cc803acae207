"""The checkout's development tools, not in the wheel: ``python -m tools.NAME`` from the checkout's root.

Test vectors and the docs' frame tables (``vectors``, ``dbc_docs``, ``regenerate``: everything generated, with
:mod:`mrseat.gen`), the on-target cost and bounds (``target_cost``, ``stm32_bounds``, ``firmware_size``,
``qemu_run``), the MISRA check, the results pages (``results``), the layer check (``import_graph``), the QEMU
guest that proves the SocketCAN path (``guest``), the system setup scripts and the benchmarks (``bench/``).
"""
