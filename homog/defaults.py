"""Defaults that more than one module relies on, in one place (so that the cell problems, the factor tables,
Persson theory and the scenes cannot disagree).

``GAP_CUTOFF_OVER_HRMS``
    The regularisation of the rim of the real contact (docs/rim.md): gaps below ``gap_cutoff`` count as
    contact -- impermeable, left out of <1/u> and <u grad p>, carrying the boundary shear stress tau1.  It is
    a physical input (a boundary-film thickness, m); the default, 1e-3 h_rms (1 nm on the paper's reference
    spectrum), is this project's convention since its first release, kept so that earlier results reproduce.
    phi_f moves as gap_cutoff^(-1/3) in the rim: supply the thickness your interface has.
"""
from __future__ import annotations

__all__ = ["GAP_CUTOFF_OVER_HRMS", "gap_cutoff"]

GAP_CUTOFF_OVER_HRMS = 1e-3


def gap_cutoff(hrms: float) -> float:
    """The default gap cutoff (m) for a surface of rms roughness ``hrms`` (m)."""
    return GAP_CUTOFF_OVER_HRMS * hrms
