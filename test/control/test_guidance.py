"""Guidance: control laws, saturation consistency, convergence of F̂ on a double integrator."""

import math

import pytest

from heol_usv_ros.control.controller import controller_from_dict, make_guidance, update_guidance
from heol_usv_ros.control.flatness import heading_of, surge_of
from heol_usv_ros.control.guidance import FlatnessGuidance, GuidanceParams
from heol_usv_ros.control.laws import IpdParams, make_law
from heol_usv_ros.declare import NO_LIMIT
from heol_usv_ros.validation import ConfigError


def _state_from(zeta: complex, vel: complex, psi: float):
    # Body velocities that give world velocity `vel` at heading ψ.
    body = vel * complex(math.cos(psi), -math.sin(psi))
    return zeta.real, zeta.imag, psi, body.real, body.imag


def test_pd_law_is_flatness_plus_pd():
    g = make_guidance("pd", beta=10.0, Kp=1.0, Kd=2.0)
    x, y, psi, u, v = _state_from(1 + 2j, 0.5 - 0.1j, 0.3)
    cmd = g.step(0.0, x, y, psi, u, v, 3 + 1j, 1 + 0j, 0.2j)
    e = (3 + 1j) - (1 + 2j)
    e_dot = (1 + 0j) - (0.5 - 0.1j)
    w = 0.2j + e + 2 * e_dot
    assert abs(cmd.w - w) < 1e-12 and cmd.F_hat == 0
    q = w + 10 * (1 + 0j)
    assert cmd.psi_ref == pytest.approx(heading_of(q))
    assert cmd.F_u == pytest.approx(surge_of(q, psi))  # projection on the measured heading


@pytest.mark.parametrize("law", ["heol", "heol-riachy"])
def test_estimate_converges_to_a_constant_disturbance_on_a_double_integrator(law):
    # ζ̈ = w + F exactly (ZOH), the vessel heading aligned with ψ* (ideal autopilot).
    F = 0.5 - 50j
    h = 0.01
    g = make_guidance(law)
    zeta, vel, psi = 0 + 10j, 0j, 0.0
    for k in range(3000):
        t = k * h
        ref_p, ref_v = complex(2 * t, 0), 2 + 0j
        cmd = g.step(t, *_state_from(zeta, vel, psi), ref_p, ref_v, 0j)
        psi = cmd.psi_ref
        acc = cmd.F_u * complex(math.cos(psi), math.sin(psi)) - 10.0 * vel + F
        zeta += h * vel + 0.5 * h * h * acc
        vel += h * acc
    assert abs(cmd.F_hat - F) < 1e-3
    assert abs(cmd.error) < 1e-4


def test_saturation_scales_w_along_q():
    g = make_guidance("pd", surge_force_max=5.0, m_u=2.0)  # F_u <= 2.5 m/s²
    p = g.params
    x, y, psi, u, v = _state_from(0j, 0j, 0.2)
    cmd = g.step(0.0, x, y, psi, u, v, 100 + 50j, 0j, 0j)
    unsat_q = 1.0 * (100 + 50j)  # Kp e, no velocity
    assert cmd.saturated
    assert cmd.F_u == pytest.approx(2.5) and cmd.tau_u == pytest.approx(5.0)
    assert cmd.psi_ref == pytest.approx(heading_of(unsat_q))  # direction unchanged
    q_applied = cmd.w + p.beta * 0j
    assert surge_of(q_applied, psi) == pytest.approx(cmd.F_u, rel=1e-12)
    assert abs(q_applied.imag * unsat_q.real - q_applied.real * unsat_q.imag) < 1e-9



