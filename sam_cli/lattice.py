"""Geometry of the 45-degree lattice (docs/model.md section 1), in one place
for the kernels, the NumPy reference and the statistics.

Column c = i + L runs over 0 .. 2L with absorbing walls and 0 .. 2L+1 with
periodic ones (an even number of columns, 2L+2, so that the checkerboard
closes). Site (c, n) exists iff c + n is even; grain (c, n) rests on
(c - 1, n + 1) and (c + 1, n + 1) and receives from (c - 1, n - 1) and
(c + 1, n - 1). The @jitable functions compile in the kernels too.
"""

import numpy as np

from sam_cli.arith import jitable


@jitable
def n_columns(L, periodic):
    """Number of columns of the lattice."""
    return 2 * L + 2 if periodic else 2 * L + 1


@jitable
def row_size(L, n, periodic):
    """Grains in row n (one row): L+1 on even rows, L on odd rows (L+1 if periodic)."""
    return L + 1 if (n % 2 == 0 or periodic) else L


@jitable
def upper_neighbours(c, ncols, periodic):
    """Columns of the upper-left and upper-right neighbours of column c (-1 or ncols: a wall)."""
    if periodic:
        return (c - 1) % ncols, (c + 1) % ncols
    return c - 1, c + 1


@jitable
def is_wall(c, ncols):
    """Whether column c is a wall column (its outward share leaves the lattice)."""
    return c == 0 or c == ncols - 1


def grains_in_row(L, n, periodic, dimension=2):
    """Grains in row n: L+1 on even rows, L on odd rows (L+1 if periodic); in
    three dimensions the square of that (docs/model.md section 9)."""
    n = np.asarray(n)
    return np.where((n % 2 == 0) | periodic, L + 1, L) ** (dimension - 1)


