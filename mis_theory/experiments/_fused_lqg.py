r"""One OPTIMIST run on the scalar LQG task as a single compiled loop (issue 12).

:func:`mis_theory.agents.base.run_agent` drives an agent one Python call at a time
(``select``, ``sample_theta``, the episode, ``update``): on the seed's LQG (K = 100,
T = 5000) the kernels of :mod:`mis_theory.agents._kernels` take about 0.3 s of a 0.7 s run,
the rest is interpreter overhead.  :func:`play_optimist_fused` runs the *same* steps inside one
numba function, on the agent's own buffers, and gives the same result bit for bit:

* the random numbers are drawn up front, in the order the Python loop draws them: one
  ``agent_rng.standard_normal(d)`` per step (one ``standard_normal(T * d)`` call gives the
  same stream) and, per episode, ``env_rng.random()`` then ``env_rng.standard_normal(H - 1)``
  (:meth:`mis_theory.tasks.lqg.LQG.sample_return`); none of them depends on the arm played;
* the episode (:func:`scalar_lqg_return`) is the scalar loop of ``LQG.sample_return`` with
  the same operations in the same order (no fused multiply-add: ``fastmath`` is off);
* selection and update call the very kernels the agent calls
  (:func:`~mis_theory.agents._kernels.index_terms`,
  :func:`~mis_theory.agents._kernels.optimist_select_lazy`,
  :func:`~mis_theory.agents._kernels.diag_gaussian_row`,
  :func:`~mis_theory.agents._kernels.optimist_add_sample`), with the per-step schedule
  :math:`\log(1/\delta_t)` of seed Theorem 4.4.1 taken from the agent's own table.

Every step the compiled loop cannot take exactly as the agent would (a finite bonus that
overflowed, issue 10; a buffer that must grow; a payoff outside ``[0, f_inf]``; a
non-finite parameter; an overflowing density ratio) is handed back: that one step goes
through the agent's Python methods (which handle it, or raise the same error as the plain
loop), and the compiled loop resumes at the next step.  ``tests/experiments`` checks the
equality with :func:`run_agent` on many configurations.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numba import njit

from mis_theory.agents._kernels import (
    diag_gaussian_row,
    finite_bonus_overflowed,
    index_terms,
    optimist_add_sample,
    optimist_select_lazy,
)

__all__ = ["fused_supported", "play_optimist_fused", "scalar_lqg_return"]

# lqg parameter vector of the kernels
_A, _B, _Q, _R, _SIG, _S_MAX, _U_MAX, _GAMMA, _LO, _HI, _COST_MAX, _H = range(12)


@njit(cache=True, fastmath=False)
def scalar_lqg_return(
    th: float, unit: float, noise: np.ndarray, p: np.ndarray
) -> float:  # pragma: no cover - compiled by numba
    """Raw return of one scalar LQG episode from its draws (``LQG.sample_return``'s loop).

    ``unit`` is the episode's ``rng.random()`` (start state ``lo + (hi - lo) * unit``),
    ``noise`` its ``H - 1`` standard normals, ``p`` the task constants (``_A``...``_H``).
    """
    s = p[_LO] + (p[_HI] - p[_LO]) * unit
    a, b, q, r = p[_A], p[_B], p[_Q], p[_R]
    sig, big_s, big_u, disc = p[_SIG], p[_S_MAX], p[_U_MAX], p[_GAMMA]
    horizon = int(p[_H])
    total = 0.0
    weight = 1.0
    last = horizon - 1
    for h in range(horizon):
        u = th * s
        if u > big_u:
            u = big_u
        elif u < -big_u:
            u = -big_u
        total += weight * (q * s * s + r * u * u)
        if h == last:
            break
        s = a * s + b * u + sig * noise[h]
        if s > big_s:
            s = big_s
        elif s < -big_s:
            s = -big_s
        weight *= disc
    return -total


@njit(cache=True, fastmath=False)
def _optimist_lqg_steps(
    t0: int,
    t1: int,
    dens_t: np.ndarray,
    phi_sum: np.ndarray,
    f: np.ndarray,
    scale: np.ndarray,
    counts_f: np.ndarray,
    counts: np.ndarray,
    log_s: np.ndarray,
    neg_div_t: np.ndarray,
    inv: np.ndarray,
    bb_base: np.ndarray,
    bb_slack: np.ndarray,
    state_thetas: np.ndarray,
    means: np.ndarray,
    stds: np.ndarray,
    inv_var: np.ndarray,
    log_norm: np.ndarray,
    row: np.ndarray,
    log_l: np.ndarray,
    floats: np.ndarray,
    ints: np.ndarray,
    z: np.ndarray,
    unit: np.ndarray,
    noise: np.ndarray,
    lqg: np.ndarray,
    arms_out: np.ndarray,
    payoffs_out: np.ndarray,
    thetas_out: np.ndarray,
) -> int:  # pragma: no cover - compiled by numba
    """Steps ``t0 <= t < t1`` of :class:`~mis_theory.agents.Optimist` on the scalar LQG.

    ``floats = [eps, c_f or bonus_constant, log(1/delta) or nan, f_inf, margin,
    max_log_ratio, max_seen]``; ``ints = [initial_arm, bb_from, n_evaluated, pending_arm,
    capacity]`` (``pending_arm``: the arm selected at the returned step, ``-1`` if none).
    Returns the first step not taken (``t1`` when all were).
    """
    eps = floats[0]
    c_known = floats[1]
    log_l_const = floats[2]
    f_inf = floats[3]
    margin = floats[4]
    max_log_ratio = floats[5]
    max_seen = floats[6] != 0.0
    capacity = ints[4]
    d = means.shape[1]
    theta = np.empty(d)
    top = 0.0  # max(f[:t]) (payoffs are >= 0, so 0 is the value before any sample)
    for k in range(t0):
        if f[k] > top:
            top = f[k]
    for t in range(t0, t1):
        ints[3] = -1
        if t >= capacity:
            return t
        if t == 0:
            arm = ints[0]
        else:
            c_f = top * c_known if max_seen else c_known
            m, bonus = index_terms(log_s, t, log_l[t - 1], eps, c_f)
            if log_l_const == log_l_const:  # threshold_delta == "constant"
                m = index_terms(log_s, t, log_l_const, eps, c_f)[0]
            if finite_bonus_overflowed(log_s, bonus):
                return t  # the agent ranks by the exact log index (issue 10)
            arm, n_eval = optimist_select_lazy(
                dens_t, inv, f, m, bonus, bb_base, bb_slack, ints[1], t, margin
            )
            ints[1] = t
            ints[2] += n_eval
        ints[3] = arm
        total = 0.0
        for i in range(d):
            theta[i] = means[arm, i] + z[t, i] * stds[arm, i]
            total += theta[i]
        if not np.isfinite(total):
            return t
        payoff = 1.0 + scalar_lqg_return(theta[0], unit[t], noise[t], lqg) / lqg[_COST_MAX]
        if not (np.isfinite(payoff) and 0.0 <= payoff <= f_inf):
            return t
        diag_gaussian_row(means, inv_var, log_norm, theta, row)
        bad = optimist_add_sample(
            dens_t,
            phi_sum,
            f,
            scale,
            counts_f,
            log_s,
            neg_div_t[arm],
            row,
            arm,
            t,
            payoff,
            inv,
            max_log_ratio,
        )
        if bad != -np.inf:
            return t
        counts[arm] += 1
        for i in range(d):
            state_thetas[t, i] = theta[i]
            thetas_out[t, i] = theta[i]
        arms_out[t] = arm
        payoffs_out[t] = payoff
        if payoff > top:
            top = payoff
        ints[3] = -1
    return t1


def fused_supported(agent: Any, task: Any) -> bool:
    """Whether :func:`play_optimist_fused` reproduces ``run_agent(agent, task...)`` exactly.

    The agent must be a fresh :class:`~mis_theory.agents.Optimist` with diagonal arms, the
    balance-heuristic estimator and the serial index, and the task a scalar
    :class:`~mis_theory.tasks.lqg.LQG` with a finite cost bound. ``MIS_THEORY_FUSED=0`` in
    the environment turns the fused loop off (the plain :func:`run_agent` loop is used).

    Examples
    --------
    >>> import numpy as np
    >>> from mis_theory.agents import Optimist, UCB1
    >>> from mis_theory.agents.optimist import diagonal_batch
    >>> from mis_theory.tasks.lqg import LQG
    >>> arms = diagonal_batch(np.array([[-0.9], [-0.5]]), np.full((2, 1), 0.01))
    >>> task = LQG.seed_1d()
    >>> fused_supported(Optimist(arms, f_inf=1.0), task), fused_supported(UCB1(arms), task)
    (True, False)
    """
    import os

    from mis_theory.agents.optimist import Optimist

    if os.environ.get("MIS_THEORY_FUSED", "1") == "0":
        return False
    return (
        type(agent) is Optimist
        and agent.t == 0
        and agent._means is not None
        and agent.estimator == "balance"
        and not agent.parallel
        and bool(getattr(task, "is_scalar", False))
        and math.isfinite(float(task.cost_max))
        and float(task.cost_max) > 0.0
        and int(task.horizon) >= 1
    )


def _draws(
    horizon: int,
    dim: int,
    ep_len: int,
    agent_rng: np.random.Generator,
    env_rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The run's random numbers, drawn in the order of the plain loop (see module doc)."""
    z = agent_rng.standard_normal(horizon * dim).reshape(horizon, dim)
    unit = np.empty(horizon)
    noise = np.empty((horizon, max(ep_len - 1, 1)))
    for e in range(horizon):
        unit[e] = env_rng.random()
        if ep_len > 1:
            env_rng.standard_normal(ep_len - 1, out=noise[e])
    return z, unit, noise


def play_optimist_fused(
    agent: Any,
    task: Any,
    horizon: int,
    agent_rng: np.random.Generator,
    env_rng: np.random.Generator,
) -> Any:
    """``run_agent(agent, lambda th, _: task.sample_payoff(th, env_rng), horizon, agent_rng)``.

    The same :class:`~mis_theory.agents.base.RunResult` (arms, payoffs, thetas, played means
    and stds) and the same final agent state, bit for bit, from one compiled loop; requires
    :func:`fused_supported`.

    Examples
    --------
    >>> import numpy as np
    >>> from mis_theory.agents import Optimist, run_agent
    >>> from mis_theory.agents.optimist import diagonal_batch
    >>> from mis_theory.tasks.lqg import LQG
    >>> arms = diagonal_batch(np.linspace(-1.2, -0.2, 6)[:, None], np.full((6, 1), 0.15**2))
    >>> task = LQG.seed_1d()
    >>> def run(fused):
    ...     agent = Optimist(arms, f_inf=1.0, horizon=300)
    ...     a_rng, e_rng = np.random.default_rng(1), np.random.default_rng(2)
    ...     if fused:
    ...         return play_optimist_fused(agent, task, 300, a_rng, e_rng)
    ...     return run_agent(agent, lambda th, _r: task.sample_payoff(th, e_rng), 300, a_rng)
    >>> a, b = run(True), run(False)
    >>> bool(np.array_equal(a.arms, b.arms) and np.array_equal(a.payoffs, b.payoffs))
    True
    """
    from mis_theory.agents.base import RunResult
    from mis_theory.agents.optimist import _BOUND_MARGIN, _MAX_LOG_RATIO

    if not fused_supported(agent, task):
        raise ValueError(
            "play_optimist_fused needs a fresh diagonal Optimist (balance estimator, serial) "
            "and a scalar LQG task with a finite cost bound; use run_agent otherwise"
        )
    if not isinstance(agent_rng, np.random.Generator) or not isinstance(
        env_rng, np.random.Generator
    ):
        raise TypeError("agent_rng and env_rng must be numpy.random.Generator objects")
    if isinstance(horizon, bool) or int(horizon) != horizon or int(horizon) < 1:
        raise ValueError(f"horizon must be a positive integer, got {horizon!r}")
    horizon = int(horizon)
    dim = int(agent._dim)
    ep_len = int(task.horizon)
    start = time.perf_counter()
    z, unit, noise = _draws(horizon, dim, ep_len, agent_rng, env_rng)
    lqg = np.array(
        [
            float(task.A[0, 0]),
            float(task.B[0, 0]),
            float(task.Q[0, 0]),
            float(task.R[0, 0]),
            float(task.noise_std[0]),
            float(task.state_bound[0]),
            float(task.action_bound[0]),
            float(task.gamma),
            float(task.s0_low[0]),
            float(task.s0_high[0]),
            float(task.cost_max),
            float(ep_len),
        ]
    )
    agent._log_l(horizon)  # the schedule table covers every step
    log_l = agent._log_l._table
    constant = agent.threshold_delta == "constant"
    floats = np.array(
        [
            agent.eps,
            agent.bonus_constant if agent.bonus_scale == "max_seen" else agent._c_f,
            -math.log(agent.delta) if constant else math.nan,
            agent.f_inf,
            _BOUND_MARGIN,
            _MAX_LOG_RATIO,
            1.0 if agent.bonus_scale == "max_seen" else 0.0,
        ]
    )
    arms_out = np.empty(horizon, dtype=np.int64)
    payoffs_out = np.empty(horizon)
    thetas_out = np.empty((horizon, dim))
    t = 0
    while t < horizon:
        s = agent._state
        ints = np.array([agent.initial_arm, agent._bb_from, 0, -1, s.capacity], dtype=np.int64)
        t_new = int(
            _optimist_lqg_steps(
                t, horizon, agent._dens_t, s.phi_sum, s.f, s.scale, agent._counts_f,
                agent.counts, agent._log_s, agent._neg_div_t, agent._inv, agent._bb_base,
                agent._bb_slack, s.thetas, agent._means, agent._stds, agent._inv_var,
                agent._log_norm, agent._row, log_l, floats, ints, z, unit, noise, lqg,
                arms_out, payoffs_out, thetas_out,
            )
        )  # fmt: skip
        # the agent's Python-side view of the steps the kernel took
        agent._hist_arms.extend(arms_out[t:t_new].tolist())
        agent._hist_payoffs.extend(payoffs_out[t:t_new].tolist())
        agent._bb_from = int(ints[1])
        agent.n_evaluated += int(ints[2])
        if t_new > t:
            agent._inv_t = t_new
        t = t_new
        if t >= horizon:
            break
        if int(ints[3]) >= 0:  # the kernel selected this step's arm, then handed it back
            agent._sel_t, agent._sel_arm = t, int(ints[3])
        # one step through the agent's own methods (handles the case, or raises like the loop)
        arm = int(agent.select())
        theta = agent._means[arm] + z[t] * agent._stds[arm]
        th = float(theta[0])
        if not math.isfinite(th):
            raise ValueError(f"theta must be finite, got {th!r}")
        payoff = 1.0 + float(scalar_lqg_return(th, unit[t], noise[t], lqg)) / float(task.cost_max)
        agent.update(arm, theta, payoff)
        arms_out[t] = arm
        payoffs_out[t] = payoff
        thetas_out[t] = theta
        t += 1
    seconds = time.perf_counter() - start
    return RunResult(
        arms=arms_out,
        payoffs=payoffs_out,
        thetas=thetas_out,
        extras={
            "means": agent._means[arms_out].copy(),
            "stds": agent._stds[arms_out].copy(),
            "seconds": seconds,
        },
    )
