"""The project's numba flavours, defined once.

Every compiled function in landlab_sph is decorated with one of:

``jit``
    serial ``numba.njit(cache=True)``; for small helpers and inner functions.
``jit_fast``
    as ``jit`` with the fastmath flags that are safe for SPH sums
    (reassociation and contraction, but NaN and inf still honoured, so a
    numerical failure is still detected).
``jit_inline``
    as ``jit``, inlined into its caller at numba's IR level: a row body shared
    by several loops, each of which passes it a constant (a kernel code), so
    that the constant folds, the kernel's branch disappears from the pair loop
    and the caller's fastmath flags apply (used by the pair loops of
    :mod:`landlab_sph.surface.swe`).
``pjit``
    ``numba.njit(parallel=True, cache=True)`` with the same flags; use
    ``prange`` on the outer loop over destination particles only, and write only
    to index ``i`` inside it (no races, results independent of the thread count).
    A ``pjit`` function is a :class:`SizeDispatch`: it runs a serial build
    (``jit_fast`` of the same code, ``prange`` as ``range``) while its largest
    array argument has fewer than :data:`PARALLEL_FROM` entries, and the
    parallel build from there on. Each build compiles on its first use only:
    a small scene never compiles the parallel builds, which take about twice
    as long to compile (benchmarks/README.md, "First-run compile of the
    default scene"). The two builds agree to round-off, not bit for bit
    (LLVM reassociates the pair sums differently in each under the fastmath
    flags; ``tests/test_threads.py``): which one runs depends on the problem
    size only, never on the thread count, so a run is still reproducible.

Compilation is lazy: nothing compiles at import; the first call compiles and the
result is cached on disk (``cache=True``).

Numba checks a cached function against its own source file only, not against
the files of the functions it inlines: after an upgrade or an edit of, say,
``kernels.py``, a cached pair loop of ``swe.py`` would still run the old
kernel. :func:`clear_stale_cache` (run once at import) therefore keeps a
digest of every source file of the package beside numba's cache and drops all
of the package's cache files when the digest changes.

Set ``LANDLAB_SPH_DISABLE_JIT=1`` to run everything as plain Python (for
debugging and coverage). This is announced with a warning, because it is
hundreds of times slower; there is never a silent fallback when numba is
missing.
"""

import hashlib
import os
import types
import warnings
from pathlib import Path

import numba
from numpy import ndarray as _ndarray

__all__ = [
    "jit", "jit_fast", "jit_inline", "pjit", "prange", "JIT_DISABLED", "num_threads", "clear_stale_cache", "is_cached",
    "SizeDispatch", "PARALLEL_FROM",
]

_PACKAGE_DIRS = (Path(__file__).resolve().parent.parent,)  # the whole landlab_sph package
_STAMP = "landlab_sph_sources.sha256"


def clear_stale_cache(dirs=_PACKAGE_DIRS):
    """Drop numba's cache files of the package if any of its sources changed.

    The digest of every module below ``dirs`` that uses these flavours is kept in
    ``__pycache__/landlab_sph_sources.sha256`` of the first directory; when it
    differs, every ``*.nbi`` / ``*.nbc`` in the ``__pycache__`` folders below
    ``dirs`` is removed (numba then recompiles on first call) and the digest is
    rewritten. Does nothing when ``NUMBA_CACHE_DIR`` is set (the cache lives
    elsewhere, under the user's control) or the folders are read-only.
    Returns the number of cache files removed.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return 0
    digest = hashlib.sha256()
    for root in dirs:
        for path in sorted(root.rglob("*.py")):
            text = path.read_bytes()
            if b"landlab_sph.engine._numba" in text or path.name == "_numba.py":  # the compiled modules
                digest.update(str(path.relative_to(root)).encode())
                digest.update(text)
    stamp = dirs[0] / "__pycache__" / _STAMP
    try:
        if stamp.is_file() and stamp.read_text() == digest.hexdigest():
            return 0
        removed = 0
        for root in dirs:
            for cache in root.rglob("__pycache__"):
                for path in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
                    path.unlink(missing_ok=True)
                    removed += 1
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest.hexdigest())
        return removed
    except OSError:  # read-only install: numba will not write its cache there either
        return 0

JIT_DISABLED = os.environ.get("LANDLAB_SPH_DISABLE_JIT", "0").lower() not in (
    "",
    "0",
    "false",
    "no",
)

# Reassociation and contraction only: no "nnan"/"ninf", so NaN checks still work.
SAFE_FASTMATH = {"reassoc", "contract", "arcp", "nsz"}

if JIT_DISABLED:
    warnings.warn(
        "LANDLAB_SPH_DISABLE_JIT is set: landlab_sph runs as pure Python "
        "(for debugging only; expect it to be ~100x slower)",
        RuntimeWarning,
        stacklevel=2,
    )

    def _identity_decorator(func=None, **_):
        if func is None:
            return lambda f: f
        return func

    jit = jit_fast = jit_inline = pjit = _identity_decorator
    prange = range
else:
    clear_stale_cache()
    jit = numba.njit(cache=True)
    jit_fast = numba.njit(cache=True, fastmath=SAFE_FASTMATH)
    jit_inline = numba.njit(cache=True, inline="always")
    prange = numba.prange

PARALLEL_FROM = int(os.environ.get("LANDLAB_SPH_PARALLEL_FROM", "20000"))
"""A :class:`SizeDispatch` runs its parallel build from this many entries in its largest array argument on.

