"""Brute-force oracles and hypothesis strategies for the tests.

``push``: exhaustive searches over the reference move semantics of grid-push worlds, and
``random_world``, which builds a world from a ``random.Random``-like source of choices;
the tests hand it ``hypothesis.strategies.randoms(use_true_random=False)``, whose every
choice is a hypothesis draw, so a failing world shrinks to a small one (fewer walls,
fewer bodies, the first placements) instead of to another integer seed.  The multirobot
oracle lives in the package (``rearrange.solver.multirobot.bruteforce``) because its
benchmark uses it too.
"""
from hypothesis import strategies as st

#: A source of structural choices for ``random_world`` (and any other world builder that
#: takes a ``random.Random``): shrinks with hypothesis.
WORLDS = st.randoms(use_true_random=False, note_method_calls=False)
