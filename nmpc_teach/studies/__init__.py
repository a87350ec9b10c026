"""The experiments the notebooks and the figures command run, one module per subject.

Each study calls the paper's blocks (:mod:`nmpc_teach`) on the examples
(:mod:`nmpc_teach.examples`) and returns its results as dataclasses, tables and figures.
Studies import blocks and examples, never dashboards.
"""
