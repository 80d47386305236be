"""Fossen's full Otter USV, as MSS / PythonVehicleSimulator's `otter.py` models it.

6-DOF rigid body about the centre of origin CO with the CG offset of hull and payload
(mass matrix H(r_g)ᵀ M_CG H(r_g), with its couplings), added masses and their Coriolis
matrix C_A(ν_r) (the Munk moment included), linear damping with the nonlinear yaw term,
strip-theory cross-flow drag (Hoerner's coefficient, 21 strips as otter.py sums them),
hydrostatic restoring in heave, roll and pitch, and the payload's weight moment. This is
the plant "not written with" the controller: HEOL is told the diagonal 3-DOF reduction
(`model.vessel.otter_fossen`), not these terms.

Internally in Fossen's frames, NED / FRD: η = (N, E, D, φ, θ, ψ), ν = (u, v, w, p, q, r).
The simulator's state is ENU / FLU (x east, y north, ψ from east counter-clockwise, v to
port, r counter-clockwise): x = E, y = N, ψ = π/2 − ψ_NED, v = −v_FRD, r = −r_FRD.

Not otter.py's: its forward Euler (RK4 here, at the simulator's step) and a wind force,
applied in the body frame at CO (otter.py has none).
"""

from __future__ import annotations

import math

import numpy as np

from .dynamics import VesselSimulator

RHO = 1025.0  # [kg/m³] otter.py's water density (crossFlowDrag uses 1026)
G = 9.81  # [m/s²]

# Hoerner's 2D cross-flow drag coefficient against B/(2T) (Fossen's gnc.Hoerner table).
_HOERNER_B2T = np.array([
    0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336,
    0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031])
_HOERNER_CD = np.array([
    1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796,
    0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593])


def skew(a: np.ndarray) -> np.ndarray:
    """S(a), with S(a) b = a × b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def transform_h(r: np.ndarray) -> np.ndarray:
    """H(r) = [[I, S(r)ᵀ], [0, I]]: moves a 6-DOF matrix from the point r to CO."""
    H = np.identity(6)
    H[0:3, 3:6] = skew(r).T
    return H


def rotation_zyx(phi: float, theta: float, psi: float) -> np.ndarray:
    """R(Θ) body → NED, zyx Euler angles [rad]."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array([[cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                     [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                     [-st, ct * sf, ct * cf]])


def euler_rates_zyx(phi: float, theta: float) -> np.ndarray:
    """T(Θ): Θ̇ = T(Θ) ω (singular at θ = ±90°)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    return np.array([[1.0, sf * st / ct, cf * st / ct], [0.0, cf, -sf],
                     [0.0, sf / ct, cf / ct]])


def coriolis_of_mass(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(ν) of a 6 × 6 mass matrix (Fossen 2021, ch. 3; symmetrized first)."""
    M = 0.5 * (M + M.T)
    a = M[0:3, 0:3] @ nu[0:3] + M[0:3, 3:6] @ nu[3:6]
    b = M[3:6, 0:3] @ nu[0:3] + M[3:6, 3:6] @ nu[3:6]
    C = np.zeros((6, 6))
    C[0:3, 3:6] = -skew(a)
    C[3:6, 0:3] = -skew(a)
    C[3:6, 3:6] = -skew(b)
    return C


