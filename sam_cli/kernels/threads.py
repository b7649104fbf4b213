"""numba's thread count, asked and set here so that nothing outside
kernels/ imports numba (a small run never loads it)."""

import os
import sys

from sam_cli.errors import COMMAND_LINE, UserError


def set_threads(threads):
    """Set numba's thread count (None: leave it, all cores by default); returns it.
    With None and numba not imported yet, it is not imported (small runs never
    load it): the count is numba's default, $NUMBA_NUM_THREADS or the cores
    this process may use."""
    if threads is None:
        if "numba" in sys.modules:
            return sys.modules["numba"].get_num_threads()
        return int(os.environ.get("NUMBA_NUM_THREADS") or len(os.sched_getaffinity(0)))
    if isinstance(threads, bool) or not isinstance(threads, int):
        raise UserError(COMMAND_LINE, "--threads", f"{threads!r}: expected a whole number of threads")
    import numba

    if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
        raise UserError(COMMAND_LINE, "--threads", f"must be between 1 and {numba.config.NUMBA_NUM_THREADS}")
    numba.set_num_threads(threads)
    return threads
