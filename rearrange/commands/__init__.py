"""CLI commands, one module per system (plus ``core``).

Each module has ``register(subparsers, modules)``; a module may also define
``solve_arguments(parser)`` to add options to ``rearrange solve`` that its adapter reads
through ``solve_options(args)``.
"""
