"""Physics terms: one module per term, all @njit loops over a CSR neighbour list.

Each loop takes plain numpy arrays and the pair kernel values of
psph.kernels.smoothing.pair_values (``w[k]`` and ``f[k] = W'(r)/r`` for pair
k), runs over the query particles [0, n_query) and never knows whether a
neighbour j is real, a periodic image, a wall particle or an MPI ghost.
"""