@pytest.mark.parametrize("astern, v_ref, a_ref, F_u", [
    (math.inf, 1.0, 0.0, -0.9),   # SPEC: q projected on the heading, astern as it comes
    (0.05, 1.0, 0.0, 0.0),        # under way: no thrust astern, the heading still turns to q
    (0.05, 0.0, 0.1, 0.0),        # at rest but starting (0 + 1 s x 0.1 m/s^2): under way
    (math.inf, 0.0, 0.1, -0.9),   # the same, SPEC
    (0.05, 0.04, 0.01, -0.986),   # holding (0.04 + 0.01 <= 0.05): astern allowed
    (0.0, 0.0, 0.0, -1.0),        # a reference at rest: astern allowed even at 0
])
def test_astern_only_while_the_reference_holds(astern, v_ref, a_ref, F_u):
    # PD (Kp 1, Kd 2), beta 0.1, psi = 0: the boat 1 m ahead of its reference, at its
    # velocity (e = -1, e_dot = 0): q = a_ref - 1 + beta v_ref along x, aft of the heading.
    g = make_guidance("pd", beta=0.1, surge_force_min=-100.0, astern_below_mps=astern)
    x, y, psi, u, v = _state_from(1 + 0j, complex(v_ref), 0.0)
    cmd = g.step(0.0, x, y, psi, u, v, 0j, complex(v_ref), complex(a_ref))
    q = a_ref - 1.0 + 0.1 * v_ref
    assert cmd.F_u == pytest.approx(F_u, abs=1e-12)
    assert cmd.F_u == pytest.approx(q if F_u != 0.0 else 0.0, abs=1e-12)
    assert cmd.saturated == (F_u == 0.0)
    # Held at 0 by the astern rule, not at surge_force_min (-100 N): named as such.
    assert cmd.astern_withheld == (F_u == 0.0)
    assert cmd.psi_ref == pytest.approx(heading_of(complex(q)))  # turns toward q either way
    # The estimator is told the input applied: F_u e^{i psi} - beta v_ref.
    assert cmd.w == pytest.approx(complex(cmd.F_u) - 0.1 * v_ref, abs=1e-12)


@pytest.mark.parametrize("astern", [math.inf, 0.05])
def test_at_surge_force_min_the_limit_is_the_vessels_not_the_astern_rule(astern):
    # q = -1 m/s^2 astern of a boat at rest 1 m ahead of a reference at rest (astern
    # allowed by both rules; m_u 1 kg): held at surge_force_min (-0.5 N), not withheld.
    g = make_guidance("pd", beta=0.1, surge_force_min=-0.5, astern_below_mps=astern)
    x, y, psi, u, v = _state_from(1 + 0j, 0j, 0.0)
    cmd = g.step(0.0, x, y, psi, u, v, 0j, 0j, 0j)
    assert cmd.tau_u == pytest.approx(-0.5) and cmd.saturated and not cmd.astern_withheld


def test_astern_below_mps_must_be_a_non_negative_speed():
    with pytest.raises(ConfigError, match="astern_below_mps"):
        GuidanceParams(astern_below_mps=-0.1).validated()
    with pytest.raises(ConfigError, match="astern_below_mps"):
        GuidanceParams(astern_below_mps=float("nan")).validated()

def test_riachy_disturbance_matches_plain_ipd_in_steady_state():
    # With the window full, both laws report the same F̂ up to the small dynamics of ė.
    res = {}
    for law in ("heol", "heol-riachy"):
        test = make_guidance(law)
        zeta, vel, psi, h = 0j, 0j, 0.0, 0.01
        for k in range(2000):
            t = k * h
            cmd = test.step(t, *_state_from(zeta, vel, psi), complex(t, 0), 1 + 0j, 0j)
            psi = cmd.psi_ref
            acc = cmd.F_u * complex(math.cos(psi), math.sin(psi)) - 10.0 * vel - 20j
            zeta += h * vel + 0.5 * h * h * acc
            vel += h * acc
        res[law] = cmd.F_hat
    assert abs(res["heol"] - res["heol-riachy"]) < 1e-3


