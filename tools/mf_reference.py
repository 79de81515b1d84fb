#!/usr/bin/env python3
"""Independent reference implementation of the steady-state Magic Formula (MF 5.2 and MF 6.1/6.2).

Written from `shared/tires/MF_EQUATIONS.md` (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed.,
2012, appendix 4.E, as implemented by MFeval 4.0), NOT from dekf's Rust code, to produce the
reference values of `crates/dekf-core/tests/tire_reference.rs`. Pure Python 3 standard library
(`math` only); the `.tir` reader is a small one of its own that reads only what is needed.

Axes: ISO-W (x along the wheel heading, y left, z up). Inputs: kappa (> 0 driving), tan_alpha
(alpha* = tan(alpha) sgn(Vcx), given directly), gamma [rad], Fz [N], Vcx [m/s].
No turn slip (all zeta = 1), lambda'_mu = lambda*_mu (A_mu = 1).

Guards and conventions (the ones dekf documents for its Rust module; each also marked where used):
  G1 eps = 1e-6 in the denominators of Bx (4.E16), By (4.E26) and Kya' (4.E39), with the sign of
     the denominator (Pacejka 2012 p. 177, MFeval `epsilon * sign(.)`), so that it pushes the
     denominator away from zero (Kya < 0 in ISO-W files).
  G2 Fz <= 0: all forces and moments are zero (a lifted wheel).
  G3 below VXLOW the horizontal shifts SHx (4.E17) and (PHY1 + PHY2 dfz) LHY (the non-camber
     part of SHy, 4.E27), the vertical shifts SVx (4.E18), SVy (4.E28 and 4.E29), SVyk (4.E66)
     and the residual torque Mzr (through Dr, 4.E47) are multiplied by
     0.5 (1 - cos(pi |Vcx| / VXLOW)). The camber part SVyg of SVy is reduced where it is
     defined (4.E28), so it is reduced in the compensation term -SVyg/Kya' of SHy (4.E27) as
     well: the camber stiffness Kyg0 stays what 4.E30 says at every speed.
  G4 MF 6.x: gamma* = sin(gamma) in every camber term (Pacejka 2012 4.E4); MF 5.2 uses gamma
     itself, scaled by LGAX (Fx), LGAY (Fy) and LGAZ (Mz), as PAC2002 does.
     (MF_EQUATIONS.md, after MFeval, writes plain gamma in mux (4.E13), Bt (A58), Dt (A60) and s
     (A56) and Fz0 instead of Fz0' in s; `--mfeval` switches to that variant, for comparison.)
  G5 cos'(alpha) = Vcx / Vc = 1 / sqrt(1 + alpha*^2), applied once to the trail t (4.E33, 4.E73)
     and once to the residual torque (inside Dr for MF 6.x, 4.E47; on Mzr for MF 5.2).
  G6 combined Mz: alpha_t,eq = atan(sqrt(tan(alpha_t)^2 + (Kxk/Kya')^2 kappa^2)) sgn(alpha_t),
     the same for alpha_r (A54, A55); Bt, Ct, Dt, Et are those of the pure-slip trail (Et keeps
     alpha_t in its arctan, 4.E44).
  G7 MF 6.x: the trail acts on Fy0 at gamma = 0 (pure, 4.E32) and on Gyk(gamma=0) Fy0(gamma=0)
     (combined, 4.E74); MF 5.2: Mz0 = -t0 Fy0 + Mzr0, Mz = -t (Fy - SVyk) + Mzr + s Fx.

Usage:
  python3 tools/mf_reference.py                  # human-readable table
  python3 tools/mf_reference.py --rust           # the Rust const table of tire_reference.rs
  python3 tools/mf_reference.py --mfeval ...     # the MF_EQUATIONS.md/MFeval gamma variant (G4)
"""

import math
import os
import sys

EPS = 1e-6

# ----------------------------------------------------------------------------- .tir reading

