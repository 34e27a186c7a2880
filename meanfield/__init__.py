"""meanfield — Persson's mean-field contact and lubrication theory and the macroscale line contact.

Imports flow one way: ``studies -> meanfield -> homog``.

``persson``      multiscale contact mechanics: G(q), P(zeta), u(p) and its inverse p_cont(u)
``gaps``         the distribution of interfacial separations P(u), <1/u>
``flowfactors``  analytic flow / shear-stress factors (effective medium, eqs 15, 19, 20): persson_table
``linecontact``  macroscale mixed-lubrication line contact (Reynolds + elasticity + asperity contact)
``ehl``          smooth-contact references: Moes groups, Martin, the exact soft-EHL inlet asymptote
``plotting``     plot_stribeck: a Stribeck table as mu(v) with its parts, films and the fluid's load share
``adaptive``     Stribeck curves to a requested error in mu (per-speed mesh ladders, Richardson, estimates)
"""
from .linecontact import LineContact, LineContactResult, SealedTransition, hertz_line
from .adaptive import AccuracyNotReached, adaptive_stribeck
from .flowfactors import PerssonFactors, effective_medium, persson_table
from .gaps import GapDistribution, GapModel
from .persson import PerssonContact
from .plotting import plot_stribeck

__all__ = ["PerssonContact", "GapModel", "GapDistribution", "PerssonFactors", "effective_medium", "persson_table",
           "LineContact", "LineContactResult", "SealedTransition", "hertz_line", "adaptive_stribeck",
           "AccuracyNotReached", "plot_stribeck"]
