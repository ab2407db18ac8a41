"""Periodic orbits by harmonic balance (HB), with Floquet multipliers by the monodromy through
one variational integration, by the Magnus integral of the sampled Jacobian, or by Hill's method.

**Unknowns.** A self-excited whirl has an unknown frequency ω, so the orbit is written in the
phase τ = ωt ∈ [0, 2π) as a truncated Fourier series of the scaled state u = q/s (positions in c_b,
velocities in √(g c_b), as `rotorjax.analysis.simulate` scales them):

    u(τ) = a_0 + Σ_{k=1..H} a_k cos kτ + b_k sin kτ,

and the unknowns are the (2H+1)·n coefficients and w = ω/ω_ref. NLvib's and MatCont's HB use the
same real cos/sin basis.

**Residual (alternating frequency/time).** The harmonics of u̇ = f(u) are balanced:
ω·D·c − F(c) = 0, with D the derivative in the cos/sin basis (d/dτ cos kτ = −k sin kτ) and F(c)
the first H harmonics of f evaluated at N time points τ_j = 2πj/N: `jnp.fft.irfft` synthesises
u(τ_j), the bearing forces are evaluated at all N points in one batch (`vmap`), and
`jnp.fft.rfft` analyses them. N ≥ 2H + 1 (N > 2H + 1 reduces aliasing of the strongly nonlinear
film force). The equations are divided by ω_ref so that they are O(c).

**Phase condition.** The orbit may be shifted in τ; the integral phase condition of AUTO and
MatCont, ∫⟨u(τ), u_ref′(τ)⟩ dτ = 0 against a reference orbit (the guess, or the previous point
of a branch), removes that freedom: Σ_k k(a_k·b_ref,k − b_k·a_ref,k) = 0.

**Jacobian.** `optimistix.Newton` differentiates the residual with `jax.jacfwd`. The AFT map is
wrapped in a custom JVP whose rule evaluates the state Jacobian ∂f/∂u at the N time points once
and applies it to every tangent. The state Jacobian is the system's `jacobian` (forward-mode
autodiff with four tangents through each distinct bearing's film, the rest of f being linear),
so the (2H+1)·n + 1 tangents of `jacfwd` cost 4·N film tangents per bearing instead of
N·((2H+1)·n + 1). The rule is the exact derivative of the discrete residual (no finite
differences). Tangents with respect to the system's parameters are propagated too, so implicit
differentiation of the solve reaches them.

**Floquet multipliers.**
- `floquet="monodromy"`: the monodromy matrix ∂φ_T/∂u0 by `jax.jacfwd` through one diffrax
  period from the converged orbit's state at τ = 0 (the reference of the shooting solver).
- `floquet="hill"`: Hill's method. The Jacobian of the harmonic equations with respect to the
  coefficients, A = ω·D − ∂F/∂c, has the eigenvalues λ + ikω (k = −H … H) of each Floquet
  exponent λ. The n exponents are taken as the eigenvalues whose eigenvectors carry the most weight
  in the low harmonics (the symmetric-eigenvector sorting of Lazarus & Thomas 2010, which is robust
  where sorting by |Im λ| fails near ω/2); the multipliers are exp(λT). The test suite checks it
  against the monodromy.
- `floquet="magnus"`: the monodromy of the variational equation δu' = A(t)·δu, with A = ∂f/∂u at
  the N AFT times (the samples Hill's matrix is made of) interpolated trigonometrically, by the
  fourth-order Magnus method (`magnus_monodromy`). It needs no flow of the nonlinear system and
  its eigenproblem is n×n, where Hill's is (2H+1)n × (2H+1)n (at H = 16 on the Jeffcott rotor,
  8 against 264); both converge to the Floquet multipliers of the same sampled A(t), so they
  agree to the Magnus error (tested). Continuation uses it.

**Truncation check.** The converged coefficients, padded with zeros to 2H harmonics, are put into
the 2H-harmonic residual; its largest entry (relative to the largest coefficient) estimates the
truncation error. It is reported as `PeriodicOrbit.truncation_error`, and a warning names it when
it is above `truncation_tol`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.scipy.linalg
import numpy as np
import optimistix as optx

from ... import _programs
from ...system._base import AbstractSystem
from ._orbit import (
    COLLAPSE_AMPLITUDE,
    PeriodicOrbit,
    PeriodicOrbitError,
    VectorField,
    _problem,
    orbit_status,
    semi_amplitude,
)
from ._shooting import _analyse, _config

DEFAULT_HARMONICS = 12
DEFAULT_NEWTON_TOL = 1e-10
DEFAULT_TRUNCATION_TOL = 1e-5
N_DENSE = 512  # samples of the returned orbit (the trig polynomial, so exact at each sample)
FLOQUET_METHODS = ("hill", "magnus", "monodromy")


class HBConfig(eqx.Module):
    """Static settings of a harmonic-balance solve."""

    n_harmonics: int = eqx.field(static=True)
    n_time: int = eqx.field(static=True)
    newton_tol: float = eqx.field(static=True)
    max_newton: int = eqx.field(static=True)

    def newton(self) -> optx.Newton:
        """Newton, stopped once its step is below √newton_tol / 10 (and the residual before
        it too). Newton converges quadratically here, so the point after such a step lies
        within about its square of the solution: the step that a `newton_tol` test on the step
        would add only confirms it. Whether the returned point solves the equations is decided
        on its residual against `newton_tol` (`_converged`)."""
        tol = STEP_TOL_FACTOR * self.newton_tol**0.5
        return optx.Newton(rtol=tol, atol=tol)


STEP_TOL_FACTOR = 0.1
"""Newton's step tolerance as a multiple of √newton_tol (`HBConfig.newton`)."""


