"""Real 2-D FFTs with plans built once per shape and buffers reused.

The solvers spend most of their time in pairs of real-to-complex /
complex-to-real transforms of one fixed shape.  :class:`RealFFT2` owns two
aligned work buffers (``real`` and ``spec``) and the FFTW plans that act on
them; :func:`plan` caches one object per ``(shape, threads, backend)`` so that
repeated solves never re-plan.  When pyFFTW is not importable the numpy backend
gives identical results (tests check agreement to 1e-12).

Conventions match :func:`numpy.fft.rfft2` / :func:`numpy.fft.irfft2`:
``forward`` is unnormalised, ``backward`` divides by ``nx*ny``.

Plans (``effort="wisdom"``, the default): FFTW_MEASURE, which is 1.5-1.7x faster per transform pair than
FFTW_ESTIMATE at 1024^2-2048^2 here, but picks its plan by timing -- two processes could pick different plans
and differ in the last bits.  So the measured plans are kept in one wisdom file per machine
(:func:`wisdom_file`; ``HOMOG_FFTW_WISDOM`` names another): a process plans a shape from the file's wisdom when
it is there and measures (under a file lock, then adds it to the file) only when it is not, so every process on
a machine uses the same plan and results are reproducible bit-for-bit.  Where the file cannot be used
(read-only home, no ``fcntl``) planning falls back to FFTW_ESTIMATE, deterministic by construction.

The public ``forward``/``backward`` methods return *new* arrays.  The
``exec_forward``/``exec_backward`` methods work in place on the buffers and are
for solver inner loops only: whatever they leave in ``real``/``spec`` is
overwritten by the next call.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import platform
import threading
from pathlib import Path

import numpy as np

from . import validate as V

try:  # pragma: no cover - exercised through whichever backend is installed
    import pyfftw

    HAVE_PYFFTW = True
except ImportError:  # pragma: no cover
    pyfftw = None
    HAVE_PYFFTW = False

__all__ = ["RealFFT2", "plan", "HAVE_PYFFTW", "available_backends"]

BACKENDS = ("pyfftw", "numpy")


def available_backends() -> tuple:
    return BACKENDS if HAVE_PYFFTW else ("numpy",)


class RealFFT2:
    """Planned real 2-D transform of one shape.

    Parameters
    ----------
    shape : (nx, ny)
        Real-space grid shape (any positive sizes, odd included).
    threads : int
        FFTW threads (default 1: on shared 2-core machines one thread is fastest
        per job and leaves the other core to the next job).
    backend : {"auto", "pyfftw", "numpy"}
    effort : {"wisdom", "FFTW_ESTIMATE", "FFTW_MEASURE"}
        Planning (module docstring).  Default "wisdom": measured plans shared by every process of the
        machine through the wisdom file -- fast and reproducible.  ``FFTW_MEASURE`` alone can pick different
        plans in different processes (measured: four runs of one seeded factor table, four hashes).
    """

    def __init__(self, shape, *, threads: int = 1, backend: str = "auto", effort: str = "wisdom"):
        nx, ny = V.pair("shape", shape, kind=V.integer, lo=1)
        self.shape = (nx, ny)
        self.spec_shape = (nx, ny // 2 + 1)
        self.threads = V.integer("threads", threads, lo=1)
        V.choice("backend", backend, ("auto",) + BACKENDS)
        if backend == "auto":
            backend = "pyfftw" if HAVE_PYFFTW else "numpy"
        if backend == "pyfftw" and not HAVE_PYFFTW:
            raise ValueError("backend = 'pyfftw' requested but pyFFTW is not installed")
        self.backend = backend
        self.norm = 1.0 / (nx * ny)
        if backend == "pyfftw":
            self.real = pyfftw.empty_aligned(self.shape, dtype="float64")
            self.spec = pyfftw.empty_aligned(self.spec_shape, dtype="complex128")
            self._fwd = _fftw(self.real, self.spec, "FFTW_FORWARD", effort, self.threads)
            # c2r transforms destroy their input; the spectrum buffer is always refilled first.
            self._bwd = _fftw(self.spec, self.real, "FFTW_BACKWARD", effort, self.threads, ("FFTW_DESTROY_INPUT",))
        else:
            self.real = np.empty(self.shape)
            self.spec = np.empty(self.spec_shape, dtype=complex)
        self.real[...] = 0.0
        self.spec[...] = 0.0

    # -- in-place, buffer-level API (solver inner loops) ---------------------------
    def exec_forward(self) -> np.ndarray:
        """``spec <- rfft2(real)``; returns the ``spec`` buffer (reused!)."""
        if self.backend == "pyfftw":
            self._fwd.execute()
        else:
            self.spec[...] = np.fft.rfft2(self.real)
        return self.spec

    def exec_backward(self) -> np.ndarray:
        """``real <- irfft2(spec)`` (normalised); ``spec`` is destroyed. Returns ``real`` (reused!)."""
        if self.backend == "pyfftw":
            self._bwd.execute()
            self.real *= self.norm
        else:
            self.real[...] = np.fft.irfft2(self.spec, s=self.shape)
        return self.real

    # -- safe API: new arrays ------------------------------------------------------
    def forward(self, x) -> np.ndarray:
        """rfft2 of a real (nx, ny) array, as a new complex array."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape != self.shape:
            raise ValueError(f"x has shape {x.shape}, this plan is for {self.shape}")
        self.real[...] = x
        return self.exec_forward().copy()

    def backward(self, X) -> np.ndarray:
        """irfft2 (normalised) of an (nx, ny//2+1) spectrum, as a new real array."""
        X = np.asarray(X, dtype=np.complex128)
        if X.shape != self.spec_shape:
            raise ValueError(f"X has shape {X.shape}, this plan expects {self.spec_shape}")
        self.spec[...] = X
        return self.exec_backward().copy()