# The coefficients this implementation reads; anything else in a file is ignored.
KEYS = """
FITTYP PROPERTY_FILE_FORMAT LONGVL VXLOW UNLOADED_RADIUS FNOMIN INFLPRES NOMPRES LATERAL_STIFFNESS
VERTICAL_STIFFNESS Q_RE0 Q_V1 BREFF DREFF FREFF PFZ1
LFZO LCX LMUX LEX LKX LHX LVX LGAX LCY LMUY LEY LKY LKYC LKZC LHY LVY LGAY LTR LRES LGAZ
LXAL LYKA LVYKA LS LMUV
PCX1 PDX1 PDX2 PDX3 PEX1 PEX2 PEX3 PEX4 PKX1 PKX2 PKX3 PHX1 PHX2 PVX1 PVX2 PPX1 PPX2 PPX3 PPX4
RBX1 RBX2 RBX3 RCX1 REX1 REX2 RHX1
PCY1 PDY1 PDY2 PDY3 PEY1 PEY2 PEY3 PEY4 PEY5 PKY1 PKY2 PKY3 PKY4 PKY5 PKY6 PKY7
PHY1 PHY2 PHY3 PVY1 PVY2 PVY3 PVY4 PPY1 PPY2 PPY3 PPY4 PPY5
RBY1 RBY2 RBY3 RBY4 RCY1 REY1 REY2 RHY1 RHY2 RVY1 RVY2 RVY3 RVY4 RVY5 RVY6
QBZ1 QBZ2 QBZ3 QBZ4 QBZ5 QBZ9 QBZ10 QCZ1 QDZ1 QDZ2 QDZ3 QDZ4 QDZ6 QDZ7 QDZ8 QDZ9 QDZ10 QDZ11
QEZ1 QEZ2 QEZ3 QEZ4 QEZ5 QHZ1 QHZ2 QHZ3 QHZ4 PPZ1 PPZ2 SSZ1 SSZ2 SSZ3 SSZ4
""".split()

SI_UNITS = {
    "LENGTH": ("meter",),
    "FORCE": ("newton", "n"),
    "ANGLE": ("radian", "radians", "rad"),
}


def read_tir(path):
    """Returns {KEY: value} for the keys in KEYS (strings for quoted values, floats otherwise).

    Section headers `[NAME]`, comment lines starting with `!` or `$`, `KEY = VALUE $comment`.
    Only files in SI units are accepted (both bundled files are); the [UNITS] are checked.
    """
    wanted = set(KEYS)
    out = {}
    units = {}
    section = None
    with open(path, encoding="latin-1") as f:
        for raw in f:
            line = raw.strip()
            if not line or line[0] in "!$":
                continue
            if line.startswith("["):
                section = line[1 : line.index("]")].strip().upper()
                continue
            if "=" not in line:
                continue  # table rows ([SHAPE])
            key, value = line.split("=", 1)
            key = key.strip().upper()
            value = value.split("$", 1)[0].strip()
            if value.startswith("'"):
                value = value.strip("'").strip()
            else:
                value = float(value)
            if section == "UNITS":
                units[key] = value
            elif key in wanted:
                if key in out:
                    raise ValueError(f"{path}: {key} given twice")
                out[key] = value
    for dim, names in SI_UNITS.items():
        if dim in units and str(units[dim]).lower() not in names:
            raise ValueError(f"{path}: unit {dim} = {units[dim]!r} is not SI")
    return out


class Tyre:
    """A coefficient set: `c(name)` gives a coefficient with the .tir defaults (L* = 1 except
    LMUV = 0, everything else 0)."""

    def __init__(self, values, name=""):
        self.values = dict(values)
        self.name = name
        fittyp = self.values.get("FITTYP")
        fmt = str(self.values.get("PROPERTY_FILE_FORMAT", "")).upper()
        if fittyp in (61.0, 62.0):
            self.mf6 = True
        elif fittyp in (6.0, 21.0, 52.0) or fmt in ("PAC2002", "MF_05"):
            self.mf6 = False
        else:
            raise ValueError(f"{name}: unknown Magic Formula version")

    def c(self, key):
        if key in self.values:
            return float(self.values[key])
        if key == "LMUV":
            return 0.0
        if key.startswith("L"):
            return 1.0
        return 0.0


