"""Makes ``robot_contract`` (tests/robots) importable for this plugin's tests."""
import sys
from pathlib import Path

_ROBOTS = str(Path(__file__).resolve().parents[2] / "robots")
if _ROBOTS not in sys.path:
    sys.path.insert(0, _ROBOTS)
