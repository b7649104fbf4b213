"""The rules of docs/model.md sections 1 to 3 in plain NumPy, one silo at a time.

This is the code a user would otherwise write: a Python loop over rows, each
row vectorised over its columns. It uses the same counter-based draws and the
same floating-point operations in the same order as the numba kernel, so the
two agree bit for bit (tests/test_kernels.py); the benchmark uses it as the
baseline.
"""

from dataclasses import dataclass

import numpy as np

from sam_cli import laws, rng
from sam_cli.arith import neumaier_add
from sam_cli.lattice import n_columns, on_lattice_3d
from sam_cli.laws import draw_q_pair_row, draw_q_row, slip_rule_row


@dataclass
class SiloState:
    """One propagated silo: apparent weight, wall load, profile, fields."""

    W: float
    absorbed: float
    row_sums: np.ndarray
    w: np.ndarray  # (H+1, ncols), zero off the lattice
    q: np.ndarray  # (H+1, ncols), q+ after the slip rule
    wall_shares: np.ndarray  # the loads absorbed by the walls, in the order they are added


def propagate_silo(key, L, H, periodic, law, R_c, w_g):
    """Propagate one silo with key `key`; R_c None means no arching."""
    ncols = n_columns(L, periodic)
    w_field = np.zeros((H + 1, ncols))
    q_field = np.zeros((H + 1, ncols))
    row_sums = np.zeros(H + 1)
    up_right = np.zeros(ncols + 2)
    up_left = np.zeros(ncols + 2)
    abs_total, abs_comp = 0.0, 0.0
    wall_shares = []
    with np.errstate(over="ignore"):
        row_keys = rng.row_key(key, np.arange(H + 1), rng.PURPOSE_Q)
        grain_cols = np.arange(0, ncols, 2), np.arange(1, ncols, 2)
        for n in range(H + 1):
            cols = grain_cols[n & 1]
            w_plus = up_right[cols]
            w_minus = up_left[cols + 2]
            w = w_g + w_plus + w_minus
            q = draw_q_row(rng.site_draw(row_keys[n], cols), law)
            if R_c is not None:
                q = slip_rule_row(q, w_plus, w_minus, w, R_c)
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
                wall_shares += [left[1], right[ncols]]
            row_sums[n] = np.cumsum(w)[-1]  # sequential, as in the kernel
            w_field[n, cols] = w
            q_field[n, cols] = q
            up_right, up_left = right, left
    return SiloState(row_sums[H], abs_total + abs_comp, row_sums, w_field, q_field, np.array(wall_shares))


def piston_transmission(key, L, H, law, R_c, alpha, F=1.0):
    """The piston (docs/model.md section 6) in plain linear floating point: returns (F_s, F_w)
    for load F. R_c None means no arching. This is what the log-space kernel
    avoids: for tall cells F_s underflows to 0 although a load path exists."""
    ncols = n_columns(L, False)
    w = np.zeros(ncols)
    w[::2] = F / (L + 1)
    right = np.zeros(ncols + 2)
    left = np.zeros(ncols + 2)
    F_w = 0.0
    with np.errstate(over="ignore"):
        for n in range(H + 1):
            cols = np.arange(n & 1, ncols, 2)
            if n > 0:
                w_plus, w_minus = right[cols], left[cols + 2]
                w = np.zeros(ncols)
                w[cols] = w_plus + w_minus
            q = draw_q_row(rng.site_draw(rng.row_key(key, n, rng.PURPOSE_Q), cols), law)
            wall = (cols == 0) | (cols == ncols - 1)
            if R_c is not None and n > 0:
                q = np.where(wall, q, slip_rule_row(q, w_plus, w_minus, w_plus + w_minus, R_c))
            u = rng.to_unit(rng.site_draw(rng.row_key(key, n, rng.PURPOSE_WALL), cols))
            jam = wall & (u < alpha)
            F_w += w[cols][jam].sum()
            share = np.where(jam, 0.0, q * w[cols])
            rest = np.where(jam, 0.0, w[cols] - q * w[cols])
            right = np.zeros(ncols + 2)
            left = np.zeros(ncols + 2)
            right[cols + 1] = share
            left[cols + 1] = rest
            F_w += left[1] + right[ncols]
            left[1] = 0.0
            right[ncols] = 0.0
    return right.sum() + left.sum(), F_w


