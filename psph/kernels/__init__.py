"""SPH smoothing kernels (:mod:`psph.kernels.smoothing`) and the O(N)
cell-linked-list neighbour search (:mod:`psph.kernels.neighbours`)."""
