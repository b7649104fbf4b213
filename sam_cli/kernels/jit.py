"""All numba compilation flags in one place.

fastmath stays off: the kernels must agree bit for bit with the NumPy
reference (sam_cli.reference), and the slip rule's tie test (w+ == w-) must
not be reassociated away. Compiled code is cached on disk, so a second run
of the same experiment does not compile again.
"""

from numba import njit

FLAGS = dict(cache=True, fastmath=False, error_model="numpy", nogil=True)


def kernel(parallel=False):
    """Decorator for a kernel: njit with the project's flags."""
    return njit(parallel=parallel, **FLAGS)