class FullOtter:
    """The Otter of otter.py with a payload of `payload_kg` [kg] at (0.05, 0, −0.35) m."""

    L = 2.0  # length [m]
    B_PONTOON = 0.25  # beam of one pontoon [m]
    Y_PONTOON = 0.395  # propeller arm = pontoon centreline [m]

    def __init__(self, payload_kg: float = 25.0):
        m, mp = 55.0, float(payload_kg)
        self.m_total = m + mp
        self.mp = mp
        self.r_p = np.array([0.05, 0.0, -0.35])
        r_g = self.r_g = (m * np.array([0.2, 0.0, -0.2]) + mp * self.r_p) / (m + mp)
        self.H_g = transform_h(r_g)
        self.S_p = skew(self.r_p)
        L, B = self.L, 1.08
        S_g = skew(r_g)
        Ig_cg = m * np.diag([(0.4 * B) ** 2, (0.25 * L) ** 2, (0.25 * L) ** 2])
        self.Ig = Ig_cg - m * S_g @ S_g - mp * self.S_p @ self.S_p
        Cw, Cb = 0.75, 0.4
        nabla = (m + mp) / RHO
        self.T = nabla / (2 * Cb * self.B_PONTOON * L)  # draft [m]
        MRB_cg = np.zeros((6, 6))
        MRB_cg[0:3, 0:3] = (m + mp) * np.identity(3)
        MRB_cg[3:6, 3:6] = self.Ig
        MRB = self.H_g.T @ MRB_cg @ self.H_g
        self.MA = -np.diag([-0.1 * m, -1.5 * m, -1.0 * m, -0.2 * self.Ig[0, 0],
                            -0.8 * self.Ig[1, 1], -1.7 * self.Ig[2, 2]])
        self.M = MRB + self.MA
        self.Minv = np.linalg.inv(self.M)
        # Hydrostatics of the two pontoons (otter.py), moved from the centre of flotation.
        Aw = Cw * L * self.B_PONTOON
        I_T = (2 * (1 / 12) * L * self.B_PONTOON ** 3
               * (6 * Cw ** 3 / ((1 + Cw) * (1 + 2 * Cw))) + 2 * Aw * self.Y_PONTOON ** 2)
        I_L = 0.8 * 2 * (1 / 12) * self.B_PONTOON * L ** 3
        KB = (1 / 3) * (5 * self.T / 2 - 0.5 * nabla / (L * self.B_PONTOON))
        KG = self.T - r_g[2]
        GM_T = KB + I_T / nabla - KG
        GM_L = KB + I_L / nabla - KG
        G33 = RHO * G * 2 * Aw
        G44 = RHO * G * nabla * GM_T
        G55 = RHO * G * nabla * GM_L
        H_cf = transform_h(np.array([-0.2, 0.0, 0.0]))
        self.G = H_cf.T @ np.diag([0.0, 0.0, G33, G44, G55, 0.0]) @ H_cf
        w3, w4, w5 = (math.sqrt(g / self.M[i, i]) for i, g in ((2, G33), (3, G44), (4, G55)))
        U_max = 6 * 0.5144
        self.D = -np.diag([-24.4 * G / U_max, -self.M[1, 1] / 1.0,
                           -2 * 0.3 * w3 * self.M[2, 2], -2 * 0.2 * w4 * self.M[3, 3],
                           -2 * 0.4 * w5 * self.M[4, 4], -self.M[5, 5] / 1.0])
        self.cd_2d = float(np.interp(self.B_PONTOON / (2 * self.T), _HOERNER_B2T,
                                     _HOERNER_CD))
        # Strip positions of the cross-flow integral: -L/2 .. L/2, 21 strips of L/20.
        self._x_strips = -L / 2 + (L / 20) * np.arange(21)

    def cross_flow_drag(self, nu_r: np.ndarray) -> np.ndarray:
        """Sway force and yaw moment of the cross flow [N, N·m] (FRD), strip theory."""
        v, r = nu_r[1], nu_r[5]
        x = self._x_strips
        vx = v + x * r
        U = np.abs(vx) * vx
        k = 0.5 * 1026.0 * self.T * self.cd_2d * (self.L / 20)
        out = np.zeros(6)
        out[1] = -k * float(np.sum(U))
        out[5] = -k * float(np.sum(x * U))
        return out

    def propeller_wrench(self, thrust_left: float, thrust_right: float
                         ) -> tuple[float, float, float]:
        """(X, Y, N) [N, N, N·m] in FRD of the propeller thrusts [N] (left = port: otter.py's
        l1 = −0.395 m, l2 = +0.395 m)."""
        arm = self.Y_PONTOON
        return thrust_left + thrust_right, 0.0, arm * (thrust_left - thrust_right)

    def accelerations(self, eta: np.ndarray, nu: np.ndarray,
                      tau: tuple[float, float, float], current_ned: complex = 0j
                      ) -> np.ndarray:
        """ν̇ (FRD) for the state η, ν (NED / FRD) under the planar wrench tau = (X, Y, N)
        [N, N, N·m] at CO in FRD (propellers, wind), in a current of constant world velocity
        N + iE [m/s]."""
        psi = eta[5]
        c, s = math.cos(psi), math.sin(psi)
        u_c = current_ned.real * c + current_ned.imag * s
        v_c = -current_ned.real * s + current_ned.imag * c
        nu_c = np.array([u_c, v_c, 0.0, 0.0, 0.0, 0.0])
        dnu_c = np.array([nu[5] * v_c, -nu[5] * u_c, 0.0, 0.0, 0.0, 0.0])
        nu_r = nu - nu_c
        CRB_cg = np.zeros((6, 6))
        CRB_cg[0:3, 0:3] = self.m_total * skew(nu[3:6])
        CRB_cg[3:6, 3:6] = -skew(self.Ig @ nu[3:6])
        C = self.H_g.T @ CRB_cg @ self.H_g + coriolis_of_mass(self.MA, nu_r)
        R = rotation_zyx(eta[3], eta[4], psi)
        f_payload = R.T @ np.array([0.0, 0.0, self.mp * G])
        g0 = np.concatenate([f_payload, self.S_p @ f_payload])
        forces = np.array([tau[0], tau[1], 0.0, 0.0, 0.0, tau[2]])
        damp = -self.D @ nu_r
        damp[5] -= 10.0 * self.D[5, 5] * abs(nu_r[5]) * nu_r[5]
        total = forces + damp + self.cross_flow_drag(nu_r) - C @ nu_r - self.G @ eta + g0
        return dnu_c + self.Minv @ total

    @staticmethod
    def kinematics(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """η̇ = (R(Θ) ν₁, T(Θ) ν₂)."""
        return np.concatenate([rotation_zyx(eta[3], eta[4], eta[5]) @ nu[0:3],
                               euler_rates_zyx(eta[3], eta[4]) @ nu[3:6]])


def ned_of_enu(x: float, y: float, psi: float, u: float, v: float, r: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """(η, ν) in NED / FRD of a planar ENU / FLU state, level and at rest in heave."""
    return (np.array([y, x, 0.0, 0.0, 0.0, math.pi / 2 - psi]),
            np.array([u, -v, 0.0, 0.0, 0.0, -r]))


def enu_of_ned(eta: np.ndarray, nu: np.ndarray
               ) -> tuple[float, float, float, float, float, float]:
    """The planar ENU / FLU state (x, y, ψ, u, v, r) of (η, ν) in NED / FRD."""
    return (float(eta[1]), float(eta[0]), math.pi / 2 - float(eta[5]), float(nu[0]),
            -float(nu[1]), -float(nu[5]))


class FullOtterSimulator(VesselSimulator):
    """VesselSimulator whose hull is the full Otter: the same inputs (wrench or thrusts,
    propeller lag, limits), the same planar state (x, y, ψ, u, v, r) in ENU / FLU, read off
    the 6-DOF state after each RK4 step (heave, roll and pitch kept in `eta`, `nu`)."""

    def __init__(self, params, state, env=None, limits=None, t0: float = 0.0):
        super().__init__(params, state, env, limits, t0)
        self.otter = FullOtter(params.payload_kg)
        self.eta, self.nu = ned_of_enu(*self.state)

    def _nu_dot(self, t: float, y: np.ndarray, tau_u: float, tau_r: float) -> np.ndarray:
        eta, nu = y[:6], y[6:]
        wind = self.wind_at(t)  # world ENU, east + i north [N]
        psi = math.pi / 2 - eta[5]
        c, s = math.cos(psi), math.sin(psi)
        fu = wind.real * c + wind.imag * s  # FLU
        fv = -wind.real * s + wind.imag * c
        cur = self.env.current
        tau = (tau_u + fu, -fv, -tau_r)  # FRD
        return np.concatenate([self.otter.kinematics(eta, nu),
                               self.otter.accelerations(eta, nu, tau,
                                                        complex(cur.imag, cur.real))])

    def _rk4(self, taus: tuple, h: float):
        (tu0, tr0), (tu1, tr1), (tu2, tr2) = taus
        t, f = self.t, self._nu_dot
        y = np.concatenate([self.eta, self.nu])
        k1 = f(t, y, tu0, tr0)
        k2 = f(t + 0.5 * h, y + 0.5 * h * k1, tu1, tr1)
        k3 = f(t + 0.5 * h, y + 0.5 * h * k2, tu1, tr1)
        k4 = f(t + h, y + h * k3, tu2, tr2)
        y = y + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        self.eta, self.nu = y[:6], y[6:]
        self.state = enu_of_ned(self.eta, self.nu)
        self.t = t + h
        return self.state


def make_simulator(params, state, env=None, limits=None, t0: float = 0.0
                   ) -> VesselSimulator:
    """The plant `params.dynamics` names: the 3-DOF VesselSimulator or the full Otter."""
    if params.dynamics == "otter_6dof":
        return FullOtterSimulator(params, state, env, limits, t0)
    return VesselSimulator(params, state, env, limits, t0)