@pytest.mark.parametrize("data,msg", [
    ({"Kp": 0.0}, "Hurwitz"),
    ({"Kp": -1.0}, "Kp: -1.0 is outside its declared range"),
    ({"Kd": 0.0}, "Hurwitz"),
    ({"window_s": 0.01}, "even"),
    ({"window_s": 0.015}, "whole number"),
    ({"Kp_pid": 1.0, "Kd_pid": 1.0, "Ki_pid": 2.0}, "Hurwitz"),
    ({"m_u": 0.0}, "m_u"),
    ({"law": "mpc"}, "law"),
    ({"gain": 3}, "gain"),
    ({"Kp": "big"}, "Kp"),
])
def test_invalid_params_are_refused_with_the_key(data, msg):
    with pytest.raises(ConfigError, match=msg) as exc:
        controller_from_dict(data)
    assert str(exc.value).startswith("controller.") and "\n" not in str(exc.value)


def test_runtime_update_keeps_window_unless_taps_change():
    g = make_guidance()
    for k in range(20):
        g.step(k * 0.01, 0, 0, 0, 0, 0, 0j, 0j, 0j)
    update_guidance(g, {"Kp": 2.0})
    assert g.law.estimator.full
    update_guidance(g, {"window_s": 0.2})
    assert not g.law.estimator.full and g.law.estimator.n == 20
    with pytest.raises(ConfigError):
        update_guidance(g, {"Kd": -1.0})
    assert g.law.params.Kd == 2.0


def test_actuator_lag_feeds_the_estimator_what_a_lagged_actuator_delivers():
    # A double integrator whose input goes through a first-order lag τ: with the lag in
    # the estimator, F̂ equals the true constant disturbance; without it, F̂ is off while
    # w changes.
    import math

    tau, h, F = 0.1, 0.01, complex(0.3, -0.2)
    out = {}
    for lag in (0.0, tau):
        # β at the bottom of its declared range (> 0, issue 20): the plant takes w itself,
        # which β does not change (it enters q = w + β v only).
        g = FlatnessGuidance(GuidanceParams(beta=1e-4, actuator_lag_s=lag),
                             make_law("heol", IpdParams(), 0.01))
        pos, vel, w_act = 0j, 0j, 0j
        errs = []
        for k in range(3000):
            t = k * h
            ref = complex(math.sin(0.5 * t), 0.2 * t)
            ref_v = complex(0.5 * math.cos(0.5 * t), 0.2)
            ref_a = complex(-0.25 * math.sin(0.5 * t), 0.0)
            cmd = g.step(t, pos.real, pos.imag, 0.0, vel.real, vel.imag, ref, ref_v, ref_a)
            # Exact lag of the ZOH command over the period, then exact double integration.
            for _ in range(20):
                w_act += (cmd.w - w_act) * (1 - math.exp(-h / 20 / tau))
                acc = w_act + F
                pos += vel * h / 20 + 0.5 * acc * (h / 20) ** 2
                vel += acc * h / 20
            if t > 10:
                errs.append(abs(cmd.F_hat - F))
        out[lag] = max(errs)
    assert out[tau] < 0.01 * abs(F)  # the lagged input is what the vessel got
    assert out[0.0] > 3 * out[tau]


def _hovercraft_under(g, F: complex, h: float, steps: int = 1000):
    """The hovercraft (β = 10) tracking x* = 2t from 10 m off under a constant disturbance
    F, with the guidance g; the last command."""
    zeta, vel, psi = 0 + 10j, 0j, 0.0
    for k in range(steps):
        t = k * h
        cmd = g.step(t, *_state_from(zeta, vel, psi), complex(2 * t, 0), 2 + 0j, 0j)
        psi = cmd.psi_ref
        acc = cmd.F_u * complex(math.cos(psi), math.sin(psi)) - 10.0 * vel + F
        zeta += h * vel + 0.5 * h * h * acc
        vel += h * acc
    return cmd


def test_fhat_max_bounds_the_estimate_keeping_its_direction():
    # The double integrator above with F larger than the declared bound: F̂ stops at the
    # bound, along the estimate, and the law counts the samples it bounded.
    F, bound, h = 3.0 - 4.0j, 2.0, 0.01
    g = make_guidance("heol", fhat_max=bound)
    cmd = _hovercraft_under(g, F, h)
    assert abs(cmd.F_hat) == pytest.approx(bound, rel=1e-12)
    raw = g.law.estimator.F_hat  # what the estimator itself says, unbounded
    assert abs(raw) > bound and abs(cmd.F_hat - raw * bound / abs(raw)) < 1e-12
    assert g.law.bounded > 500
    with pytest.raises(ConfigError, match="fhat_max"):
        make_guidance("heol", fhat_max=0.0)