def simplex_fractions(draws):
    """Three of four fractions uniform on the simplex (Dirichlet(1, 1, 1, 1)) from each site
    hash: the spacings of three uniforms of 42 bits from the site's hash, sorted (docs/model.md section 9)."""
    with np.errstate(over="ignore"):
        u = np.sort(np.stack(rng.simplex_uniforms(draws)), axis=0)
    return u[0], u[1] - u[0], u[2] - u[1]


# The four lower neighbours of grain (cx, cy, n): (cx + dx, cy + dy, n + 1), in this order.
DIRECTIONS = ((1, 1), (1, -1), (-1, 1), (-1, -1))


def propagate_silo_3d(key, L, H, periodic, law, R_c, w_g):
    """Propagate one three-dimensional silo (docs/model.md section 9) with key `key`:
    a separable law (q_x and q_y drawn from `law`, the shares q_x q_y, q_x (1 - q_y), ...)
    or the simplex law (four fractions uniform on the simplex). R_c None means no arching
    (the slip rule per axis applies to the separable law only). Returns a SiloState whose
    fields are (H+1, ncols, ncols)."""
    ncols = n_columns(L, periodic)
    shape = (ncols, ncols)
    w_field = np.zeros((H + 1,) + shape)
    q_field = np.zeros((H + 1, 2) + shape)
    row_sums = np.zeros(H + 1)
    incoming = [np.zeros(shape) for _ in DIRECTIONS]  # what arrives at each site from each upper neighbour
    abs_total, abs_comp = 0.0, 0.0
    wall_shares = []
    simplex = law[0] == laws.SIMPLEX
    with np.errstate(over="ignore"):
        for n in range(H + 1):
            sites = on_lattice_3d(L, n, periodic)
            cx, cy = np.nonzero(sites)
            index = (cx * ncols + cy).astype(np.uint64)
            # from the upper neighbour at (cx - dx, cy - dy): direction k carries (dx, dy)
            pp, pm, mp, mm = (arrival[cx, cy] for arrival in incoming)
            x_plus, x_minus = pp + pm, mp + mm  # from the -x side and from the +x side
            w = w_g + x_plus + x_minus
            draws = rng.site_draw(rng.row_key(key, n, rng.PURPOSE_Q), index)
            if simplex:
                f1, f2, f3 = simplex_fractions(draws)
                shares = [f1 * w, f2 * w, f3 * w]
                shares.append(w - shares[0] - shares[1] - shares[2])
                qx, qy = f1 + f2, f1 + f3  # the fractions passed to +x and to +y
            else:
                qx, qy = draw_q_pair_row(draws, law)
                if R_c is not None and n > 0:
                    y_plus, y_minus = pp + mp, pm + mm  # from the -y side and from the +y side
                    qx = slip_rule_row(qx, x_plus, x_minus, w, R_c)
                    qy = slip_rule_row(qy, y_plus, y_minus, w, R_c)
                right = qx * w
                left = w - right
                up_right = qy * right
                up_left = qy * left
                shares = [up_right, right - up_right, up_left, left - up_left]
            incoming = []
            for (dx, dy), share in zip(DIRECTIONS, shares):
                full = np.zeros(shape)
                full[cx, cy] = share
                if periodic:
                    incoming.append(np.roll(full, (dx, dy), axis=(0, 1)))
                    continue
                padded = np.zeros((ncols + 2, ncols + 2))
                padded[1 + dx : 1 + dx + ncols, 1 + dy : 1 + dy + ncols] = full
                incoming.append(padded[1:-1, 1:-1].copy())
                if n < H:
                    border = padded.copy()
                    border[1:-1, 1:-1] = 0.0
                    for value in border[border != 0.0]:
                        abs_total, abs_comp = neumaier_add(abs_total, abs_comp, value)
                        wall_shares.append(value)
            row_sums[n] = np.cumsum(w)[-1]  # sequential over the sites, cx then cy
            w_field[n][sites] = w
            q_field[n, 0][sites] = qx
            q_field[n, 1][sites] = qy
    return SiloState(row_sums[H], abs_total + abs_comp, row_sums, w_field, q_field, np.array(wall_shares))
