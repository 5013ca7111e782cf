"""Commands of the push planner: solve options, classify, precedence, import-xsb."""
from __future__ import annotations


def solve_arguments(p) -> None:
    g = p.add_argument_group("push planner (grid-push)")
    g.add_argument("--no-precedence", action="store_true",
                   help="run Plan() with a null precedence graph (Table III's comparison)")
    g.add_argument("--jobs", type=int, default=None, help="processes for precedence tests")
    g.add_argument("--epsilon", type=int, default=None,
                   help="radius of the perturbation neighbourhood in cells (default 3)")
    g.add_argument("--rounds", type=int, default=None,
                   help="k of epsilon^k-linear plans: perturbation rounds + 1 (default 2)")
    g.add_argument("--max-plan-calls", type=int, default=None,
                   help="Plan() call budget (default n^3, as in Sec. IX)")


def register(sub, modules) -> None:
    pass