def hb_config(n_harmonics, n_time, newton_tol, max_newton) -> HBConfig:
    H = int(n_harmonics)
    if H < 1 or H != n_harmonics:
        raise ValueError(f"n_harmonics = {n_harmonics!r} is invalid: must be an integer >= 1")
    N = 4 * H if n_time is None else int(n_time)
    if n_time is not None and N != n_time:
        raise ValueError(f"n_time = {n_time!r} is invalid: must be an integer")
    if N < 2 * H + 1:
        raise ValueError(
            f"n_time = {n_time!r} is invalid for n_harmonics = {H}: the time grid must have at "
            f"least 2·n_harmonics + 1 = {2 * H + 1} points (more reduce aliasing)"
        )
    tol = float(newton_tol)
    if not tol > 0:
        raise ValueError(f"newton_tol = {newton_tol!r} is invalid: must be > 0")
    m = int(max_newton)
    if m < 1:
        raise ValueError(f"max_newton = {max_newton!r} is invalid: must be an integer >= 1")
    return HBConfig(n_harmonics=H, n_time=N, newton_tol=tol, max_newton=m)


# ------------------------------------------------------------------------------------------------
# the Fourier basis


def synthesise(C, n_time: int):
    """u(τ_j), j = 0 … N−1, from the real coefficients C, shape (2H+1, n): rows a_0, a_1…a_H,
    b_1…b_H."""
    H = (C.shape[0] - 1) // 2
    a0, a, b = C[0], C[1 : H + 1], C[H + 1 :]
    X = jnp.zeros((n_time // 2 + 1, C.shape[1]), jnp.result_type(C, 1j))
    X = X.at[0].set(n_time * a0)
    X = X.at[1 : H + 1].set(0.5 * n_time * (a - 1j * b))
    return jnp.fft.irfft(X, n=n_time, axis=0)


def analyse(F, H: int):
    """The first H harmonics (rows as in `synthesise`) of samples F (N, n) at τ_j = 2πj/N."""
    N = F.shape[0]
    X = jnp.fft.rfft(F, axis=0) / N
    return jnp.concatenate(
        [jnp.real(X[:1]), 2 * jnp.real(X[1 : H + 1]), -2 * jnp.imag(X[1 : H + 1])]
    )


def derivative(C):
    """Coefficients of du/dτ: cos_k ← k·b_k, sin_k ← −k·a_k."""
    H = (C.shape[0] - 1) // 2
    k = jnp.arange(1, H + 1, dtype=C.dtype)[:, None]
    a, b = C[1 : H + 1], C[H + 1 :]
    return jnp.concatenate([jnp.zeros_like(C[:1]), k * b, -k * a])


def _phase(C, C_ref):
    """∫⟨u, u_ref′⟩ dτ / π, normalised by |u_ref′|."""
    d_ref = derivative(C_ref)
    return jnp.sum(C[1:] * d_ref[1:]) / jnp.maximum(jnp.sqrt(jnp.sum(d_ref**2)), 1e-300)


# ------------------------------------------------------------------------------------------------
# the residual


@eqx.filter_custom_jvp
def _aft(C, problem, omega, *, n_time):
    """F(c): the first H harmonics of f(u(τ_j), Ω) (see the module docstring)."""
    H = (C.shape[0] - 1) // 2
    U = synthesise(C, n_time)
    return analyse(jax.vmap(lambda u: problem.rhs(u, omega))(U), H)


@_aft.def_jvp
def _aft_jvp(primals, tangents, *, n_time):
    out, dout, _ = _aft_rule(primals, tangents, n_time)
    return out, dout


def _aft_rule(primals, tangents, n_time):
    """The AFT map's value, its tangent, and the state Jacobian at the N time points."""
    C, problem, omega = primals
    dC, dproblem, domega = tangents
    H = (C.shape[0] - 1) // 2
    U = synthesise(C, n_time)

    # f, the state Jacobian and (when the speed varies) ∂f/∂Ω at every time point, from one pass
    # through the films: they depend on the primals only, so under `jacfwd` (a tangent batch)
    # they are computed once and applied to every tangent
    speed = domega is not None
    lin = jax.vmap(lambda u: problem.linearise(u, omega, speed=speed))(U)
    Fu, J = lin[0], lin[1]
    out = analyse(Fu, H)
    dF = jnp.zeros_like(Fu)
    if dC is not None:
        dF = dF + jnp.einsum("jab,jb->ja", J, synthesise(dC, n_time))
    if speed:
        dF = dF + lin[2] * domega
    if jax.tree_util.tree_leaves(dproblem):
        # the parameters' tangents (e.g. implicit differentiation with respect to the design)
        def g(p):
            return jax.vmap(lambda u: p.rhs(u, omega))(U)

        _, dFp = eqx.filter_jvp(g, (problem,), (dproblem,))
        dF = dF + dFp
    return out, analyse(dF, H), J


@eqx.filter_custom_jvp
def _aft_sampled(C, problem, omega, *, n_time):
    """`(F(c), J)`: the AFT map of `_aft` and, beside it, the state Jacobian ∂f/∂u at the N time
    points (scaled units, 1/s; shape (N, n, n)) that its derivative is made of. Under Newton's
    linearisation the Jacobian comes from the same film pass as the tangents, so a corrector
    that returns it as its aux has the Floquet samples of its last iterate for free. The
    Jacobian output carries no derivative."""
    U = synthesise(C, n_time)
    Fu, J = jax.vmap(lambda u: problem.linearise(u, omega))(U)
    return analyse(Fu, (C.shape[0] - 1) // 2), J


@_aft_sampled.def_jvp
def _aft_sampled_jvp(primals, tangents, *, n_time):
    out, dout, J = _aft_rule(primals, tangents, n_time)
    return (out, J), (dout, jnp.zeros_like(J))


def hb_equations(C, w, omega, problem, omega_ref, n_time):
    """The balance ω·D·c − F(c), divided by ω_ref, shape (2H+1, n); ω = w·ω_ref."""
    return w * derivative(C) - _aft(C, problem, omega, n_time=n_time) / omega_ref


def _unpack(y, H, n):
    return y[: (2 * H + 1) * n].reshape(2 * H + 1, n), y[(2 * H + 1) * n]


@_programs.jit
def hb_solve(problem, omega, C0, w0, C_ref, omega_ref, cfg: HBConfig):
    """Newton (optimistix) on the balance and the phase condition at fixed Ω."""
    H, n = cfg.n_harmonics, C0.shape[1]

    def G(y, args):
        C, w = _unpack(y, H, n)
        r = hb_equations(C, w, omega, problem, omega_ref, cfg.n_time)
        return jnp.concatenate([r.reshape(-1), _phase(C - C_ref, C_ref)[None]])

    y0 = jnp.concatenate([C0.reshape(-1), jnp.asarray(w0, C0.dtype)[None]])
    sol = optx.root_find(
        G,
        cfg.newton(),
        y0,
        max_steps=cfg.max_newton,
        throw=False,
    )
    y = sol.value
    res = jnp.max(jnp.abs(G(y, None)))
    ok = _converged(y, res, cfg)
    C, w = _unpack(y, H, n)
    return C, w, ok, res, sol.stats["num_steps"]


def _converged(y, res, cfg):
    """The equations met to `newton_tol` at the returned point (largest entry of the residual),
    whatever Newton's own verdict: its stopping test is on the step (`HBConfig.newton`), and an
    ill-conditioned Jacobian (cond ~ 1e6 near a fold) lets the steps dither after the residual
    has reached round-off. The equations, not the step, define the orbit."""
    return (res <= cfg.newton_tol) & jnp.all(jnp.isfinite(y))


# ------------------------------------------------------------------------------------------------
# Floquet multipliers by Hill's method


def hill_matrix(C, w, omega, problem, omega_ref, n_time):
    """A = ∂(ω·D·c − F(c))/∂c in physical time units [1/s], shape ((2H+1)n, (2H+1)n)."""
    H, n = (C.shape[0] - 1) // 2, C.shape[1]

    def r(c):
        return (
            omega_ref * hb_equations(c.reshape(2 * H + 1, n), w, omega, problem, omega_ref, n_time)
        ).reshape(-1)

    return jax.jacfwd(r)(C.reshape(-1))


def hill_exponents(A, H: int, n: int, whirl):
    """The n Floquet exponents λ from the Hill matrix A at the whirl frequency ω [rad/s].

    −A has the eigenvalues λ + ikω of each exponent λ (a family; exp((λ + ikω)T) = exp(λT), so
    which member represents it does not change the multiplier). Truncation also leaves eigenvalues
    that belong to no family (approximations of the range of the fast, strongly time-varying film
    damping: they have no shifted partners). The choice:
    - a member's family residual is the distance from λ ± iω to the nearest eigenvalues, over ω:
      spectrally small for a resolved exponent, O(1) for a truncation artefact;
    - one member per family: eigenvalues with |Im| > ω/2 rank last, and of two members of one
      family (λ_i − λ_j ≈ ±iω) the worse-scored is dropped.
    The sorting is tested against the monodromy by integration."""
    lam = jnp.linalg.eigvals(-A)
    shift = 1j * whirl
    d = jnp.abs(lam[:, None] - lam[None, :])

    def nearest(z):
        return jnp.min(jnp.abs(z[:, None] - lam[None, :]), axis=1)

    resid = (nearest(lam + shift) + nearest(lam - shift)) / whirl
    outside = jnp.abs(jnp.imag(lam)) > 0.5 * whirl * (1 + 1e-6)
    score = resid + 1e3 * outside
    order = jnp.argsort(score)
    lam_s, score_s = lam[order], score[order]
    # same family: λ_i − λ_j ≈ ±iω (relative to ω)
    dd = lam_s[:, None] - lam_s[None, :]
    fam = (jnp.abs(dd - shift) < 1e-3 * whirl) | (jnp.abs(dd + shift) < 1e-3 * whirl)
    earlier = jnp.tril(jnp.ones_like(d, dtype=bool), k=-1)
    duplicate = jnp.any(fam & earlier, axis=1)
    idx = jnp.argsort(score_s + 1e6 * duplicate)[:n]
    return lam_s[idx]


# ------------------------------------------------------------------------------------------------
# Floquet multipliers by the Magnus integral of the sampled Jacobian

# Magnus steps over a period: 4 per AFT time point, at least 256. The fourth-order error falls
# 16-fold per doubling; at these counts it is below the error of sampling the Jacobian at the N
# AFT times, which both this method and Hill's share (test_harmonic_balance: the closed-form
# rotating system, and the multipliers against Hill's and the diffrax monodromy).
MAGNUS_STEPS_PER_SAMPLE = 4
MAGNUS_MIN_STEPS = 256
_GAUSS = (0.5 - np.sqrt(3.0) / 6.0, 0.5 + np.sqrt(3.0) / 6.0)


def interpolate_periodic(samples, taus):
    """The trigonometric interpolant of `samples` (N, ...) at τ_j = 2πj/N, evaluated at `taus`
    (M,): the unique trig polynomial of degree N/2 (its Nyquist term a cosine, so the interpolant
    is real) through the samples, spectrally accurate for a smooth periodic function."""
    N = samples.shape[0]
    X = jnp.fft.fft(samples, axis=0) / N
    k = np.fft.fftfreq(N, 1.0 / N)
    E = jnp.exp(1j * taus[:, None] * k[None, :])
    if N % 2 == 0:
        E = E.at[:, N // 2].set(jnp.cos(0.5 * N * taus))
    return jnp.real(jnp.tensordot(E, X, axes=1))


def magnus_monodromy(J, period, steps: int | None = None):
    """The monodromy Φ(T) of δu' = A(t)·δu over one period, from A = ∂f/∂u sampled at the N AFT
    times t_j = jT/N (`J`, shape (N, n, n), in 1/s).

    A(t) is the trigonometric interpolant of the samples (`interpolate_periodic`), the same N
    samples that Hill's matrix is built from. The integral is the fourth-order Magnus method with
    two Gauss points per step (Iserles & Nørsett; Blanes, Casas & Ros): over a step h,
    Ω = h/2·(A₁ + A₂) + √3/12·h²·[A₂, A₁] and Φ ← exp(Ω)·Φ. A matrix exponential per step makes it
    exact for a constant A and stable for the stiff, fast-decaying film modes whatever the step.
    The M exponentials (`steps`; default max(4N, 256)) are independent (one batch); their ordered
    product is a tree of matrix products."""
    N, n = J.shape[0], J.shape[1]
    M = max(MAGNUS_STEPS_PER_SAMPLE * N, MAGNUS_MIN_STEPS) if steps is None else int(steps)
    h = 2 * jnp.pi / M
    starts = jnp.arange(M) * h
    taus = jnp.concatenate([starts + _GAUSS[0] * h, starts + _GAUSS[1] * h])
    A = interpolate_periodic(J, taus)
    A1, A2 = A[:M], A[M:]
    dt = period / M
    Om = 0.5 * dt * (A1 + A2) + (np.sqrt(3.0) / 12.0) * dt**2 * (A2 @ A1 - A1 @ A2)
    P = jax.scipy.linalg.expm(Om)
    # the ordered product Φ_M ⋯ Φ_1, pairwise (padded with identities to a power of two)
    size = 1 << (M - 1).bit_length()
    if size > M:
        P = jnp.concatenate([P, jnp.broadcast_to(jnp.eye(n, dtype=P.dtype), (size - M, n, n))])
    while P.shape[0] > 1:
        P = P[1::2] @ P[0::2]
    return P[0]


def sampled_jacobian(problem, C, omega, n_time):
    """∂f/∂u (scaled units, 1/s) at the N AFT times of the orbit with coefficients C."""
    U = synthesise(C, n_time)
    return jax.vmap(lambda u: problem.jacobian(u, omega))(U)


@_programs.jit
def _magnus_multipliers(problem, C, w, omega, omega_ref, n_time):
    """(multipliers, monodromy in scaled units) by `magnus_monodromy`."""
    T = 2 * jnp.pi / (w * omega_ref)
    Phi = magnus_monodromy(sampled_jacobian(problem, C, omega, n_time), T)
    return jnp.linalg.eigvals(Phi), Phi


# ------------------------------------------------------------------------------------------------
# the public solve


def _fit_trajectory(ts, qs, scale, H):
    """Fourier coefficients of one sampled period (ts uniform over [0, T)), and ω = 2π/T."""
    ts = np.asarray(ts, float)
    qs = np.asarray(qs, float) / np.asarray(scale)[None, :]
    N = ts.shape[0]
    if N < 2 * H + 1:
        raise ValueError(
            f"guess trajectory has {N} samples: fitting n_harmonics = {H} needs >= {2 * H + 1}"
        )
    T = (ts[-1] - ts[0]) * N / (N - 1)
    C = np.asarray(analyse(jnp.asarray(qs), H))
    return C, 2 * np.pi / T


def _coefficients_from_guess(problem, guess, omega, H):
    """(C, ω) from a HopfResult, a PeriodicOrbit, or a trajectory (ts, qs) over one period."""
    from .._hopf import HopfResult

    s = np.asarray(problem.scale)
    if isinstance(guess, PeriodicOrbit):
        hb = guess.harmonics
        if hb is not None and hb.shape[0] == 2 * H + 1:
            return np.asarray(hb), 2 * np.pi / float(guess.period)
        if hb is not None:
            return _resize(np.asarray(hb), H), 2 * np.pi / float(guess.period)
        n_pts = max(4 * H, 64)
        t = np.linspace(0.0, float(guess.period), n_pts, endpoint=False)
        qs = _resample(np.asarray(guess.ts), np.asarray(guess.orbit), float(guess.period), t)
        return _fit_trajectory(t, qs, s, H)
    if isinstance(guess, HopfResult):
        T = float(guess.period(omega))
        t = np.linspace(0.0, T, max(4 * H, 64), endpoint=False)
        return _fit_trajectory(t, np.asarray(guess.state(omega, t)), s, H)
    try:
        ts, qs = guess
        ts = np.asarray(ts, float)
        qs = np.asarray(qs, float)
    except (TypeError, ValueError):
        raise ValueError(
            f"guess = {guess!r} is invalid: must be a HopfResult, a PeriodicOrbit, or a state "
            "trajectory (ts, qs) sampled uniformly over one period"
        ) from None
    if ts.ndim != 1 or qs.ndim != 2 or qs.shape != (ts.shape[0], problem.n):
        raise ValueError(
            f"guess trajectory is invalid: ts has shape {ts.shape} and qs {qs.shape}; must be "
            f"(N,) and (N, {problem.n}), one period sampled uniformly"
        )
    if not (np.all(np.isfinite(ts)) and np.all(np.isfinite(qs))):
        raise ValueError("guess trajectory is invalid: it holds a non-finite state or time")
    if not np.all(np.diff(ts) > 0):
        raise ValueError("guess trajectory is invalid: ts must increase")
    return _fit_trajectory(ts, qs, s, H)


def _resize(C, H):
    """Coefficients truncated or zero-padded to H harmonics."""
    H0 = (C.shape[0] - 1) // 2
    out = np.zeros((2 * H + 1, C.shape[1]))
    m = min(H, H0)
    out[0] = C[0]
    out[1 : m + 1] = C[1 : m + 1]
    out[H + 1 : H + 1 + m] = C[H0 + 1 : H0 + 1 + m]
    return out


def _resample(ts, qs, T, t):
    """Periodic linear interpolation of a sampled orbit onto t."""
    tt = np.concatenate([ts, [ts[0] + T]])
    qq = np.concatenate([qs, qs[:1]], axis=0)
    return np.stack([np.interp(t, tt, qq[:, j]) for j in range(qs.shape[1])], axis=1)


def _dense(problem, C, T):
    """The orbit at N_DENSE times over one period (SI), with its amplitude, largest ε_rub and
    largest peak-to-peak excursion of a scaled state (the collapse test), in one program."""
    us = synthesise(C, N_DENSE)
    qs = us * problem.scale
    ts = jnp.arange(N_DENSE) * (T / N_DENSE)
    amp = semi_amplitude(jax.vmap(problem.amplitude_signal)(qs))
    rub = jnp.max(jax.vmap(problem.rub)(qs))
    size = jnp.max(jnp.max(us, axis=0) - jnp.min(us, axis=0))
    return ts, qs, amp, rub, size


_dense_jit = eqx.filter_jit(_dense)


def balance_and_truncation(problem, C, w, omega, omega_ref, n_time):
    """`(r, error)` from one pass of f over the 2N-point grid: the balance r (as `hb_equations`
    at N points: f at the grid's even points, which are the N AFT times) and the truncation
    error (module docstring: the 2H-harmonic residual at the zero-padded coefficients, largest
    entry relative to the largest coefficient)."""
    H, n = (C.shape[0] - 1) // 2, C.shape[1]
    C2 = jnp.zeros((4 * H + 1, n), C.dtype)
    C2 = C2.at[: H + 1].set(C[: H + 1]).at[2 * H + 1 : 3 * H + 1].set(C[H + 1 :])
    f = jax.vmap(lambda u: problem.rhs(u, omega))(synthesise(C2, 2 * n_time))
    r = w * derivative(C) - analyse(f[::2], H) / omega_ref
    r2 = w * derivative(C2) - analyse(f, 2 * H) / omega_ref
    return r, jnp.max(jnp.abs(r2)) / jnp.maximum(jnp.max(jnp.abs(C[1:])), 1e-300)


@_programs.jit
def truncation_error(problem, C, w, omega, omega_ref, n_time):
    """Largest entry of the 2H-harmonic residual at the H-harmonic solution, relative to the
    largest coefficient (module docstring)."""
    return balance_and_truncation(problem, C, w, omega, omega_ref, n_time)[1]


@_programs.jit
def _hill_multipliers(problem, C, w, omega, omega_ref, n_time):
    H, n = (C.shape[0] - 1) // 2, C.shape[1]
    A = hill_matrix(C, w, omega, problem, omega_ref, n_time)
    lam = hill_exponents(A, H, n, w * omega_ref)
    T = 2 * jnp.pi / (w * omega_ref)
    return jnp.exp(lam * T)


def orbit_from_coefficients(
    problem,
    omega,
    C,
    w,
    omega_ref,
    ok,
    res,
    steps,
    hb: HBConfig,
    floquet,
    flow_cfg,
    stats,
    analysis=None,
) -> PeriodicOrbit:
    """A `PeriodicOrbit` from converged (or failed) HB coefficients, with its status.
    `floquet=None` leaves the multipliers and the truncation error unset (NaN): for the points
    that only locate a fold. `analysis`: the truncation error and Magnus multipliers that the
    corrector measured already (`hb_arclength`'s `CycleAnalysis`), used for `floquet="magnus"`
    instead of measuring them again."""
    C = jnp.asarray(C)
    n = problem.n
    freq = float(w) * float(omega_ref)
    finite = bool(np.all(np.isfinite(np.asarray(C)))) and np.isfinite(freq) and freq > 0
    T = 2 * np.pi / freq if finite else float("nan")
    if finite:
        ts, qs, amp, max_rub, size = _dense_jit(problem, C, jnp.asarray(T))
        amp, max_rub, size = float(amp), float(max_rub), float(size)
    else:
        ts = jnp.full((N_DENSE,), jnp.nan)
        qs = jnp.full((N_DENSE, n), jnp.nan)
        amp = max_rub = float("nan")
        size = 0.0
    M_si = jnp.full((n, n), jnp.nan)
    mult = jnp.full((n,), jnp.nan + 0j)
    err = float("nan")
    if floquet is not None and bool(ok) and finite and size >= COLLAPSE_AMPLITUDE and max_rub < 1.0:
        if analysis is not None and floquet == "magnus":  # the corrector's CycleAnalysis
            err = float(analysis.truncation_error)
            mult, M = analysis.multipliers, analysis.monodromy
        else:
            om = jnp.asarray(omega, C.dtype)
            wj, rj = jnp.asarray(w), jnp.asarray(omega_ref)
            err = float(truncation_error(problem, C, wj, om, rj, hb.n_time))
            if floquet == "monodromy":
                u0 = qs[:1] / problem.scale  # the orbit at τ = 0 (scaled)
                M, *_ = _analyse(problem, u0, jnp.asarray(T), om, flow_cfg, 2)
                mult = jnp.asarray(np.linalg.eigvals(np.asarray(M)))
                stats = dict(stats, flow_evaluations=stats.get("flow_evaluations", 0) + 1)
            elif floquet == "magnus":
                mult, M = _magnus_multipliers(problem, C, wj, om, rj, hb.n_time)
            else:
                mult = _hill_multipliers(problem, C, wj, om, rj, hb.n_time)
        if floquet in ("monodromy", "magnus"):  # the monodromy (scaled) in SI units
            s = np.asarray(problem.scale)
            M_si = jnp.asarray(s[:, None] * np.asarray(M) / s[None, :])
    status = orbit_status(ok, res, finite, size, max_rub)
    return PeriodicOrbit(
        omega=float(omega),
        period=float(T),
        state=qs[0],
        ts=ts,
        orbit=qs,
        multipliers=mult,
        monodromy=M_si,
        amplitude=float(amp),
        max_rub=max_rub,
        residual=float(res),
        status=int(status),
        stats=dict(stats, newton_steps=int(steps), n_harmonics=hb.n_harmonics, n_time=hb.n_time),
        segment_states=qs[:1] / problem.scale,
        method="harmonic_balance",
        harmonics=C,
        truncation_error=err,
    )


def harmonic_balance(
    system,
    omega,
    guess,
    *,
    n_harmonics: int = DEFAULT_HARMONICS,
    n_time: int | None = None,
    floquet: str = "monodromy",
    newton_tol: float = DEFAULT_NEWTON_TOL,
    max_newton: int = 30,
    truncation_tol: float = DEFAULT_TRUNCATION_TOL,
    rtol: float = 1e-10,
    measure: Callable | None = None,
    throw: bool = True,
) -> PeriodicOrbit:
    """Solve for a periodic orbit of the autonomous system at `omega` by harmonic balance, with
    its Floquet multipliers (see the module docstring for the method).

    **Arguments:**
    - `system`: a rotorjax system (balanced, autonomous), a `VectorField`, or a callable
      `fn(x, omega) -> ẋ` (then the state size comes from the guess).
    - `omega`: the speed Ω [rad/s] (the parameter of a `VectorField`).
    - `guess`: a `HopfResult` (its normal-form cycle at this Ω, Eqs. 38–42), a `PeriodicOrbit`
      (from shooting or harmonic balance, e.g. at a nearby speed), or a state trajectory
      `(ts, qs)` [s, SI] sampled uniformly over one period (ts[-1] one sample short of the
      period; at least 2·n_harmonics + 1 samples).
    - `n_harmonics`: H; `n_time`: the AFT time points N (default 4H, at least 2H + 1).
    - `floquet`: "monodromy" (one variational diffrax integration over the period, flow rtol
      `rtol`), "magnus" (the Magnus integral of the state Jacobian at the AFT times, no flow
      integration) or "hill" (Hill's method, no integration).
    - `newton_tol`, `max_newton`: the tolerance on the equations' largest residual (scaled
      units) that the solution must meet, and Newton's budget. Newton stops once its step is
      below √newton_tol / 10; converging quadratically, it is then within about the square of
      that step of the solution, and the residual there decides.
    - `truncation_tol`: the relative truncation error above which a warning is issued.
    - `measure(q) -> scalar`: the signal whose semi-amplitude is `amplitude` (default: journal 0's
      x relative to its housing [m], or x[0] for a `VectorField`).
    - `throw`: raise `PeriodicOrbitError` unless the status is `CONVERGED` (default).

    **Returns:** a `PeriodicOrbit` (`method="harmonic_balance"`, `harmonics` the scaled
    coefficients, `truncation_error`).

    **Raises:** `ValueError` for a bad system, speed, guess or option (too few time points for H
    harmonics, a non-finite guess); `PeriodicOrbitError` (with `throw=True`) when Newton does not
    converge, the solve collapses onto an equilibrium, or the orbit reaches the bearing shell.
    """
    if callable(system) and not isinstance(system, (AbstractSystem, VectorField)):
        system = VectorField(system, _guess_states(guess))
    problem = _problem(system, measure)
    omega = float(omega)
    if not np.isfinite(omega):
        raise ValueError(f"omega = {omega!r} is invalid: must be finite")
    if problem.system is not None and not omega > 0:
        raise ValueError(f"omega = {omega!r} is invalid: the speed must be > 0 [rad/s]")
    if floquet not in FLOQUET_METHODS:
        raise ValueError(f"floquet = {floquet!r} is invalid: must be one of {FLOQUET_METHODS}")
    hb = hb_config(n_harmonics, n_time, newton_tol, max_newton)
    flow_cfg = _config(None, rtol, None, 20_000, 1, None, 1)
    C0, w_ref = _coefficients_from_guess(problem, guess, omega, hb.n_harmonics)
    if not (np.all(np.isfinite(C0)) and np.isfinite(w_ref) and w_ref > 0):
        raise ValueError("guess is invalid: its state or period is not finite")
    if np.max(np.abs(C0[1:])) < COLLAPSE_AMPLITUDE:
        raise ValueError(
            "guess is invalid: it is not a cycle (its oscillating part is below "
            f"{COLLAPSE_AMPLITUDE:g} in scaled units: an equilibrium)"
        )
    C0 = jnp.asarray(C0)
    om = jnp.asarray(omega, C0.dtype)
    C, w, ok, res, steps = hb_solve(problem, om, C0, 1.0, C0, jnp.asarray(w_ref), hb)
    orbit = orbit_from_coefficients(
        problem, omega, C, w, w_ref, ok, res, steps, hb, floquet, flow_cfg, {}
    )
    if throw and not orbit.converged:
        raise PeriodicOrbitError(
            f"harmonic_balance at omega = {omega:.6g}: {orbit.message} (Newton "
            f"steps {int(steps)}, residual {orbit.residual:.3g}, n_harmonics {hb.n_harmonics})",
            orbit.status,
        )
    if orbit.converged and orbit.truncation_error > truncation_tol:
        warnings.warn(
            f"harmonic_balance at omega = {omega:.6g}: truncation error "
            f"{orbit.truncation_error:.3g} > truncation_tol = {truncation_tol:g} with "
            f"n_harmonics = {hb.n_harmonics}: raise n_harmonics",
            stacklevel=2,
        )
    return orbit


def _guess_states(guess) -> int:
    if isinstance(guess, PeriodicOrbit):
        return int(guess.state.shape[0])
    try:
        return int(np.asarray(guess[1]).shape[1])
    except (TypeError, IndexError):
        raise ValueError(
            f"guess = {guess!r} is invalid: must be a trajectory (ts, qs) or a PeriodicOrbit"
        ) from None
