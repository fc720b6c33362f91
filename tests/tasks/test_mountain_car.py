"""Tests of the Continuous Mountain Car task against gymnasium's MountainCarContinuous-v0."""

from __future__ import annotations

import numpy as np
import pytest

from mis_theory.tasks.mountain_car import SEED_MEAN_BOX, MountainCarContinuous

gym = pytest.importorskip("gymnasium")


def _gym_env():
    return gym.make("MountainCarContinuous-v0").unwrapped


def _open_loop_actions(rng: np.random.Generator, n: int, horizon: int) -> np.ndarray:
    """Random actions (also beyond the force bound +-1) and square waves that reach the goal."""
    acts = rng.uniform(-1.5, 1.5, size=(n, horizon))
    half = n // 2
    phase = rng.uniform(0.0, 6.0, size=(half, 1))
    acts[:half] = 1.2 * np.sign(np.sin(np.arange(horizon) / 17.0 + phase))
    return acts


def test_open_loop_matches_gymnasium_bit_for_bit():
    """Same start and actions: identical states, rewards and termination step by step."""
    task = MountainCarContinuous()
    rng = np.random.default_rng(12345)
    n, horizon = 16, 500
    acts = _open_loop_actions(rng, n, horizon)
    p0 = rng.uniform(-0.6, -0.4, size=n)
    states, rewards, alive = task.rollout_actions(acts, p0)
    env = _gym_env()
    n_terminated = 0
    for i in range(n):
        env.reset(seed=0)
        env.state = np.array([p0[i], 0.0])
        for h in range(horizon):
            assert alive[i, h]
            obs, r, term, trunc, _ = env.step(np.array([acts[i, h]]))
            assert obs[0] == states[i, h + 1, 0] and obs[1] == states[i, h + 1, 1], (i, h)
            assert r == rewards[i, h], (i, h, r, rewards[i, h])
            assert not trunc
            if term:
                n_terminated += 1
                assert h == horizon - 1 or not alive[i, h + 1]
                break
        else:
            assert alive[i].all()
    # the square waves pump energy and must reach the goal, so termination is exercised
    assert n_terminated >= n // 2


def test_closed_loop_linear_policy_matches_gymnasium():
    """The linear controller fed gymnasium's float32 observations gives the same return."""
    task = MountainCarContinuous()
    rng = np.random.default_rng(7)
    lo = np.array([b[0] for b in SEED_MEAN_BOX])
    hi = np.array([b[1] for b in SEED_MEAN_BOX])
    thetas = rng.uniform(lo, hi, size=(12, 2))
    p0 = rng.uniform(-0.6, -0.4, size=12)
    ours, lengths = task.simulate(thetas, rng, start_positions=p0, return_lengths=True)
    env = _gym_env()
    reached = 0
    for i in range(len(thetas)):
        env.reset(seed=0)
        env.state = np.array([p0[i], 0.0])
        obs = env.state.astype(np.float32)
        total, steps = 0.0, 0
        for _ in range(task.horizon):
            a = float(np.clip(thetas[i] @ obs.astype(np.float64), -1.0, 1.0))
            obs, r, term, _, _ = env.step(np.array([a]))
            total += r
            steps += 1
            if term:
                reached += 1
                break
        assert steps == lengths[i]
        assert total == pytest.approx(ours[i], rel=0, abs=1e-9)
    assert 0 < reached < len(thetas)  # both outcomes occur in the sample


def test_numpy_and_compiled_simulators_agree():
    task = MountainCarContinuous()
    rng = np.random.default_rng(3)
    thetas = np.column_stack([rng.uniform(-1, 1, 400), rng.uniform(0, 20, 400)])
    p0 = rng.uniform(-0.6, -0.4, size=400)
    a = task.simulate(thetas, rng, start_positions=p0)
    b = task.simulate_numpy(thetas, rng, start_positions=p0)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    t64 = MountainCarContinuous(gymnasium_float32=False)
    np.testing.assert_allclose(
        t64.simulate(thetas, rng, start_positions=p0),
        t64.simulate_numpy(thetas, rng, start_positions=p0),
        rtol=0,
        atol=1e-9,
    )


def test_zero_policy_has_zero_return_and_never_terminates():
    """With no throttle the car oscillates in the valley: return 0, full horizon."""
    task = MountainCarContinuous()
    ret, lengths = task.simulate(np.zeros((5, 2)), np.random.default_rng(0), return_lengths=True)
    np.testing.assert_array_equal(ret, 0.0)
    np.testing.assert_array_equal(lengths, task.horizon)