def test_within_the_heading_reach_the_estimator_is_told_w_as_computed():
    # heading_reach_rad never reached: every command bit for bit the same as without it.
    kw = dict(m_u=85.5, beta=0.9, estimator="velocity", window_s=0.3)
    a, b = make_guidance("heol", **kw), make_guidance("heol", heading_reach_rad=0.5, **kw)
    zeta, vel, psi = 0j, 1.0 + 0j, 0.0
    largest = 0.0
    for k in range(300):
        t = 0.01 * k
        ref = (complex(t, 0.2), 1.0 + 0j, 0j)
        ca = a.step(t, *_state_from(zeta, vel, psi), *ref)
        cb = b.step(t, *_state_from(zeta, vel, psi), *ref)
        assert ca == cb
        largest = max(largest, abs(ca.psi_ref - psi))
        psi = 0.7 * ca.psi_ref  # lags behind ψ*, within the reach
        assert abs(ca.psi_ref - psi) < 0.5
        acc = ca.F_u * complex(math.cos(psi), math.sin(psi)) - 0.9 * vel
        zeta, vel = zeta + 0.01 * vel + 0.5e-4 * acc, vel + 0.01 * acc
    assert largest > 0.05  # the heading did lag


def test_beyond_the_heading_reach_the_estimator_is_told_what_the_reachable_heading_gives():
    # The heading held 1 rad behind ψ* (a turn still to come), reach 0.3 rad: the input
    # the law is told (cmd.w) is q projected on ψ + 0.3 minus β v, and on a plant that
    # delivers exactly that plus d, F̂ is d to rounding: the turn is not a disturbance.
    from heol_usv_ros.control.flatness import flat_input_of

    d, beta, h, reach = complex(0.05, -0.02), 0.9, 0.01, 0.3
    g = make_guidance("heol", beta=beta, estimator="velocity", window_s=0.5,
                      velocity_feedforward="measured", heading_reach_rad=reach)
    zeta, vel, psi_ref = 0j, 1.0 + 0j, 0.0
    for k in range(300):
        t = k * h
        psi = psi_ref - 1.0
        cmd = g.step(t, *_state_from(zeta, vel, psi), complex(t, 2.0), 1.0 + 0j, 0j)
        psi_ref = cmd.psi_ref
        q = complex(cmd.F_u * math.cos(psi), cmd.F_u * math.sin(psi))  # projected on ψ
        if abs(cmd.psi_ref - psi) > reach + 1e-9 and k > 0:
            edge = psi + reach
            full_q = cmd.w + beta * vel  # what the law was told, plus β v
            told = flat_input_of(surge_of(full_q, edge), edge, vel, beta)
            assert cmd.w == pytest.approx(told, abs=1e-12)
            assert abs(q) > 0.0
        acc = cmd.w + d  # the plant delivers what the estimator was told, plus d
        zeta, vel = zeta + h * vel + 0.5 * h * h * acc, vel + h * acc
    assert cmd.F_hat == pytest.approx(d, abs=1e-9)


def test_fhat_stays_within_the_thrust_authority():
    # No fhat_max given: the bound is surge_force_max / m_u, the most the thrust can cancel.
    F, h = 3.0 - 4.0j, 0.01
    g = make_guidance("heol", m_u=2.0, surge_force_max=4.0)
    cmd = _hovercraft_under(g, F, h)
    assert abs(cmd.F_hat) == pytest.approx(2.0, rel=1e-12) and g.law.bounded > 500
    # No limit declared: NO_LIMIT / m_u (m_u = 1), far above any disturbance.
    assert make_guidance("heol").law.authority == NO_LIMIT


def test_a_reach_must_be_positive():
    with pytest.raises(ConfigError, match="heading_reach_rad"):
        make_guidance("heol", heading_reach_rad=0.0)


