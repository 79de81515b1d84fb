#!/usr/bin/env python3
"""An independent NumPy implementation of dekf's 4-DOF vehicle model, with complex-step Jacobians.

Two uses:
1. A second implementation of the estimator's model, written from the equations in the module
   docs of `crates/dekf-core/src/vehicle/four_dof.rs` (coupled form: Ackermann steering,
   elastic and geometric lateral load transfer, aerodynamic drag, the roll-coupled lateral
   dynamics, the rolled body's yaw and longitudinal coupling and the quasi-static pitch) and
   from `shared/tires/MF_EQUATIONS.md` (the pure-slip Magic Formula, Pacejka 2012
   4.E1-4.E49), NOT from dekf's Rust code. It reads the tyre from the `.tir` file with
   `mf_reference.read_tir`. `python/tests/test_vehicle_reference.py`
   checks that it and `dekf.linearize` agree on f, h and all their Jacobians.
2. The realistic peer of dekf in `python/bench/speed.py`: what a vehicle-dynamics engineer who
   picks filterpy writes, a NumPy model whose Jacobians come from complex-step
   differentiation (Squire and Trapp 1998, `f'(x) = Im f(x + i h) / h`, exact to rounding for
   analytic code), all 12 directions (7 states, 5 inputs) evaluated at once as one
   vectorised call over a (13, ...) complex array.

Scope: MF 6.x tyre files, zero camber, pure slip (dekf's default, `SlipMode::Pure`), the
coupled model form (dekf's default, `ModelForm::Coupled`), forward-Euler discretisation. The
non-analytic pieces (|x|, sgn, min) act on the real part, so the complex step stays exact.

Rolling radius (`rolling_radius=True`, the default as dekf's, four_dof.rs module docs): each
wheel's slip is (omega R_ref - Vcx) / D with R_ref its tyre's effective rolling radius
(Pacejka 2012 A3.1, A3.6) at the load-transfer loop's first-guess loads, plus, in each pass,
omega (Re(Fz) - R_ref) / D at the pass' loads.

Lateral tyre relaxation (`relaxation=True`, four_dof.rs module docs): per axle a relaxed
slip s_a, s_a' = D_a (tan(alpha_a) - s_a) / sigma_a with sigma_a = |K_ya(Fz_static)| / C_y
(Pacejka 2012 sec. 7.2; C_y the .tir's LATERAL_STIFFNESS), each wheel seeing its kinematic
slip shifted by (s_a - tan(alpha_a)) (1 - tau_c D_a / sigma_a): the carcass damper (Kelvin-Voigt,
the tyre transmits s + tau_c s'), no shift once tau_c D_a / sigma_a reaches 1.

Layouts (ISO 8855, SI): x = [vx, vy, yaw_rate, roll, roll_rate, slip_front, slip_rear],
u = [delta (road wheel, rad),
omega_fl, omega_fr, omega_rl, omega_rr (rad/s)], p = [m, b, hs, iz, ix], y = [yaw_rate,
ay_sensor, roll_rate, ax_sensor]; wheels in the order fl, fr, rl, rr.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mf_reference as mfr  # noqa: E402

EPS = mfr.EPS
STEP = 1e-20  # complex step; any tiny value works (no subtractive cancellation)

# The fixed model constants that `dekf.VehicleParams` does not expose, as documented in
# crates/dekf-core/src/vehicle/params.rs (`VehicleParams::default`). A divergence between these
# and the Rust defaults makes test_vehicle_reference.py fail, which is the point of an oracle.
MODEL_CONSTANTS = {
    "gravity": 9.81,  # m/s^2
    "low_speed": 1.0,  # v0 of the slip denominator (Vcx^4 + v0^4)^(1/4), m/s
    "load_transfer_iterations": 2,  # exposed by dekf.VehicleParams since session 10
    "drag_area": 1.0,  # Cd A, m^2
    "air_density": 1.2,  # kg/m^3
    "ackermann": 1.0,  # Ackermann fraction (1: full Ackermann)
    "carcass_damping_time": 0.003,  # tau_c of the tyres' carcass damper, s (since session 11)
}


def _sgn(x):
    """Pacejka's sgn of the real part (zero at zero)."""
    return np.sign(np.real(x))


def _abs(x):
    """|x| for real or complex-step arguments: x sgn(Re x)."""
    return x * np.where(np.real(x) < 0.0, -1.0, 1.0)


