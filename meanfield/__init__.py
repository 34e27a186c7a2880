"""meanfield — Persson's mean-field contact and lubrication theory and the macroscale line contact.

Imports flow one way: ``studies -> meanfield -> homog``.

``persson``      multiscale contact mechanics: G(q), P(zeta), u(p) and its inverse p_cont(u)
``gaps``         the distribution of interfacial separations P(u), <1/u>
``flowfactors``  analytic flow / shear-stress factors (effective medium, eqs 15, 19, 20): persson_table
``linecontact``  macroscale mixed-lubrication line contact, assembled from its parts:
``profile``      the undeformed geometry and its scales (Cylinder; the Profile protocol for others)
``elastic1d``    the 1-D elastic operator (exact log-kernel integrals)
``linemesh``     the mesh that follows the film, with its far-field quadratures
``reynolds1d``   the finite-volume Reynolds equation, its local factors and cavitation
``complementarity``  the smoothing Newton driver of the complementarity system
``linefriction`` the friction split (eqs 9-31) and the far fields' share
``stribeck``     Stribeck curves over any MacroContact: stribeck(), StribeckCurve (to/from HDF5, plot)
``ehl``          smooth-contact references: Moes groups, Martin, the exact soft-EHL inlet asymptote
``plotting``     plot_stribeck: a Stribeck table as mu(v) with its parts, films and the fluid's load share
``adaptive``     Stribeck curves to a requested error in mu (per-speed mesh ladders, Richardson, estimates)
``asymptotes``   the minimal mean-field model (exponential contact law, no flow factors) as a factor source, and
                 its low- and high-speed Stribeck asymptotes (issue 22, item 4)
``rodseal``      a reciprocating rod seal from the same parts: LipProfile (dry punch contact), RodSeal (both
                 strokes' friction, carried films, net leakage per cycle)
"""
from .linecontact import LineContact, LineContactResult, LineProblem, ReformationWarning, SealedTransition, hertz_line
from .profile import Cylinder, Profile
from .stribeck import MacroContact, StribeckCurve, stribeck
from .adaptive import AccuracyNotReached, adaptive_stribeck
from .flowfactors import PerssonFactors, effective_medium, persson_table
from .gaps import GapDistribution, GapModel
from .persson import PerssonContact
from .plotting import plot_stribeck
from .rodseal import LipProfile, RodSeal, RodSealResult, RodSealSweep, StarvedNoConvergence, dry_contact

__all__ = ["PerssonContact", "GapModel", "GapDistribution", "PerssonFactors", "effective_medium", "persson_table",
           "LineContact", "LineContactResult", "LineProblem", "ReformationWarning", "SealedTransition", "Cylinder", "Profile",
           "MacroContact", "StribeckCurve", "stribeck", "hertz_line", "adaptive_stribeck",
           "AccuracyNotReached", "plot_stribeck", "LipProfile", "RodSeal", "RodSealResult", "RodSealSweep", "StarvedNoConvergence",
           "dry_contact"]
