"""Friction of a line-contact solution, split into its parts (paper eqs 9-31), with the far fields' share.

On the upper body (the cylinder), per unit length and divided by the load w:

* couette:        int theta (phi_f + phi_fs) eta v / u dx           (theta: the fluid fraction, 1 in a full film)
* poiseuille:     int (phi_fp - 2) u/2 dp/dx dx
* fluid_rolling:  -int p du/dx dx                                   (macro-rolling of the fluid pressure)
* adhesive:       tau1 int A/A0 dx                                  (shear in the area of real contact)
* solid_rolling:  0 on the paper's rigid, flat counter-surface (its Sec. 2.5, Appendix A)

and on the counter-surface (``parts_lower``) the viscous stress with the opposite sign and -phi_fp u/2 dp/dx.
That is case A, the rough cylinder at rest (the paper's Appendix, "Up rough, Low fixed" in its notation of a
sliding lower body).  In case B the cylinder is the smooth, resting body and the rough flat slides ("Low rough,
Up fixed"): on the cylinder the couette part is theta (phi_f - phi_fs) eta v / u with the table's case-B phi_fs
(phi_f + phi_fs of the case-A sign) and the poiseuille part -phi_fp u/2 dp/dx; on the flat the opposite viscous
stress and (phi_fp - 2) u/2 dp/dx.  The energy balance requires it: with the rough-body form on the smooth
cylinder mu w v fell 6 % short of the dissipation (docs/theory.md, §Energy balance).
Segment-wise with midpoint averages, so that the product rule (u p)' = u p' + p u' holds exactly and eq 31 (the
two bodies' forces cancel) closes to round-off: ``balance`` is therefore a consistency identity of the discrete
products, not a check of mu (the checks are ``tests/test_linecontact_friction.py``: Martin's closed form, the
energy balance, the domain).

The energy balance (:func:`film_dissipation`): the dissipation of the homogenised fields, by a quadrature of its
own, against the power mu w v; unlike eq 31 it fails on a state that is not a solution.

Far fields (:func:`far_field_tails`): beyond both ends of the mesh the gap is extended exactly (profile +
log-kernel deflection of the solved pressure) and the film friction is added by quadrature, so that mu does not
depend on where the mesh ends (docs/theory.md, §Line contact).
"""
from __future__ import annotations

import numpy as np

from homog.energy import homogenised_dissipation

__all__ = ["far_field_tails", "film_dissipation", "friction_split", "PARTS"]

PARTS = ("adhesive", "couette", "poiseuille", "fluid_rolling", "solid_rolling")


