import sys
from pathlib import Path

# tests import their brute-force oracles as plain modules
sys.path.insert(0, str(Path(__file__).parent))