def total_grains(L, H, periodic, dimension=2):
    """Grains in rows 0 .. H: H//2 + 1 even rows of L+1, (H+1)//2 odd rows (each squared in three dimensions)."""
    even, odd = L + 1, (L + 1 if periodic else L)
    return even ** (dimension - 1) * (H // 2 + 1) + odd ** (dimension - 1) * ((H + 1) // 2)


def on_lattice(L, n, periodic):
    """Boolean mask of the columns of row n that hold a grain."""
    return (np.arange(n_columns(L, periodic)) + n) % 2 == 0


def mean_field_profile(L, H, periodic, w_g=1.0):
    """w(c, n) with q = 1/2 everywhere and no arching: the ensemble mean of
    the pure q-model for any symmetric law (docs/model.md section 7). Shape (H+1, ncols)."""
    ncols = n_columns(L, periodic)
    w = np.zeros((H + 1, ncols))
    w[0, on_lattice(L, 0, periodic)] = w_g
    for n in range(1, H + 1):
        half = 0.5 * w[n - 1]
        from_left = np.roll(half, 1)
        from_right = np.roll(half, -1)
        if not periodic:
            from_left[0] = 0.0
            from_right[-1] = 0.0
        w[n] = np.where(on_lattice(L, n, periodic), w_g + from_left + from_right, 0.0)
    return w


def q_model_screening_length(L):
    """-1 / ln cos(pi / (2L + 2)): the slowest decay of the pure q-model's
    mean profile with absorbing walls, W_sat - W(n) ~ exp(-n / lambda),
    about 8 (L + 1)^2 / pi^2 - 1/3 (docs/model.md section 7.1)."""
    import math

    return -1.0 / math.log(math.cos(math.pi / (2 * L + 2)))


def on_lattice_3d(L, n, periodic):
    """Boolean mask (ncols, ncols) of the sites of row n of the three-dimensional
    lattice (docs/model.md section 9): (cx, cy, n) holds a grain iff cx + n and cy + n are even."""
    column = on_lattice(L, n, periodic)
    return column[:, None] & column[None, :]


def q_model_screening_length_3d(L):
    """-1 / (2 ln cos(pi / (2L + 2))): the slowest decay of the mean profile of the
    three-dimensional pure q-model with four absorbing walls, half the 2D one
    (the mean recursion separates into one 2D walk per axis, docs/model.md section 9)."""
    return 0.5 * q_model_screening_length(L)


def same_site_moments_3d(law, q2=None):
    """E[f_d f_d'] of the four fractions a grain of the 3D lattice passes to its lower
    neighbours d = (a, b), a, b in {0, 1} (the -x/+x and -y/+y sides), as a 4 x 4 array
    in the order (0, 0), (0, 1), (1, 0), (1, 1): "separable" (q_x, q_y independent with
    E[q^2] = q2: f = g_a(q_x) g_b(q_y), g_1(q) = q, g_0(q) = 1 - q) or "simplex"
    (Dirichlet(1, 1, 1, 1): 1/10 on the diagonal, 1/20 off it)."""
    if law == "simplex":
        return np.full((4, 4), 1 / 20) + np.eye(4) / 20
    m2 = np.array([[q2, 0.5 - q2], [0.5 - q2, q2]])  # E[g_a g_a'] of one axis
    return np.kron(m2, m2)


def second_moment_3d(moments, sites, depths):
    """E[v^2] of v = w / E[w] at each depth of `depths` in the pure 3D q-model on a
    periodic lattice of `sites` x `sites` grains a row (L + 1 for lattice.L = L), w_g
    deposited in every row, the fractions of different grains independent with the
    same-site moments `moments` (same_site_moments_3d): the exact recursion of the
    two-point function S_n(x) = E[w_n(z) w_n(z + x)] (docs/model.md section 9),

        S_n+1(x) = w_g^2 + 2 w_g E[w_n] + S_n(0) A(x) + (K * S_n)(x),

    with A(x) = sum over d' - d = x of (E[f_d f_d'] - 1/16) and K the convolution with
    the distribution of d - d' of two independent uniform directions. NumPy's sums of a
    few terms: an oracle for the tests, not a stored result."""
    offsets = [(a - 1 / 2, b - 1 / 2) for a in (0, 1) for b in (0, 1)]
    A = np.zeros((3, 3))
    for i, d in enumerate(offsets):
        for j, e in enumerate(offsets):
            A[int(e[0] - d[0]) + 1, int(e[1] - d[1]) + 1] += moments[i, j] - 1 / 16
    K = np.outer([1 / 4, 1 / 2, 1 / 4], [1 / 4, 1 / 2, 1 / 4])
    S, mean, out, depths = np.ones((sites, sites)), 1.0, {}, sorted(depths)
    for n in range(depths[-1] + 1):
        if n in depths:
            out[n] = S[0, 0] / (mean * mean)
        spread = sum(K[u + 1, v + 1] * np.roll(S, (u, v), axis=(0, 1)) for u in (-1, 0, 1) for v in (-1, 0, 1))
        same = np.zeros((sites, sites))
        for u in (-1, 0, 1):
            for v in (-1, 0, 1):
                same[u % sites, v % sites] += A[u + 1, v + 1]
        S = 1.0 + 2.0 * mean + S[0, 0] * same + spread
        mean += 1.0
    return [out[n] for n in depths]


def deep_second_moment_3d(moments, sites=None):
    """E[v^2] in the deep limit of second_moment_3d: 1 / (1 - g), with g the sum over
    the row's Fourier modes k != 0 (an integral where `sites` is None: the infinite row)
    of A(k) / (1 - K(k)), the fixed point of the recursion (docs/model.md section 9)."""
    k = (2 * np.pi * np.arange(sites) / sites if sites else (np.arange(4000) + 0.5) * 2 * np.pi / 4000)
    k1, k2 = np.meshgrid(k, k, indexing="ij")
    offsets = [(a - 1 / 2, b - 1 / 2) for a in (0, 1) for b in (0, 1)]
    A = sum(moments[i, j] * np.cos(k1 * (e[0] - d[0]) + k2 * (e[1] - d[1]))
            for i, d in enumerate(offsets) for j, e in enumerate(offsets))
    spread = np.cos(k1 / 2) ** 2 * np.cos(k2 / 2) ** 2
    A = A - spread
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(1 - spread > 1e-15, A / (1 - spread), 0.0)
    return float(1 / (1 - ratio.mean()))
