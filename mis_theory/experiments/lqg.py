r"""The LQG experiments of seed Section 5.2 (Figs 5.1-5.4) as a runner problem.

Arms (seed Section 5.2):

* **5.2.1, gain only** (default): ``arms`` hyper-policies
  :math:`\nu_\xi = \mathcal N(\mu, \sigma^2)` with :math:`\mu` on ``numpy.linspace(-1, 1, arms)``
  and a fixed :math:`\sigma` (0.15 in the seed).
* **5.2.2, gain and standard deviation** (``learn_std=True``): a
  ``(arms // std_levels) x std_levels`` grid of :math:`(\mu, \rho)` with
  :math:`\nu_\xi = \mathcal N(\mu, e^{2\rho})`; :math:`\rho` is uniform on
  :math:`[\log\sigma_0, \log(c\,\sigma_0)]` with the box of
  :func:`mis_theory.bounds.hyperpolicy_std_box`, :math:`c = 0.95\sqrt{\alpha/(\alpha-1)}`, so
  that every pairwise :math:`d_{1+\epsilon}` is finite (Assumption 4.4.1). The seed's box
  :math:`[\sigma_0, 2\sigma_0]` violates it at :math:`\epsilon = 1` (erratum
  ``sec-5.1.2-std-condition``: at ratio 2, :math:`d_2 = \infty`).

The task is :meth:`mis_theory.tasks.lqg.LQG.seed_1d` (Table 5.1) with payoffs in [0, 1] from
the affine map of the true return range (erratum ``eq-5.7-payoff-normalisation``; the seed's
:math:`\mathcal R/\mathcal R_{max}` does not land in [0, 1]). Regret is computed from the exact
arm means :meth:`~mis_theory.tasks.lqg.LQG.arm_means` (payoff units), never from realised
returns and never against a constant. The seed's own code measured regret against a
hard-coded constant (``/work/shared/DESIGN.md``), so its numbers carry a seed-dependent offset.

Common random numbers: episode ``t`` of run ``r`` uses the environment stream of run ``r``
(one start state and ``H - 1`` noise draws per episode) for every agent; the parameter
:math:`\theta_t \sim \nu_{x_t}` is drawn from the agent's own stream by
:func:`mis_theory.agents.base.run_agent`.

Presets (issue 11).  Every choice on which the theorems and the authors' public code differ
is a parameter of :func:`lqg_config` (see :data:`FACTORS`); :data:`PRESETS` names the two
coherent sets, ``"theory"`` (the default: the theorems' constants and known bounds) and
``"public-code"`` (the choices of the authors' public code and of seed Sec. 5.2):

* ``bonus_constant``: ``"theorem"`` :math:`\sqrt2 + 4/3` (seed (4.9), Thm 4.4.1) or
  ``"public"`` :math:`\sqrt2 + 1/3`;
* ``f_norm``: ``"known"`` :math:`\|f\|_\infty = 1` or ``"max-seen"`` (largest payoff so far);
* ``start_state``: ``"per-episode"`` (:math:`s_0 \sim U[-4, 4]` in every episode, seed Sec. 5.2)
  or ``"per-run"`` (one :math:`s_0 \sim U[-4, 4]` per run, the first draw of the run's
  environment stream, kept for every episode like the public ``LQG1D``); with ``"per-run"``
  the regret uses the exact arm means *given* that :math:`s_0`;
* ``ucb1_schedule``: ``"auer"`` (:math:`2\log t`, seed (3.6)) or ``"seed"``
  (:math:`2\log(1/\delta_t)`, :math:`\delta_t = 3\delta/(t^2\pi^2K)`, the schedule seed
  Sec. 5.2 says every algorithm used);
* ``gpucb_model``: ``"srinivas"`` (Srinivas et al.'s :math:`\beta_t`, modelled noise
  variance ``gp_noise_var``) or ``"public"`` (scikit-learn's default kernel
  ``ConstantKernel(1) * RBF(1)``, fixed; ``alpha = 1e-10``; prior mean 0; the public
  :math:`\beta_t = 2\log(|D|(t\pi)^2\delta/6)`);
* ``threshold_delta`` (OPTIMIST's truncation threshold): ``"schedule"``
  (:math:`\log(1/\delta_t)`) or ``"constant"`` (:math:`\log(1/\delta)`, what the public code
  computes); not part of either preset's difference in the issue, studied as an extra row.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mis_theory._lazy import logsumexp_rows  # numpy only: one CLI run need not import scipy
from mis_theory.experiments.runner import ExperimentConfig, ExperimentResult, PlayResult
from mis_theory.experiments.stats import loglog_slope

__all__ = [
    "AGENT_NAMES",
    "FACTORS",
    "PRESETS",
    "paper_regret",
    "preset_options",
    "LQGBandit",
    "log10_theorem_excess",
    "log10_theorem_excess_discretized",
    "validate_optimist2_run",
    "lqg_config",
    "make_lqg_bandit",
    "realised_beta",
    "validate_optimist_run",
    "write_figures",
]

#: Agents understood by :class:`LQGBandit`: the first three play the K-point grid, OPTIMIST2
#: (seed Algorithm 4.2) searches the continuous box that contains it, on its own cell-centre
#: grid of :math:`\lceil t^{1/\kappa}\rceil^d` points.
AGENT_NAMES = ("optimist", "ucb1", "gpucb", "optimist2")

#: The choices on which the theorems and the public code differ: ``name -> (theory value,
#: public-code value)`` (issue 11; see the module docstring).
FACTORS: dict[str, tuple[str, str]] = {
    "bonus_constant": ("theorem", "public"),
    "f_norm": ("known", "max-seen"),
    "start_state": ("per-episode", "per-run"),
    "ucb1_schedule": ("auer", "seed"),
    "gpucb_model": ("srinivas", "public"),
    "threshold_delta": ("schedule", "constant"),
}

#: The five factors of the issue's ``public-code`` preset (``threshold_delta`` stays at the
#: theorem's value in both presets and is switched separately).
PUBLIC_CODE_FACTORS = ("bonus_constant", "f_norm", "start_state", "ucb1_schedule", "gpucb_model")

PRESETS: dict[str, dict[str, str]] = {
    "theory": {k: v[0] for k, v in FACTORS.items()},
    "public-code": {k: (v[1] if k in PUBLIC_CODE_FACTORS else v[0]) for k, v in FACTORS.items()},
}


def preset_options(preset: str, **overrides: str | None) -> dict[str, str]:
    """The factor values of ``preset`` with the non-``None`` ``overrides`` applied.

    Examples
    --------
    >>> preset_options("public-code", ucb1_schedule="auer")["ucb1_schedule"]
    'auer'
    >>> preset_options("theory")["bonus_constant"]
    'theorem'
    """
    if preset not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {preset!r}")
    out = dict(PRESETS[preset])
    for key, value in overrides.items():
        if value is None:
            continue
        if key not in FACTORS:
            raise ValueError(f"unknown factor {key!r}; choose from {', '.join(FACTORS)}")
        if value not in FACTORS[key]:
            raise ValueError(f"{key} must be one of {FACTORS[key]}, got {value!r}")
        out[key] = value
    return out


def lqg_config(
    *,
    arms: int = 100,
    sigma: float = 0.15,
    horizon: int = 5000,
    learn_std: bool = False,
    std_levels: int = 5,
    delta: float = 0.2,
    eps: float = 1.0,
    mu_low: float = -1.0,
    mu_high: float = 1.0,
    gp_length_scale: float = 1.0,
    gp_noise_var: float = 0.01,
    kappa: float = 2.0,
    bonus_constant: str = "theorem",
    f_norm: str = "known",
    start_state: str = "per-episode",
    ucb1_schedule: str = "auer",
    gpucb_model: str = "srinivas",
    threshold_delta: str = "schedule",
    estimator: str = "balance",
) -> ExperimentConfig:
    r"""Configuration of the seed's LQG bandit experiment (Section 5.2, Table 5.1).

    Parameters
    ----------
    arms : int
        Number of arms ``K`` (5.2.2: ``arms = n_mu * std_levels``).
    sigma : float
        Fixed hyper-policy std (5.2.1) or the smallest std :math:`\sigma_0` (5.2.2).
    horizon : int
        Pulls per run, ``T + 1`` in the seed's ``t = 0, ..., T``.
    learn_std : bool
        Seed 5.2.2: arms on a (mean, log-std) grid.
    std_levels : int
        Number of log-std levels of the 5.2.2 grid.
    delta, eps : float
        OPTIMIST confidence and Rényi order ``1 + eps`` (seed: 0.2 and 1).
    mu_low, mu_high : float
        Range of the hyper-policy means.
    gp_length_scale, gp_noise_var : float
        GP-UCB kernel length scale (scikit-learn's default RBF has 1.0, seed eq. (5.9)) and
        observation-noise variance.
    kappa : float
        OPTIMIST2 discretisation exponent, :math:`\tau_t = \lceil t^{1/\kappa}\rceil`
        (seed Thm 4.4.3 asks :math:`\kappa \ge 2`).
    bonus_constant, f_norm, start_state, ucb1_schedule, gpucb_model, threshold_delta : str
        The factors of :data:`FACTORS` (module docstring); the defaults are the ``"theory"``
        preset.
    estimator : {"balance", "martingale"}
        OPTIMIST/OPTIMIST2 index: the seed's (4.8)-(4.9), or the one proved for adaptive
        samples (:mod:`mis_theory.adaptive`; it needs the theory preset's bonus factors).

    Examples
    --------
    >>> cfg = lqg_config(horizon=10, **preset_options("public-code"))
    >>> cfg.params["start_state"], cfg.params["ucb1_schedule"]
    ('per-run', 'seed')
    """
    opts = {
        "bonus_constant": bonus_constant,
        "f_norm": f_norm,
        "start_state": start_state,
        "ucb1_schedule": ucb1_schedule,
        "gpucb_model": gpucb_model,
        "threshold_delta": threshold_delta,
    }
    for key, value in opts.items():
        if value not in FACTORS[key]:
            raise ValueError(f"{key} must be one of {FACTORS[key]}, got {value!r}")
    if estimator not in ("balance", "martingale"):
        raise ValueError(f"estimator must be 'balance' or 'martingale', got {estimator!r}")
    if estimator == "martingale" and any(
        opts[k] != FACTORS[k][0] for k in ("bonus_constant", "f_norm", "threshold_delta")
    ):
        raise ValueError(
            "estimator='martingale' has its own bonus (mis_theory.adaptive): keep "
            "bonus_constant, f_norm and threshold_delta at the theory preset's values"
        )
    if isinstance(arms, bool) or not isinstance(arms, (int, np.integer)) or arms < 2:
        raise ValueError(f"arms must be an integer >= 2, got {arms!r}")
    if not (isinstance(sigma, (int, float)) and math.isfinite(sigma) and sigma > 0):
        raise ValueError(f"sigma must be a finite number > 0, got {sigma!r}")
    if not (0.0 < float(delta) < 1.0):
        raise ValueError(f"delta must lie in (0, 1), got {delta!r}")
    if not (0.0 < float(eps) <= 1.0):
        raise ValueError(f"eps must lie in (0, 1], got {eps!r}")
    if not (math.isfinite(mu_low) and math.isfinite(mu_high) and mu_low < mu_high):
        raise ValueError(f"need finite mu_low < mu_high, got [{mu_low}, {mu_high}]")
    if not (math.isfinite(kappa) and kappa > 1.0):
        raise ValueError(f"kappa must be a finite number > 1 (seed Thm 4.4.3: >= 2), got {kappa!r}")
    if learn_std:
        if isinstance(std_levels, bool) or not isinstance(std_levels, (int, np.integer)):
            raise ValueError(f"std_levels must be an integer >= 2, got {std_levels!r}")
        if std_levels < 2 or arms % std_levels or arms // std_levels < 2:
            raise ValueError(
                f"with learn_std, arms={arms} must be a multiple of std_levels={std_levels} "
                "(>= 2) with at least 2 means; for example arms=100, std_levels=5"
            )
    params: dict[str, Any] = {
        "task": "LQG.seed_1d",
        "arms": int(arms),
        "sigma": float(sigma),
        "learn_std": bool(learn_std),
        "std_levels": int(std_levels) if learn_std else 1,
        "delta": float(delta),
        "eps": float(eps),
        "mu_low": float(mu_low),
        "mu_high": float(mu_high),
        "gp_length_scale": float(gp_length_scale),
        "gp_noise_var": float(gp_noise_var),
        "kappa": float(kappa),
        **opts,
    }
    if estimator != "balance":  # absent by default: earlier configs keep their hash
        params["estimator"] = estimator
    return ExperimentConfig(
        name="lqg", params=params, horizon=int(horizon), problem_factory=make_lqg_bandit
    )


def make_lqg_bandit(params: Mapping[str, Any]) -> LQGBandit:
    """Problem factory of :func:`lqg_config` (module level, so it pickles by reference).

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> problem = make_lqg_bandit(cfg.params)
    >>> problem.n_arms, bool(np.all((0 <= problem.arm_means) & (problem.arm_means <= 1)))
    (5, True)
    """
    return LQGBandit(params)


class LQGBandit:
    """The discrete LQG bandit of seed Section 5.2 with exact arm means.

    Attributes
    ----------
    task : LQG
    mus, sigmas : ndarray, shape (K,)
        Hyper-policy mean and std of every arm.
    arm_means : ndarray, shape (K,)
        Exact expected payoff (``LQG.arm_means(...).payoff``).
    raw_means : ndarray, shape (K,)
        Exact expected discounted return (negative cost).
    best_mean : float
    divergences : ndarray, shape (K, K)
        :math:`D_{1+\\epsilon}(p_i\\|p_j)` in nats (exact Gaussian formula).
    std_box : (float, float) or None
        The (corrected) std box of the 5.2.2 grid.

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> problem = build_problem(cfg)
    >>> isinstance(problem, LQGBandit), problem.n_arms, int(np.argmax(problem.arm_means))
    (True, 5, 1)
    """

    def __init__(self, params: Mapping[str, Any]) -> None:
        from mis_theory.agents.optimist import diagonal_batch
        from mis_theory.renyi import renyi_divergence_matrix
        from mis_theory.tasks.lqg import LQG

        self.params = dict(params)
        self.task = LQG.seed_1d()
        k = int(params["arms"])
        sigma = float(params["sigma"])
        self.eps = float(params["eps"])
        self.delta = float(params["delta"])
        self.std_box: tuple[float, float] | None = None
        if params["learn_std"]:
            from mis_theory.bounds import hyperpolicy_std_box, max_std_ratio

            levels = int(params["std_levels"])
            lo, hi = hyperpolicy_std_box(sigma, 1.0 + self.eps)
            assert hi / lo < float(max_std_ratio(1.0 + self.eps))
            self.std_box = (lo, hi)
            mu_grid = np.linspace(params["mu_low"], params["mu_high"], k // levels)
            rho_grid = np.linspace(math.log(lo), math.log(hi), levels)
            mm, rr = np.meshgrid(mu_grid, rho_grid, indexing="ij")  # arm = i_mu * levels + i_rho
            self.mus = mm.ravel()
            self.rhos = rr.ravel()
            self.sigmas = np.exp(self.rhos)
            # seed Sec. 5.1.2: start from the largest std (here: at the central mean)
            self.initial_arm = int((k // levels) // 2 * levels + levels - 1)
        else:
            self.mus = np.linspace(params["mu_low"], params["mu_high"], k)
            self.sigmas = np.full(k, sigma)
            self.rhos = np.log(self.sigmas)
            self.initial_arm = k // 2
        # Interpolation tolerance 1e-8 in payoff units (1e-8 * C_max raw): the regret of a
        # 5000-pull run then carries at most ~5e-5 of numerical error. (The task's default,
        # 1e-9 * C_max, did not converge on theta in [-2, -1] at the time of writing.)
        means = self.task.arm_means(self.mus, self.sigmas, tol=1e-8 * self.task.cost_max)
        self.arm_means: NDArray[np.float64] = np.asarray(means.payoff, dtype=np.float64)
        self.raw_means: NDArray[np.float64] = np.asarray(means.raw_return, dtype=np.float64)
        self.arm_means_error = float(means.error_bound) / self.task.cost_max
        self.best_mean = float(self.arm_means.max())
        # the continuous box searched by OPTIMIST2 (it contains every grid arm)
        if self.std_box is not None:
            self.box_lo = np.array([params["mu_low"], math.log(self.std_box[0])])
            self.box_hi = np.array([params["mu_high"], math.log(self.std_box[1])])
        else:
            self.box_lo = np.array([float(params["mu_low"])])
            self.box_hi = np.array([float(params["mu_high"])])
        self._box_best: float | None = None
        self.batch = diagonal_batch(self.mus[:, None], (self.sigmas**2)[:, None])
        self.divergences = renyi_divergence_matrix(self.batch, self.batch, 1.0 + self.eps)
        self.f_inf = float(self.task.payoff_bound)

    @property
    def n_arms(self) -> int:
        return int(self.mus.size)

    def make_agent(self, name: str, horizon: int, rng: np.random.Generator) -> Any:
        """Build agent ``name`` on this arm set."""
        if name == "optimist":
            from mis_theory.agents.optimist import Optimist

            return Optimist(
                self.batch,
                f_inf=self.f_inf,
                delta=self.delta,
                eps=self.eps,
                initial_arm=self.initial_arm,
                horizon=horizon,
                rng=rng,
                **self.index_options(),
            )
        if name == "ucb1":
            from mis_theory.agents.ucb import UCB1

            return UCB1(
                self.batch,
                rng=rng,
                schedule=str(self.params.get("ucb1_schedule", "auer")),
                delta=self.delta,
            )
        if name == "gpucb":
            from mis_theory.agents.gpucb import GPUCB

            if self.params.get("gpucb_model", "srinivas") == "public":
                # scikit-learn's default GaussianProcessRegressor(): 1.0 * RBF(1.0), fixed,
                # alpha = 1e-10, normalize_y=False (prior mean 0); the public beta_t
                return GPUCB(
                    self.batch,
                    length_scale=1.0,
                    noise_var=1e-10,
                    signal_var=1.0,
                    prior_mean=0.0,
                    delta=self.delta,
                    rng=rng,
                    beta_rule="public",
                )
            return GPUCB(
                self.batch,
                length_scale=float(self.params["gp_length_scale"]),
                noise_var=float(self.params["gp_noise_var"]),
                delta=self.delta,
                rng=rng,
            )
        if name == "optimist2":
            from mis_theory.agents.optimist import Optimist2

            fixed = None if self.std_box is not None else float(self.params["sigma"])
            return Optimist2(
                self.box_lo,
                self.box_hi,
                f_inf=self.f_inf,
                kappa=float(self.params.get("kappa", 2.0)),
                delta=self.delta,
                eps=self.eps,
                fixed_std=fixed,
                horizon=horizon,
                rng=rng,
                **self.index_options(),
            )
        raise ValueError(f"unknown agent {name!r}; choose from {', '.join(AGENT_NAMES)}")

    def index_options(self) -> dict[str, Any]:
        """OPTIMIST/OPTIMIST2 keyword options of this configuration's factors."""
        from mis_theory.bounds import C_DEV_LOWER, C_DEV_UPPER

        p = self.params
        if p.get("estimator", "balance") == "martingale":
            return {"estimator": "martingale"}
        return {
            "bonus_constant": C_DEV_UPPER
            if p.get("bonus_constant", "theorem") == "public"
            else C_DEV_LOWER,
            "bonus_scale": "max_seen" if p.get("f_norm", "known") == "max-seen" else "known",
            "threshold_delta": str(p.get("threshold_delta", "schedule")),
        }

    @property
    def fixed_start(self) -> bool:
        """``True`` with ``start_state="per-run"`` (one start state per run)."""
        return self.params.get("start_state", "per-episode") == "per-run"

    def means_given_start(self, s0: float) -> tuple[NDArray[np.float64], float]:
        """Exact arm means (payoff units) given the start state ``s0``, and their maximum.

        Cached per process; the interpolation tolerance is 1e-7 payoff units (a 5000-pull
        regret then carries at most 5e-4 of numerical error)."""
        from mis_theory.tasks.lqg import LQG

        key = (float(s0), self.mus.tobytes(), self.sigmas.tobytes())
        hit = _START_MEANS.get(key)
        if hit is None:
            task = LQG.seed_1d(start_state=float(s0))
            means = task.arm_means(self.mus, self.sigmas, tol=1e-7 * task.cost_max)
            pay = np.asarray(means.payoff, dtype=np.float64)
            hit = (pay, float(pay.max()))
            if len(_START_MEANS) >= 256:
                _START_MEANS.pop(next(iter(_START_MEANS)))
            _START_MEANS[key] = hit
        return hit

    # ------------------------------------------------------------------ continuous arms
    def exact_means(self, mus: NDArray, sigmas: NDArray) -> NDArray[np.float64]:
        """Exact payoff means of hyper-policies ``N(mus, sigmas^2)`` (unique rows evaluated
        once; same tolerance as the grid arms)."""
        pairs = np.column_stack([np.ravel(mus), np.ravel(sigmas)])
        uniq, inverse = np.unique(pairs, axis=0, return_inverse=True)
        vals = self.task.arm_means(uniq[:, 0], uniq[:, 1], tol=1e-8 * self.task.cost_max)
        return np.asarray(vals.payoff, dtype=np.float64)[np.ravel(inverse)]

    def box_best_mean(self) -> float:
        r""":math:`\sup_{x \in \text{box}} \mu(x)` (dense grid, then bounded refinement).

        Never below the best grid arm (the grid lies in the box).
        """
        if self._box_best is not None:
            return self._box_best
        from scipy.optimize import minimize, minimize_scalar

        lo, hi = self.box_lo, self.box_hi
        if lo.size == 1:
            grid = np.linspace(lo[0], hi[0], 801)
            sig = float(self.params["sigma"])
            vals = self.exact_means(grid, np.full(grid.size, sig))
            k = int(np.argmax(vals))
            a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
            res = minimize_scalar(
                lambda m: -float(self.exact_means(np.array([m]), np.array([sig]))[0]),
                bounds=(a, b),
                method="bounded",
                options={"xatol": 1e-10},
            )
            best = max(float(vals[k]), -float(res.fun))
        else:
            gm = np.linspace(lo[0], hi[0], 201)
            gr = np.linspace(lo[1], hi[1], 21)
            mm, rr = np.meshgrid(gm, gr, indexing="ij")
            vals = self.exact_means(mm.ravel(), np.exp(rr.ravel()))
            k = int(np.argmax(vals))
            x0 = np.array([mm.ravel()[k], rr.ravel()[k]])
            res = minimize(
                lambda x: -float(self.exact_means(x[:1], np.exp(x[1:]))[0]),
                x0,
                method="L-BFGS-B",
                bounds=list(zip(lo, hi, strict=True)),
                options={"ftol": 1e-15, "gtol": 1e-12},
            )
            best = max(float(vals[k]), -float(res.fun))
        self._box_best = max(best, self.best_mean)
        return self._box_best

    def best_mean_for(self, agent: str) -> float:
        """Optimum of the arm set searched by ``agent`` (box for OPTIMIST2, grid otherwise)."""
        return self.box_best_mean() if agent == "optimist2" else self.best_mean

    def played_means(self, agent: str, record: Any) -> NDArray[np.float64] | None:
        """Exact means of the hyper-policies OPTIMIST2 played (``None`` for grid agents)."""
        if agent != "optimist2":
            return None
        return self.exact_means(record.extras["x_mean"], record.extras["x_std"])

    def play(
        self,
        agent: str,
        horizon: int,
        *,
        agent_rng: np.random.Generator,
        env_rng: np.random.Generator,
    ) -> PlayResult:
        """One run: ``theta_t`` from the agent stream, episodes from the shared env stream."""
        from mis_theory.agents.base import run_agent

        obj = self.make_agent(agent, horizon, agent_rng)
        task = self.task
        s0: float | None = None
        if self.fixed_start:
            if agent == "optimist2":
                raise ValueError(
                    "start_state='per-run' is implemented for the grid agents (optimist, ucb1, "
                    "gpucb); run optimist2 with start_state='per-episode'"
                )
            from mis_theory.tasks.lqg import LQG

            # the run's start state: the first draw of its environment stream (all agents)
            s0 = float(env_rng.uniform(-4.0, 4.0))
            task = LQG.seed_1d(start_state=s0)

        def sample_payoff(theta: np.ndarray, _rng: np.random.Generator) -> float:
            return task.sample_payoff(theta, env_rng)

        from mis_theory.experiments._fused_lqg import fused_supported, play_optimist_fused

        if fused_supported(obj, task):  # the same run, bit for bit, as one compiled loop
            res = play_optimist_fused(obj, task, horizon, agent_rng, env_rng)
        else:
            res = run_agent(obj, sample_payoff, horizon, agent_rng)
        if s0 is not None:
            means, best = self.means_given_start(s0)
            arms = np.asarray(res.arms, dtype=np.int64)
            # mu is shifted so that best_mean - mu = best_given_s0 - mean_given_s0 (the gap
            # given s0); the unshifted means are in extras["mu_given_s0"]
            return PlayResult(
                arms=res.arms,
                payoffs=res.payoffs,
                extras={
                    "s0": np.array([s0]),
                    "best_given_s0": np.array([best]),
                    "mu_given_s0": means[arms],
                },
                mu=means[arms] + (self.best_mean - best),
            )
        if agent == "optimist2":
            # the grid changes over time: keep the hyper-policy played at every step
            # (column 0: the gain's mean and std)
            means = np.asarray(res.extras["means"], dtype=np.float64)[:, 0]
            stds = np.asarray(res.extras["stds"], dtype=np.float64)[:, 0]
            return PlayResult(
                arms=res.arms, payoffs=res.payoffs, extras={"x_mean": means, "x_std": stds}
            )
        return PlayResult(arms=res.arms, payoffs=res.payoffs)

    # ------------------------------------------------------------------ validation
    def optimist2_constants(self) -> dict[str, Any]:
        r"""Constants of seed Thm 4.4.3 for the OPTIMIST2 box.

        * ``d``: box dimension; ``half_widths`` :math:`h_i = (hi_i - lo_i)/2`; ``D``
          :math:`= \max_i h_i` (the theorem's :math:`[-D, D]^d` after a translation, which
          changes neither regret nor Lipschitz constants);
        * ``L``: :math:`\ell_1` Lipschitz constant of :math:`\mu`, the largest coordinate
          constant of :func:`mis_theory.bounds.lipschitz_gaussian_hyperpolicy_bounded` (payoff
          in [0, 1]; the mean coordinate at the smallest std);
        * ``log_v_eps``: :math:`\log\sup_{x,x'} d_{1+\epsilon}(p_x\|p_{x'})` over the box:
          :math:`2(1+\epsilon)D^2/\sigma^2` for a fixed std (the log of
          :func:`mis_theory.bounds.renyi_bound_fixed_std`), else the largest exact divergence
          between the extreme means over a fine grid of std pairs.
        """
        from mis_theory.agents.optimist import diagonal_batch
        from mis_theory.bounds import lipschitz_gaussian_hyperpolicy_bounded
        from mis_theory.renyi import renyi_divergence_matrix

        h = (self.box_hi - self.box_lo) / 2.0
        d = int(h.size)
        alpha = 1.0 + self.eps
        if self.std_box is None:
            sig = float(self.params["sigma"])
            L = float(lipschitz_gaussian_hyperpolicy_bounded(sig, self.f_inf, "mean"))
            log_v = 2.0 * alpha * float(h[0]) ** 2 / sig**2
        else:
            s_lo, s_hi = self.std_box
            L = max(
                float(lipschitz_gaussian_hyperpolicy_bounded(s_lo, self.f_inf, "mean")),
                float(lipschitz_gaussian_hyperpolicy_bounded(s_lo, self.f_inf, "log_std")),
            )
            stds = np.exp(np.linspace(math.log(s_lo), math.log(s_hi), 41))
            ends = np.array([self.box_lo[0], self.box_hi[0]])
            mm, ss = np.meshgrid(ends, stds, indexing="ij")
            batch = diagonal_batch(mm.ravel()[:, None], (ss.ravel() ** 2)[:, None])
            log_v = float(np.max(renyi_divergence_matrix(batch, batch, alpha)))
        return {"d": d, "half_widths": h.tolist(), "D": float(h.max()), "L": L, "log_v_eps": log_v}

    def _validate_optimist2(self, result: ExperimentResult) -> dict[str, Any]:
        from mis_theory.bounds import regret_bound_discretized

        horizon = int(result.config.horizon)
        T = horizon - 1
        kappa = float(self.params.get("kappa", 2.0))
        c = self.optimist2_constants()
        v = math.exp(c["log_v_eps"]) if c["log_v_eps"] < 700 else math.inf
        best = self.box_best_mean()
        runs = []
        thm_first = None
        for rec, curve in zip(result.records["optimist2"], result.regret("optimist2"), strict=True):
            mu = result.mu(rec)
            delta0 = float(best - mu[0])
            thm = float(
                regret_bound_discretized(
                    T,
                    c["d"],
                    kappa,
                    self.delta,
                    self.eps,
                    v,
                    self.f_inf,
                    c["L"],
                    c["D"],
                    delta0=delta0,
                )
            )
            thm_first = thm if thm_first is None else thm_first
            runs.append(
                validate_optimist2_run(
                    self,
                    rec.extras["x_mean"],
                    rec.extras["x_std"],
                    curve,
                    delta0=delta0,
                    theorem_bound=thm,
                    constants=c,
                    kappa=kappa,
                )
            )
        log10_thm = log10_theorem_excess_discretized(
            T, c["d"], kappa, self.delta, self.eps, c["log_v_eps"], self.f_inf, c["L"], c["D"]
        )
        max_gap_box = float(best - np.min(self.arm_means))
        return {
            "theorem": "4.4.3",
            "kappa": kappa,
            "best_mean_box": best,
            **c,
            "v_eps": v if math.isfinite(v) else None,
            "theorem_bound": thm_first,
            "log10_theorem_bound_minus_delta0": log10_thm,
            "theorem_vacuous": bool(log10_thm >= math.log10((T + 1) * max(max_gap_box, 1e-300))),
            **_fraction_block(runs, self.delta),
            "data_dependent_final_mean": float(np.mean([r["data_dependent_final"] for r in runs])),
            "runs": runs,
        }

    def validate(self, result: ExperimentResult) -> dict[str, Any]:
        """Regret validation of seed Thm 4.4.1 and (A.21) for every OPTIMIST run.

        See :func:`validate_optimist_run` for what is computed. Growth slopes of every agent
        are reported too.
        """
        from mis_theory.bounds import regret_bound_discrete

        horizon = int(result.config.horizon)
        T = horizon - 1  # Regret(T) = sum_{t=0}^{T}
        log_v = float(np.max(self.divergences))
        v_eps = math.exp(log_v) if log_v < 700 else math.inf  # finite but beyond float64
        gaps = self.best_mean - self.arm_means
        max_gap = float(gaps.max())
        out: dict[str, Any] = {
            "regret_definition": "sum_{t=0}^{T} (mu* - mu(x_t)), exact arm means",
            "T": T,
            "K": self.n_arms,
            "delta": self.delta,
            "eps": self.eps,
            "f_inf": self.f_inf,
            "max_gap": max_gap,
            "trivial_bound_T_max_gap": (T + 1) * max_gap,
            "log_v_eps": log_v,
            "v_eps": v_eps if math.isfinite(v_eps) else None,
            "v_eps_overflows_float64": not math.isfinite(v_eps),
            "v_eps_definition": (
                "sup over arm pairs of d_{1+eps}(p_x||p_x') = exp(max D); equals the sup of "
                "Assumption 4.4.1 (harmonic-mean bound <= max over components, attained "
                "when all past pulls are one arm)"
            ),
            "arm_means_numerical_error": self.arm_means_error,
            "payoff_units": {
                "payoff": "1 + R / C_max (affine map of the true return range [-C_max, 0])",
                "C_max": float(self.task.cost_max),
                "seed_R_max": float(self.task.discounts.sum()),
                "note": (
                    "the same units as the paper: the public LQG1D pays 1 - c_h / 28.8 per "
                    "step and the experiment divides the discounted return by R_max = "
                    "sum_h gamma^h, which is exactly 1 - (discounted cost) / C_max; the "
                    "printed eq. (5.7) divides the raw cost by R_max (erratum "
                    "eq-5.7-payoff-normalisation)"
                ),
            },
            "factors": {k: self.params.get(k, v[0]) for k, v in FACTORS.items()},
            "bounds_note": (
                None
                if all(self.params.get(k, v[0]) == v[0] for k, v in FACTORS.items())
                else "the Thm 4.4.1 / (A.21) checks below use the theorem's constants and the "
                "per-episode arm means; this configuration departs from them (factors above)"
            ),
            "slopes": {
                a: {
                    "mean_curve": loglog_slope(result.regret(a).mean(axis=0)),
                    "definition": "least squares of log R(t) on log t, t in [T/2, T]",
                }
                for a in result.agents
            },
        }
        if self.std_box is not None:
            out["std_box"] = list(self.std_box)
        if "optimist2" in result.agents:
            out["optimist2"] = self._validate_optimist2(result)
        if "optimist" not in result.agents:
            return out
        delta0 = float(gaps[self.initial_arm])
        theorem = float(
            regret_bound_discrete(
                T, self.n_arms, self.delta, self.eps, v_eps, self.f_inf, delta0=delta0
            )
        )
        log10_thm = log10_theorem_excess(T, self.n_arms, self.delta, self.eps, log_v, self.f_inf)
        runs = []
        for rec, curve in zip(result.records["optimist"], result.regret("optimist"), strict=True):
            runs.append(validate_optimist_run(self, rec.arms, curve, theorem_bound=theorem))
        n = len(runs)
        frac_thm = sum(r["within_theorem"] for r in runs) / n
        frac_dd = sum(r["within_data_dependent_all_t"] for r in runs) / n
        frac_rv = sum(r["within_theorem_realised_v"] for r in runs) / n
        target = 1.0 - self.delta
        out["optimist"] = {
            "theorem": "4.4.1",
            "theorem_bound": theorem,
            "log10_theorem_bound_minus_delta0": log10_thm,
            "delta0": delta0,
            "theorem_vacuous": bool(
                log10_thm >= math.log10((T + 1) * max_gap) if max_gap > 0 else True
            ),
            "fraction_within_theorem": frac_thm,
            "fraction_within_data_dependent": frac_dd,
            "fraction_within_theorem_realised_v": frac_rv,
            "required_fraction": target,
            "ok": bool(frac_thm >= target and frac_dd >= target),
            "flag": None
            if (frac_thm >= target and frac_dd >= target)
            else "fewer than 1 - delta of the runs satisfy a high-probability bound",
            "data_dependent_final_mean": float(np.mean([r["data_dependent_final"] for r in runs])),
            "data_dependent_vacuous_fraction": sum(r["data_dependent_vacuous"] for r in runs) / n,
            "data_dependent_slope_mean": _slope_or_reason(
                _mean_or_none([r["data_dependent_slope"] for r in runs])
            ),
            "runs": runs,
        }
        return out


def _log10_core(T: int, eps: float, log_v_eps: float, f_inf: float, log_term: float) -> float:
    a = eps / (1.0 + eps)
    c = (1.0 + eps) * (2.0 * math.sqrt(2.0) + 5.0 / 3.0) * f_inf
    ln = math.log(c) + math.log(T) / (1.0 + eps) + a * (log_v_eps + math.log(log_term))
    return ln / math.log(10.0)


def log10_theorem_excess(
    T: int, K: int, delta: float, eps: float, log_v_eps: float, f_inf: float
) -> float:
    r""":math:`\log_{10}` of the Thm 4.4.1 bound minus :math:`\Delta_0`, in log space.

    .. math::
        \log_{10}\Bigl(C\,T^{\frac{1}{1+\epsilon}}\bigl[v_\epsilon\,(2\log T
        + \log\tfrac{\pi^2 K}{3\delta})\bigr]^{\frac{\epsilon}{1+\epsilon}}\Bigr),
        \quad C = (1+\epsilon)(2\sqrt2 + \tfrac53)\|f\|_\infty,

    finite even when :math:`v_\epsilon` overflows float64 (for instance
    :math:`\log v_\epsilon = 900`), so that *how* vacuous the bound is can be reported.

    Examples
    --------
    >>> import math
    >>> from mis_theory.bounds import regret_bound_discrete
    >>> x = log10_theorem_excess(T=5000, K=100, delta=0.2, eps=1.0, log_v_eps=math.log(2.0), f_inf=1.0)
    >>> round(x, 6), math.isclose(10 ** x, regret_bound_discrete(5000, 100, 0.2, 1.0, 2.0, 1.0))
    (3.647818, True)
    >>> round(log10_theorem_excess(5000, 100, 0.2, 1.0, 177.8, 1.0), 1)
    42.1
    """
    log_term = 2.0 * math.log(T) + math.log(math.pi**2 * K / (3.0 * delta))
    return _log10_core(T, eps, log_v_eps, f_inf, log_term)


def log10_theorem_excess_discretized(
    T: int,
    d: int,
    kappa: float,
    delta: float,
    eps: float,
    log_v_eps: float,
    f_inf: float,
    L: float,
    D: float,
) -> float:
    r""":math:`\log_{10}` of the Thm 4.4.3 bound minus :math:`\Delta_0`, in log space:
    :math:`C_1 d T^{1-1/\kappa} + C_2 T^{\frac{1}{1+\epsilon}}[v_\epsilon((2 + d/\kappa)\log T
    + d\log 2 + \log\frac{\pi^2}{3\delta})]^{\frac{\epsilon}{1+\epsilon}}`.

    Examples
    --------
    >>> import math
    >>> from mis_theory.bounds import regret_bound_discretized
    >>> x = log10_theorem_excess_discretized(T=5000, d=2, kappa=3, delta=0.2, eps=1.0, log_v_eps=math.log(2.0), f_inf=1.0, L=1.0, D=1.0)
    >>> round(x, 6), math.isclose(10 ** x, regret_bound_discretized(5000, 2, 3, 0.2, 1.0, 2.0, 1.0, 1.0, 1.0))
    (3.743502, True)
    """
    log_term = (
        (2.0 + d / kappa) * math.log(T) + d * math.log(2.0) + math.log(math.pi**2 / (3.0 * delta))
    )
    core = _log10_core(T, eps, log_v_eps, f_inf, log_term) * math.log(10.0)
    disc = kappa / (kappa - 1.0) * L * D * d * T ** (1.0 - 1.0 / kappa)
    return (
        float(np.logaddexp(core, math.log(disc)) / math.log(10.0))
        if disc > 0
        else core / math.log(10.0)
    )


_START_MEANS: dict[tuple[Any, ...], tuple[NDArray[np.float64], float]] = {}


def paper_regret(result: ExperimentResult, agent: str) -> NDArray[np.float64]:
    r"""The paper's measure: :math:`\sum_{s \le t} (\mu^* - f_s)` with the *realised* payoffs
    :math:`f_s` (seed Fig. 5.1), shape ``(runs, T)``.

    :math:`\mu^*` is the best arm's exact mean (given the run's start state with
    ``start_state="per-run"``), not the public code's hard-coded constants (0.96512 in
    ``ucb1.py``, 5 in ``gpucb.py``/``optimist.py``), so the curve differs from the exact
    regret (:meth:`ExperimentResult.regret`) only by the noise of the payoffs around their means.

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> paper_regret(res, "ucb1").shape
    (1, 50)
    """
    curves = []
    for rec in result.records[agent]:
        best = rec.extras.get("best_given_s0")
        mu_star = float(best[0]) if best is not None else result.best_mean_of(agent)
        curves.append(np.cumsum(mu_star - np.asarray(rec.payoffs, dtype=np.float64)))
    return np.stack(curves)


def _fraction_block(runs: list[dict[str, Any]], delta: float) -> dict[str, Any]:
    n = len(runs)
    frac_thm = sum(r["within_theorem"] for r in runs) / n
    frac_dd = sum(r["within_data_dependent_all_t"] for r in runs) / n
    ok = frac_thm >= 1.0 - delta and frac_dd >= 1.0 - delta
    return {
        "fraction_within_theorem": frac_thm,
        "fraction_within_data_dependent": frac_dd,
        "required_fraction": 1.0 - delta,
        "ok": bool(ok),
        "flag": None if ok else "fewer than 1 - delta of the runs satisfy a high-probability bound",
    }


def _mean_or_none(values: list[float | str | None]) -> float | None:
    vals = [float(v) for v in values if isinstance(v, int | float)]
    return float(np.mean(vals)) if vals else None


#: what the JSON says where a growth rate does not exist (never ``null``, issue 10)
NO_SLOPE = "undefined: the curve is infinite or has fewer than 2 positive points"


def _slope_or_reason(slope: float | None) -> float | str:
    return NO_SLOPE if slope is None else slope


def realised_beta(
    arms: NDArray[np.int64],
    divergences: NDArray[np.float64],
    n_arms: int,
    delta: float,
    eps: float,
    log_inv_delta: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    r"""Radii :math:`\beta_t(x_t)`, ``t = 1..T``, of the arms OPTIMIST actually played.

    Recomputed from the chosen arms exactly as the agent computes them: the harmonic-mean
    bound of seed Thm 5.1.1 on the mixture of the past behaviours,

    .. math::
        \hat d_t(x) = \frac{t}{\sum_j n_j(t)\, e^{-D_{1+\epsilon}(p_x\|p_j)}}
        \ \ge\ d_{1+\epsilon}(p_x\|\Phi_t),
        \qquad \beta_t(x) = \Bigl(\frac{\hat d_t(x)\log(1/\delta_t)}{t}\Bigr)^{\frac{\epsilon}{1+\epsilon}},

    with :math:`n_j(t)` the pulls of arm ``j`` among :math:`x_0, \dots, x_{t-1}` and
    :math:`\delta_t` of seed Thm 4.4.1 (or the given ``log_inv_delta[t-1]``, for instance the
    schedule of Thm 4.4.3 for OPTIMIST2, whose "arms" are then the distinct hyper-policies
    it played). Thm 4.1.1 (and so (A.14)) still holds with the upper
    bound :math:`\hat d` in place of :math:`d` in both :math:`M_t` and the radius, since the
    bias and variance bounds of Lemma 4.1.1 are increasing in :math:`d`.

    Returns
    -------
    beta : ndarray, shape (T,)
    log_d : ndarray, shape (T,)
        :math:`\log \hat d_t(x_t)`.
    log_inv_delta : ndarray, shape (T,)

    Examples
    --------
    >>> D = np.array([[0.0, 0.5], [0.5, 0.0]])
    >>> beta, log_d, log_inv_delta = realised_beta(np.array([0, 1, 1, 0]), D, n_arms=2, delta=0.2, eps=1.0)
    >>> beta.shape, bool(np.all(np.isfinite(beta)))
    ((3,), True)
    """
    from mis_theory.bounds import beta_t, log_inv_delta_discrete

    arms = np.asarray(arms, dtype=np.int64)
    horizon = arms.size
    if horizon < 2:
        empty = np.zeros(0)
        return empty, empty.copy(), empty.copy()
    onehot = np.zeros((horizon, n_arms))
    onehot[np.arange(horizon), arms] = 1.0
    counts_before = np.cumsum(onehot, axis=0)[:-1]  # row t-1: pulls among x_0..x_{t-1}
    t = np.arange(1, horizon, dtype=np.float64)
    neg_d = -np.asarray(divergences, dtype=np.float64)[arms[1:]]  # (T, K): -D(x_t || j)
    log_counts = np.full_like(counts_before, -np.inf)
    np.log(counts_before, out=log_counts, where=counts_before > 0)
    log_s = logsumexp_rows(neg_d + log_counts)  # D >= 0, so no inf - inf
    log_d = np.log(t) - log_s  # +inf when every past behaviour has D = inf
    if log_inv_delta is None:
        lid = np.asarray(log_inv_delta_discrete(t, n_arms, delta), dtype=np.float64)
    else:
        lid = np.asarray(log_inv_delta, dtype=np.float64)
        if lid.shape != t.shape:
            raise ValueError(f"log_inv_delta must have shape {t.shape}, got {lid.shape}")
    with np.errstate(over="ignore"):
        d_hat = np.where(log_d < 700.0, np.exp(np.minimum(log_d, 700.0)), np.inf)
    beta = np.asarray(beta_t(d_hat, t, lid, eps), dtype=np.float64)
    return beta, log_d, lid


def validate_optimist_run(
    problem: LQGBandit,
    arms: NDArray[np.int64],
    regret_curve: NDArray[np.float64],
    *,
    theorem_bound: float,
) -> dict[str, Any]:
    r"""Compare one OPTIMIST run with seed Thm 4.4.1 and with the data-dependent bound (A.21).

    * (a) the theorem: :math:`R(T) \le` ``theorem_bound``
      (:func:`mis_theory.bounds.regret_bound_discrete` with the arm set's :math:`v_\epsilon`);
    * (b) (A.21): :math:`R(t) \le \Delta_0 + (c^+ + c^-)\sum_{s=1}^{t}\beta_s(x_s)` for
      **every** ``t = 0..T`` (the event (A.14) covers all ``t`` at once, so (A.21) holds
      simultaneously for every horizon with probability :math:`\ge 1 - \delta`);
    * (c) the theorem's form with :math:`v_\epsilon` replaced by the largest
      :math:`\hat d_t(x_t)` actually met (a deterministic consequence of (A.21), steps
      (A.22)-(A.24)).

    The seed's proof (A.16) applies Thm 4.1.1, stated for independent samples, to adaptively
    collected ones (see the errata list); these checks are empirical evidence, not a proof.

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["optimist"], runs=1, seed=0, progress=False)
    >>> v = res.validation["optimist"]
    >>> v["fraction_within_theorem"], v["ok"]
    (1.0, True)
    """
    from mis_theory.bounds import data_dependent_regret_bound, regret_bound_discrete

    arms = np.asarray(arms, dtype=np.int64)
    curve = np.asarray(regret_curve, dtype=np.float64)
    T = arms.size - 1
    beta, log_d, _lid = realised_beta(
        arms, problem.divergences, problem.n_arms, problem.delta, problem.eps
    )
    delta0 = float(problem.best_mean - problem.arm_means[arms[0]])
    dd = np.concatenate(
        [
            [delta0],
            np.asarray(data_dependent_regret_bound(delta0, beta, problem.f_inf, cumulative=True)),
        ]
    )
    max_gap = float(problem.best_mean - problem.arm_means.min())
    slack = 1e-12 * max(1.0, float(dd[-1])) if np.isfinite(dd[-1]) else 0.0
    within_dd = bool(np.all(curve <= dd + slack))
    log_v_real = float(np.max(log_d)) if log_d.size else 0.0
    v_real = math.exp(log_v_real) if log_v_real < 700 else math.inf
    thm_real = float(
        regret_bound_discrete(
            max(T, 1),
            problem.n_arms,
            problem.delta,
            problem.eps,
            max(v_real, 1.0),
            problem.f_inf,
            delta0=delta0,
        )
    )
    return {
        "final_regret": float(curve[-1]),
        "delta0": delta0,
        "within_theorem": bool(curve[-1] <= theorem_bound),
        "data_dependent_final": float(dd[-1]),
        "within_data_dependent_all_t": within_dd,
        "data_dependent_vacuous": bool(dd[-1] >= (T + 1) * max_gap),
        "data_dependent_slope": _slope_or_reason(loglog_slope(dd)),
        "log_v_realised": log_v_real,
        "theorem_bound_realised_v": thm_real,
        "within_theorem_realised_v": bool(curve[-1] <= thm_real),
        "regret_slope": loglog_slope(curve),
    }


def write_figures(
    result: ExperimentResult, problem: LQGBandit, out_dir: str | Any
) -> dict[str, str]:
    """PNG figures of an LQG experiment (seed Figs 5.1/5.4, 5.2, 5.3 and regret vs bounds).

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> import tempfile
    >>> res = run_experiment(cfg, ["optimist", "ucb1"], runs=1, seed=0, progress=False)
    >>> sorted(write_figures(res, build_problem(cfg), tempfile.mkdtemp()))
    ['arm_means', 'regret', 'regret_bounds', 'selected_arms']
    """
    from mis_theory.experiments._lqg_figures import FigureJob, FigureProblem, figure_names
    from mis_theory.experiments._lqg_figures import write_figures as write_named_figures

    job = FigureJob(result, FigureProblem.from_problem(problem))
    return write_named_figures(job, out_dir, figure_names(result.agents, measures=False))


def validate_optimist2_run(
    problem: LQGBandit,
    x_mean: NDArray[np.float64],
    x_std: NDArray[np.float64],
    regret_curve: NDArray[np.float64],
    *,
    delta0: float,
    theorem_bound: float,
    constants: Mapping[str, Any],
    kappa: float,
) -> dict[str, Any]:
    r"""One OPTIMIST2 run against seed Thm 4.4.3 and its data-dependent form (A.56):

    .. math::
        R(t) \le \Delta_0 + (c^+ + c^-)\sum_{s=1}^{t}\beta_s(x_s)
              + L \sum_{s=1}^{t}\frac{\sum_i h_i}{\tau_s},

    with :math:`\beta_s` from the harmonic-mean bound over the distinct hyper-policies played
    so far and :math:`\delta_s` of Thm 4.4.3; :math:`\sum_i h_i/\tau_s` bounds the
    :math:`\ell_1` distance from any point of the box to its nearest cell centre
    (the seed's :math:`LDd/\tau_t`, erratum ``thm-4.4.2-grid-spacing`` for why cell centres).

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=60)
    >>> res = run_experiment(cfg, ["optimist2"], runs=1, seed=0, progress=False)
    >>> v = res.validation["optimist2"]
    >>> v["ok"], 0.0 <= v["fraction_within_data_dependent"] <= 1.0
    (True, True)
    """
    from mis_theory.agents.optimist import diagonal_batch
    from mis_theory.bounds import (
        data_dependent_regret_bound,
        log_inv_delta_discretized,
        tau_schedule,
    )
    from mis_theory.renyi import renyi_divergence_matrix

    curve = np.asarray(regret_curve, dtype=np.float64)
    pairs = np.column_stack([np.ravel(x_mean), np.ravel(x_std)])
    uniq, ids = np.unique(pairs, axis=0, return_inverse=True)
    ids = np.ravel(ids).astype(np.int64)
    batch = diagonal_batch(uniq[:, :1], uniq[:, 1:] ** 2)
    div = renyi_divergence_matrix(batch, batch, 1.0 + problem.eps)
    horizon = ids.size
    t = np.arange(1, horizon, dtype=np.int64)
    d = int(constants["d"])
    lid = np.asarray(log_inv_delta_discretized(t, d, kappa, problem.delta), dtype=np.float64)
    beta, log_d, _ = realised_beta(ids, div, uniq.shape[0], problem.delta, problem.eps, lid)
    tau = np.asarray(tau_schedule(t, kappa), dtype=np.float64)
    disc = float(problem.optimist2_constants()["L"]) * float(np.sum(constants["half_widths"])) / tau
    dd = np.concatenate(
        [
            [delta0],
            np.asarray(data_dependent_regret_bound(delta0, beta, problem.f_inf, cumulative=True))
            + np.cumsum(disc),
        ]
    )
    slack = 1e-12 * max(1.0, float(dd[-1])) if np.isfinite(dd[-1]) else 0.0
    return {
        "final_regret": float(curve[-1]),
        "delta0": float(delta0),
        "within_theorem": bool(curve[-1] <= theorem_bound),
        "data_dependent_final": float(dd[-1]),
        "within_data_dependent_all_t": bool(np.all(curve <= dd + slack)),
        "log_v_realised": float(np.max(log_d)) if log_d.size else 0.0,
        "distinct_hyperpolicies": int(uniq.shape[0]),
        "regret_slope": loglog_slope(curve),
    }
