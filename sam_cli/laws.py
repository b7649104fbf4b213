"""The q laws of docs/model.md section 2, each written once.

A law is its name (the spec's `grains.q_law`), its parameters (keys of
`[grains]`) and one draw: `draw_q(draw, law)` turns a grain's site hash
(rng.site_draw) into its q+. `law` is the packed tuple (id, q_lo, q_span,
beta_a) that `pack(grains)` makes from a spec; the silo and sweep kernels,
the piston and the NumPy reference all take it as one argument and call
`draw_q` (the silo kernel with the id as a constant of its closure, so that
only that law's draw is compiled in).

A new law: its name and id below, its parameters in spec.Grains and in
`pack`, its branch in `draw_q`.
"""

import numpy as np

from sam_cli.arith import jitable
from sam_cli.rng import beta_symmetric, to_unit

UNIFORM, BAND, BETA, FIXED = 0, 1, 2, 3
IDS = {"uniform": UNIFORM, "band": BAND, "beta": BETA, "fixed": FIXED}


def pack(grains):
    """The packed law of a spec's [grains]: (id, q_lo, q_span, beta_a)."""
    return IDS[grains.q_law], 0.5 - grains.q_delta, 2.0 * grains.q_delta, float(grains.q_beta_a)


@jitable
def draw_q(draw, law):
    """q+ of a grain from its site hash: uniform on [0, 1), uniform on
    [q_lo, q_lo + q_span) (the band), Beta(a, a), or 1/2."""
    if law[0] == UNIFORM:
        return to_unit(draw)
    if law[0] == BAND:
        return law[1] + law[2] * to_unit(draw)
    if law[0] == BETA:
        return beta_symmetric(draw, law[3])
    return 0.5


def draw_q_row(draws, law):
    """draw_q of an array of site hashes (the NumPy reference): whole arrays
    where the law's arithmetic works on them, site by site for the beta law."""
    if law[0] == BETA:
        return np.array([draw_q(d, law) for d in draws])
    q = draw_q(draws, law)
    return q if np.shape(q) == np.shape(draws) else np.full(np.shape(draws), q)  # the fixed law: a constant