def far_field_tails(pb, P, U, U0, J0, flux_out, v, *, supply_flux=None):
    """The friction of the far fields beyond both domain ends (N/m per part) of the problem ``pb`` (a
    :class:`meanfield.linecontact.LineProblem`), by quadrature on the gap's exact extension
    U = U0 + h0(X)/delta - kel int p0 ln|X - X'| (the solved pressure's elastic deflection, whose far field
    -(2 w/(pi E_r)) ln|x| changes the tails by O(ln L / L^3)).

    Inlet (x < -L, full film, flux J0): Couette eta v phi/u, the pressure gradient of the Reynolds flux
    dp/dx = 12 eta (C v/2 - q)/(u^3 phi_p); on the cylinder Poiseuille (phi_fp - 2) u p'/2 and macro-rolling
    -int p u' = -p(-L) u(-L) + int u p' (by parts, p u -> 0 at -inf); on the counter-surface -phi_fp u p'/2.
    On the parabola the three are 2, -6 and +12 eta v R / L: mu's 1/L convergence on a truncated domain.
    Asperity contact is not extended (its load would be missing from eq 2); the domain must hold it.
    Outlet (x > L, cavitated, p = 0): the Couette stress of the fluid fraction (theta = q / C for "jfo", whose
    tail is O(L^-3); theta = 1 for "swift-stieber", 2 eta v R / L).  A starved inlet (``supply_flux``, the supply's
    scaled flux) is a partial film beyond the inlet end too: p = 0 and theta = supply / C, sheared as Elrod-Adams
    shears every partial film.  Returns the parts and, for independent checks (the energy balance), the tail
    fields in SI units."""
    sc, lf = pb.scales, pb.factors
    p0 = P + lf.flow(U, sc, deriv=False)["pc"]
    tails, fields = {}, {}
    for end in ("inlet", "outlet"):
        Xq, wq, Kq = pb.mesh.tails[end]
        Uq = np.maximum(U0 + pb.scaled_profile(Xq) - sc.kel * (Kq @ p0), 1e-12)
        fa = lf.flow(Uq, sc, deriv=False)
        ff = lf.friction(Uq, sc, gap_cutoff=pb.rim_cutoff)
        ff["A"], ff["phif"] = pb.model.rim_friction(Uq * sc.delta, pb.rim_cutoff, ff["A"], ff["phif"])
        # far out (u > 100 h_rms) the smooth limits: the factors differ from them by O(h_rms/u) (phi_f - 1 =
        # 1e-4 at 100 h_rms on the Fig. 1 table), and a table's extrapolation to gaps of metres is not to be
        # trusted (measured: a Persson table's area fraction rose to 1e-3 at u = 2000 h_rms, which gave the
        # outlet tail a spurious 1e-3 of adhesive friction at 1e-3 m/s)
        smooth = Uq * sc.delta > 100 * lf.hrms
        if lf.source is not None and smooth.any():
            for k, val in (("phip", 1.0 + lf.phi_p_min), ("phis", 0.0)):
                fa[k] = np.where(smooth, val, fa[k])
            for k, val in (("phif", 1.0), ("phifs", 0.0), ("phifp", 1.0), ("A", 0.0)):
                ff[k] = np.where(smooth, val, ff[k])
        C = Uq + sc.S * fa["phis"]
        sgn = 1.0 if pb.model.case == "A" else -1.0  # the table's phi_fs carries the case-B sign (eq 8)
        shear = ff["phif"] + sgn * ff["phifs"]
        # u p' weights of the cylinder's and the counter-surface's Poiseuille parts (module docstring)
        w_up, w_low = (0.5 * (ff["phifp"] - 2), -0.5 * ff["phifp"])
        if sgn < 0:
            w_up, w_low = -0.5 * ff["phifp"], 0.5 * (ff["phifp"] - 2)
        if end == "inlet" and supply_flux is not None:
            theta = np.clip(supply_flux / np.maximum(C, 1e-300), 0.0, 1.0)
            dPdX = np.zeros_like(Uq)
        elif end == "inlet":
            theta = np.ones_like(Uq)
            dPdX = sc.lam * (C - J0) / (Uq ** 3 * fa["phip"])
        else:
            theta = np.ones_like(Uq) if flux_out is None else np.where(
                C > flux_out, np.clip(flux_out / np.maximum(C, 1e-300), 0.0, 1.0), 1.0)
            dPdX = np.zeros_like(Uq)
        pd = sc.ps * sc.delta  # u dp in N/m
        UdP = wq * Uq * dPdX
        tails[end] = dict(
            couette=pb.eta * v * sc.ell / sc.delta * float(wq @ (theta * shear / Uq)),
            poiseuille=pd * float(UdP @ w_up),
            fluid_rolling=pd * ((-P[0] * U[0] if end == "inlet" else 0.0) + float(UdP.sum())),
            # no asperity contact beyond the ends: the load and elasticity of the far fields are the fluid's,
            # so contact area out there would come without its load (measured: a Persson table's contact
            # reaching past the outlet at 1e-3 m/s gave 1e-3 of spurious adhesive friction); the domain holds
            # the contact (doubling it changes mu by < 1e-5 in the boundary regime, README)
            adhesive=0.0,
            poiseuille_lower=pd * float(UdP @ w_low))
        fields[end] = dict(x=Xq * sc.ell, weight=wq * sc.ell, gap=Uq * sc.delta, theta=theta,
                           dpdx=dPdX * sc.ps / sc.ell,
                           # the far field's load int p dx = int (X_0 - X) P' dX (by parts; 0 at the outlet)
                           load=sc.ps * sc.ell * float((wq * (pb.mesh.X[0] - Xq)) @ dPdX))
    return tails, fields


