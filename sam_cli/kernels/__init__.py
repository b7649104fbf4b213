"""Numba kernels: the hot loops, and nothing of TOML, HDF5 or the terminal."""
