"""Constraint models (OR-Tools CP-SAT, PySAT): pure ``build_*`` and ``decode_*`` functions.

Nothing here imports ``solver``.  ``build_*(...) -> (model, varmap)``; ``decode_*(solver,
varmap) -> ...``; every variable is named.
"""
