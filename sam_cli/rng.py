"""Counter-based random numbers: every draw is a pure function of its indices.

A draw is addressed by (seed, silo, row n, column c, purpose). Nothing is
sequential, so silo k of seed s is the same silo whatever the thread count,
the order of evaluation, the chunking or the command that builds it.

The hash is the SplitMix64 finaliser (Steele, Lea & Flood 2014):

    silo_key  = mix64(mix64(seed ^ SEED_SALT) + GOLDEN (silo + 1))
    row_key   = mix64(silo_key ^ mix64(GOLDEN (16 n + purpose + 1)))
    draw(c)   = mix64(row_key + GOLDEN (c + 1))           # one per site
    u         = (draw >> 11) 2^-53                        # in [0, 1)

so the draws of one row are a SplitMix64 stream started at a hashed key.
Laws that need several uniforms at a site (beta) take them from the site's
own sub-stream mix64(draw(c) + GOLDEN (j + 1)), j = 0, 1, ...

The functions are plain NumPy-compatible Python (they work on uint64 arrays
and scalars) and are also callable from numba kernels (sam_cli.arith.jitable), so
the reference implementation and the kernels share one definition.
"""

import math

import numpy as np

from sam_cli import libm
from sam_cli.arith import jitable

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S11 = np.uint64(11)
_S27 = np.uint64(27)
_S30 = np.uint64(30)
_S31 = np.uint64(31)
SEED_SALT = np.uint64(0x5CA1AB1E0DDBA11)
_UNIT = 2.0**-53


# Purposes: which random number of a site a draw is. New purposes append (at most 16:
# row_key spaces the rows 16 purposes apart).
PURPOSE_Q = 0  # the q+ draw of a grain (section 2)
PURPOSE_WALL = 1  # the piston's wall draw alpha_pm(n) (section 6)
PURPOSE_CONFIG = 2  # the piston: configuration j of a run
PURPOSE_REDRAW = 3  # the piston: the redraw decision of step k of a run
PURPOSE_PERTURB = 4  # the sweep's perturbation experiment: R_c and dR_c of perturbation j (row 0)


@jitable
def mix64(z):
    """SplitMix64 finaliser: a bijective 64-bit hash (uint64 in, uint64 out)."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@jitable
def to_unit(x):
    """Map a uint64 hash to a double in [0, 1) with 53 random bits."""
    return (x >> _S11) * _UNIT


def silo_keys(seed, first, count):
    """Keys of silos first .. first+count-1 of `seed` (uint64 array)."""
    return silo_keys_at(seed, np.arange(first, first + count, dtype=np.uint64))


def silo_keys_at(seed, silos):
    """Keys of the silos with the given indices (uint64 array)."""
    with np.errstate(over="ignore"):
        seed_key = mix64(np.uint64(seed) ^ SEED_SALT)
        return mix64(seed_key + GOLDEN * (np.asarray(silos, dtype=np.uint64) + np.uint64(1)))


@jitable
def row_key(silo_key, n, purpose):
    """Key of row n of a silo for one purpose."""
    return mix64(silo_key ^ mix64(GOLDEN * np.uint64(16 * n + purpose + 1)))


@jitable
def site_draw(key, c):
    """The hash of column c (int or int array) in a row with key `key`."""
    return mix64(key + GOLDEN * np.uint64(c + 1))


@jitable
def _sub_uniform(draw, j):
    return to_unit(mix64(draw + GOLDEN * np.uint64(j + 1)))


@jitable
def _std_normal(draw, j):
    """Marsaglia polar method on the site sub-stream; returns (z, next j)."""
    while True:
        x1 = 2.0 * _sub_uniform(draw, j) - 1.0
        x2 = 2.0 * _sub_uniform(draw, j + 1) - 1.0
        j += 2
        s = x1 * x1 + x2 * x2
        if 0.0 < s < 1.0:
            return x1 * math.sqrt(-2.0 * libm.log(s) / s), j


@jitable
def _gamma(draw, j, shape):
    """Gamma(shape, 1) by Marsaglia & Tsang (2000); returns (g, next j)."""
    boost = shape < 1.0
    k = shape + 1.0 if boost else shape
    d = k - 1.0 / 3.0
    cc = 1.0 / math.sqrt(9.0 * d)
    while True:
        z, j = _std_normal(draw, j)
        v = 1.0 + cc * z
        if v <= 0.0:
            continue
        v = v * v * v
        u = _sub_uniform(draw, j)
        j += 1
        if u < 1.0 - 0.0331 * (z * z) * (z * z) or libm.log(u) < 0.5 * z * z + d * (
            1.0 - v + libm.log(v)
        ):
            g = d * v
            break
    if boost:
        u = _sub_uniform(draw, j)
        j += 1
        g = g * libm.exp(libm.log(u) / shape) if u > 0.0 else 0.0
    return g, j


@jitable
def beta_symmetric(draw, a):
    """A Beta(a, a) variate from the sub-stream of one site draw (scalar)."""
    g1, j = _gamma(draw, 0, a)
    g2, j = _gamma(draw, j, a)
    total = g1 + g2
    if total == 0.0:
        return 0.5
    return g1 / total