_CACHE: dict = {}
_LOCK = threading.Lock()


def plan(shape, *, threads: int = 1, backend: str = "auto") -> RealFFT2:
    """A cached :class:`RealFFT2` for ``shape`` (one per shape/threads/backend and thread).

    The cache is per Python thread because the plan owns mutable buffers.
    """
    if backend == "auto":
        backend = "pyfftw" if HAVE_PYFFTW else "numpy"
    key = (tuple(int(s) for s in shape), int(threads), backend, threading.get_ident())
    with _LOCK:
        p = _CACHE.get(key)
    if p is None:
        p = RealFFT2(shape, threads=threads, backend=backend)
        with _LOCK:
            _CACHE[key] = p
    return p


def wavevectors(shape, size, *, half=True):
    """Angular wavevector components on the FFT grid, in 1/m.

    Returns ``(qx, qy)`` broadcastable to the rfft layout ``(nx, ny//2+1)`` when
    ``half`` (default) or to the full ``(nx, ny)`` layout otherwise.
    """
    nx, ny = shape
    Lx, Ly = size
    qx = 2 * np.pi * np.fft.fftfreq(nx, d=Lx / nx)
    qy = 2 * np.pi * (np.fft.rfftfreq(ny, d=Ly / ny) if half else np.fft.fftfreq(ny, d=Ly / ny))
    return qx[:, None], qy[None, :]


