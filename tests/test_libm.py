"""sam_cli.libm: the same bits in Python, in the kernels and on arrays, and
glibc's FMA build's bits (docs/reproducibility.md)."""

import math
import os
import platform
from fractions import Fraction

import numpy as np
import pytest
from numba import njit

import sam_cli.kernels.jit  # noqa: F401 (gives numba fma, as_bits, from_bits)
from sam_cli import libm
from sam_cli.kernels.jit import _fma_without_instruction

FUNCTIONS = ("exp", "log", "log1p", "expm1")  # the first three are glibc's


def arguments(name, n, seed=5):
    """Arguments over the whole domain, the near-1 and tiny ranges, the edges and the specials."""
    rng = np.random.default_rng(seed)
    special = [0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, 5e-324, 2.2250738585072014e-308, 1e-300, 1e300]
    if name in ("exp", "expm1"):
        x = [rng.uniform(-746, 710, n), rng.uniform(-1, 1, n), rng.uniform(-1e-15, 1e-15, n // 10),
             [512.0, -512.0, 1023.9, -1024.0, 709.78, -745.13, -708.4, 5.551115123125783e-17]]
    elif name == "log":
        x = [2.0 ** rng.uniform(-1074, 1024, n), rng.uniform(0.93, 1.07, n), 1 + rng.uniform(-1e-12, 1e-12, n // 10)]
    else:
        x = [rng.uniform(-1, 3, n), rng.uniform(-1e-6, 1e-6, n), 2.0 ** rng.uniform(-80, 1023, n),
             -(2.0 ** rng.uniform(-80, 0, n)), [-0.2929, 0.41422, -1.5, 2.0**53]]
    return np.concatenate([np.asarray(v, dtype=np.float64) for v in x + [special]])


@njit
def _in_kernel(which, x):
    out = np.empty(x.size)
    for i in range(x.size):
        v = x[i]
        out[i] = libm.exp(v) if which == 0 else libm.log(v) if which == 1 else libm.log1p(v) if which == 2 else libm.expm1(v)
    return out


@njit
def _c_library(which, x):
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = math.exp(x[i]) if which == 0 else (math.log(x[i]) if which == 1 else math.log1p(x[i]))
    return out


def same_bits(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return (a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))


@pytest.mark.parametrize("name", FUNCTIONS)
def test_python_kernels_and_arrays_give_the_same_bits(name):
    x = arguments(name, 3000)
    with np.errstate(all="ignore"):
        python = np.array([getattr(libm, name)(float(v)) for v in x])
        kernel = _in_kernel(FUNCTIONS.index(name), x)
    assert same_bits(python, kernel).all()
    if name != "log1p":  # log1p_array is Kahan's formula on log: its own bits, checked for accuracy below
        array = getattr(libm, f"{name}_array")
        assert same_bits(array(x), kernel).all()  # the compiled loop, numba being loaded
        compiled = libm.COMPILED.pop(name)
        try:
            assert same_bits(array(x), kernel).all()  # the NumPy path of a run that never loads numba
        finally:
            libm.COMPILED[name] = compiled


@njit
def _fma_without_the_instruction(a, b, c):
    out = np.empty(a.size)
    for i in range(a.size):
        out[i] = _fma_without_instruction(a[i], b[i], c[i])
    return out


def test_the_array_and_software_fmas_are_exact():
    rng = np.random.default_rng(2)
    n = 20000
    a = rng.standard_normal(n) * 2.0 ** rng.integers(-200, 200, n)
    b = rng.standard_normal(n) * 2.0 ** rng.integers(-200, 200, n)
    near = rng.random(n) < 0.5  # half of them cancel a b almost exactly
    c = np.where(near, -(a * b) * (1 + rng.standard_normal(n) * 2.0 ** rng.integers(-60, 0, n)),
                 rng.standard_normal(n) * 2.0 ** rng.integers(-400, 400, n))
    exact = [float(Fraction(x) * Fraction(y) + Fraction(z)) for x, y, z in zip(a, b, c)]
    assert same_bits(libm._fma_array(a, b, c), exact).all()
    assert same_bits([libm.fma(x, y, z) for x, y, z in zip(a, b, c)], exact).all()
    assert same_bits([libm.fma_from_sums(x, y, z) for x, y, z in zip(a, b, c)], exact).all()
    assert same_bits(_fma_without_the_instruction(a, b, c), exact).all()
    # a processor without the instruction at the edges of the fast path and beyond: zeros,
    # subnormals, overflow, infinities, NaN (libm.fma, exact integer arithmetic, is checked above)
    edges = [0.0, 5e-324, 2.0**-1022, 2.0**-451, 2.0**-449, 1.0, 1.5 + 2.0**-52, 2.0**449, 2.0**451, 2.0**901,
             1.7976931348623157e308, np.inf, np.nan]
    edges = np.array(edges + [-x for x in edges])
    a, b, c = (x.ravel() for x in np.meshgrid(edges, edges, edges, indexing="ij"))
    with np.errstate(all="ignore"):
        assert same_bits(_fma_without_the_instruction(a, b, c), [libm.fma(x, y, z) for x, y, z in zip(a, b, c)]).all()


def test_expm1_and_log1p_arrays_are_accurate():
    x = np.concatenate([np.linspace(-30, 30, 2001), 10.0 ** np.linspace(-300, -1, 600), -(10.0 ** np.linspace(-300, -1, 600))])
    for f, exact in ((libm.expm1_array, np.expm1), (libm.log1p_array, np.log1p)):
        y = x[x > -1] if f is libm.log1p_array else x
        with np.errstate(invalid="ignore"):  # 0 / 0 at x = 0, where both are exactly 0
            relerr = np.abs(f(y) - exact(y)) / np.abs(exact(y))
        assert np.nanmax(relerr) < 8 * 2.0**-52


def _glibc_with_fma():
    """Why the C library's exp/log/log1p are not glibc's FMA build here, or ''."""
    libc, version = platform.libc_ver()
    if libc != "glibc" or tuple(map(int, version.split(".")[:2])) < (2, 28):
        return f"the C library is {libc} {version}, not glibc >= 2.28"
    if platform.machine() != "x86_64":
        return f"not x86-64 ({platform.machine()})"
    flags = open("/proc/cpuinfo").read().split("flags", 2)[1].split("\n")[0].split()
    if "fma" not in flags or "avx2" not in flags:
        return "this processor has no FMA and AVX2: glibc uses its SSE2 variants"
    if "hwcaps" in os.environ.get("GLIBC_TUNABLES", ""):
        return "GLIBC_TUNABLES changes glibc's choice of variant"
    return ""


@pytest.mark.parametrize("name", FUNCTIONS[:3])
def test_the_bits_are_glibcs_fma_build(name):
    reason = _glibc_with_fma()
    if reason:
        pytest.skip(reason)
    x = arguments(name, 300_000, seed=9)
    with np.errstate(all="ignore"):
        assert same_bits(_in_kernel(FUNCTIONS.index(name), x), _c_library(FUNCTIONS.index(name), x)).all()