def test_energy_pumping_policy_reaches_goal_and_action_cost_scaling():
    """a = clip(20 v) pumps energy; return = 100 - c * sum a^2, linear in the cost c."""
    rng = np.random.default_rng(1)
    p0 = rng.uniform(-0.6, -0.4, size=8)
    theta = np.tile([0.0, 20.0], (8, 1))
    r01, l01 = MountainCarContinuous(action_cost=0.1).simulate(
        theta, rng, start_positions=p0, return_lengths=True
    )
    r1, l1 = MountainCarContinuous(action_cost=1.0).simulate(
        theta, rng, start_positions=p0, return_lengths=True
    )
    np.testing.assert_array_equal(l01, l1)
    assert np.all(l01 < 500)
    # cost part scales by 10 exactly (up to rounding): 100 - r1 = 10 (100 - r01)
    np.testing.assert_allclose(100.0 - r1, 10.0 * (100.0 - r01), rtol=1e-12)
    assert np.all(r01 > 80)


def test_seed_reported_returns_need_gymnasium_action_cost():
    """Evidence for the default c = 0.1.

    The seed reports PGPE's average return 88.0 with the hyperpolicy std diag(0.15, 3). On a
    21 x 21 grid of means over the box, the best Monte-Carlo average (20 episodes each,
    gains drawn from the hyperpolicy) is about 70 with c = 1 (the seed's literal wording)
    and about 96 with c = 0.1 (gymnasium), so only c = 0.1 is compatible with the seed.
    The margins (18 and 8 return units) are many standard errors (< 3) of the maximum.
    """
    rng = np.random.default_rng(0)
    g1, g2 = np.meshgrid(np.linspace(-1, 1, 21), np.linspace(0, 20, 21))
    mu = np.column_stack([g1.ravel(), g2.ravel()])
    m = 20
    best = {}
    for c in (0.1, 1.0):
        thetas = np.repeat(mu, m, axis=0) + rng.normal(size=(len(mu) * m, 2)) * [0.15, 3.0]
        ret = MountainCarContinuous(action_cost=c).simulate(thetas, rng)
        best[c] = ret.reshape(len(mu), m).mean(axis=1).max()
    assert best[1.0] < 88.0 < best[0.1]


def test_payoff_in_unit_interval_and_bounds():
    task = MountainCarContinuous()
    assert task.return_bounds == (-50.0, 100.0)
    rng = np.random.default_rng(11)
    thetas = rng.normal([0.0, 10.0], [3.0, 30.0], size=(300, 2))
    p = task.sample_payoffs(thetas, rng)
    assert np.all((p >= 0) & (p <= 1))
    np.testing.assert_allclose(task.raw_from_payoff(task.payoff([-50.0, 100.0])), [-50.0, 100.0])
    disc = MountainCarContinuous(gamma=0.9, horizon=10)
    assert disc.return_bounds[0] == pytest.approx(-0.1 * sum(0.9**h for h in range(10)))
    with pytest.raises(ValueError, match="clip_actions"):
        MountainCarContinuous(clip_actions=False).payoff([0.0])


def test_reproducible_by_seed():
    task = MountainCarContinuous()
    th = np.array([[-0.3, 12.0], [0.5, 3.0]])
    a = task.simulate(th, np.random.default_rng(99))
    b = task.simulate(th, np.random.default_rng(99))
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"horizon": 0}, "horizon"),
        ({"gamma": 1.5}, "gamma"),
        ({"action_cost": -1.0}, "action_cost"),
        ({"start_low": 0.5, "start_high": 0.5}, "start range"),
    ],
)
def test_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MountainCarContinuous(**kwargs)


def test_theta_shape_validation():
    task = MountainCarContinuous()
    with pytest.raises(ValueError, match="thetas"):
        task.simulate(np.zeros((3, 4)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="NaN"):
        task.simulate(np.array([np.nan, 0.0]), np.random.default_rng(0))


def test_cli_mountain_car_small_run_reproducible_and_resumes(tmp_path):
    """`mis-theory mountain-car` end to end (tiny horizon, serial): outputs, resume, seeds."""
    import json

    from mis_theory.cli import main

    argv = ["mountain-car", "--horizon", "40", "--runs", "2", "--backend", "serial",
            "--agents", "optimist2,pgpe,pbpois,hoo", "--pgpe-lr", "1.0", "--batch-size", "5",
            "--quiet", "--no-figures", "--json"]  # fmt: skip
    out1, out2 = tmp_path / "a", tmp_path / "b"
    assert main([*argv, "--out", str(out1)]) == 0
    assert main([*argv, "--out", str(out2)]) == 0
    r1 = json.loads((out1 / "control.json").read_text())
    r2 = json.loads((out2 / "control.json").read_text())
    assert r1["agents"].keys() == {"optimist2", "pgpe", "pbpois", "hoo"}
    for a in r1["agents"]:
        assert r1["agents"][a]["average_return"] == r2["agents"][a]["average_return"]
        lo, hi = -50.0, 100.0
        assert lo <= r1["agents"][a]["average_return"]["mean"] <= hi
    assert (out1 / "returns.csv").read_text() == (out2 / "returns.csv").read_text()
    # re-running resumes every run from the checkpoints
    assert main([*argv, "--out", str(out1)]) == 0
    assert main(["mountain-car", "--out", str(out1), "--horizon", "1"]) == 2