def _guard(x):
    """Denominator x + eps sgn(x) with sgn(0) = 1 (mf_reference G1)."""
    return x + np.where(np.real(x) >= 0.0, EPS, -EPS)


def _min1(x):
    return np.where(np.real(x) > 1.0, 1.0, x)


def _mf(b, c, d, e, x):
    """D sin(C atan(B x - E (B x - atan(B x)))) (4.E9, 4.E19)."""
    bx = b * x
    return d * np.sin(c * np.arctan(bx - e * (bx - np.arctan(bx))))


class PureTyre:
    """The pure-slip Magic Formula 6.x at zero camber: Fx0 (4.E9-4.E18), Fy0 (4.E19-4.E30),
    Mz0 (4.E31-4.E49), with mf_reference's guards G1-G3 and G5."""

    def __init__(self, path: str) -> None:
        t = mfr.Tyre(mfr.read_tir(path), os.path.basename(path))
        if not t.mf6:
            raise ValueError(f"{path}: only MF 6.x files are supported here")
        self.c = c = t.c
        nompres = c("NOMPRES")
        dpi = (c("INFLPRES") - nompres) / nompres if nompres > 0.0 else 0.0
        self.fz0p = c("FNOMIN") * c("LFZO")  # (4.E1)
        self.vxlow = c("VXLOW")
        self.r0 = c("UNLOADED_RADIUS")
        self.pres_mux = (1.0 + c("PPX3") * dpi + c("PPX4") * dpi**2) * c("LMUX")
        self.pres_kx = (1.0 + c("PPX1") * dpi + c("PPX2") * dpi**2) * c("LKX")
        self.pres_muy = (1.0 + c("PPY3") * dpi + c("PPY4") * dpi**2) * c("LMUY")
        self.kya0 = c("PKY1") * self.fz0p * (1.0 + c("PPY1") * dpi) * c("LKY")
        self.kya_den = c("PKY2") * (1.0 + c("PPY2") * dpi)
        self.dt0 = (self.r0 / self.fz0p) * c("LTR") * (1.0 - c("PPZ1") * dpi)
        # Not through c(): its fallback for an absent key starting with "L" is a scale
        # factor's 1.
        self.c_y = float(t.values.get("LATERAL_STIFFNESS", 0.0))
        # The effective rolling radius (Pacejka 2012 A3.1, A3.6): MF 6.x's Q_RE0 (default 1)
        # and Q_V1, BREFF, DREFF, FREFF, and the vertical stiffness at the inflation pressure
        # Cz = VERTICAL_STIFFNESS (1 + PFZ1 dpi).
        val = lambda key, default: float(t.values.get(key, default))  # noqa: E731
        self.q_re0, self.q_v1 = val("Q_RE0", 1.0), val("Q_V1", 0.0)
        self.breff, self.dreff, self.freff = val("BREFF", 0.0), val("DREFF", 0.0), val("FREFF", 0.0)
        self.cz = val("VERTICAL_STIFFNESS", 0.0) * (1.0 + val("PFZ1", 0.0) * dpi)
        self.fnomin, self.v0 = c("FNOMIN"), c("LONGVL")
        if c("LMUV") != 0.0:
            raise ValueError(f"{path}: LMUV != 0 (slip-speed friction decay) is not supported")

    def rolling_radius(self, fz, omega):
        """Effective rolling radius Re [m] at load fz [N] and spin omega [rad/s]: (A3.1) the
        free radius R0 (Q_RE0 + Q_V1 (R0 omega / V0)^2), (A3.6) less (Fz0 / Cz) (FREFF x +
        DREFF atan(BREFF x)), x = Fz / Fz0 with Fz0 = FNOMIN; a negative load counts as none."""
        x = np.where(np.real(fz) > 0.0, fz, 0.0 * fz) / self.fnomin
        free = self.r0 * (self.q_re0 + self.q_v1 * (self.r0 * omega / self.v0) ** 2)
        return free - (self.fnomin / self.cz) * (self.freff * x + self.dreff * np.arctan(self.breff * x))

    def cornering_stiffness(self, fz):
        """K_ya at zero camber (4.E25)."""
        c = self.c
        return self.kya0 * np.sin(c("PKY4") * np.arctan((fz / self.fz0p) / self.kya_den))

    def forces(self, kappa, tan_alpha, fz, vcx):
        """(Fx0, Fy0, Mz0) in ISO-W; any broadcastable shapes, real or complex."""
        c = self.c
        fz0p = self.fz0p
        dfz = (fz - fz0p) / fz0p  # (4.E2a)
        avx = _abs(vcx)
        if self.vxlow > 0.0:  # G3
            low = np.where(np.real(avx) < self.vxlow,
                           0.5 * (1.0 - np.cos(math.pi * avx / self.vxlow)), 1.0)
        else:
            low = 1.0
        cos_pa = 1.0 / np.sqrt(1.0 + tan_alpha * tan_alpha)  # (4.E6), G5

        # Fx0 (4.E9-4.E18)
        cx = c("PCX1") * c("LCX")
        dx = (c("PDX1") + c("PDX2") * dfz) * self.pres_mux * fz
        kxk = fz * (c("PKX1") + c("PKX2") * dfz) * np.exp(c("PKX3") * dfz) * self.pres_kx
        bx = kxk / _guard(cx * dx)
        kx = kappa + (c("PHX1") + c("PHX2") * dfz) * c("LHX") * low
        ex = _min1((c("PEX1") + c("PEX2") * dfz + c("PEX3") * dfz**2)
                   * (1.0 - c("PEX4") * _sgn(kx)) * c("LEX"))
        svx = fz * (c("PVX1") + c("PVX2") * dfz) * c("LVX") * c("LMUX") * low
        fx0 = _mf(bx, cx, dx, ex, kx) + svx

        # Fy0 (4.E19-4.E30), gamma = 0
        cy = c("PCY1") * c("LCY")
        kya = self.kya0 * np.sin(c("PKY4") * np.arctan((fz / fz0p) / self.kya_den))
        shy = (c("PHY1") + c("PHY2") * dfz) * c("LHY") * low
        svy = fz * (c("PVY1") + c("PVY2") * dfz) * c("LVY") * c("LMUY") * low
        dy = (c("PDY1") + c("PDY2") * dfz) * self.pres_muy * fz
        ay = tan_alpha + shy
        ey = _min1((c("PEY1") + c("PEY2") * dfz) * (1.0 - c("PEY3") * _sgn(ay)) * c("LEY"))
        by = kya / _guard(cy * dy)
        fy0 = _mf(by, cy, dy, ey, ay) + svy

        # Mz0 (4.E31-4.E49), gamma = 0
        alpha_t = tan_alpha + c("QHZ1") + c("QHZ2") * dfz  # (4.E34, 4.E35)
        alpha_r = tan_alpha + shy + svy / _guard(kya)  # (4.E37-4.E39)
        bt = (c("QBZ1") + c("QBZ2") * dfz + c("QBZ3") * dfz**2) * c("LKY") / c("LMUY")
        ct = c("QCZ1")
        dt = fz * (c("QDZ1") + c("QDZ2") * dfz) * self.dt0
        et = _min1((c("QEZ1") + c("QEZ2") * dfz + c("QEZ3") * dfz**2)
                   * (1.0 + c("QEZ4") * (2.0 / math.pi) * np.arctan(bt * ct * alpha_t)))
        br = c("QBZ9") * c("LKY") / c("LMUY") + c("QBZ10") * by * cy
        dr = fz * self.r0 * (c("QDZ6") + c("QDZ7") * dfz) * c("LRES") * c("LMUY") \
            * _sgn(vcx) * cos_pa * low
        bta = bt * alpha_t
        trail = dt * np.cos(ct * np.arctan(bta - et * (bta - np.arctan(bta)))) * cos_pa
        mz0 = -trail * fy0 + dr * np.cos(np.arctan(br * alpha_r))

        loaded = np.real(fz) > 0.0  # G2: a lifted wheel carries nothing
        return (np.where(loaded, fx0, 0.0), np.where(loaded, fy0, 0.0),
                np.where(loaded, mz0, 0.0))


