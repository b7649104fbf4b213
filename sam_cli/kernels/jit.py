"""All numba compilation flags in one place, and where compiled kernels live.

fastmath stays off: the kernels must agree bit for bit with the NumPy
reference (sam_cli.reference), and the slip rule's tie test (w+ == w-) must
not be reassociated away.

Compiled code is cached on disk, so a second run does not compile again.
Numba keys a cached kernel on its own source file only: a change to a
helper it calls (the draws in rng.py, say) would leave the old machine code
in use. So the cache folder is named by a hash of every source file the
kernels are compiled from (the kernels and, transitively, what they import
from the package), numba's, NumPy's and Python's versions: any change there
starts a fresh folder. The folder lies under $NUMBA_CACHE_DIR if set, else
under the user's cache folder (~/.cache/sam), else the temporary folder,
the first that is writable, so that read-only and shared installs work.
With none writable, kernels compile in every process.
"""

import ast
import functools
import hashlib
import inspect
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy
import numba
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils, config
from numba.extending import intrinsic, overload, register_jitable

from sam_cli import arith, exact, lattice, laws, libm, rng

# The plain-Python modules whose @jitable functions (sam_cli.arith) the kernels call.
JITABLE_MODULES = (arith, exact, libm, rng, lattice, laws)

PACKAGE = Path(__file__).resolve().parents[1]
FLAGS = dict(fastmath=False, error_model="numpy", nogil=True)


def _module_files(module):
    """Source files a `sam_cli...` module name may refer to."""
    rel = Path(*module.split(".")[1:])
    return [p for p in (PACKAGE / rel / "__init__.py", (PACKAGE / rel).with_suffix(".py")) if p.is_file()]


def kernel_sources():
    """The package's source files that kernels are compiled from: every file
    of kernels/ and, transitively, the package modules they import."""
    todo, seen = sorted((PACKAGE / "kernels").glob("*.py")), set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("sam_cli"):
                submodules = [f"{node.module}.{alias.name}" for alias in node.names]
                names = [name for name in submodules if _module_files(name)]
                if len(names) < len(submodules):  # some names are attributes of the module itself
                    names.append(node.module)
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names if alias.name.startswith("sam_cli")]
            else:
                continue
            for name in names:
                todo += _module_files(name)
    return sorted(seen)


def cache_key():
    """Hash of what the compiled kernels depend on (16 hex digits)."""
    h = hashlib.sha256()
    for path in kernel_sources():
        h.update(path.relative_to(PACKAGE).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    h.update(f"numba {numba.__version__} numpy {numpy.__version__} {sys.version} {platform.machine()}".encode())
    return h.hexdigest()[:16]


def _writable(folder):
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
        return True
    except OSError:
        return False


def cache_dir():
    """The folder of this build's compiled kernels, or None if none is writable."""
    roots = []
    if os.environ.get("NUMBA_CACHE_DIR"):
        roots.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    roots.append(Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "sam")
    roots.append(Path(tempfile.gettempdir()) / f"sam-cache-{os.getuid()}")
    for root in roots:
        folder = root / f"kernels-{cache_key()}"
        if _writable(folder):
            return folder
    return None


CACHE_DIR = cache_dir()


@intrinsic
def _fma(typingctx, a, b, c):
    """LLVM's fma: one rounding, the instruction where the processor has one,
    else a call of the C library's exact fma (never a multiply and an add)."""
    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(double, [double] * 3), "llvm.fma.f64")
        return builder.call(fn, args)

    return types.float64(types.float64, types.float64, types.float64), codegen


@intrinsic
def _as_bits(typingctx, x):
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, i):
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


def _target_has_fma():
    """Whether the processor numba compiles for has the fma instruction."""
    from numba.core.codegen import get_host_cpu_features

    features = config.CPU_FEATURES if config.CPU_FEATURES is not None else get_host_cpu_features()
    return "+fma" in features.split(",")


@overload(exact.fma)
def _fma_overload(a, b, c):
    if _target_has_fma():
        return lambda a, b, c: _fma(float(a), float(b), float(c))
    return lambda a, b, c: _fma_without_instruction(float(a), float(b), float(c))


@register_jitable
def _fma_without_instruction(a, b, c):
    """Where LLVM's fma would call the C library's, whose exact software fma
    costs 200 ns: the same bits from sums (7 ns), the C library's at the edges."""
    if exact.fma_from_sums_is_exact(a, b, c):
        return exact.fma_from_sums(a, b, c)
    return _fma(a, b, c)


@overload(exact.as_bits)
def _as_bits_overload(x):
    return lambda x: _as_bits(float(x))


@overload(exact.from_bits)
def _from_bits_overload(i):
    return lambda i: _from_bits(numba.int64(i))


@overload(rng.fraction)
def _fraction_overload(u, bits):
    return lambda u, bits: exact.from_bits(numba.int64(u << numba.uint64(52 - bits)) | _ONE_BITS) - 1.0


_ONE_BITS = numba.int64(0x3FF0000000000000)


def _register_jitable():
    """Register with numba every @jitable function defined in JITABLE_MODULES (each once: where it is defined)."""
    for module in JITABLE_MODULES:
        for function in vars(module).values():
            if inspect.isfunction(function) and getattr(function, "jitable", False) and function.__module__ == module.__name__:
                register_jitable(function)


_register_jitable()


def kernel(parallel=False):
    """Decorator for a kernel: njit with the project's flags, cached in CACHE_DIR."""

    def decorate(function):
        if CACHE_DIR is None:
            return njit(parallel=parallel, cache=False, **FLAGS)(function)
        previous = config.CACHE_DIR
        config.CACHE_DIR = str(CACHE_DIR)  # numba fixes a kernel's cache folder when it is decorated
        try:
            return njit(parallel=parallel, cache=True, **FLAGS)(function)
        finally:
            config.CACHE_DIR = previous

    return decorate


def specialised(factory):
    """A kernel factory memoised on its flags: factory(*flags) returns a
    kernel that reads the flags as closure constants, so numba compiles (and
    caches, keyed on the closure's values) one machine code per combination
    and removes the branches of the effects that are off. Plain calls then
    dispatch directly; numba's `literally` would re-type the kernel on every
    call (0.17 s each)."""
    return functools.cache(factory)