Below it a parallel loop has too little work to share out (a few thousand
particles: the whole step takes milliseconds), and the first run compiles
only the serial builds. Set ``LANDLAB_SPH_PARALLEL_FROM`` (before import) to
change it, e.g. 0 for parallel builds only (tests/test_threads.py does).
"""


class SizeDispatch:
    """A ``pjit`` function: a serial and a parallel numba build of one Python function, chosen by problem size.

    ``f(*args)`` calls the serial build (``jit_fast``) when the largest first
    dimension among the array arguments is below :data:`PARALLEL_FROM`, else
    the parallel build (``njit(parallel=True)``, the same fastmath flags). The
    code writes only to index ``i`` of a ``prange`` loop, so the two compute
    the same thing; they agree to round-off (module docstring). Each build
    compiles (or loads from numba's cache) on its first call; the serial build
    is cached under the function's name plus ``__serial`` (numba's cache index
    does not tell the two apart by their flags). Called from Python only (a
    jitted function cannot call it).
    """

    def __init__(self, func):
        self.py_func = func
        self.__name__, self.__qualname__, self.__doc__ = func.__name__, func.__qualname__, func.__doc__
        self.__module__, self.__wrapped__ = func.__module__, func
        serial = types.FunctionType(func.__code__, func.__globals__, func.__name__, func.__defaults__,
                                    func.__closure__)
        serial.__qualname__ = func.__qualname__ + "__serial"
        serial.__module__ = func.__module__
        self.serial = jit_fast(serial)
        self.parallel = numba.njit(cache=True, parallel=True, fastmath=SAFE_FASTMATH)(func)

    def build_for(self, *args, **kwargs):
        """The build that ``self(*args, **kwargs)`` calls: :attr:`serial` or :attr:`parallel`."""
        return self.parallel if _reaches(args, PARALLEL_FROM) or _reaches(kwargs.values(), PARALLEL_FROM) else self.serial

    def __call__(self, *args, **kwargs):
        # the choice inlined (it runs at every call: tens of thousands per run)
        if _reaches(args, PARALLEL_FROM) or (kwargs and _reaches(kwargs.values(), PARALLEL_FROM)):
            return self.parallel(*args, **kwargs)
        return self.serial(*args, **kwargs)


def _reaches(values, size):
    """Whether an array among ``values`` has a first dimension of ``size`` or more."""
    for a in values:
        if type(a) is _ndarray:
            if a.ndim and a.shape[0] >= size:
                return True
        else:
            shape = getattr(a, "shape", None)
            if shape and shape[0] >= size:
                return True
    return False


if not JIT_DISABLED:
    pjit = SizeDispatch


def num_threads():
    """Number of threads numba's parallel loops use now."""
    return 1 if JIT_DISABLED else numba.get_num_threads()


def is_cached(*functions):
    """True when numba's on-disk cache has an index for each of ``functions`` (one ``stat`` each).

    A cheap test of a cold cache (a fresh install, a new ``NUMBA_CACHE_DIR``
    or sources changed since the last compile): False means the first call of
    at least one of them compiles. Also True with the JIT disabled, and for an
    object that is not a caching dispatcher. Of a :class:`SizeDispatch` it
    tests the serial build (what a scene below :data:`PARALLEL_FROM`
    particles runs).
    """
    functions = [f.serial if isinstance(f, SizeDispatch) else f for f in functions]
    for func in functions:
        cache_file = getattr(getattr(func, "_cache", None), "_cache_file", None)
        index = getattr(cache_file, "_index_path", None)
        if index is not None and not os.path.exists(index):
            return False
    return True
