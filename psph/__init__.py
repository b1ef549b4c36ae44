"""psph: MPI-parallel diffuse-interface SPH."""
__version__ = "0.1.0"
