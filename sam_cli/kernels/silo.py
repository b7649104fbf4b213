"""The silo kernel: one top-to-bottom pass per silo (docs/model.md sections 1 to 3).

Row buffers hold the load each grain passes down: `right[c+1] = q+ w` (to
column c+1) and `left[c+1] = w - q+ w` (to column c-1), with one ghost cell
on each side. Absorbing walls keep their ghosts at zero, so a wall grain sees
load from one side only and its outward share leaves the lattice (it is
added to `absorbed`); periodic walls copy the opposite edge into the ghosts.
Two buffer rows alternate by row parity, so memory per silo is O(L).

The effect flags (`periodic`, `law`, `arching`, `weighted`) and the
observable flags are compile-time literals: numba compiles one specialised
kernel per combination and caches it, so an effect or observable that is off
costs nothing in the hot loop.
"""

import numpy as np
from numba import literally, prange
from numba.extending import register_jitable

from sam_cli.kernels.jit import kernel
from sam_cli.rng import PURPOSE_Q, beta_symmetric, row_key, site_draw, to_unit

LAW_UNIFORM, LAW_BAND, LAW_BETA, LAW_FIXED = 0, 1, 2, 3


@kernel()
def draw_q(rk, c, law, q_lo, q_span, beta_a):
    """The random q+ of column c in a row with key rk, for the given law."""
    if law == LAW_FIXED:
        return 0.5
    d = site_draw(rk, c)
    if law == LAW_UNIFORM:
        return to_unit(d)
    if law == LAW_BAND:
        return q_lo + q_span * to_unit(d)
    return beta_symmetric(d, beta_a)


@kernel()
def slip_rule(q, w_plus, w_minus, w, R_c):
    """q+ of a grain after the slip rule (docs/model.md section 3): 0 (slip left) iff
    w- - w+ >= R_c w, 1 (slip right) iff w+ - w- >= R_c w, and the draw q
    otherwise; a tie w- == w+ never slips. min/max compile to selects, so
    random slips cost no branch misses (1.4x faster than if/else)."""
    d = w_minus - w_plus
    thr = R_c * w
    q = min(q, 0.0 if (d >= thr) & (d > 0.0) else 1.0)
    return max(q, 1.0 if (-d >= thr) & (d < 0.0) else 0.0)


@register_jitable
def neumaier_add(total, comp, x):
    """Compensated summation step: returns the new (total, compensation)."""
    t = total + x
    if abs(total) >= abs(x):
        comp += (total - t) + x
    else:
        comp += (x - t) + total
    return t, comp


@kernel()
def propagate_row(
    right, left, cur, ncols, rk, law, q_lo, q_span, beta_a, arching, R_c, weighted, w_g,
    record, w_out, q_out,
):
    """Row n (buffer row cur = n & 1) from the shares of row n-1 (1 - cur).

    Returns the row's total load W(n); with `record`, also writes w and q+
    of its grains into w_out[c], q_out[c] (a loop-invariant test).
    """
    up = 1 - cur
    total = 0.0
    for c in range(cur, ncols, 2):
        w_plus = right[up, c]  # from (c-1, n-1), ghost offset +1
        w_minus = left[up, c + 2]  # from (c+1, n-1)
        if weighted:
            w = w_g + w_plus + w_minus
        else:
            w = w_plus + w_minus
        q = draw_q(rk, c, law, q_lo, q_span, beta_a)
        if arching:
            q = slip_rule(q, w_plus, w_minus, w, R_c)
        share = q * w
        right[cur, c + 1] = share
        left[cur, c + 1] = w - share
        total += w
        if record:
            w_out[c] = w
            q_out[c] = q
    return total


@kernel(parallel=True)
def silo_chunk(
    keys, first_silo, L, H, periodic, law, q_lo, q_span, beta_a, arching, R_c,
    weighted, w_g, W, absorbed, profile, row_sums, bottom, bottom_rows,
    fields, fields_w, fields_q,
):
    """Propagate the silos with keys `keys` (silo indices first_silo, ...).

    Writes W[s] (the apparent weight, docs/model.md section 2) and absorbed[s] (the
    load taken by the walls); when the literal flags ask for them also
    row_sums[s, n] (the profile W(n)), bottom_rows[s, c] (w(c, H)), and the
    fields w and q+ of global silos below fields_w.shape[0].
    """
    literally(periodic)
    literally(law)
    literally(arching)
    literally(weighted)
    literally(profile)
    literally(bottom)
    literally(fields)
    ncols = 2 * L + 2 if periodic else 2 * L + 1
    for s in prange(keys.shape[0]):
        key = keys[s]
        gs = first_silo + s
        keep_field = fields and gs < fields_w.shape[0]
        right = np.zeros((2, ncols + 2))  # indexed by row parity
        left = np.zeros((2, ncols + 2))
        scratch = np.zeros(ncols)
        abs_total = 0.0
        abs_comp = 0.0
        rowsum = 0.0
        for n in range(H + 1):
            cur = n & 1
            rk = row_key(key, n, PURPOSE_Q)
            record = keep_field or (bottom and n == H)
            w_out = fields_w[gs, n] if keep_field else (bottom_rows[s] if bottom and n == H else scratch)
            q_out = fields_q[gs, n] if keep_field else scratch
            rowsum = propagate_row(
                right, left, cur, ncols, rk, law, q_lo, q_span, beta_a, arching, R_c,
                weighted, w_g, record, w_out, q_out,
            )
            if keep_field and bottom and n == H:
                bottom_rows[s, :] = fields_w[gs, n]
            if periodic:
                right[cur, 0] = right[cur, ncols]
                left[cur, ncols + 1] = left[cur, 1]
            elif cur == 0 and n < H:
                abs_total, abs_comp = neumaier_add(abs_total, abs_comp, left[cur, 1])
                abs_total, abs_comp = neumaier_add(abs_total, abs_comp, right[cur, ncols])
            if profile:
                row_sums[s, n] = rowsum
        W[s] = rowsum
        absorbed[s] = abs_total + abs_comp
