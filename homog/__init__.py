"""homog — numerical homogenisation of lubricated soft contacts with anisotropic roughness.

Pipeline (each stage a module named after its physics):

``psd``        self-affine spectra and their analytic statistics
``surface``    periodic rough surfaces (generation, measured statistics)
``fft``        planned real FFTs with reused buffers (pyFFTW, numpy fallback)
``io``         HDF5 storage of surfaces with units and provenance
``contact``    periodic elastic contact by FFT boundary elements
``reference``  analytic solutions (Westergaard, JGH, complete contact, flow-factor asymptotes)
``topology``   periodic clusters and percolation
``heap``       freed memory kept for the next cell (glibc thresholds)
``reynolds``   microscale Reynolds cell problems -> flow and shear-stress factors
``energy``     the cells' dissipation, from their fields and as the factors' quadratic form (energy balance)
``factors``    factor tables over separations and realizations (HDF5, interpolation)
``multiscale`` band-by-band contact: a finer band's load path as the coarser band's traction-separation law
``multiscale_spectrum`` whole spectra band by band, contact and flow (multiscale_table; one keyed step per band)
``sources``    the factor-source protocol: what a macroscale solver reads from a factor table (units, calls)
``validate``   input checks shared by every package (ValueError naming parameter, value, allowed range)
``runtime``    process-wide settings (heap thresholds, BLAS threads) that a program opts in to, never a solve

Everything is SI; physical parameters are keyword-only.
"""
from .errors import NoConvergence, UnresolvedSpectrum
from .psd import SelfAffinePSD, TabulatedPSD, psd_1d_from_2d, psd_2d_from_1d
from .surface import Surface, generate_surface, line_scan_psd
from .contact import ContactResult, load_path, load_path_table, solve_contact
from .reynolds import CellFactors, cell_factors
from .factors import FactorTable, factor_table
from .sources import FactorSource
from .multiscale import InterfaceLaw, interface_law, two_band_contact, multiband_contact
from .multiscale_spectrum import multiscale_table

__version__ = "0.1.0"

__all__ = [
    "NoConvergence", "UnresolvedSpectrum", "SelfAffinePSD", "TabulatedPSD", "psd_1d_from_2d", "psd_2d_from_1d",
    "Surface", "generate_surface", "line_scan_psd", "ContactResult", "solve_contact", "load_path",
    "load_path_table", "CellFactors", "cell_factors", "FactorTable", "factor_table", "FactorSource",
    "InterfaceLaw", "interface_law", "two_band_contact", "multiband_contact", "multiscale_table",
    "__version__",
]
