"""The rules of SPEC sections 1 to 3 in plain NumPy, one silo at a time.

This is the code a user would otherwise write: a Python loop over rows, each
row vectorised over its columns. It uses the same counter-based draws and the
same floating-point operations in the same order as the numba kernel, so the
two agree bit for bit (tests/test_kernels.py); the benchmark uses it as the
baseline.
"""

from dataclasses import dataclass

import numpy as np

from sam_cli import rng
from sam_cli.kernels.silo import LAW_BAND, LAW_BETA, LAW_FIXED, LAW_UNIFORM, neumaier_add
from sam_cli.lattice import n_columns


@dataclass
class SiloState:
    """One propagated silo: apparent weight, wall load, profile, fields."""

    W: float
    absorbed: float
    row_sums: np.ndarray
    w: np.ndarray  # (H+1, ncols), zero off the lattice
    q: np.ndarray  # (H+1, ncols), q+ after the slip rule


def draw_q(rk, cols, law, q_lo, q_span, beta_a):
    """q+ of the given columns of a row with key rk."""
    if law == LAW_FIXED:
        return np.full(cols.shape, 0.5)
    d = rng.site_draw(rk, cols)
    if law == LAW_UNIFORM:
        return rng.to_unit(d)
    if law == LAW_BAND:
        return q_lo + q_span * rng.to_unit(d)
    assert law == LAW_BETA
    return np.array([rng.beta_symmetric(x, beta_a) for x in d])


def propagate_silo(key, L, H, periodic, law, q_lo, q_span, beta_a, R_c, w_g):
    """Propagate one silo with key `key`; R_c None means no arching."""
    ncols = n_columns(L, periodic)
    w_field = np.zeros((H + 1, ncols))
    q_field = np.zeros((H + 1, ncols))
    row_sums = np.zeros(H + 1)
    up_right = np.zeros(ncols + 2)
    up_left = np.zeros(ncols + 2)
    abs_total, abs_comp = 0.0, 0.0
    with np.errstate(over="ignore"):
        for n in range(H + 1):
            cols = np.arange(n & 1, ncols, 2)
            w_plus = up_right[cols]
            w_minus = up_left[cols + 2]
            w = w_g + w_plus + w_minus
            q = draw_q(rng.row_key(key, n, rng.PURPOSE_Q), cols, law, q_lo, q_span, beta_a)
            if R_c is not None:
                q = np.where((w_minus > w_plus) & (w_minus - w_plus >= R_c * w), 0.0, q)
                q = np.where((w_plus > w_minus) & (w_plus - w_minus >= R_c * w), 1.0, q)
            share = q * w
            right = np.zeros(ncols + 2)
            left = np.zeros(ncols + 2)
            right[cols + 1] = share
            left[cols + 1] = w - share
            if periodic:
                right[0] = right[ncols]
                left[ncols + 1] = left[1]
            elif n % 2 == 0 and n < H:
                abs_total, abs_comp = neumaier_add(abs_total, abs_comp, left[1])
                abs_total, abs_comp = neumaier_add(abs_total, abs_comp, right[ncols])
            row_sums[n] = np.cumsum(w)[-1]  # sequential, as in the kernel
            w_field[n, cols] = w
            q_field[n, cols] = q
            up_right, up_left = right, left
    return SiloState(row_sums[H], abs_total + abs_comp, row_sums, w_field, q_field)