def test_the_heading_lead_adds_lead_times_the_turn_rate_of_q_and_changes_nothing_else():
    # On a circle at ω, on the reference and without an estimate, q = ζ̈* + β ζ̇* turns at
    # ω; differenced over a step h, TurnRate reads sin(ωh)/h (the chord's angle) exactly.
    R, omega, h, beta, lead = 20.0, 0.1, 0.01, 2.0, 0.7
    kw = dict(beta=beta, velocity_feedforward="reference")
    plain, led = make_guidance("pd", **kw), make_guidance("pd", heading_lead_s=lead, **kw)
    for k in range(50):
        t = k * h
        z = R * complex(math.cos(omega * t), math.sin(omega * t))
        v, a = 1j * omega * z, -omega**2 * z
        psi = math.atan2(v.imag, v.real)
        x, y, _, u, vv = _state_from(z, v, psi)
        c0 = plain.step(t, x, y, psi, u, vv, z, v, a)
        c1 = led.step(t, x, y, psi, u, vv, z, v, a)
        assert (c1.F_u, c1.w, c1.F_hat) == (c0.F_u, c0.w, c0.F_hat)
        expected = 0.0 if k == 0 else lead * math.sin(omega * h) / h
        assert c1.psi_ref - c0.psi_ref == pytest.approx(expected, abs=1e-12)


def test_the_heading_lead_is_bounded_and_refused_when_not_finite():
    from heol_usv_ros.control.guidance import LEAD_MAX_RAD

    g = make_guidance("pd", beta=1.0, heading_lead_s=10.0)
    cmds = []
    for k in range(3):  # q swings by ~90° per step: the lead would be ~1500 rad
        t = 0.01 * k
        ref = 1j ** k
        cmds.append(g.step(t, 0.0, 0.0, 0.0, 0.0, 0.0, 0j, ref, 0j))
    base = make_guidance("pd", beta=1.0)
    plain = [base.step(0.01 * k, 0.0, 0.0, 0.0, 0.0, 0.0, 0j, 1j ** k, 0j) for k in range(3)]
    for c, p in zip(cmds[1:], plain[1:]):
        assert abs(c.psi_ref - p.psi_ref) == pytest.approx(LEAD_MAX_RAD)
        assert c.lead_clipped and not p.lead_clipped  # reported, for /diagnostics
    assert not cmds[0].lead_clipped  # no turn rate yet: no lead
    with pytest.raises(ConfigError, match="heading_lead_s"):
        make_guidance("pd", heading_lead_s=float("inf"))
    with pytest.raises(ConfigError, match="heading_lead_s"):
        make_guidance("pd", heading_lead_s=-1.0)


@pytest.mark.parametrize("estimator", ["velocity", "position"])
def test_the_estimator_watches_the_centre_of_gravity(estimator):
    # A body whose CG follows a quadratic path while it turns with ψ(t) quadratic; base_link
    # sits d behind the CG. From base_link's odometry (position, body velocities, r) the
    # estimator must be handed the CG's own position and velocity, to rounding.
    d = 0.153
    g = make_guidance("heol", m_u=85.5, beta=0.9, estimator=estimator, window_s=0.3,
                      cg_x_m=d)
    seen = []
    command = g.law.command
    g.law.command = lambda t, zeta, zeta_dot, *rest: (seen.append((zeta, zeta_dot)),
                                                      command(t, zeta, zeta_dot, *rest))[1]
    for k in range(50):
        t = 0.01 * k
        zeta_g, vel_g = complex(1.0 + 0.5 * t + 0.1 * t * t, -2.0 + 0.3 * t * t), \
            complex(0.5 + 0.2 * t, 0.6 * t)
        psi, r = 0.3 + 0.4 * t + 0.25 * t * t, 0.4 + 0.5 * t
        lever = d * complex(math.cos(psi), math.sin(psi))
        zeta_b, vel_b = zeta_g - lever, vel_g - 1j * r * lever  # rigid body
        g.step(t, *_state_from(zeta_b, vel_b, psi), complex(t, 0.0), 1.0 + 0j, 0j, r)
        assert seen[-1][0] == pytest.approx(zeta_g, abs=1e-12)
        assert seen[-1][1] == pytest.approx(vel_g, abs=1e-12)


