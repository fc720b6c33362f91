"""Tests of the cart-pole swing-up task (seed Sec. 5.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from mis_theory.tasks.cartpole import SEED_MEAN_BOX, CartPoleSwingUp


def test_equations_of_motion_match_sympy_lagrangian():
    """Accelerations equal those derived symbolically from the Lagrangian (Euler-Lagrange)."""
    t = sp.symbols("t")
    M, m, l, inertia, g, F = sp.symbols("M m l I g F", positive=True)
    u, phi = sp.Function("u")(t), sp.Function("phi")(t)
    x_com = u - l * sp.sin(phi)
    y_com = l * sp.cos(phi)
    kinetic = (
        sp.Rational(1, 2) * M * u.diff(t) ** 2
        + sp.Rational(1, 2) * m * (x_com.diff(t) ** 2 + y_com.diff(t) ** 2)
        + sp.Rational(1, 2) * inertia * phi.diff(t) ** 2
    )
    lag = kinetic - m * g * y_com
    eqs = [sp.Eq(lag.diff(q.diff(t)).diff(t) - lag.diff(q), gen) for q, gen in ((u, F), (phi, 0))]
    sol = sp.solve(eqs, [u.diff(t, 2), phi.diff(t, 2)], dict=True)[0]
    task = CartPoleSwingUp()
    rng = np.random.default_rng(0)
    for _ in range(20):
        ph, dph, f = rng.uniform(-4, 4), rng.uniform(-8, 8), rng.uniform(-10, 10)
        subs = {
            M: task.cart_mass,
            m: task.pole_mass,
            l: task.half_length,
            inertia: task.inertia,
            g: task.gravity,
            F: f,
        }
        values = {phi: ph, phi.diff(t): dph}
        ddu_ref = float(sol[u.diff(t, 2)].subs(subs).subs(phi.diff(t), dph).subs(phi, ph))
        ddp_ref = float(sol[phi.diff(t, 2)].subs(subs).subs(phi.diff(t), dph).subs(phi, ph))
        ddu, ddp = task.accelerations(values[phi], values[phi.diff(t)], f)
        assert ddu == pytest.approx(ddu_ref, rel=1e-12, abs=1e-12)
        assert ddp == pytest.approx(ddp_ref, rel=1e-12, abs=1e-12)


def test_thin_rod_reduces_to_florian_corrected_equations():
    """With I = m l^2 / 3 (w = 0) and theta = -phi: Florian (2007) eqs. without friction."""
    task = CartPoleSwingUp(pole_width=0.0)
    mc, mp, l, g = task.cart_mass, task.pole_mass, task.half_length, task.gravity
    rng = np.random.default_rng(1)
    th, dth, f = rng.uniform(-4, 4, 50), rng.uniform(-8, 8, 50), rng.uniform(-10, 10, 50)
    # Florian (2007), eq. (23)-(24) with mu_c = mu_p = 0 (theta clockwise from upright):
    tot = mc + mp
    ddth = (g * np.sin(th) + np.cos(th) * (-f - mp * l * dth**2 * np.sin(th)) / tot) / (
        l * (4.0 / 3.0 - mp * np.cos(th) ** 2 / tot)
    )
    ddx = (f + mp * l * (dth**2 * np.sin(th) - ddth * np.cos(th))) / tot
    ddu, ddphi = task.accelerations(-th, -dth, f)
    np.testing.assert_allclose(ddu, ddx, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ddphi, -ddth, rtol=1e-12, atol=1e-12)


def test_pole_at_rest_hanging_down_stays_down():
    """u = u' = phi' = 0, phi = pi, F = 0: equilibrium, reward cos(pi) = -1 each step."""
    task = CartPoleSwingUp()
    ret, lengths = task.simulate(
        np.zeros((1, 4)),
        np.random.default_rng(0),
        start_states=[[0.0, 0.0, math.pi, 0.0]],
        return_lengths=True,
    )
    assert lengths[0] == task.horizon
    assert ret[0] == pytest.approx(-sum(task.gamma**h for h in range(task.horizon)), rel=1e-9)


def test_energy_is_nearly_conserved_without_force():
    """Free swing with a small step: mechanical energy drifts by < 1e-3 relative over 2 s."""
    task = CartPoleSwingUp(dt=1e-4)
    mc, mp, l, j, g = task.cart_mass, task.pole_mass, task.half_length, task.inertia, task.gravity
    u, du, phi, dphi = 0.0, 0.3, 2.0, 1.0

    def energy(du, phi, dphi):
        return (0.5 * (mc + mp) * du**2 - mp * l * math.cos(phi) * du * dphi
                + 0.5 * (j + mp * l * l) * dphi**2 + mp * g * l * math.cos(phi))  # fmt: skip

    e0 = energy(du, phi, dphi)
    for _ in range(20000):
        ddu, ddp = task.accelerations(phi, dphi, 0.0)
        du, dphi = du + task.dt * float(ddu), dphi + task.dt * float(ddp)
        u, phi = u + task.dt * du, phi + task.dt * dphi
    assert abs(energy(du, phi, dphi) - e0) < 1e-3 * max(1.0, abs(e0))


def test_leaving_the_track_terminates_with_penalty():
    """Positive feedback on the cart velocity drives it off the track: -100, episode ends."""
    task = CartPoleSwingUp()
    s0 = [[0.0, 1.0, math.pi, 0.0]]
    ret, lengths = task.simulate([[0.0, 10.0, 0.0, 0.0]], np.random.default_rng(0),
                                 start_states=s0, return_lengths=True)  # fmt: skip
    assert lengths[0] < 60
    lo, hi = task.return_bounds
    assert lo <= ret[0] <= hi
    # without termination the penalty keeps accruing
    no_term = CartPoleSwingUp(terminate=False)
    ret2, l2 = no_term.simulate([[0.0, 10.0, 0.0, 0.0]], np.random.default_rng(0),
                                start_states=s0, return_lengths=True)  # fmt: skip
    assert l2[0] == 500 and ret2[0] < -50 * (1 - 0.99 ** (500 - lengths[0])) / 0.01


def test_return_bounds():
    task = CartPoleSwingUp()
    lo, hi = task.return_bounds
    assert hi == pytest.approx((1 - 0.99**500) / 0.01)
    assert lo == pytest.approx(-100.0, abs=1e-9)  # 1/(1-gamma) = 100 = |fall_reward|
    # brute force over the fall step for another gamma
    t2 = CartPoleSwingUp(gamma=0.9, horizon=50)
    brute = min(
        [-sum(0.9**k for k in range(h)) - 100 * 0.9**h for h in range(50)]
        + [-sum(0.9**k for k in range(50))]
    )
    assert t2.return_bounds[0] == pytest.approx(brute)
    rng = np.random.default_rng(3)
    thetas = rng.uniform(-0.2, 0.2, size=(500, 4)) * 20
    p = task.sample_payoffs(thetas, rng)
    assert np.all((p >= 0) & (p <= 1))


def test_numpy_and_compiled_agree():
    task = CartPoleSwingUp()
    rng = np.random.default_rng(4)
    lo = np.array([b[0] for b in SEED_MEAN_BOX])
    thetas = rng.uniform(lo * 10, -lo * 10, size=(200, 4))
    s0 = task.sample_starts(200, rng)
    a = task.simulate(thetas, rng, start_states=s0)
    b = task.simulate_numpy(thetas, rng, start_states=s0)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_start_distribution_and_reproducibility():
    task = CartPoleSwingUp()
    s = task.sample_starts(20000, np.random.default_rng(5))
    assert np.all(s.min(axis=0) >= [-1, -2, math.pi - 1, -3])
    assert np.all(s.max(axis=0) <= [1, 2, math.pi + 1, 3])
    th = np.full((3, 4), 0.1)
    np.testing.assert_array_equal(task.simulate(th, np.random.default_rng(9)),
                                  task.simulate(th, np.random.default_rng(9)))  # fmt: skip


def test_validation():
    with pytest.raises(ValueError, match="gamma"):
        CartPoleSwingUp(gamma=2.0)
    with pytest.raises(ValueError, match="fall_reward"):
        CartPoleSwingUp(fall_reward=5.0)
    with pytest.raises(ValueError, match="thetas"):
        CartPoleSwingUp().simulate(np.zeros((2, 3)), np.random.default_rng(0))


def test_cli_cartpole_records_bonus_and_estimate(tmp_path):
    """`mis-theory cartpole` end to end: OPTIMIST2's bonus at sigma = 0.001 is infinite for
    almost every selected arm (never-played grid points share no information)."""
    import json

    from mis_theory.cli import main

    out = tmp_path / "cp"
    argv = ["cartpole", "--horizon", "30", "--runs", "1", "--backend", "serial",
            "--quiet", "--no-figures", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    report = json.loads((out / "control.json").read_text())
    bonus = report["bonus_vs_estimate"]
    assert bonus["iterations"] == 29
    assert bonus["fraction_bonus_infinite"] > 0.5
    assert bonus["fraction_bonus_exceeds_payoff_bound"] == 1.0
    assert -100.0 <= report["agents"]["optimist2"]["average_return"]["mean"] <= 100.0