def friction_split(*, x, u, p, f, theta, eta, v, tau1, w, tails, case="A", theta_cells=None):
    """The parts of mu on the cylinder and on the counter-surface (dicts over :data:`PARTS`) and the relative
    residual of eq 31, from the solution's fields on the mesh (SI: x, u, p in m, m, Pa; ``f`` the friction
    factors at the nodes, ``theta`` the fluid fraction) and the far fields' parts ``tails``; ``case`` "A" (the
    rough cylinder at rest) or "B" (the rough flat slides under the smooth cylinder; module docstring).
    ``theta_cells``: the fluid fraction of each cell where it is not the mean of its nodes' (a film front inside
    the cell, :func:`meanfield.reynolds1d.film_front_fractions`)."""
    if case not in ("A", "B"):
        raise ValueError(f"case = {case!r}: allowed 'A' or 'B'")
    dx = np.diff(x)
    um, pm = 0.5 * (u[1:] + u[:-1]), 0.5 * (p[1:] + p[:-1])
    du, dp = np.diff(u), np.diff(p)
    fm = {k: 0.5 * (f[k][1:] + f[k][:-1]) for k in ("phif", "phifs", "phifp", "A")}
    thm = 0.5 * (theta[1:] + theta[:-1]) if theta_cells is None else theta_cells
    # the smooth body's viscous stress is (phi_f + phi_fs) eta v/u with phi_fs of the case-A sign in both cases;
    # the pressure term -phi_fp u p'/2 is the smooth body's, (phi_fp - 2) u p'/2 the rough body's (the paper's
    # Appendix table); case A: the cylinder is rough, case B smooth
    sgn = 1.0 if case == "A" else -1.0
    with np.errstate(divide="ignore"):
        couette = np.sum(thm * (fm["phif"] + sgn * fm["phifs"]) * eta * v / um * dx)
    rough, smooth = np.sum(0.5 * (fm["phifp"] - 2) * um * dp), -np.sum(0.5 * fm["phifp"] * um * dp)
    poiseuille, lower_poiseuille = (rough, smooth) if case == "A" else (smooth, rough)
    rolling = -np.sum(pm * du)
    adhesive = tau1 * np.sum(fm["A"] * dx)
    for end in tails.values():  # the far fields, part by part (cylinder and counter-surface alike)
        couette += end["couette"]
        poiseuille += end["poiseuille"]
        rolling += end["fluid_rolling"]
        adhesive += end["adhesive"]
        lower_poiseuille += end["poiseuille_lower"]
    # eq 31 over the whole line: p u -> 0 at both infinities, and the inlet tail's rolling carries the
    # -p(-L) u(-L) of its integration by parts, so the two bodies' sums cancel identically
    down = -couette + lower_poiseuille
    up_fluid = couette + poiseuille + rolling
    scale = max(abs(couette), abs(poiseuille), abs(rolling), 1e-300)
    balance = abs(down + up_fluid) / scale
    # solid macro-rolling (Appendix A): -p_cont [grad u_up - grad u E_down / (E_down + E_up)] vanishes
    # identically on the nominally flat, rigid counter-surface (E_down -> inf, u_down = 0; the paper's Sec. 2.5)
    parts = dict(adhesive=adhesive / w, couette=couette / w, poiseuille=poiseuille / w,
                 fluid_rolling=rolling / w, solid_rolling=0.0)
    # the counter-surface (eqs caseA.down, caseA.down1): the viscous stress with the opposite sign and the other
    # body's Poiseuille term; no macro-rolling (flat and rigid, grad u_down = 0); the asperity shear reversed
    lower = dict(adhesive=-adhesive / w, couette=-couette / w,
                 poiseuille=lower_poiseuille / w, fluid_rolling=0.0, solid_rolling=0.0)
    return parts, lower, balance


