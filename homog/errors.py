"""Typed errors of the package.

Bad *input* raises :class:`ValueError` (naming the parameter, its value and the
allowed range); a solver that fails to reach its tolerance raises
:class:`NoConvergence`, which carries the residual history so that a caller can
see *how* it failed instead of receiving a silently wrong answer.
"""
from __future__ import annotations

import numpy as np

__all__ = ["NoConvergence", "UnresolvedSpectrum"]


class NoConvergence(RuntimeError):
    """A solver did not reach its tolerance.

    Attributes
    ----------
    residual : float
        Final residual (in the solver's own, documented, relative measure).
    iterations : int
        Iterations performed.
    history : numpy.ndarray
        Residual after every iteration.
    """

    def __init__(self, message: str, *, residual: float, iterations: int, history=()):
        self.residual = float(residual)
        self.iterations = int(iterations)
        self.history = np.asarray(history, dtype=float)
        self.message = str(message)  # without the residual suffix, for errors that add their own context
        super().__init__(f"{message} (residual {self.residual:.3e} after {self.iterations} iterations)")

    def __reduce__(self):
        # rebuilt from its attributes, not by calling __init__ again: subclasses take other keyword-only
        # arguments, and an error that fails to unpickle in the parent of a process pool surfaces as a
        # BrokenProcessPool instead of itself (measured: a SealedTransition in a scene's worker did)
        return _rebuild, (type(self), self.args, dict(self.__dict__))


def _rebuild(cls, args, state):
    e = cls.__new__(cls)
    e.args = args
    e.__dict__.update(state)
    return e


class UnresolvedSpectrum(ValueError):
    """The grid cannot represent the requested power spectrum.

    A :class:`ValueError` subclass, raised when the Nyquist wavenumber of a grid
    lies below the spectrum's large-wavenumber cut-off (or the cell is too small
    for its smallest wavenumber) and the caller did not ask for truncation.
    ``required_shape`` gives a grid that would resolve it.
    """

    def __init__(self, message: str, *, required_shape=None, required_size=None):
        self.required_shape = required_shape
        self.required_size = required_size
        super().__init__(message)
