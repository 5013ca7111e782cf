"""The pebble-graph planner (Krontiris et al. 2014).

``model`` (the arm-independent interface), ``roadmap`` and ``cache`` (the manipulation roadmap,
Sec. VI), ``mcp`` (minimum-conflict paths), ``rpg`` and ``signatures`` (Sec. IV-A, IV-B),
``hypergraph`` (Sec. IV-C to IV-E), ``pebble_motion``, ``smoothing`` (Sec. IV-F), ``planner``
(the ``rpg`` method), ``baseline`` (the ``search`` method), ``plan`` and ``reach`` (helpers).
"""