_DISSIPATION_FACTORS = ("phi_p_xx", "phi_s", "phi_f", "phi_fs", "phi_fp", "area_fraction")


def _factors_at(contact, u, cutoff):
    """The factors at gaps u (m) as the line contact reads them: the smooth limits beyond 100 h_rms (as in
    :func:`far_field_tails`) and phi_p with the solver's floor; all smooth without a factor source."""
    if contact.factors is None:
        one, zero = np.ones_like(u), np.zeros_like(u)
        return dict(phi_p_xx=one, phi_s=zero, phi_f=one, phi_fs=zero, phi_fp=one, area_fraction=zero)
    kw = {} if cutoff is None else dict(gap_cutoff=cutoff)
    f = contact.factors.interpolate(u, names=_DISSIPATION_FACTORS, **kw)
    # the rim's stress law before the smooth limits (which hold whatever the rim)
    f["area_fraction"], f["phi_f"] = contact.rim_friction(u, cutoff, f["area_fraction"], f["phi_f"])
    smooth = u > 100 * contact.hrms
    for k, val in zip(_DISSIPATION_FACTORS, (1.0, 0.0, 1.0, 0.0, 1.0, 0.0)):
        f[k] = np.where(smooth, val, f[k])
    f["phi_p_xx"] = f["phi_p_xx"] + contact.phi_p_min
    return f


def film_dissipation(contact, result) -> dict:
    """The dissipation (W/m per unit length of the line) of a line-contact state, from its fields: the
    homogenised form of :func:`homog.energy.homogenised_dissipation` (docs/theory.md, §Energy balance),
    theta (phi_f + s phi_fs) eta v^2/u + u^3 phi_p p'^2/(12 eta) + tau1 v A/A0, integrated over the mesh and the
    far fields.  Its own quadrature, independent of the friction split's: per segment the midpoint gap, p' by
    differences of the nodal pressure and the factors read at the midpoint gap; the far fields on their tail
    points (no asperity contact there, as in :func:`far_field_tails`).

    contact : the :class:`meanfield.LineContact`;  result : its :class:`meanfield.LineContactResult` (or any state's
    ``LineProblem.result``).  Returns ``total`` and its parts ``couette``, ``poiseuille``, ``adhesive``, and
    ``cross``, the factors' reciprocity defect int (v p'/2)(phi_fp u - u - h_rms phi_s) dx (case A sign), not
    in ``total``.  For a solution, ``total`` equals the power mu w v to discretisation error where the factors are
    reciprocal (``tests/test_energy_balance.py``); ``total + cross`` equals it whether or not they are."""
    v, cut = result.speed, result.info["rim_cutoff"]
    kw = dict(hrms=contact.hrms, eta=contact.eta, v=v, tau1=contact.tau1, case=contact.case)
    x, u, p, th = result.x, result.gap, result.p_fluid, result.info["theta"]
    dx = np.diff(x)
    # the cells' fluid fractions (a film front inside a cell counted where it sits, as the friction counts it)
    thc = result.info.get("theta_cells")
    segs = [(0.5 * (u[1:] + u[:-1]), np.diff(p) / dx, 0.5 * (th[1:] + th[:-1]) if thc is None else thc, dx, True)]
    for end in ("inlet", "outlet"):
        t = result.info["tail_fields"][end]
        segs.append((t["gap"], t["dpdx"], t["theta"], t["weight"], False))
    out = dict.fromkeys(("total", "couette", "poiseuille", "adhesive", "cross"), 0.0)
    for gap, dpdx, theta, w, contact_zone in segs:
        f = _factors_at(contact, gap, cut)
        d = homogenised_dissipation(mean_gap=gap, phi_p=f["phi_p_xx"], phi_s=f["phi_s"], phi_f=f["phi_f"],
                                    phi_fs=f["phi_fs"], phi_fp=f["phi_fp"], G=dpdx, theta=theta,
                                    area_fraction=f["area_fraction"] if contact_zone else 0.0, **kw)
        for k in out:
            out[k] += float(np.broadcast_to(d[k], w.shape) @ w)
    return out