# ----------------------------------------------------------------------------- helpers


def sgn(x):
    """Pacejka's sgn: zero at zero."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def guard(x):
    """Denominator x + eps sgn(x), with sgn(0) = 1 (G1)."""
    return x + (EPS if x >= 0.0 else -EPS)


def mf(b, c, d, e, x):
    """D sin(C atan(B x - E (B x - atan(B x))))."""
    return d * math.sin(c * math.atan(b * x - e * (b * x - math.atan(b * x))))


def mf_weight(b, c, e, x):
    """cos(C atan(B x - E (B x - atan(B x)))), the combined-slip weighting shape."""
    return math.cos(c * math.atan(b * x - e * (b * x - math.atan(b * x))))


# ----------------------------------------------------------------------------- the model


class Point:
    """The basic quantities of one operating point (4.E1-4.E8)."""

    def __init__(self, t, kappa, tan_alpha, gamma, fz, vcx, mfeval=False):
        c = t.c
        self.kappa, self.fz, self.vcx = kappa, fz, vcx
        self.astar = tan_alpha  # alpha* (4.E3), given
        self.gamma = gamma
        self.fz0p = c("FNOMIN") * c("LFZO")  # (4.E1)
        self.dfz = (fz - self.fz0p) / self.fz0p  # (4.E2a)
        nompres = c("NOMPRES")
        self.dpi = (c("INFLPRES") - nompres) / nompres if (t.mf6 and nompres > 0.0) else 0.0
        if t.mf6:
            self.gs = math.sin(gamma)  # gamma* (4.E4)
            # G4: the camber seen by mux, Bt, Dt and s
            self.g_plain = gamma if mfeval else self.gs
        else:
            self.gs = gamma
            self.g_plain = gamma
        # slip speed |Vs| with Vsx = -kappa |Vcx| (4.E5) and Vsy = tan(alpha) |Vcx|
        vs = abs(vcx) * math.hypot(kappa, tan_alpha)
        v0 = c("LONGVL")
        lmuv = c("LMUV")
        den = 1.0 + lmuv * vs / v0 if (lmuv != 0.0 and v0 > 0.0) else 1.0
        self.lmux_s = c("LMUX") / den  # lambda*_mux (4.E7)
        self.lmuy_s = c("LMUY") / den
        self.lmux_p = self.lmux_s  # lambda'_mu with A_mu = 1 (4.E8)
        self.lmuy_p = self.lmuy_s
        # cos'(alpha) = Vcx / Vc with Vc = |Vcx| sqrt(1 + tan^2 alpha) (4.E6), G5
        self.cos_pa = 1.0 / math.sqrt(1.0 + tan_alpha * tan_alpha)
        vxlow = c("VXLOW")
        if vxlow > 0.0 and abs(vcx) < vxlow:  # G3
            self.low = 0.5 * (1.0 - math.cos(math.pi * abs(vcx) / vxlow))
        else:
            self.low = 1.0


def fx0(t, p):
    """Pure longitudinal force (4.E9-4.E18). Returns (Fx0, Kxk)."""
    c = t.c
    if t.mf6:
        gx = p.g_plain
        pres_mu = 1.0 + c("PPX3") * p.dpi + c("PPX4") * p.dpi**2
        pres_k = 1.0 + c("PPX1") * p.dpi + c("PPX2") * p.dpi**2
    else:
        gx = p.gamma * c("LGAX")
        pres_mu = pres_k = 1.0
    Cx = c("PCX1") * c("LCX")  # (4.E11)
    mux = (c("PDX1") + c("PDX2") * p.dfz) * pres_mu * (1.0 - c("PDX3") * gx**2) * p.lmux_s  # (4.E13)
    Dx = mux * p.fz  # (4.E12)
    Kxk = p.fz * (c("PKX1") + c("PKX2") * p.dfz) * math.exp(c("PKX3") * p.dfz) * pres_k * c("LKX")
    Bx = Kxk / guard(Cx * Dx)  # (4.E16), G1
    SHx = (c("PHX1") + c("PHX2") * p.dfz) * c("LHX") * p.low  # (4.E17), G3
    SVx = p.fz * (c("PVX1") + c("PVX2") * p.dfz) * c("LVX") * p.lmux_p * p.low  # (4.E18), G3
    kx = p.kappa + SHx  # (4.E10)
    Ex = (c("PEX1") + c("PEX2") * p.dfz + c("PEX3") * p.dfz**2) * (1.0 - c("PEX4") * sgn(kx)) * c("LEX")
    Ex = min(Ex, 1.0)  # (4.E14)
    return mf(Bx, Cx, Dx, Ex, kx) + SVx, Kxk  # (4.E9)


class Lat:
    pass


def fy0(t, p, gs):
    """Pure lateral force with camber `gs` (MF 6.x: gamma*, MF 5.2: gamma), 4.E19-4.E30."""
    c = t.c
    r = Lat()
    dfz, dpi, fz, fz0p = p.dfz, p.dpi, p.fz, p.fz0p
    r.Cy = c("PCY1") * c("LCY")  # (4.E21)
    if t.mf6:
        r.Kya = (
            c("PKY1")
            * fz0p
            * (1.0 + c("PPY1") * dpi)
            * (1.0 - c("PKY3") * abs(gs))
            * math.sin(
                c("PKY4")
                * math.atan((fz / fz0p) / ((c("PKY2") + c("PKY5") * gs**2) * (1.0 + c("PPY2") * dpi)))
            )
            * c("LKY")
        )  # (4.E25)
        SVyg = fz * (c("PVY3") + c("PVY4") * dfz) * gs * c("LKYC") * p.lmuy_p * p.low  # (4.E28), G3
        Kyg0 = fz * (c("PKY6") + c("PKY7") * dfz) * (1.0 + c("PPY5") * dpi) * c("LKYC")  # (4.E30)
        SHy0 = (c("PHY1") + c("PHY2") * dfz) * c("LHY") * p.low  # G3
        r.SHy = SHy0 + (Kyg0 * gs - SVyg) / guard(r.Kya)  # (4.E27)
        r.SVy = fz * (c("PVY1") + c("PVY2") * dfz) * c("LVY") * p.lmuy_p * p.low + SVyg  # (4.E29)
        r.muy = (
            (c("PDY1") + c("PDY2") * dfz)
            * (1.0 + c("PPY3") * dpi + c("PPY4") * dpi**2)
            * (1.0 - c("PDY3") * gs**2)
            * p.lmuy_s
        )  # (4.E23)
        ay = p.astar + r.SHy  # (4.E20)
        Ey = (c("PEY1") + c("PEY2") * dfz) * (
            1.0 + c("PEY5") * gs**2 - (c("PEY3") + c("PEY4") * gs) * sgn(ay)
        ) * c("LEY")  # (4.E24)
    else:
        gy = gs * c("LGAY")
        # PKY4 = 2 hard-wired for MF 5.2
        r.Kya = c("PKY1") * fz0p * math.sin(2.0 * math.atan(fz / (c("PKY2") * fz0p))) * (
            1.0 - c("PKY3") * abs(gy)
        ) * c("LKY")
        r.SHy = (c("PHY1") + c("PHY2") * dfz) * c("LHY") * p.low + c("PHY3") * gy  # G3
        r.SVy = fz * ((c("PVY1") + c("PVY2") * dfz) * c("LVY") + (c("PVY3") + c("PVY4") * dfz) * gy) * p.lmuy_p
        r.SVy *= p.low  # G3
        r.muy = (c("PDY1") + c("PDY2") * dfz) * (1.0 - c("PDY3") * gy**2) * p.lmuy_s
        ay = p.astar + r.SHy
        Ey = (c("PEY1") + c("PEY2") * dfz) * (1.0 - (c("PEY3") + c("PEY4") * gy) * sgn(ay)) * c("LEY")
    Ey = min(Ey, 1.0)
    Dy = r.muy * fz  # (4.E22)
    r.By = r.Kya / guard(r.Cy * Dy)  # (4.E26), G1
    r.Fy0 = mf(r.By, r.Cy, Dy, Ey, ay) + r.SVy  # (4.E19)
    return r


def weights(t, p, gs):
    """Combined-slip weights (Gxa, Gyk) at camber `gs` (4.E51-4.E65)."""
    c = t.c
    # Fx (4.E51-4.E57)
    Bxa = (c("RBX1") + c("RBX3") * gs**2) * math.cos(math.atan(c("RBX2") * p.kappa)) * c("LXAL")
    Cxa = c("RCX1")
    Exa = min(c("REX1") + c("REX2") * p.dfz, 1.0)
    SHxa = c("RHX1")
    alpha_s = p.astar + SHxa
    Gxa = mf_weight(Bxa, Cxa, Exa, alpha_s) / mf_weight(Bxa, Cxa, Exa, SHxa)
    # Fy (4.E59-4.E65)
    Byk = (c("RBY1") + c("RBY4") * gs**2) * math.cos(math.atan(c("RBY2") * (p.astar - c("RBY3")))) * c("LYKA")
    Cyk = c("RCY1")
    Eyk = min(c("REY1") + c("REY2") * p.dfz, 1.0)
    SHyk = c("RHY1") + c("RHY2") * p.dfz
    kappa_s = p.kappa + SHyk
    Gyk = mf_weight(Byk, Cyk, Eyk, kappa_s) / mf_weight(Byk, Cyk, Eyk, SHyk)
    return Gxa, Gyk


def svyk(t, p, muy):
    """The kappa-induced side force SVyk (4.E66, 4.E67), with the low-speed reduction (G3)."""
    c = t.c
    DVyk = muy * p.fz * (c("RVY1") + c("RVY2") * p.dfz + c("RVY3") * p.gs) * math.cos(math.atan(c("RVY4") * p.astar))
    return DVyk * math.sin(c("RVY5") * math.atan(c("RVY6") * p.kappa)) * c("LVYKA") * p.low


def evaluate(t, kappa, tan_alpha, gamma, fz, vcx, mfeval=False):
    """Returns ((Fx0, Fy0, Mz0), (Fx, Fy, Mz)): pure and combined slip."""
    if not fz > 0.0:  # G2
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    c = t.c
    p = Point(t, kappa, tan_alpha, gamma, fz, vcx, mfeval)
    Fx0, Kxk = fx0(t, p)
    lat = fy0(t, p, p.gs)
    lat0 = fy0(t, p, 0.0) if t.mf6 else lat  # Fy0 at gamma = 0 (G7, MF 6.x only)

    # ---- aligning torque, pure slip (4.E31-4.E49)
    gz = p.gs if t.mf6 else p.gamma * c("LGAZ")  # camber of SHt, Et, Dr (and Bt, Dt, s for MF 5.2)
    gb = p.g_plain if t.mf6 else gz  # camber of Bt, Dt, s (G4)
    R0 = c("UNLOADED_RADIUS")
    SHt = c("QHZ1") + c("QHZ2") * p.dfz + (c("QHZ3") + c("QHZ4") * p.dfz) * gz  # (4.E35)
    alpha_t = p.astar + SHt  # (4.E34)
    Kya_p = guard(lat.Kya)  # (4.E39), G1
    SHf = lat.SHy + lat.SVy / Kya_p  # (4.E38)
    alpha_r = p.astar + SHf  # (4.E37)
    Bt = (c("QBZ1") + c("QBZ2") * p.dfz + c("QBZ3") * p.dfz**2) * (1.0 + c("QBZ4") * gb + c("QBZ5") * abs(gb))
    Bt *= c("LKY") / p.lmuy_s  # (A58)
    Ct = c("QCZ1")  # (4.E41)
    Dt = p.fz * (c("QDZ1") + c("QDZ2") * p.dfz) * (1.0 + c("QDZ3") * gb + c("QDZ4") * gb**2)
    Dt *= (R0 / p.fz0p) * c("LTR")  # (A60)
    if t.mf6:
        Dt *= 1.0 - c("PPZ1") * p.dpi
    Et = (c("QEZ1") + c("QEZ2") * p.dfz + c("QEZ3") * p.dfz**2) * (
        1.0 + (c("QEZ4") + c("QEZ5") * gz) * (2.0 / math.pi) * math.atan(Bt * Ct * alpha_t)
    )
    Et = min(Et, 1.0)  # (4.E44)
    Br = c("QBZ9") * c("LKY") / p.lmuy_s + c("QBZ10") * lat.By * lat.Cy  # (4.E45)
    Cr = 1.0  # (4.E46)
    if t.mf6:
        Dr = (
            p.fz
            * R0
            * (
                (c("QDZ6") + c("QDZ7") * p.dfz) * c("LRES")
                + ((c("QDZ8") + c("QDZ9") * p.dfz) * (1.0 + c("PPZ2") * p.dpi) + (c("QDZ10") + c("QDZ11") * p.dfz) * abs(gz))
                * gz
                * c("LKZC")
            )
            * p.lmuy_s
            * sgn(vcx)
            * p.cos_pa
        )  # (4.E47), G5
    else:
        Dr = p.fz * R0 * ((c("QDZ6") + c("QDZ7") * p.dfz) * c("LRES") + (c("QDZ8") + c("QDZ9") * p.dfz) * gz)
        Dr *= p.lmuy_s * p.cos_pa  # cos'(alpha) of Mzr0 (G5)
    Dr *= p.low  # G3

    def trail(a):  # (4.E33) / (4.E73), G5, G6 (Et from alpha_t)
        return Dt * math.cos(Ct * math.atan(Bt * a - Et * (Bt * a - math.atan(Bt * a)))) * p.cos_pa

    t0 = trail(alpha_t)
    Mzr0 = Dr * math.cos(Cr * math.atan(Br * alpha_r))  # (4.E36)
    fy_trail = lat0.Fy0 if t.mf6 else lat.Fy0  # G7
    Mz0 = -t0 * fy_trail + Mzr0  # (4.E31, 4.E32)
    pure = (Fx0, lat.Fy0, Mz0)

    # ---- combined slip
    Gxa, Gyk = weights(t, p, p.gs)
    Fx = Gxa * Fx0  # (4.E50)
    SVyk = svyk(t, p, lat.muy)
    Fy = Gyk * lat.Fy0 + SVyk  # (4.E58)
    rk2 = (Kxk / Kya_p) ** 2 * p.kappa**2
    alpha_t_eq = math.atan(math.sqrt(math.tan(alpha_t) ** 2 + rk2)) * sgn(alpha_t)  # (A55), G6
    alpha_r_eq = math.atan(math.sqrt(math.tan(alpha_r) ** 2 + rk2)) * sgn(alpha_r)  # (A54)
    tc = trail(alpha_t_eq)
    Mzr = Dr * math.cos(Cr * math.atan(Br * alpha_r_eq))  # (4.E75)
    fz0_s = c("FNOMIN") if mfeval else p.fz0p  # (A56) uses Fz0, (4.E76) Fz0' (G4)
    s = R0 * (c("SSZ1") + c("SSZ2") * (Fy / fz0_s) + (c("SSZ3") + c("SSZ4") * p.dfz) * gb) * c("LS")
    if t.mf6:
        _, Gyk0 = weights(t, p, 0.0)
        Fy_p = Gyk0 * lat0.Fy0  # (4.E74), G7
    else:
        Fy_p = Fy - SVyk
    Mz = -tc * Fy_p + Mzr + s * Fx  # (4.E71, 4.E72)
    return pure, (Fx, Fy, Mz)


# ----------------------------------------------------------------------------- the table

HERE = os.path.dirname(os.path.abspath(__file__))
TIRES = [
    ("Van", os.path.join(HERE, "..", "data", "tires", "thesis_van_205_60R15_MF62.tir")),
    ("Sedan", os.path.join(HERE, "..", "data", "tires", "sedan_245_40R18_PAC2002.tir")),
]

GRID_FZ = [2000.0, 4000.0, 6000.0]
GRID_KAPPA = [-0.1, 0.0, 0.05, 0.2]
GRID_TAN_ALPHA = [-0.1, 0.0, 0.03, 0.15]
GRID_GAMMA = [0.0, 0.03]
GRID_VCX = 20.0
# Extra points: low speed (vcx = 0.5 < VXLOW = 1), a standstill, zero load, and one beyond
# the grid in every direction (large slips, negative camber).
EXTRA = [
    # (kappa, tan_alpha, gamma, fz, vcx)
    (0.05, 0.03, 0.03, 4000.0, 0.5),
    (-0.1, -0.1, 0.0, 4000.0, 0.5),
    (0.05, 0.03, 0.03, 4000.0, 0.0),
    (0.05, 0.03, 0.03, 0.0, 20.0),
    (0.6, -0.8, -0.05, 3000.0, 30.0),
]


def points():
    for fz in GRID_FZ:
        for kappa in GRID_KAPPA:
            for ta in GRID_TAN_ALPHA:
                for g in GRID_GAMMA:
                    yield (kappa, ta, g, fz, GRID_VCX)
    yield from EXTRA


def r17(x):
    """17 significant digits (round-trips any f64)."""
    return f"{x:.16e}"


def main(argv):
    mfeval = "--mfeval" in argv
    tyres = [(name, Tyre(read_tir(path), name)) for name, path in TIRES]
    if "--rust" in argv:
        # Rows of `([kappa, tan_alpha, gamma, fz, vcx], [Fx0, Fy0, Mz0, Fx, Fy, Mz])`.
        for name, t in tyres:
            print("#[rustfmt::skip]")
            print('#[allow(clippy::excessive_precision, reason = "17 significant digits, as printed")]')
            print(f"const {name.upper()}_REF: &[Row] = &[")
            for pt in points():
                pure, comb = evaluate(t, *pt, mfeval=mfeval)
                inputs = ", ".join(repr(v) for v in pt)
                vals = ", ".join(r17(v) for v in pure + comb)
                print(f"    ([{inputs}], [{vals}]),")
            print("];")
        return 0
    print(
        f"{'tyre':5} {'kappa':>6} {'tan_a':>6} {'gamma':>5} {'Fz':>6} {'vcx':>4} | "
        f"{'Fx0':>24} {'Fy0':>24} {'Mz0':>24} | {'Fx':>24} {'Fy':>24} {'Mz':>24}"
    )
    for name, t in tyres:
        for kappa, ta, g, fz, vcx in points():
            pure, comb = evaluate(t, kappa, ta, g, fz, vcx, mfeval)
            vals = " ".join(f"{v:24.16e}" for v in pure) + " | " + " ".join(f"{v:24.16e}" for v in comb)
            print(f"{name:5} {kappa:6} {ta:6} {g:5} {fz:6} {vcx:4} | {vals}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except BrokenPipeError:  # `| head`
        sys.exit(0)
