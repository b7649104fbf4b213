"""Plain-Python arithmetic that the numba kernels compile too.

Functions marked `@jitable` are ordinary Python (the NumPy reference and the
small-run path call them directly) and are registered with numba by
sam_cli.kernels.jit, so that kernels can call them. Nothing here imports
numba: a run that never loads a kernel never pays numba's import.
"""

JITABLE = []


def jitable(function):
    """Mark a function as callable from kernels (registered on kernel import)."""
    JITABLE.append(function)
    return function


@jitable
def neumaier_add(total, comp, x):
    """Compensated summation step: returns the new (total, compensation)."""
    t = total + x
    if abs(total) >= abs(x):
        comp += (total - t) + x
    else:
        comp += (x - t) + total
    return t, comp
