"""Fuzz :func:`mis_theory.mixture.variational_bound` (seed Lemma A.0.1; issue 10).

The variational bound is the tightest member of the Lemma A.0.1 family, solved as a convex
program (cvxpy/Clarabel) and polished by exact block-coordinate steps. Hypothesis draws

* valid inputs: dimension d = 1..4, 1..3 target and 1..6 behaviour components, diagonal and
  full covariances with condition numbers 1, 1e2, 1e5, 1e8 and overall scales 1e-2..1e2,
  weights from a Dirichlet with one entry replaced by 0, 1e-300, 1e-12 or 1e-6 (renormalised),
  means 0, 1, 10 or 1000 standard deviations apart (optionally all shifted by 1e6), and orders
  alpha in (0, 1) (1e-3, uniform, 1 - 1e-9, 1 - 1e-15), alpha = 1 (KL, accepted), (1, 2]
  (1 + 1e-15, 1 + 1e-9, uniform, 2), large (5, 50, 1000) and beyond float range for
  (alpha - 1) D (5e-324, 1e-300, 1e160, 1e300); a "duplicate" mode makes every component of
  each mixture the same Gaussian (then the divergence is known exactly);
* invalid inputs: NaN/inf/complex/bool/string means, covariances and weights, wrong shapes,
  non-symmetric and non-positive-definite matrices, weights not summing to 1 or of the wrong
  length, dimension mismatch, non-mixture target/behaviour (str, None, array, list, batch), and
  alpha NaN, 0, negative, inf, 10**400, bool, str, complex, None, an array.

Invariants for valid inputs, each against an independent computation (what it would detect):

1. ``D`` is a float, finite >= 0 or exactly ``+inf``, never NaN, and the call emits no
   ``RuntimeWarning`` (any warning is an error): detects overflow/0*inf paths in the log-space
   code and cvxpy failures leaking out.
2. ``phi``/``psi`` are feasible (rows of phi sum to zeta, columns of psi to beta, rel. 1e-9)
   and ``D`` equals the Lemma A.0.1 right side at the returned ``(log_phi, log_psi)``,
   re-evaluated with 40-digit mpmath and *mpmath* closed-form component divergences
   (:func:`_mp_renyi`, not :mod:`mis_theory.renyi`): detects a reported number that is not
   the value of a feasible point (then it is no certified bound), e.g. the cancellation
   defect fixed here. (2 and 4 allow the closed-form error inherited from mis_theory.renyi,
   measured against mpmath per case; 3 does not.)
3. ``D`` upper-bounds the true divergence: ``D >= renyi_quadrature(...).D - error`` for a
   Gaussian target in d = 1 (alpha >= 1e-6, converged results: the two quadrature defects
   this fuzzer found, fixed since, have regression tests below; d = 2 in
   :func:`test_upper_bounds_quadrature_2d`), and ``D >= renyi_bracket(...,
   variational=False).lower`` (a certified lower bound that does not use this function) up
   to alpha = 1e200; tolerance ``max(1e-12, 16 d eps kappa) (1 + D)`` (closed-form rounding
   at condition number kappa, as in :mod:`mis_theory.bracket`).
4. Exactness: with one behaviour component and one target component, or with every component
   a copy of the same Gaussian (any weights), ``D`` equals the mpmath closed form
   :math:`D_\\alpha(P\\|Q)` (rel. 1e-9 + closed-form rounding): detects a bound that drops
   *below* the truth (found: 0.27 nats below at alpha = 1 + 1e-15) or a loose solve.
5. Documented order (``variational_bound`` Notes, claims ``lemma-a.0.1-variational`` and
   ``eq-a.71-optimal-weights``): for a one-component target ``D`` equals the harmonic-mean
   bound ``log_harmonic_mean_bound(D_k, beta)`` of Thm 5.1.1 (A.71 is the exact minimiser);
   for every target ``D <= mixture_harmonic_bound`` (the Lemma member psi = zeta beta^T);
   and no random feasible (phi, psi) (10 Dirichlet draws, mpmath) is lower than ``D`` by more
   than 1e-7 (1 + |D|): detects a solver/polish that stops at a non-optimal point.
6. ``D = +inf`` exactly when alpha > 1 and some target component of positive weight has
   infinite divergence (mpmath: ``alpha Sigma_k + (1 - alpha) Sigma_l`` not positive
   definite) to every behaviour component of positive weight; the code returns the
   ``"infinite"`` status in that case only, and a finite value otherwise (cases within 1e-9
   relative of the finiteness boundary are skipped): detects a spurious inf or a finite
   number where no feasible point is finite.

Invalid inputs must raise ``ValueError``/``TypeError`` whose message names the argument
(``target``, ``behaviour``, ``alpha``, or for the constructors ``mean``, ``cov``,
``weights``, ``components``), never a cvxpy/numpy exception and never return NaN.

Sizes: the ``ci`` profile (derandomised, the default) runs 200 valid examples (alpha < 1: 55,
= 1: 10, (1, 2]: 71, > 2: 64; 49 with D = inf, 44 exact cases, 113 harmonic equalities, 146
bracket and 41 quadrature comparisons, 7 quadrature refusals at absurd alpha), 150 invalid
ones, 4 two-dimensional quadratures, the regression tests: about 35-40 s
of CPU in all (``COUNTS`` holds the per-invariant counts). ``HYPOTHESIS_PROFILE=thorough``
draws 20x more (about 7.5 min). Command:
``python -m pytest tests/fuzz/test_variational_fuzz.py -q -p no:cacheprovider``.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from typing import Any

import mpmath as mp
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import mis_theory.mixture as M
from mis_theory.bracket import renyi_bracket
from mis_theory.distributions import Gaussian, GaussianBatch, GaussianMixture
from mis_theory.renyi import renyi_divergence

THOROUGH = os.environ.get("HYPOTHESIS_PROFILE", "ci") == "thorough"
EPS = float(np.finfo(float).eps)
#: how often each invariant was reached (for the README numbers; asserted by nothing)
COUNTS: dict[str, int] = {}


def _count(key: str) -> None:
    COUNTS[key] = COUNTS.get(key, 0) + 1


def fuzz(ci: int) -> Any:
    """``ci`` examples in the (derandomised) ci profile, 20x under ``thorough``."""
    return settings(
        max_examples=20 * ci if THOROUGH else ci,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


# ----------------------------------------------------------------------------- independent maths
def _mp_renyi(mu_p: np.ndarray, cov_p: np.ndarray, mu_q: np.ndarray, cov_q: np.ndarray,
              a: float) -> tuple[float, float]:
    """Gaussian ``D_alpha(P||Q)`` in 50-digit mpmath (closed form, Gil et al. 2013), and the
    smallest eigenvalue of ``Sigma_alpha`` relative to its largest (``nan`` for KL); the
    working precision grows with |log10 alpha| (alpha Sigma_Q + (1 - alpha) Sigma_P cancels)."""
    with mp.workdps(50 + int(abs(math.log10(a)))):
        Sp, Sq = mp.matrix(cov_p.tolist()), mp.matrix(cov_q.tolist())
        dm = mp.matrix((mu_p - mu_q).tolist())
        d = len(mu_p)
        if a == 1.0:
            Sqi = mp.inverse(Sq)
            tr = mp.fsum((Sqi * Sp)[i, i] for i in range(d))
            quad = (dm.T * Sqi * dm)[0]
            return float((tr + quad - d + mp.log(mp.det(Sq) / mp.det(Sp))) / 2), math.nan
        A = mp.mpf(a)
        Sa = A * Sq + (1 - A) * Sp
        ev = mp.eigsy(Sa, eigvals_only=True)
        top = max(abs(e) for e in ev)
        rel = float(min(ev) / top) if top > 0 else -1.0
        if min(ev) <= 0:
            return math.inf, rel
        quad = (dm.T * mp.inverse(Sa) * dm)[0]
        logdet = mp.log(mp.det(Sa)) - (1 - A) * mp.log(mp.det(Sp)) - A * mp.log(mp.det(Sq))
        return float(A / 2 * quad - logdet / (2 * (A - 1))), rel


def _mp_lemma(D: np.ndarray, a: float, log_phi: np.ndarray, log_psi: np.ndarray) -> float:
    """Lemma A.0.1 right side (nats) at ``(phi, psi)`` in 40-digit mpmath; phi normalised to
    total mass one in mpmath (the weights sum to one only to rounding, which 1/(alpha-1)
    would amplify). Terms with phi = 0 vanish; an active term with c = inf or psi = 0 makes
    the value inf for alpha >= 1 and contributes 0 for alpha < 1."""
    with mp.workdps(40):
        A = mp.mpf(a)
        act = [(mp.mpf(float(d_)), mp.mpf(float(f)), float(g))
               for d_, f, g in zip(D.ravel(), log_phi.ravel(), log_psi.ravel(), strict=True)
               if f != -np.inf]
        lS = mp.log(mp.fsum(mp.exp(f) for _, f, _ in act))
        terms = []
        for d_, f, g in act:
            f = f - lS
            if g == -np.inf or mp.isinf(d_):
                if a >= 1.0:
                    return math.inf
                continue
            g_ = mp.mpf(g)
            terms.append(mp.exp(f) * (d_ + f - g_) if a == 1.0 else
                         mp.exp((A - 1) * d_ + A * f + (1 - A) * g_))
        if a == 1.0:
            return float(mp.fsum(terms))
        s = mp.fsum(terms)
        return math.inf if s == 0 else float(mp.log(s) / (A - 1))


def _full(g: Gaussian) -> np.ndarray:
    return np.asarray(g.cov, dtype=float)


def _cond(g: Gaussian) -> float:
    ev = np.linalg.eigvalsh(_full(g))
    return float(ev.max() / ev.min())


# ----------------------------------------------------------------------------- strategies
ALPHAS = st.one_of(
    st.sampled_from([1e-3, 1.0 - 1e-9, 1.0 - 1e-15]),
    st.floats(0.01, 0.99),
    st.just(1.0),
    st.sampled_from([1.0 + 1e-15, 1.0 + 1e-9, 2.0]),
    st.floats(1.01, 2.0),
    st.sampled_from([5.0, 50.0, 1000.0]),
    st.sampled_from([5e-324, 1e-300, 1e160, 1e300]),  # (alpha - 1) D beyond float range
)


@dataclass
class Case:
    target: GaussianMixture
    behaviour: GaussianMixture
    alpha: float
    kappa: float  # largest covariance condition number
    duplicate: bool  # every component of each mixture is the same Gaussian


def _cov(rng: np.random.Generator, d: int, diag: bool, log10_cond: float, scale: float) -> Any:
    e = rng.uniform(-0.5, 0.5, d)
    if d >= 2:
        e[0], e[1] = -0.5, 0.5  # the condition number is attained
    ev = scale * 10.0 ** (log10_cond * e)
    if diag:
        return ev
    Q, _ = np.linalg.qr(rng.standard_normal((d, d)))
    C = (Q * ev) @ Q.T
    return 0.5 * (C + C.T)


def _weights(rng: np.random.Generator, n: int, tiny: float | None) -> np.ndarray:
    w = rng.dirichlet(np.ones(n))
    if tiny is not None and n >= 2:
        w[int(rng.integers(n))] = tiny
    return w / w.sum()


@st.composite
def cases(draw: st.DrawFn) -> Case:
    d = draw(st.integers(1, 4))
    L = draw(st.sampled_from([1, 1, 2, 3]))
    K = draw(st.integers(1, 6))
    diag = draw(st.booleans())
    duplicate = draw(st.integers(0, 5)) == 0
    cond = draw(st.sampled_from([0.0, 2.0, 5.0, 8.0]))
    sep = draw(st.sampled_from([0.0, 1.0, 10.0, 1000.0]))
    shift = draw(st.sampled_from([0.0, 0.0, 0.0, 1e6]))
    tiny = draw(st.sampled_from([None, None, 0.0, 1e-300, 1e-12, 1e-6]))
    alpha = draw(ALPHAS)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))

    def gauss() -> Gaussian:
        scale = float(10.0 ** rng.uniform(-2.0, 2.0))
        mean = shift + sep * math.sqrt(scale) * rng.standard_normal(d)
        return Gaussian(mean, _cov(rng, d, diag, cond, scale))

    if duplicate:
        g, h = gauss(), gauss()
        tcomp, bcomp = [g] * L, [h] * K
    else:
        tcomp, bcomp = [gauss() for _ in range(L)], [gauss() for _ in range(K)]
    target = GaussianMixture(_weights(rng, L, tiny), tcomp)
    behaviour = GaussianMixture(_weights(rng, K, tiny), bcomp)
    kappa = max(_cond(c) for c in tcomp + bcomp)
    return Case(target, behaviour, float(alpha), kappa, duplicate)


# ----------------------------------------------------------------------------- valid inputs
def _solve(target: Any, behaviour: Any, alpha: float) -> M.VariationalBound:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # RuntimeWarning (and any other warning) is a failure
        return M.variational_bound(target, behaviour, alpha)


def _check_case(c: Case, *, reference: bool = True) -> M.VariationalBound:
    a, tm, bm = c.alpha, c.target, c.behaviour
    L, K, d = tm.n_components, bm.n_components, tm.dim
    v = _solve(tm, bm, a)
    _count("cases")
    _count(f"alpha {'<1' if a < 1 else '=1' if a == 1 else '<=2' if a <= 2 else '>2'}")
    # 1. finite >= 0 or +inf, never NaN
    assert isinstance(v.D, float) and not math.isnan(v.D), v
    assert v.D >= 0.0
    rtol = max(1e-12, 16 * d * EPS * c.kappa)
    tol = rtol * (1.0 + (abs(v.D) if math.isfinite(v.D) else 0.0))
    # independent component divergences (mpmath)
    Dm = np.empty((L, K))
    near_boundary = False
    for l_, pl in enumerate(tm.components):
        for k, qk in enumerate(bm.components):
            Dm[l_, k], rel = _mp_renyi(pl.mean, _full(pl), qk.mean, _full(qk), a)
            near_boundary |= abs(rel) < 1e-9
    zeta, beta = tm.weights, bm.weights
    # 6. +inf exactly when a positive-weight target row has no finite positive-weight entry
    inf_expected = a > 1.0 and any(
        zeta[l_] > 0 and not any(np.isfinite(Dm[l_, k]) and beta[k] > 0 for k in range(K))
        for l_ in range(L)
    )
    if not near_boundary:
        assert math.isinf(v.D) == inf_expected, (v.D, Dm, zeta, beta)
        assert (v.status == "infinite") == inf_expected, v.status
    if not near_boundary:
        _count("inf checked")
    if math.isinf(v.D):
        _count("inf")
        return v
    # 2. feasibility and the value at the returned point
    assert v.log_phi is not None and v.log_psi is not None
    phi, psi = np.exp(v.log_phi), np.exp(v.log_psi)
    assert np.all(phi >= 0) and np.all(psi >= 0)
    np.testing.assert_allclose(phi.sum(axis=1), zeta, rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(psi.sum(axis=0), beta, rtol=1e-9, atol=1e-300)
    # The bound is built on mis_theory.renyi's closed forms; their own error (measured here
    # against mpmath) is inherited, and is renyi.py's to own: at alpha <= 1e-10 it has a floor
    # of ~1e-8 nats (test_known_renyi_defect_small_alpha_floor). Invariants 2 and 4 allow it
    # (they test the Lemma machinery), so does the random-point check of 5; invariant 3 (upper
    # bound on the truth) does not.
    Dlib = np.array([[renyi_divergence(pl, qk, a) for qk in bm.components]
                     for pl in tm.components])
    both = np.isfinite(Dlib) & np.isfinite(Dm)
    inherited = float(np.max(np.abs(Dlib[both] - Dm[both]))) if np.any(both) else 0.0
    if inherited > tol:
        _count("closed form beyond its allowance")
    at_point = _mp_lemma(Dm, a, v.log_phi, v.log_psi)
    assert abs(at_point - v.D) <= 1e-10 * (1.0 + abs(v.D)) + tol + inherited, (at_point, v.D)
    # 4. exact cases
    if (L == 1 and K == 1) or c.duplicate:
        exact = Dm[0, 0]
        _count("exact")
        assert abs(v.D - exact) <= 1e-9 * (1.0 + exact) + tol + inherited, (v.D, exact)
    # 5. documented order against the harmonic-mean bounds (library closed forms)
    if L == 1:
        h = float(M.log_harmonic_mean_bound(Dlib[0], beta))
        _count("harmonic equality")
        assert abs(v.D - h) <= 1e-9 * (1.0 + abs(h)) + tol, (v.D, h)
    mh = M.mixture_harmonic_bound(tm, bm, a)
    assert v.D <= mh + 1e-9 * (1.0 + abs(mh)) + tol, (v.D, mh)
    rng = np.random.default_rng(np.random.SeedSequence([L, K, d, int(1e6 * a) % 2**32]))
    usable = np.isfinite(Dm) | (a <= 1.0)
    for _ in range(10):
        rp = rng.dirichlet(np.ones(K), size=L) * usable
        rows = rp.sum(axis=1, keepdims=True)
        if np.any(rows <= 0):
            break
        rphi = rp / rows * zeta[:, None]
        rpsi = rng.dirichlet(np.ones(L), size=K).T * beta[None, :]
        with np.errstate(divide="ignore"):
            val = _mp_lemma(Dm, a, np.log(rphi), np.log(rpsi))
        assert val >= v.D - 1e-7 * (1.0 + abs(v.D)) - tol - inherited, (val, v.D)
    # 3. upper bound on the true divergence
    # renyi_bracket itself warns at alpha = 1e300 with means ~1e6 (bracket._edges overflows;
    # docs/handoff/issue-10-variational-fuzz.md): it is the reference only up to 1e200
    if reference and a <= 1e200:
        b = renyi_bracket(tm.components[0] if L == 1 else tm, bm, a, variational=False)
        assert b.lower <= v.D + tol, (b.lower, b.lower_method, v.D)
        _count("bracket lower")
        # the quadrature is a reference where it is accurate: below alpha = 1e-6 its log-integral
        # has an absolute floor ~1e-9 that its ``error`` does not show, and a result flagged
        # converged=False (D = inf, error NaN seen at D ~ 1.8e5 nats) is no reference; both
        # are quadrature defects reported in docs/handoff/issue-10-variational-fuzz.md
        if L == 1 and d == 1 and a >= 1e-6:
            try:
                q = M.renyi_quadrature(tm.components[0], bm, a)
            except ValueError as exc:  # its documented refusal (alpha = 1e160: rounding)
                assert "renyi_quadrature" in str(exc), exc
                _count("quadrature refused")
                return v
            if not q.converged:
                _count("quadrature not converged")
                return v
            assert math.isfinite(q.D), (v.D, q)
            assert v.D >= q.D - q.error - tol, (v.D, q)
            _count("quadrature")
    return v


@fuzz(200)
@given(cases())
def test_valid_inputs_fuzz(case: Case) -> None:
    _check_case(case)


@fuzz(4)
@given(st.sampled_from([0.5, 1.0 + 1e-9, 2.0, 5.0]), st.integers(0, 2**32 - 1))
def test_upper_bounds_quadrature_2d(alpha: float, seed: int) -> None:
    """d = 2, Gaussian target, 3 components: ``D >= renyi_quadrature - error`` (0.2-2 s per
    quadrature, hence 4 examples)."""
    rng = np.random.default_rng(seed)
    p = Gaussian(rng.standard_normal(2), _cov(rng, 2, False, 1.0, 1.0))
    comps = [Gaussian(rng.standard_normal(2), _cov(rng, 2, False, 1.0, 1.5)) for _ in range(3)]
    bm = GaussianMixture(_weights(rng, 3, None), comps)
    v = _solve(p, bm, alpha)
    q = M.renyi_quadrature(p, bm, alpha)
    if math.isinf(v.D):
        return
    assert math.isfinite(q.D) and v.D >= q.D - q.error - 1e-12 * (1 + v.D), (v.D, q)


# ----------------------------------------------------------------------------- regressions
@pytest.mark.parametrize("alpha", [1.0 - 1e-15, 1.0 - 1e-12, 1.0 - 1e-9, 1.0 + 1e-15, 1.0 + 1e-9])
def test_regression_near_one_is_an_upper_bound(alpha: float) -> None:
    """Defect found by this fuzzer: near alpha = 1 the Lemma value was formed as
    ``logsumexp(...) / (alpha - 1)``, losing eps |log phi| / |alpha - 1|; with duplicate
    components (true value known exactly) the "upper bound" came out 0.27 nats *below* the
    divergence at alpha = 1 + 1e-15 (and ``mixture_harmonic_bound`` drifted the same way).
    Now both agree with the mpmath closed form to 1e-12."""
    p = Gaussian([0.0, 1.0], [1.0, 2.0])
    q = Gaussian([0.5, -1.0], [1.5, 1.0])
    exact, _ = _mp_renyi(p.mean, _full(p), q.mean, _full(q), alpha)
    for w in ([0.5, 0.5], [0.3, 0.7], [1e-300, 1.0 - 1e-300]):
        qm = GaussianMixture(w, [q, q])
        for tgt in (p, GaussianMixture([0.4, 0.6], [p, p])):
            v = _solve(tgt, qm, alpha)
            assert v.D == pytest.approx(exact, rel=1e-12, abs=1e-12)
            assert M.mixture_harmonic_bound(tgt, qm, alpha) == pytest.approx(exact, rel=1e-12)


def test_regression_near_one_continuous_in_alpha() -> None:
    """The bound is continuous through alpha = 1 (the KL form): before the fix it jumped by
    1.5e-4 nats at alpha = 1 - 1e-12 and the mixture-harmonic bound by 2.5e-5."""
    tm = GaussianMixture([0.3, 0.7], [Gaussian(0.0, 1.0), Gaussian(3.0, 0.5)])
    bm = GaussianMixture(
        [1e-300, 0.2, 0.8], [Gaussian(-1.0, 2.0), Gaussian(1.0, 1.0), Gaussian(2.5, 0.7)]
    )
    kl = _solve(tm, bm, 1.0).D
    mh1 = M.mixture_harmonic_bound(tm, bm, 1.0)
    for eps in (1e-15, 1e-12, 1e-9):
        for a in (1.0 - eps, 1.0 + eps):
            assert abs(_solve(tm, bm, a).D - kl) <= 2e-9 + 1e-12
            assert abs(M.mixture_harmonic_bound(tm, bm, a) - mh1) <= 2e-9 + 1e-12


def test_regression_near_one_wide_spread() -> None:
    """Defect found by the thorough profile after the first near-one fix: the Lemma value was
    shifted by max v, and m + log S / u cancelled when a tiny-weight term had v ~ 3e4
    (D_lk up to 3e9): 1.1e-7 nats above the value at the returned point at alpha = 1 + 1e-15.
    Now shifted by the weighted mean (error of the KL form)."""
    tm = GaussianMixture([0.7038653123372861, 0.2961346876627139],
                         [Gaussian(867.5874686229421, 0.001586950573307146),
                          Gaussian(187.6559551994383, 73.95142697446359)])
    bm = GaussianMixture(
        [0.1557791319224462, 0.49222913370444876, 0.35199173437310505],
        [Gaussian(369.5986571835286, 168.45333757053024),
         Gaussian(-74.37227012890371, 0.005552460789619104),
         Gaussian(-54.21819377582763, 0.00014581718650094044)])
    _check_case(Case(tm, bm, 1.0 + 1e-15, 1.0, False))


@pytest.mark.parametrize("alpha", [5e-324, 1e-310, 1e160, 1e300])
def test_regression_extreme_alpha(alpha: float) -> None:
    """Defect found by this fuzzer: for alpha >= ~1e155 the solver scaling (alpha - 1) D_lk
    overflowed: RuntimeWarnings and ``D = inf`` for a finite divergence (``mixture_harmonic_bound``
    too); for a subnormal alpha the psi update formed ((alpha - 1) / alpha) D = -inf * 0 = NaN:
    RuntimeWarnings and ``D = inf``. Now: no warning, the exact value at the returned point
    (mpmath), an upper bound on the certified lower bound, and exact for duplicate components."""
    tm = GaussianMixture([0.3, 0.7], [Gaussian(0.0, 1.0), Gaussian(0.5, 0.8)])
    bm = GaussianMixture([0.5, 0.5], [Gaussian(-0.2, 1.0), Gaussian(0.4, 0.9)])
    case = Case(tm, bm, alpha, 1.0, False)
    v = _check_case(case)
    assert math.isfinite(v.D)
    dup = Case(GaussianMixture([0.3, 0.7], [tm.components[0]] * 2),
               GaussianMixture([0.5, 0.5], [bm.components[0]] * 2), alpha, 1.0, True)
    _check_case(dup)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mh = M.mixture_harmonic_bound(tm, bm, alpha)
    assert v.D <= mh * (1 + 1e-12) and math.isfinite(mh) and mh >= 0.0


def test_regression_feasible_psi_far_means_small_alpha() -> None:
    """Defect found by the thorough profile: with means ~1e4 apart at alpha = 1e-3 the psi
    update works with logs ~ -1e8, and ``_log_normalise`` formed ``v - (m + log s)``, whose
    rounding put the psi column sum 4.3e-9 off beta (an infeasible point). Now within 1e-13,
    and the bound equals the mpmath closed form (duplicate components)."""
    g = Gaussian([-248.22309171110945, 1203.3447242916259], [0.3530585630408593, 35.30585630408593])
    q = Gaussian([8725.468620159825, 6337.212376177671], [4.47736303184423, 447.73630318442304])
    tm = GaussianMixture([0.9996083146075878, 0.0003916853924121879], [g, g])
    v = _check_case(Case(tm, GaussianMixture([1.0], [q]), 1e-3, 100.0, True))
    assert abs(float(np.exp(v.log_psi).sum()) - 1.0) <= 1e-13  # type: ignore[arg-type]


def test_regression_subnormal_alpha_feasible_phi() -> None:
    """Defect found by the thorough profile: at alpha = 5e-324 the closed form returns
    rounding noise D ~ 7e-14, so (alpha - 1) D / alpha ~ -1e10 and a whole row of psi
    underflowed to 0; the polish then produced a phi row summing to 0 instead of zeta_l (an
    infeasible point whose value ignores that target component), and in d = 2 the psi update
    overflowed (RuntimeWarning). The polish now stops before an infeasible sweep."""
    tm = GaussianMixture([0.9690391519492841, 0.030960848050715944],
                         [Gaussian(0.0, 0.017894285780859994), Gaussian(0.0, 61.13076570151446)])
    bm = GaussianMixture([1.0], [Gaussian(0.0, 56.72411599894816)])
    v = _check_case(Case(tm, bm, 5e-324, 1.0, False))
    np.testing.assert_allclose(np.exp(v.log_phi).sum(axis=1), tm.weights, rtol=1e-12)  # type: ignore[arg-type]
    c = [[3.733632177658898, -3.47060427083015], [-3.47060427083015, 3.226235959915725]]
    tm2 = GaussianMixture([0.3, 0.7], [Gaussian([0.0, 0.0], c), Gaussian([0.0, 0.0], [1.0, 2.0])])
    bm2 = GaussianMixture([0.77, 0.23], [
        Gaussian([0.0, 0.0], [[3128.0420043467752, 1572.3299463872984],
                              [1572.3299463872984, 790.3906005548035]]),
        Gaussian([0.0, 0.0], [[35.5458327571973, 22.093249814257273],
                              [22.093249814257273, 13.732579394689198]])])
    _check_case(Case(tm2, bm2, 5e-324, 1e5, False))


_FAR_P = Gaussian(-248.22309171110945, 3.5305856304085927)
_FAR_Q = [Gaussian(-57.8032273725901, 0.011644223751767876),
          Gaussian(1547.5997776976105, 2.6701957668594583),
          Gaussian(-4621.938692034305, 54.99075661406077)]


def test_known_quadrature_defect_inf_for_finite_divergence() -> None:
    """Regression (was a strict xfail; fixed in renyi_quadrature by commit 40436a0):
    alpha = 5, d = 1: D_5(P||Q_3) < inf, so the mixture divergence is finite: 183276.99
    nats by a 1e6-point trapezoid rule of log f on [-50, 70] (the integrand's maximum is at
    x = 9.59; the variational bound is 183352.13), but renyi_quadrature returns D = inf with
    error NaN before the fix (its maximiser stopped at a wrong point; the P-coordinate run
    alone gave 181427, 1850 nats low, with error 1e-9)."""
    from scipy.special import logsumexp

    w = [0.036415790347966916, 0.5371627693326871, 0.426421440319346]
    mix = GaussianMixture(w, _FAR_Q)
    assert M.mixture_renyi_finite(_FAR_P, mix, 5.0)
    x = np.linspace(-50.0, 70.0, 1_000_001)
    vp, mu_p = float(_FAR_P.variances[0]), float(_FAR_P.mean[0])
    lp = -0.5 * (x - mu_p) ** 2 / vp - 0.5 * math.log(2 * math.pi * vp)
    lq = logsumexp([math.log(wk) - 0.5 * (x - c.mean[0]) ** 2 / c.variances[0]
                    - 0.5 * math.log(2 * math.pi * c.variances[0]) for wk, c in zip(w, _FAR_Q, strict=True)],
                   axis=0)
    D_ref = float(logsumexp(5.0 * lp - 4.0 * lq) + math.log(x[1] - x[0])) / 4.0
    assert D_ref <= _solve(_FAR_P, mix, 5.0).D
    q = M.renyi_quadrature(_FAR_P, mix, 5.0)
    assert math.isfinite(q.D) and abs(q.D - D_ref) <= q.error + 1e-6 * D_ref


def test_known_quadrature_defect_error_floor_small_alpha() -> None:
    """Regression (was a strict xfail; fixed by commit 40436a0): at alpha = 1e-12 the
    quadrature (6.3e-9) exceeded the harmonic *upper* bound (5.3e-9) while claiming error
    3.5e-13: its log-integral missed ~1e-9 of Phi (a narrow component's tail)."""
    mix = GaussianMixture([0.9996083146075878, 0.0003916853924121879], _FAR_Q[:2])
    q = M.renyi_quadrature(_FAR_P, mix, 1e-12)
    h = M.harmonic_mean_bound(_FAR_P, mix, 1e-12).D
    assert q.D - q.error <= h


def test_known_renyi_defect_small_alpha_floor() -> None:
    """Regression (was a strict xfail; fixed in mis_theory/renyi.py by another helper, in the
    working tree at 13:47 UTC): renyi_divergence had an absolute floor of ~1.1e-8 nats as
    alpha -> 0 for this pair
    (condition numbers 1e5; mpmath: 2.7e-12 at alpha = 1e-20, 0.0268582602 at 1e-10), beyond
    its stated allowance max(1e-12, 8 d eps kappa) relative (bracket._closed_form_rtol)."""
    p = Gaussian([0.0, 0.0], [[3.5039129392879813, -0.1158108506749281],
                              [-0.1158108506749281, 0.0038628801056714724]])
    q = Gaussian([0.0, 0.0], [[3424.2414433015524, 8032.527089838445],
                              [8032.527089838445, 18844.012949956494]])
    kappa = max(_cond(p), _cond(q))
    for a in (1e-20, 1e-10):
        exact, _ = _mp_renyi(p.mean, _full(p), q.mean, _full(q), a)
        got = renyi_divergence(p, q, a)
        assert abs(got - exact) <= max(1e-12, 16 * EPS * kappa) * (1.0 + exact), (a, got, exact)


def test_infinite_family_but_finite_divergence_d2() -> None:
    """Module docstring example: every D_2(P||Q_k) = inf, so the Lemma family (and the bound)
    is inf, though D_2(P||Phi) < inf (mixture_renyi_finite): inf is about the family only."""
    p = Gaussian([0.0, 0.0], [1.0, 1.0])
    comps = []
    for deg in (0.0, 60.0, 120.0):
        v = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
        prec = np.eye(2) + 3.0 * np.outer(v, v)
        comps.append(Gaussian([0.0, 0.0], np.linalg.inv(prec)))
    mix = GaussianMixture([1 / 3, 1 / 3, 1 / 3], comps)
    b = _solve(p, mix, 2.0)
    assert b.D == math.inf and b.status == "infinite"
    assert M.mixture_renyi_finite(p, mix, 2.0)


# ----------------------------------------------------------------------------- invalid inputs
NAN, INF = math.nan, math.inf
BAD_SCALARS: list[Any] = [NAN, INF, -INF, 1j, True, "0.5", None, 10**400, object()]
BAD_ALPHAS: list[Any] = [NAN, 0.0, -0.0, -1.0, INF, -INF, 10**400, True, False, "2", 2j, None,
                         np.array([2.0, 3.0]), [2.0], object()]
ARG_NAMES = ("target", "behaviour", "alpha", "mean", "cov", "weights", "components",
             "dimension")


def _assert_refused(fn: Any, *args: Any) -> None:
    """``fn(*args)`` raises ValueError/TypeError naming an argument (nothing else, no NaN)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            out = fn(*args)
        except (ValueError, TypeError) as exc:
            assert type(exc).__module__ == "builtins", type(exc)
            assert any(n in str(exc) for n in ARG_NAMES), str(exc)
            return
    raise AssertionError(f"accepted invalid input {args!r}: {out!r}")


@st.composite
def invalid_calls(draw: st.DrawFn) -> tuple[Any, ...]:
    """(callable, *args) whose call must be refused."""
    d = draw(st.integers(1, 3))
    good = GaussianMixture([0.5, 0.5], [Gaussian(np.zeros(d), np.ones(d)),
                                        Gaussian(np.ones(d), 2.0 * np.ones(d))])
    kind = draw(st.integers(0, 6))
    if kind == 0:  # bad alpha
        return (M.variational_bound, good, good, draw(st.sampled_from(BAD_ALPHAS)))
    if kind == 1:  # not a mixture / Gaussian
        bad = draw(st.sampled_from(["mix", None, np.zeros(d), [good.components[0]], 3.0,
                                    GaussianBatch(np.zeros((2, d)), np.ones((2, d)))]))
        if draw(st.booleans()):
            return (M.variational_bound, bad, good, 2.0)
        return (M.variational_bound, good, bad, 2.0)
    if kind == 2:  # dimension mismatch
        other = Gaussian(np.zeros(d + 1), np.ones(d + 1))
        return (M.variational_bound, good, other, draw(st.sampled_from([0.5, 1.0, 2.0])))
    if kind == 3:  # bad mean
        mean = draw(st.one_of(
            st.sampled_from(BAD_SCALARS),
            st.lists(st.sampled_from(BAD_SCALARS + [0.0]), min_size=d, max_size=d).filter(
                lambda m: any(not isinstance(x, float) or not math.isfinite(x) for x in m)),
            st.just(np.zeros((d, 2))), st.just([]),
        ))
        return (Gaussian, mean, np.ones(d))
    if kind == 4:  # bad covariance
        covs: list[Any] = [np.full(d, NAN), np.full(d, -1.0), np.zeros(d), np.ones(d + 1),
                           np.full((d, d), INF), np.ones((d, d + 1)), "1", np.full(d, 1j),
                           [[True] * d] * d]
        if d >= 2:
            A = np.eye(d)
            A[0, 1] = 0.5  # not symmetric
            N = np.eye(d)
            N[0, 0] = -1e-3  # symmetric, not positive definite
            S = np.ones((d, d))  # singular (PSD but not PD)
            covs += [A, N, S]
        return (Gaussian, np.zeros(d), draw(st.sampled_from(covs)))
    if kind == 5:  # bad weights
        w = draw(st.sampled_from([[0.5, 0.6], [1.0, -0.0, 0.1], [NAN, 1.0], [1.5, -0.5],
                                  [1.0], ["0.5", "0.5"], [True, False], [0.5 + 0j, 0.5],
                                  [INF, 0.0], [], [0.3, 0.3]]))
        return (GaussianMixture, w, list(good.components))
    comps = draw(st.sampled_from([[], ["g"], None, 3, [good.components[0], Gaussian(np.zeros(d + 1), np.ones(d + 1))]]))
    return (GaussianMixture, [1.0] if isinstance(comps, list) and len(comps) == 1 else [0.5, 0.5], comps)


@fuzz(150)
@given(invalid_calls())
@example((M.variational_bound, Gaussian(0.0, 1.0), Gaussian(0.0, 1.0), NAN))
@example((M.variational_bound, Gaussian(0.0, 1.0), Gaussian(0.0, 1.0), True))
@example((M.variational_bound, Gaussian(0.0, 1.0), Gaussian(0.0, 1.0), "2"))
def test_invalid_inputs_fuzz(call: tuple[Any, ...]) -> None:
    fn, *args = call
    _assert_refused(fn, *args)


def test_alpha_one_is_kl_and_accepted() -> None:
    """alpha = 1 is not refused: it is the Hershey-Olsen KL bound, exact for one component."""
    p, q = Gaussian([0.0, 1.0], [1.0, 2.0]), Gaussian([0.5, -1.0], [1.5, 1.0])
    exact, _ = _mp_renyi(p.mean, _full(p), q.mean, _full(q), 1.0)
    assert _solve(p, q, 1.0).D == pytest.approx(exact, rel=1e-12)
