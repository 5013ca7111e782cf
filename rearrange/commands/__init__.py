"""CLI commands, one module per system (plus ``core``).

Each module has ``register(subparsers, modules)``.  The options of ``rearrange solve`` are
not written here: they are generated from the methods' declarations
(:mod:`rearrange.options`, ``METHODS`` of each :mod:`rearrange.systems` module).
"""
