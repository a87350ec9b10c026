"""The instructors' answer key for the tests: ``instructors/key.py``, loaded from its file
(it is not importable from the package)."""

from pathlib import Path

from nmpc_teach.coursework.keyfile import load

ROOT = Path(__file__).resolve().parents[1]
KEY_PATH = ROOT / "instructors" / "key.py"
KEY = load(KEY_PATH)
EXERCISES = list(KEY.exercises)
