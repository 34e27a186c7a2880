"""Input checks for public functions: ``homog.validate``, public so that every package checks alike.

Each check returns the value converted (``float``, ``int``, a fresh ``float64`` array, ...) or raises
``ValueError`` whose message names the parameter, shows the offending value and states the allowed range, e.g.
``hurst = 1.5 is outside the allowed range (0, 1]``.  The meanfield and studies packages use these checks
instead of their own, so that every error message of the project reads the same way::

    from homog import validate as V
    E_r = V.positive("E_r", E_r)                       # finite and > 0
    H = V.real("hurst", hurst, lo=0.0, hi=1.0, lo_open=True)
    n = V.integer("nodes", nodes, lo=11)
    Lx, Ly = V.pair("size", size)                      # two positive numbers
    h = V.finite_array("heights", heights, ndim=2)      # a copy, every entry finite
    case = V.choice("case", case, ("A", "B"))
    speeds = V.sequence("speeds", speeds)              # a non-empty 1-D sequence

Bounds are inclusive unless ``lo_open`` / ``hi_open``; ``None`` means unbounded.
"""
from __future__ import annotations

__all__ = ["real", "positive", "integer", "pair", "finite_array", "choice", "sequence"]

import math
import numbers
import reprlib

import numpy as np


def real(name: str, value, *, lo=None, hi=None, lo_open=False, hi_open=False) -> float:
    """Return ``value`` as float after checking it is a finite real number in range.

    ``lo``/``hi`` are the bounds (``None`` = unbounded); ``*_open`` makes a bound strict.
    """
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise ValueError(f"{name} = {value!r} must be a real number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {v!r} must be finite")
    bad = False
    if lo is not None and (v < lo or (lo_open and v == lo)):
        bad = True
    if hi is not None and (v > hi or (hi_open and v == hi)):
        bad = True
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        if lo is None:
            left = "("
        if hi is None:
            right = ")"
        raise ValueError(f"{name} = {v!r} is outside the allowed range {left}{lo_s}, {hi_s}{right}")
    return v


def positive(name: str, value) -> float:
    """A finite real number > 0."""
    return real(name, value, lo=0.0, lo_open=True)


def integer(name: str, value, *, lo=None, hi=None) -> int:
    """An integer (Python or numpy) within [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} = {value!r} must be an integer")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        lo_s = "-inf" if lo is None else str(lo)
        hi_s = "inf" if hi is None else str(hi)
        raise ValueError(f"{name} = {v} is outside the allowed range [{lo_s}, {hi_s}]")
    return v


def pair(name: str, value, kind=positive, **kw) -> tuple:
    """A pair (x, y), each checked with ``kind``; a scalar is not accepted."""
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} must be a pair (x, y)") from None
    return kind(f"{name}[0]", a, **kw), kind(f"{name}[1]", b, **kw)


def finite_array(name: str, value, *, ndim=None) -> np.ndarray:
    """A float64 array with only finite entries (a new array, never a view of the input)."""
    a = np.array(value, dtype=np.float64, copy=True)
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name} must be a {ndim}-dimensional array, got shape {a.shape}")
    if a.size == 0:
        raise ValueError(f"{name} must not be empty")
    if not np.all(np.isfinite(a)):
        nbad = int(np.count_nonzero(~np.isfinite(a)))
        raise ValueError(f"{name} contains {nbad} non-finite value(s) (NaN or inf); all entries must be finite")
    return a


def choice(name: str, value, allowed) -> str:
    """One of ``allowed`` (returned unchanged)."""
    if value not in allowed:
        raise ValueError(f"{name} = {value!r} is not one of {sorted(allowed)}")
    return value


def sequence(name: str, value) -> list:
    """A non-empty 1-D sequence (list, tuple or array) of entries; a scalar or a string is not one."""
    a = np.asarray(value, dtype=object)
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name} = {reprlib.repr(value)} must be a non-empty 1-D sequence of numbers")
    return list(a)