def hermitian_weights(shape) -> np.ndarray:
    """Multiplicity of each rfft-layout column in the full spectrum (1 or 2).

    Sums over the full spectrum of a Hermitian-symmetric quantity equal
    ``sum(w * X_half)`` with these weights.
    """
    nx, ny = shape
    w = np.full(ny // 2 + 1, 2.0)
    w[0] = 1.0
    if ny % 2 == 0:
        w[-1] = 1.0
    return np.broadcast_to(w[None, :], (nx, ny // 2 + 1))


def r2c(real_in: np.ndarray, spec_out: np.ndarray, *, threads: int = 1, effort: str = "wisdom"):
    """A zero-copy planned transform ``spec_out <- rfft2(real_in)`` on caller-owned arrays.

    Returns a callable with no arguments.  Arrays must be C-contiguous; with
    pyFFTW they should come from :func:`empty_real`/:func:`empty_spec` (aligned).
    Planning by measurement (a shape new to the wisdom file) overwrites both arrays once: plan first, fill after.
    """
    if HAVE_PYFFTW:
        return _fftw(real_in, spec_out, "FFTW_FORWARD", effort, threads).execute

    def run():
        spec_out[...] = np.fft.rfft2(real_in)
    return run


def c2r(spec_in: np.ndarray, real_out: np.ndarray, *, threads: int = 1, effort: str = "wisdom"):
    """A zero-copy planned transform ``real_out <- N * irfft2(spec_in)`` (**unnormalised**;
    ``spec_in`` is destroyed).  Fold 1/N into whatever multiplies the spectrum."""
    n = real_out.size
    if HAVE_PYFFTW:
        return _fftw(spec_in, real_out, "FFTW_BACKWARD", effort, threads, ("FFTW_DESTROY_INPUT",)).execute

    def run():
        real_out[...] = np.fft.irfft2(spec_in, s=real_out.shape) * n
    return run


# ----------------------------------------------------------------------------- planning with shared wisdom
EFFORTS = ("wisdom", "FFTW_ESTIMATE", "FFTW_MEASURE")


def wisdom_file() -> Path:
    """The machine's FFTW wisdom file: ``$HOMOG_FFTW_WISDOM``, else ``~/.cache/homog/fftw-wisdom-<machine>``
    (the name hashes host, CPU model and FFTW build, so a home shared between machines keeps one per machine)."""
    env = os.environ.get("HOMOG_FFTW_WISDOM")
    if env:
        return Path(env)
    return Path.home() / ".cache" / "homog" / f"fftw-wisdom-{_machine_key()}"


@functools.lru_cache(maxsize=1)
def _machine_key() -> str:
    cpu = ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((ln for ln in f if ln.startswith("model name")), "")
    except OSError:
        pass
    key = f"{platform.node()}|{platform.machine()}|{cpu}|{os.cpu_count()}|{getattr(pyfftw, '__version__', '')}"
    return hashlib.sha256(key.encode()).hexdigest()[:16]


_PLAN_LOCK = threading.Lock()


def _fftw(a, b, direction, effort, threads, extra=()):
    """A pyFFTW plan a -> b; "wisdom" effort as in the module docstring."""
    V.choice("effort", effort, EFFORTS)
    make = lambda flags: pyfftw.FFTW(a, b, axes=(0, 1), direction=direction, flags=flags + tuple(extra),  # noqa: E731
                                     threads=threads)
    if effort != "wisdom":
        return make((effort,))
    try:
        import fcntl

        path = wisdom_file()
        path.parent.mkdir(parents=True, exist_ok=True)
        with _PLAN_LOCK, open(f"{path}.lock", "a+") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
            if path.exists():  # JSON of FFTW's own wisdom strings (no pickle: the file is not trusted code)
                pyfftw.import_wisdom(tuple(w.encode("latin-1") for w in json.loads(path.read_text())))
            try:
                return make(("FFTW_MEASURE", "FFTW_WISDOM_ONLY"))  # the machine's plan for this problem
            except RuntimeError:
                pass
            plan = make(("FFTW_MEASURE",))  # new here: measure it once for the whole machine
            tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
            tmp.write_text(json.dumps([w.decode("latin-1") for w in pyfftw.export_wisdom()]))
            os.replace(tmp, path)
            return plan
    except (ImportError, OSError, ValueError, TypeError):  # no fcntl, unwritable, or a damaged file
        return make(("FFTW_ESTIMATE",))


def empty_real(shape) -> np.ndarray:
    return pyfftw.empty_aligned(shape, dtype="float64") if HAVE_PYFFTW else np.empty(shape)


def empty_spec(shape) -> np.ndarray:
    s = (shape[0], shape[1] // 2 + 1)
    return pyfftw.empty_aligned(s, dtype="complex128") if HAVE_PYFFTW else np.empty(s, dtype=complex)