class FourDof:
    """The coupled 4-DOF model (four_dof.rs module docs) over a leading batch axis."""

    def __init__(self, vehicle: dict, tyre: PureTyre, side: str,
                 relaxation: bool = False, rolling_radius: bool = True) -> None:
        """`vehicle`: the keys of `dekf.VehicleParams().to_dict()`; missing ones of
        MODEL_CONSTANTS take its values. `side`: the side the tyre file is fitted for.
        `relaxation`: the tyres' lateral relaxation. `rolling_radius`: the wheels roll at the
        tyre's effective rolling radius of their load (four_dof.rs, "Rolling radius"), else at
        the wheel radius."""
        v = {**MODEL_CONSTANTS, **vehicle}
        self.relaxation = relaxation and tyre.c_y > 0.0
        self.rolling_radius = rolling_radius and tyre.cz > 0.0 and tyre.q_re0 > 0.0
        if v.get("form", "coupled") != "coupled" or v.get("slip_mode", "pure") != "pure":
            raise ValueError("only the coupled form with pure slip is implemented")
        self.v = v
        self.tyre = tyre
        # A tyre fitted for one side is mirrored on the other (alpha, Fy, Mz change sign).
        left = np.array([1.0, -1.0, 1.0, -1.0])
        self.mirror = left if side == "left" else -left
        self.ys = np.array([v["track_front"], -v["track_front"],
                            v["track_rear"], -v["track_rear"]]) * 0.5

    def eval(self, x, u, p):
        """xdot (n, 7) and y (n, 4) for x (n, 7), u (n, 5), p (5,) or (n, 5)."""
        v = self.v
        vx, vy, r, phi, rr, s_f, s_r = (x[:, i:i + 1] for i in range(7))
        p = np.broadcast_to(p, (x.shape[0], 5))
        m, b, hs, iz, ix = (p[:, i:i + 1] for i in range(5))
        delta = u[:, 0:1]
        omega = u[:, 1:5]
        lw = v["wheelbase"]
        c = lw - b
        h = hs + v["wheel_radius"]
        g = v["gravity"]
        tf, tr = v["track_front"], v["track_rear"]
        xs = np.concatenate([b, b, -c, -c], axis=1)
        ys = self.ys

        # Ackermann steering (Gillespie 1992 ch. 6)
        td = np.tan(delta)
        at = td * (v["ackermann"] * tf * 0.5)
        d_l = np.arctan(lw * td / (lw - at))
        d_r = np.arctan(lw * td / (lw + at))
        zero = np.zeros_like(d_l)
        steer = np.concatenate([d_l, d_r, zero, zero], axis=1)
        s, co = np.sin(steer), np.cos(steer)

        # wheel-centre velocities in wheel axes, regularised slips (4.14, Pacejka 4.E1-4.E3)
        vxb = vx - r * ys
        vyb = vy + r * xs
        vxw = vxb * co + vyb * s
        vyw = vyb * co - vxb * s
        den = np.sqrt(np.sqrt(vxw**4 + v["low_speed"] ** 4))
        slip = vyw / den  # vehicle side (the left wheel's ISO-W sign)

        fs = m * g * c / (2.0 * lw)
        rs = m * g * b / (2.0 * lw)
        elastic = phi * v["roll_stiffness"] + rr * v["roll_damping"]
        sf = v["front_roll_share"]
        rw = v["wheel_radius"]

        def loads(fx, fy_f, fy_r):
            long = fx * h / (2.0 * lw)
            lat_f = (elastic * sf + rw * fy_f) / tf
            lat_r = (elastic * (1.0 - sf) + rw * fy_r) / tr
            return np.concatenate([fs - long - lat_f, fs - long + lat_f,
                                   rs + long - lat_r, rs + long + lat_r], axis=1)

        # the first guess of the load-transfer loop: no Fx, the lateral forces of ay = vx r
        ay_guess = vx * r
        fz_guess = loads(0.0, m * ay_guess * c / lw, m * ay_guess * b / lw)
        # slips at the reference radii (the rolling radius at the first-guess loads); each
        # pass adds omega (Re(Fz) - R_ref) / D at its loads
        r_ref = self.tyre.rolling_radius(fz_guess, omega) if self.rolling_radius else rw
        kappa = (omega * r_ref - vxw) / den
        # lateral relaxation per axle: the lag of the axle's mean slip
        slip_dot = []
        if self.relaxation:
            shifted = []
            for cols, s_ax, fz_static in (((0, 1), s_f, fs), ((2, 3), s_r, rs)):
                kin = slip[:, cols].mean(axis=1, keepdims=True)
                dd = den[:, cols].mean(axis=1, keepdims=True)
                sigma = _abs(self.tyre.cornering_stiffness(fz_static)) / self.tyre.c_y
                slip_dot.append(dd * (kin - s_ax) / sigma)
                # the carcass damper: the share 1 - tau_c D / sigma of the lag reaches the tyre
                lead = v["carcass_damping_time"] * dd / sigma
                keep = np.where(np.real(lead) < 1.0, 1.0 - lead, 0.0 * lead)
                shifted.append(slip[:, cols] + (s_ax - kin) * keep)
            slip = np.concatenate(shifted, axis=1)
        else:
            slip_dot = [0.0 * s_f, 0.0 * s_r]
        tan_alpha = slip * self.mirror

        def tyres(fz):
            k = kappa
            if self.rolling_radius:
                k = kappa + omega * (self.tyre.rolling_radius(fz, omega) - r_ref) / den
            fx, fy, mz = self.tyre.forces(k, tan_alpha, fz, vxw)
            fy = fy * self.mirror
            return fx * co - fy * s, fx * s + fy * co, mz * self.mirror

        fz = fz_guess
        fxb, fyb, mz = tyres(fz)
        for _ in range(int(v["load_transfer_iterations"])):
            fz = loads(fxb.sum(axis=1, keepdims=True), fyb[:, 0:1] + fyb[:, 1:2],
                       fyb[:, 2:3] + fyb[:, 3:4])
            fxb, fyb, mz = tyres(fz)
        fx_sum = fxb.sum(axis=1, keepdims=True)
        fy_sum = fyb.sum(axis=1, keepdims=True)
        drag = 0.5 * v["air_density"] * v["drag_area"] * vx * _abs(vx)
        ax = (fx_sum - drag) / m
        yaw = (xs * fyb - ys * fxb + mz).sum(axis=1, keepdims=True)

        # roll-coupled lateral dynamics of the sprung body about the axle plane
        ms = m - v["unsprung_mass"]
        e = m * hs / ms
        sp, cp = np.sin(phi), np.cos(phi)
        c1 = m * hs * cp
        i_roll = ix + ms * e * e
        w2 = rr * rr + r * r
        f_lat = fy_sum - m * hs * sp * w2
        m_roll = m * g * hs * sp - phi * v["roll_stiffness"] - rr * v["roll_damping"]
        det = m * i_roll - c1 * c1
        a_y = (i_roll * f_lat + c1 * m_roll) / det
        p_dot = (c1 * f_lat + m * m_roll) / det

        # quasi-static pitch and the accelerometer's specific force
        kth = v["pitch_stiffness"]
        theta = -(hs * fx_sum) / (kth - m * g * hs) if math.isfinite(kth) else 0.0 * fx_sum
        st, ct = np.sin(theta), np.cos(theta)
        a_sy = a_y - e * cp * p_dot + e * sp * w2
        a_sz = -e * (sp * p_dot + cp * rr * rr)
        vert = (g + a_sz) * ct + ax * st
        ay_sensor = a_sy * cp + vert * sp
        ax_sensor = ax * ct - (g + a_sz) * st

        # the rolled body's CoG sits e sin(phi) to the side: yaw and longitudinal coupling
        # (four_dof.rs, "roll-yaw coupling"): iz r' = M - m hs sin(phi) ax,
        # vx' = ax + vy r - hs (sin(phi) r' + 2 cos(phi) r p)
        r_dot = (yaw - m * hs * sp * ax) / iz
        vx_dot = ax + vy * r - hs * (sp * r_dot + 2.0 * cp * r * rr)
        xdot = np.concatenate([vx_dot, a_y - vx * r, r_dot, rr, p_dot, *slip_dot], axis=1)
        y = np.concatenate([r, ay_sensor, rr, ax_sensor], axis=1)
        return xdot, y

    def linearize(self, x, u, p, dt):
        """Euler step and Jacobians at one point, by complex step over (x, u): the keys of
        `dekf.linearize` that a state EKF needs."""
        nx, nu = 7, 5
        x = np.asarray(x, float)
        if x.shape == (5,):  # the rigid-body states alone: the relaxed slips at 0
            x = np.concatenate([x, [0.0, 0.0]])
        pert = np.zeros((nx + nu + 1, nx + nu), complex)
        pert[np.arange(1, nx + nu + 1), np.arange(nx + nu)] = 1j * STEP
        xc = x[None, :] + pert[:, :nx]
        uc = np.asarray(u, float)[None, :] + pert[:, nx:]
        xdot, y = self.eval(xc, uc, np.asarray(p, float))
        f = xdot[0].real
        jf = xdot[1:].imag.T / STEP  # (7, 12)
        jh = y[1:].imag.T / STEP  # (4, 12)
        eye = np.eye(nx)
        return {
            "f": f, "x_next": x + dt * f,
            "dfdx": jf[:, :nx], "dfdu": jf[:, nx:],
            "F": eye + dt * jf[:, :nx], "Gu": dt * jf[:, nx:],
            "h": y[0].real, "H": jh[:, :nx], "dhdu": jh[:, nx:],
        }
