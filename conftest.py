"""Test-suite set-up: fast mode for the notebooks, a headless matplotlib."""

import os

# The notebooks run through nbmake in kernels that inherit this environment: they run
# their short (fast-mode) simulations unless NMPC_TEACH_FAST=0 is set explicitly.
os.environ.setdefault("NMPC_TEACH_FAST", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
