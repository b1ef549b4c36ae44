"""Domain decomposition, halo exchange and migration.

Only this package and psph.io import mpi4py (a test enforces it).
"""