def test_a_cg_at_base_link_changes_nothing_and_a_far_one_is_refused():
    kw = dict(m_u=85.5, beta=0.9, estimator="velocity", window_s=0.3)
    a, b = make_guidance("heol", **kw), make_guidance("heol", cg_x_m=0.0, **kw)
    zeta, vel, psi = 0j, 1.0 + 0j, 0.0
    for k in range(100):
        t = 0.01 * k
        ref = (complex(t, 0.2), 1.0 + 0j, 0j)
        assert a.step(t, *_state_from(zeta, vel, psi), *ref, 0.1) == \
            b.step(t, *_state_from(zeta, vel, psi), *ref, 0.1)
        zeta, psi = zeta + 0.01 * vel, psi + 0.001
    for bad in (11.0, math.nan, math.inf):
        with pytest.raises(ConfigError, match="cg_x_m"):
            make_guidance("heol", cg_x_m=bad, **kw)


@pytest.mark.parametrize("law", ["heol"])  # Riachy's variant holds its Ĝ; its F̂ has ė in it
def test_fhat_is_held_while_the_heading_is_beyond_hold_beyond_rad_and_one_window_after(law):
    # ζ̈ = w + F exactly (ZOH): F̂ = F. Then, for 0.5 s, the heading is reported 2 rad off
    # ψ* (a turn the vessel has not made) and the disturbance changes: F̂ stays at its
    # value, to the bit, while the window goes on filling, and for one window after; then
    # it follows the estimator again, to the new disturbance.
    F1, F2, h = 0.3 - 0.2j, -0.1 + 0.4j, 0.01
    g = make_guidance(law, hold_beyond_rad=0.5 * math.pi)
    zeta, vel = 0j, 0j
    held_at, seen = None, []
    for k in range(1500):
        t = k * h
        off = 2.0 if 1000 <= k < 1050 else 0.0
        ref = complex(math.sin(0.5 * t), 0.2 * t)
        ref_v, ref_a = complex(0.5 * math.cos(0.5 * t), 0.2), complex(-0.25 * math.sin(0.5 * t))
        psi = heading_of(ref_a + 10.0 * ref_v) + off
        cmd = g.step(t, *_state_from(zeta, vel, psi), ref, ref_v, ref_a)
        if k == 999:
            assert cmd.F_hat == pytest.approx(F1, abs=1e-6) and not cmd.fhat_held
            held_at = cmd.F_hat
        if k >= 1001:
            seen.append((k, cmd.fhat_held, cmd.F_hat))
        acc = cmd.w + (F1 if k < 1000 else F2)
        zeta += h * vel + 0.5 * h * h * acc
        vel += h * acc
    window = round(g.law.window_s / h)
    during = [s for s in seen if s[0] <= 1049 + window]
    assert len(during) > 48 and all(held for _, held, _ in during)
    assert all(f == held_at for _, _, f in during)  # held to the bit
    after = [s for s in seen if s[0] > 1050 + window]
    assert after and not any(held for _, held, _ in after)
    assert after[-1][2] == pytest.approx(F2, abs=1e-6)


def test_without_hold_beyond_rad_fhat_is_never_held():
    # SPEC's law (hold_beyond_rad inf): a heading far off ψ* holds nothing.
    g = make_guidance("heol")
    assert g.params.hold_beyond_rad == math.inf
    for k in range(300):
        cmd = g.step(k * 0.01, *_state_from(0j, 0j, 3.0), complex(0.02 * k, 1.0), 2 + 0j, 0j)
        assert not cmd.fhat_held
    assert g.law.hold_until == -math.inf


def test_hold_beyond_rad_must_be_positive():
    with pytest.raises(ConfigError, match="hold_beyond_rad"):
        make_guidance("heol", hold_beyond_rad=0.0)
