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


LANES = 16  # silos side by side: one instruction updates the same grain of several silos


@kernel()
def grain(w_plus, w_minus, rk, c, law, q_lo, q_span, beta_a, arching, R_c, weighted, w_g):
    """The load w of grain (column c) of a row with key rk, fed w+ and w-,
    and its q+ after the slip rule (docs/model.md sections 2 and 3)."""
    if weighted:
        w = w_g + w_plus + w_minus
    else:
        w = w_plus + w_minus
    q = draw_q(rk, c, law, q_lo, q_span, beta_a)
    if arching:
        q = slip_rule(q, w_plus, w_minus, w, R_c)
    return w, q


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

    LANES silos go side by side: the row buffers are [parity, column, lane]
    with the lane contiguous, so that the loop over lanes vectorises (the
    slip rule is selects). A last, short group is padded with copies that
    are dropped. Every silo sees exactly the operations of a pass of its own,
    so the bits do not depend on the lanes, the threads or the chunking.
    """
    literally(periodic)
    literally(law)
    literally(arching)
    literally(weighted)
    literally(profile)
    literally(bottom)
    literally(fields)
    ncols = 2 * L + 2 if periodic else 2 * L + 1
    count = keys.shape[0]
    n_fields = fields_w.shape[0] if fields else 0
    for g in prange((count + LANES - 1) // LANES):
        s0 = g * LANES
        live = min(LANES, count - s0)
        group_keys = np.full(LANES, keys[s0])
        group_keys[:live] = keys[s0 : s0 + live]
        right = np.zeros((2, ncols + 2, LANES))  # indexed by row parity
        left = np.zeros((2, ncols + 2, LANES))
        rk = np.zeros(LANES, dtype=np.uint64)
        total = np.zeros(LANES)
        w_rec = np.zeros((ncols, LANES))
        q_rec = np.zeros((ncols, LANES))
        abs_total = np.zeros(LANES)
        abs_comp = np.zeros(LANES)
        keep_field = fields and first_silo + s0 < n_fields
        for n in range(H + 1):
            cur = n & 1
            up = 1 - cur
            for lane in range(LANES):
                rk[lane] = row_key(group_keys[lane], n, PURPOSE_Q)
                total[lane] = 0.0
            record = keep_field or (bottom and n == H)
            for c in range(cur, ncols, 2):
                from_left = right[up, c]  # from (c-1, n-1), ghost offset +1
                from_right = left[up, c + 2]  # from (c+1, n-1)
                to_right = right[cur, c + 1]
                to_left = left[cur, c + 1]
                if record:  # two loops, so that the common one has no stores to skip
                    for lane in range(LANES):
                        w, q = grain(from_left[lane], from_right[lane], rk[lane], c, law, q_lo, q_span, beta_a,
                                     arching, R_c, weighted, w_g)
                        share = q * w
                        to_right[lane] = share
                        to_left[lane] = w - share
                        total[lane] += w
                        w_rec[c, lane] = w
                        q_rec[c, lane] = q
                else:
                    for lane in range(LANES):
                        w, q = grain(from_left[lane], from_right[lane], rk[lane], c, law, q_lo, q_span, beta_a,
                                     arching, R_c, weighted, w_g)
                        share = q * w
                        to_right[lane] = share
                        to_left[lane] = w - share
                        total[lane] += w
            if record:
                for lane in range(live):
                    gs = first_silo + s0 + lane
                    for c in range(cur, ncols, 2):
                        if keep_field and gs < n_fields:
                            fields_w[gs, n, c] = w_rec[c, lane]
                            fields_q[gs, n, c] = q_rec[c, lane]
                        if bottom and n == H:
                            bottom_rows[s0 + lane, c] = w_rec[c, lane]
            if periodic:
                for lane in range(LANES):
                    right[cur, 0, lane] = right[cur, ncols, lane]
                    left[cur, ncols + 1, lane] = left[cur, 1, lane]
            elif cur == 0 and n < H:
                for lane in range(LANES):
                    t, comp = neumaier_add(abs_total[lane], abs_comp[lane], left[cur, 1, lane])
                    abs_total[lane], abs_comp[lane] = neumaier_add(t, comp, right[cur, ncols, lane])
            if profile:
                for lane in range(live):
                    row_sums[s0 + lane, n] = total[lane]
        for lane in range(live):
            W[s0 + lane] = total[lane]
            absorbed[s0 + lane] = abs_total[lane] + abs_comp[lane]
