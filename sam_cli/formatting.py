"""Numbers as text: a value with the digits its error supports (the
command's tables, the claims report)."""

import math


def plain(value):
    """A value without an error: text as it is, a number to 6 significant digits."""
    if isinstance(value, str):
        return value
    return f"{value:.6g}"


def with_error(value, err):
    """(value, error) as text, with the digits the error supports: the error
    to one significant digit (two when it starts with 1 or 2), the value to
    the same decimal place: 298.3 and 0.5, 0.1819 and 0.0008."""
    if err is None or isinstance(value, str) or not math.isfinite(err) or err <= 0 or not math.isfinite(value):
        return plain(value), ("" if err is None else plain(err))
    exponent = math.floor(math.log10(err))
    digits = 2 if float(f"{err:.1e}"[0]) <= 2 else 1
    place = exponent - digits + 1  # the last decimal place shown
    err_text = f"{round(err, -place):.{max(-place, 0)}f}"
    if abs(value) >= 1e6 or (value != 0 and abs(value) < 1e-4):  # both in units of the value's power of ten
        power = math.floor(math.log10(abs(value)))
        decimals = max(power - place, 0)
        return f"{value / 10.0**power:.{decimals}f}e{power}", f"{err / 10.0**power:.{decimals}f}e{power}"
    return f"{round(value, -place):.{max(-place, 0)}f}", err_text
