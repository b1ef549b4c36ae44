"""Run-time diagnostics beyond the conservation monitor (diagnostics.csv).

Free of MPI: global reductions go through the `Comm` wrapper (psph/parallel/comm.py).
"""
