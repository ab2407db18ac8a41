"""Hopf normal-form coefficients of a generic vector field, by automatic differentiation.

Two independent routes compute the first Lyapunov coefficient of an equilibrium `x0` of
`dx/dt = f(x, args)` at which the Jacobian `J = ∂f/∂x` has a simple pair `λ = ±iω0` (ω0 > 0) and no
other eigenvalue on the imaginary axis:

1. `hopf_coefficients` — Kuznetsov's projection formula (Elements of Applied Bifurcation Theory,
   3rd ed., §3.5 and §8.7, Eqs. (3.20) and (8.23)). The multilinear forms `B(u, v)` and
   `C(u, v, w)` of `f` come from nested `jax.jvp` (O(n) each, never a Hessian tensor), and the only
   linear solves are with `J` and `2iω0 I − J`. This is the default and it is differentiable.
2. `hopf_coefficients_hassard` — the paper's Appendix 2 (Hassard, Kazarinoff & Wan), Eqs. 22–36,
   with full `jax.jacfwd`/`jax.hessian` tensors of `F(y) = P⁻¹ f(x0 + P y)` in the real canonical
   basis. It is kept for cross-checks and for readers of the paper.

## Conventions (both routes)

The centre-manifold expansion in the original coordinates is, with a complex coordinate `z`,

    x(z, z̄) = x0 + z q + z̄ q̄ + ½ w20 z² + w11 z z̄ + ½ w̄20 z̄² + O(|z|³)
            = x0 + 2 Re(z q) + Re(w20 z²) + w11 |z|² + O(|z|³),

    dz/dt = iω0 z + ½ g20 z² + g11 z z̄ + ½ g02 z̄² + ½ g21 z² z̄ + O(|z|⁴ and the other cubics),

where `J q = iω0 q`, `Jᵀ p = −iω0 p`, `⟨p, q⟩ = p̄ᵀ q = 1`, `z = ⟨p, x − x0⟩` to first order, and
`w20`, `w11` lie in the invariant subspace of the other eigenvalues (so `⟨p, w⟩ = ⟨p̄, w⟩ = 0`).
The Poincaré normal form is `dζ/dt = iω0 ζ + c1 ζ |ζ|² + O(|ζ|⁵)`, with (paper Eq. 36)

    c1 = i/(2ω0) (g20 g11 − 2|g11|² − |g02|²/3) + g21/2,

and `l1 = Re c1 / ω0` (Kuznetsov's first Lyapunov coefficient `l1(0)`).

**Kuznetsov normalisation** is `|q| = 1` (Euclidean) with `⟨p, q⟩ = 1`, and the phase of `q` fixed
so that its largest-modulus component is real and positive (ties broken by the lowest index).

**Scaling law.** Replacing `q → κ q` (any complex κ ≠ 0) and `p → p / κ̄` keeps `⟨p, q⟩ = 1` and
`z → z / κ`; then

    g20 → κ g20,  g11 → κ̄ g11,  g02 → (κ̄²/κ) g02,  g21 → |κ|² g21,  c1 → |κ|² c1,
    w20 → κ² w20,  w11 → |κ|² w11.

So the sign of Re c1 (super- or subcritical) and every physical amplitude `|z q|` are independent of
the scaling; the raw numbers are not.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Complex, Float, Int

from .. import _programs
from .._results import HopfError, Status, message, messages_by_code, messages_for
from .._validation import is_concrete
from ._kinematic import check_pairs, left_eigenvector, shifted_solve

# The statuses of the results (one vocabulary for the package: `rotorjax._results`).
NO_CRITICAL_PAIR = Status.NO_CRITICAL_PAIR
PAIR_NOT_SIMPLE = Status.PAIR_NOT_SIMPLE
EIGENPAIR_NOT_REFINED = Status.EIGENPAIR_NOT_REFINED
STATUS_MESSAGES = messages_for(
    (Status.SUCCESS, NO_CRITICAL_PAIR, PAIR_NOT_SIMPLE, EIGENPAIR_NOT_REFINED)
)

# Shape aliases (module-level, so the dimension strings are not parsed as annotations).
RealScalar = Float[Array, ""]
ComplexScalar = Complex[Array, ""]
IntScalar = Int[Array, ""]
RealVector = Float[Array, " n"]
ComplexVector = Complex[Array, " n"]
RealMatrix = Float[Array, "n n"]
ComplexMatrix = Complex[Array, "n n"]
StableMatrix = Float[Array, "m m"]  # m = n - 2, the non-critical block D
StableRealVector = Float[Array, " m"]
StableComplexVector = Complex[Array, " m"]
ComplexArray = Complex[Array, "..."]
RealPoints = Float[Array, "... n"]

VectorField = Callable[[RealVector, Any], RealVector]


# --------------------------------------------------------------------------------------------------
# Multilinear forms by nested jvp
# --------------------------------------------------------------------------------------------------


def _real_derivative(fx, x0, dirs):
    """D^k f(x0)[d1, ..., dk] for real directions, by k nested forward-mode passes."""
    g = fx
    for d in dirs:
        g = (lambda g_, d_: lambda x: jax.jvp(g_, (x,), (d_,))[1])(g, d)
    return g(x0)


def _second_and_third(fx, x0, dirs):
    """(D²f(x0)[u, u], D³f(x0)[u, u, u]) for each real direction u (stacked along axis 0), from
    one third-order nested jvp per direction: the primal output of the outermost pass is the
    second derivative, so both orders cost one pass."""

    def one(u):
        g1 = lambda x: jax.jvp(fx, (x,), (u,))[1]
        g2 = lambda x: jax.jvp(g1, (x,), (u,))[1]
        return jax.jvp(g2, (x0,), (u,))

    return jax.vmap(one)(dirs)


def _second(fx, x0, pairs):
    """D²f(x0)[d1, d2] for each real pair (d1, d2) stacked along axis 0 (one vmapped pass)."""
    return jax.vmap(lambda ds: _real_derivative(fx, x0, (ds[0], ds[1])))(pairs)


@eqx.filter_jit
def multilinear_form(
    f: VectorField, x0: RealVector, args: Any, *directions: ComplexVector
) -> ComplexVector:
    """The k-th derivative of a real vector field, as a complex-multilinear form.

    For k = 2 this is Kuznetsov's `B(u, v)` with `B_i(u, v) = Σ_jk ∂²f_i/∂x_j∂x_k (x0) u_j v_k`, for
    k = 3 his `C(u, v, w)`. Complex arguments are split into real and imaginary parts (f need not
    accept complex input): the form is evaluated on all 2^k real combinations by nested `jax.jvp`,
    batched with `vmap`, and recombined with the powers of i. The cost is O(2^k) evaluations of f's
    k-th order jvp, i.e. O(n) per form for a sparse f, and no derivative tensor is ever formed.

    **Arguments:**
    - `f`: the vector field `f(x, args) -> dx/dt`, real and pure JAX.
    - `x0`: the point at which to differentiate (units of x).
    - `args`: passed through to `f`.
    - `*directions`: k complex (or real) vectors of shape `(n,)`.

    **Returns:** the complex vector `D^k f(x0)[directions]`, shape `(n,)`.
    """
    x0 = jnp.asarray(x0)
    k = len(directions)
    if k == 0:
        return f(x0, args)
    cdtype = jnp.result_type(x0.dtype, jnp.complex64)
    dirs = [jnp.asarray(d).astype(cdtype) for d in directions]
    combos = list(itertools.product((0, 1), repeat=k))
    parts = [(jnp.real(d), jnp.imag(d)) for d in dirs]
    rows = [jnp.stack([pr[b] for pr, b in zip(parts, c, strict=True)]) for c in combos]
    stacked = jnp.stack(rows)
    weights = jnp.asarray([1j ** sum(c) for c in combos], dtype=cdtype)
    fx = lambda x: f(x, args)
    vals = jax.vmap(lambda ds: _real_derivative(fx, x0, tuple(ds)))(stacked)
    return jnp.tensordot(weights, vals.astype(cdtype), axes=1)


# --------------------------------------------------------------------------------------------------
# The critical eigenpair, refined differentiably
# --------------------------------------------------------------------------------------------------


def _fix_phase(q):
    """Scale q to unit Euclidean norm with its largest-modulus component real and positive."""
    q = q / jnp.linalg.norm(q)
    k = jnp.argmax(jnp.abs(jax.lax.stop_gradient(q)))
    qk = q[k]
    return q * (jnp.conj(qk) / jnp.abs(qk))


def _enforce(result, status, eigenvalues, residual, throw):
    """Raise on a failed `status`: `HopfError` (a `ValueError`) when concrete, with the
    eigenvalues, else `eqx.branched_error_if` attached to every leaf of `result` (so jit cannot
    drop the check)."""
    if not throw:
        return result
    if is_concrete(status):
        code = int(np.max(np.asarray(status)))
        if code == 0:
            return result
        vals = np.array2string(np.asarray(eigenvalues), precision=6, max_line_width=100)
        msg = f"hopf: {message(code)}; eigenvalues of J = {vals}"
        if code == EIGENPAIR_NOT_REFINED:
            msg += f"; relative eigen-residual {float(np.max(np.asarray(residual))):.3e}"
        raise HopfError(msg, code)
    msgs = messages_by_code("hopf: ", " (call eagerly to see the eigenvalues)")
    return eqx.branched_error_if(result, status != 0, status, msgs)


def _select_pair(lams, omega0, axis_tol, sep_tol):
    """Index of the +iω0 eigenvalue, its partner, and a status (`SUCCESS`, `NO_CRITICAL_PAIR` or
    `PAIR_NOT_SIMPLE`)."""
    n = lams.shape[0]
    if omega0 is None:
        key = jnp.where(jnp.imag(lams) > 0, jnp.abs(jnp.real(lams)), jnp.inf)
    else:
        key = jnp.abs(lams - 1j * omega0)
    c = jnp.argmin(key)
    lc = lams[c]
    partner = jnp.argmin(jnp.abs(lams - jnp.conj(lc)).at[c].set(jnp.inf))
    scale = jnp.abs(lc)
    on_axis = (jnp.imag(lc) > 0) & (jnp.abs(jnp.real(lc)) <= axis_tol * scale)
    idx = jnp.arange(n)
    others = (idx != c) & (idx != partner)
    dist = jnp.where(idx != c, jnp.abs(lams - lc), jnp.inf)
    simple = jnp.min(dist) > sep_tol * scale
    off_axis = jnp.all(jnp.where(others, jnp.abs(jnp.real(lams)) > sep_tol * scale, True))
    status = jnp.where(
        ~on_axis, NO_CRITICAL_PAIR, jnp.where(simple & off_axis, Status.SUCCESS, PAIR_NOT_SIMPLE)
    )
    return c, partner, status


class CriticalEigenpair(eqx.Module):
    """The critical eigenvalue of J with its right and left eigenvectors.

    **Fields:**
    - `eigenvalue`: λ ≈ iω0 (complex; Re λ is the residual distance to the Hopf point, ≈ 0).
    - `q`: right eigenvector, `J q = λ q`, `|q| = 1`, largest-modulus component real positive.
    - `p`: left eigenvector, `Jᵀ p = λ̄ p`, `⟨p, q⟩ = p̄ᵀ q = 1`.
    - `eigenvalues`: all eigenvalues of J from `jnp.linalg.eig` (not differentiated), or NaN when
      the caller gave `eigen_guess`.
    - `eigenvectors`: the matching eigenvectors (columns), or NaN.
    - `status`: 0 on success, else `NO_CRITICAL_PAIR`, `PAIR_NOT_SIMPLE` or
      `EIGENPAIR_NOT_REFINED` (`rotorjax._results.message` gives the words).
    """

    eigenvalue: ComplexScalar
    q: ComplexVector
    p: ComplexVector
    eigenvalues: ComplexVector
    eigenvectors: ComplexMatrix
    status: IntScalar

    @property
    def omega0(self) -> RealScalar:
        return jnp.imag(self.eigenvalue)


def critical_eigenpair(
    J: RealMatrix,
    *,
    omega0=None,
    eigen_guess: tuple[Any, Any] | None = None,
    eigenpair: tuple[Any, Any] | None = None,
    newton_steps: int = 3,
    axis_tol: float = 1e-6,
    sep_tol: float = 1e-6,
    throw: bool = True,
) -> CriticalEigenpair:
    """Find and refine, differentiably, the eigenpair λ ≈ iω0 of a real matrix J.

    The guess comes from `jnp.linalg.eig(stop_gradient(J))` (CPU only in JAX, and not
    differentiable), or from `eigen_guess`. It is then refined by `newton_steps` Newton steps on
    the bordered system

        (J − λ I) q = 0,   c̄ᵀ q = 1,   c = stop_gradient(guess),

    which is holomorphic in (q, λ), so Newton runs in complex arithmetic. Started from a guess
    without gradient, each Newton step maps the derivative onto the implicit-function derivative,
    so after two steps `jax.grad`/`jax.jvp` see the exact derivative of the simple eigenpair. The
    left vector then solves the non-singular bordered linear system
    `[[Jᵀ − λ̄ I, q], [q̄ᵀ, 0]] [p; s] = [0; 1]` (s = 0 at the solution).

    **Arguments:**
    - `J`: the real Jacobian, shape `(n, n)` [1/s].
    - `omega0`: optional guess of ω0 [rad/s]; the eigenvalue nearest `iω0` is taken. Without it,
      the eigenvalue with Im λ > 0 nearest the imaginary axis is taken.
    - `eigen_guess`: optional `(λ, q)` guess; skips `eig` (and the eigenvalue checks).
    - `eigenpair`: optional `(λ, q)` that already solves `J q = λ q` to working accuracy and
      carries its own exact derivatives (e.g. `threshold_speed`'s, from the implicit adjoint of
      its solve): used as is, without `eig` or Newton (only the phase and norm of q are fixed);
      its residual is still checked. Give at most one of `eigen_guess` and `eigenpair`.
    - `newton_steps`: Newton refinements of a guess (static; ≥ 2 for exact derivatives).
    - `axis_tol`: the pair counts as critical when |Re λ| ≤ axis_tol·|λ|.
    - `sep_tol`: simplicity: every other eigenvalue lies farther than sep_tol·|λ| from λ, and all
      but the conjugate partner have |Re λ_k| > sep_tol·|λ|.
    - `throw`: raise on failure (`ValueError` eagerly, with the eigenvalues;
      `equinox.EquinoxRuntimeError` under jit/vmap). With `throw=False` the failure is reported in
      `status` only (use this under vmap to get a per-point status).

    **Returns:** a `CriticalEigenpair`.

    **Raises:** `ValueError` when J has no simple critical pair (message lists the eigenvalues).
    """
    J = jnp.asarray(J)
    if J.ndim != 2 or J.shape[0] != J.shape[1]:
        raise ValueError(f"J must be a square matrix, got shape {J.shape}")
    if J.shape[0] < 2:
        raise ValueError(f"a Hopf bifurcation needs n >= 2 state variables, got n = {J.shape[0]}")
    guess, exact = _guess_or_pair(eigen_guess, eigenpair)
    pair, residual = _pair_core(J, omega0, guess, newton_steps, axis_tol, sep_tol, exact)
    return _enforce(pair, pair.status, pair.eigenvalues, residual, throw)


def _guess_or_pair(eigen_guess, eigenpair):
    """(the starting pair, whether it is exact) from the two mutually exclusive arguments."""
    if eigen_guess is not None and eigenpair is not None:
        raise ValueError("give eigen_guess (a guess to refine) or eigenpair (exact), not both")
    return (eigen_guess, False) if eigenpair is None else (eigenpair, True)


@_programs.jit
def _pair_core(J, omega0, eigen_guess, newton_steps, axis_tol, sep_tol, exact=False, pairs=None):
    """`critical_eigenpair` without the raising; returns (pair, relative residual). `exact`:
    `eigen_guess` is an exact pair with its own derivatives (no stop_gradient, no Newton).
    `pairs`: kinematic pairs for the half-size left-eigenvector solve (`_kinematic.py`)."""
    n = J.shape[0]
    cdtype = jnp.result_type(J.dtype, jnp.complex64)
    Jc = jax.lax.stop_gradient(J)
    if eigen_guess is None:
        lams, V = jnp.linalg.eig(Jc)
        c, _, status = _select_pair(lams, omega0, axis_tol, sep_tol)
        lam0, q0 = lams[c], V[:, c]
    else:
        lam0 = jnp.asarray(eigen_guess[0], dtype=cdtype)
        q0 = jnp.asarray(eigen_guess[1], dtype=cdtype)
        lams = jnp.full((n,), jnp.nan, dtype=cdtype)
        V = jnp.full((n, n), jnp.nan, dtype=cdtype)
        status = jnp.asarray(0)
    lam0 = lam0.astype(cdtype)
    cvec = _fix_phase(q0.astype(cdtype))
    if not exact:
        lam0, cvec = jax.lax.stop_gradient((lam0, cvec))

    Jz = J.astype(cdtype)
    eye = jnp.eye(n, dtype=cdtype)
    q, lam = cvec, lam0
    for _ in range(0 if exact else newton_steps):
        res = jnp.concatenate([Jz @ q - lam * q, jnp.conj(cvec) @ q[:, None] - 1.0])
        top = jnp.concatenate([Jz - lam * eye, -q[:, None]], axis=1)
        bottom = jnp.concatenate([jnp.conj(cvec), jnp.zeros((1,), cdtype)])[None, :]
        step = jnp.linalg.solve(jnp.concatenate([top, bottom], axis=0), res)
        q, lam = q - step[:n], lam - step[n]
    q = _fix_phase(q)

    p = left_eigenvector(J, lam, q, pairs)

    # Backward-stable refinement leaves residuals of order n·eps·‖J‖; a much larger one (or a NaN
    # from a singular bordered matrix) means the pair was not simple.
    qs, ps, ls = (jax.lax.stop_gradient(a) for a in (q, p, lam))
    scale = jnp.max(jnp.abs(Jc)) * n + jnp.abs(ls)
    res_q = jnp.max(jnp.abs(Jc @ qs - ls * qs)) / scale
    res_p = jnp.max(jnp.abs(Jc.T @ ps - jnp.conj(ls) * ps)) / (jnp.max(jnp.abs(ps)) * scale)
    residual = jnp.maximum(res_q, res_p)
    bad = ~(residual <= jnp.sqrt(jnp.finfo(J.dtype).eps))
    status = jnp.where((status == 0) & bad, EIGENPAIR_NOT_REFINED, status).astype(jnp.int32)
    return CriticalEigenpair(lam, q, p, lams, V, status), residual


# --------------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------------


def hopf_mu2_tau2_beta2(c1, omega0, alpha_prime, omega_prime):
    """Paper Eq. 38: μ2 = −Re c1/α′, τ2 = −(Im c1 + μ2 ω′)/ω0, β2 = 2 Re c1.

    With ε = √((Ω − Ω_th)/μ2), the period is T = 2π(1 + τ2 ε²)/ω0 and the Floquet exponent
    β = β2 ε² (Eq. 39). μ2, τ2 and β2 scale with the normalisation of c1 (all as |κ|²), while the
    products with ε² do not.

    **Arguments:**
    - `c1`: the complex c1(0) in the normalisation of the `z` that will carry ε [1/s].
    - `omega0`: ω0 [rad/s].
    - `alpha_prime`, `omega_prime`: α′ = Re λ′(Ω_th), ω′ = Im λ′(Ω_th), derivatives of the critical
      eigenvalue with respect to the bifurcation parameter [1/s per unit of the parameter].

    **Returns:** `(mu2, tau2, beta2)`.
    """
    mu2 = -jnp.real(c1) / alpha_prime
    tau2 = -(jnp.imag(c1) + mu2 * omega_prime) / omega0
    beta2 = 2.0 * jnp.real(c1)
    return mu2, tau2, beta2


class HopfCoefficients(eqx.Module):
    """Hopf normal-form coefficients in the original coordinates (module docstring conventions).

    Produced by `hopf_coefficients` (Kuznetsov normalisation, or `q_scale`·q_K with `p_K/q̄_scale`)
    and by `HassardCoefficients.kuznetsov()`.

    **Fields:**
    - `x0`: the equilibrium.
    - `eigenvalue`: λ ≈ iω0 of J (Re λ ≈ 0).
    - `q`, `p`: `J q = λ q`, `Jᵀ p = λ̄ p`, `⟨p, q⟩ = 1`; in Kuznetsov normalisation `|q| = 1`
      with the largest-modulus component of q real and positive.
    - `g20`, `g11`, `g02`, `g21`: the complex coefficients of `dz/dt` (module docstring), with
      `g20 = ⟨p, B(q,q)⟩`, `g11 = ⟨p, B(q,q̄)⟩`, `g02 = ⟨p, B(q̄,q̄)⟩`,
      `g21 = ⟨p, C(q,q,q̄)⟩ + 2⟨p, B(q, w11)⟩ + ⟨p, B(q̄, w20)⟩`.
    - `c1`: c1(0) = ½⟨p, C(q,q,q̄) + B(q̄, h20) + 2 B(q, h11)⟩ (Kuznetsov), equal to paper Eq. 36.
    - `w20`, `w11`: the centre-manifold coefficients, in the complementary invariant subspace,
      `(2iω0 I − J) w20 = Π B(q,q)`, `J w11 = −Π B(q,q̄)`, with `Π = I − q p̄ᵀ − q̄ pᵀ`.
      `w11` is real. The manifold is `x = x0 + 2Re(z q) + Re(w20 z²) + w11|z|² + O(|z|³)`.
    - `h20`, `h11`: Kuznetsov's unprojected vectors `(2iω0 I − J)⁻¹ B(q,q)` and `−J⁻¹ B(q,q̄)`
      (`h20 = w20 + g20/(iω0) q + ḡ02/(3iω0) q̄`, `h11 = w11 + (i/ω0)(g11 q − ḡ11 q̄)`).
    - `status`: 0 on success, else `NO_CRITICAL_PAIR`, `PAIR_NOT_SIMPLE` or
      `EIGENPAIR_NOT_REFINED` (`rotorjax._results.message` gives the words).
    """

    x0: RealVector
    eigenvalue: ComplexScalar
    q: ComplexVector
    p: ComplexVector
    g20: ComplexScalar
    g11: ComplexScalar
    g02: ComplexScalar
    g21: ComplexScalar
    c1: ComplexScalar
    w20: ComplexVector
    w11: RealVector
    h20: ComplexVector
    h11: RealVector
    status: IntScalar

    @property
    def omega0(self) -> RealScalar:
        """ω0 = Im λ [rad/s]."""
        return jnp.imag(self.eigenvalue)

    @property
    def l1(self) -> RealScalar:
        """l1(0) = Re c1 / ω0 (Kuznetsov's first Lyapunov coefficient in this normalisation)."""
        return jnp.real(self.c1) / self.omega0

    @property
    def c1_eq36(self) -> ComplexScalar:
        """c1 from the g's by paper Eq. 36 (a consistency check on `c1`)."""
        return _eq36(self.g20, self.g11, self.g02, self.g21, self.omega0)

    def mu2_tau2_beta2(self, alpha_prime, omega_prime):
        """Paper Eq. 38 with this result's c1 and ω0; see `hopf_mu2_tau2_beta2`."""
        return hopf_mu2_tau2_beta2(self.c1, self.omega0, alpha_prime, omega_prime)

    def centre_manifold(self, z: ComplexArray) -> RealPoints:
        """x0 + 2Re(z q) + Re(w20 z²) + w11 |z|², the centre manifold to second order in z."""
        z = jnp.asarray(z)[..., None]
        return (
            self.x0
            + 2.0 * jnp.real(z * self.q)
            + jnp.real(z**2 * self.w20)
            + jnp.abs(z) ** 2 * self.w11
        )

    def rescale(self, kappa) -> HopfCoefficients:
        """The same coefficients for `q → κ q`, `p → p/κ̄` (the scaling law of the module doc)."""
        kappa = jnp.asarray(kappa)
        kb = jnp.conj(kappa)
        k2 = jnp.abs(kappa) ** 2
        return HopfCoefficients(
            x0=self.x0,
            eigenvalue=self.eigenvalue,
            q=kappa * self.q,
            p=self.p / kb,
            g20=kappa * self.g20,
            g11=kb * self.g11,
            g02=kb**2 / kappa * self.g02,
            g21=k2 * self.g21,
            c1=k2 * self.c1,
            w20=kappa**2 * self.w20,
            w11=k2 * self.w11,
            h20=kappa**2 * self.h20,
            h11=k2 * self.h11,
            status=self.status,
        )


def _eq36(g20, g11, g02, g21, omega0):
    return (1j / (2.0 * omega0)) * (
        g20 * g11 - 2.0 * jnp.abs(g11) ** 2 - jnp.abs(g02) ** 2 / 3.0
    ) + g21 / 2.0


def _arrayify(*trees):
    """Python float/complex leaves → arrays, so the jitted cores trace (not bake in) them; one
    result per tree.

    Without this, each new value of a Python-float parameter would recompile, and could not be
    differentiated. Python ints and bools stay static (they often select a model variant). Each
    tree is rebuilt only if it holds such a leaf, so a large Module passed beside a float option
    such as `q_scale` comes back unchanged (rebuilding one would cost time on every call).
    """
    return tuple(_arrayify_one(tree) for tree in trees)


def _arrayify_one(tree):
    leaves, treedef = jax.tree.flatten(tree)
    if not any(isinstance(a, (float, complex)) for a in leaves):
        return tree
    return jax.tree.unflatten(
        treedef, [jnp.asarray(a) if isinstance(a, (float, complex)) else a for a in leaves]
    )


def _check_field(f, x0, args):
    """Eager shape checks of x0; returns x0 as a floating array. (The shape of f(x0, args) is
    checked by `_check_output` when the cores trace, so an unchanged call does not re-trace f.)"""
    x0 = jnp.asarray(x0)
    if x0.ndim != 1:
        raise ValueError(f"x0 must be a vector of shape (n,), got shape {x0.shape}")
    if x0.shape[0] < 2:
        raise ValueError(f"a Hopf bifurcation needs n >= 2 state variables, got n = {x0.shape[0]}")
    if not jnp.issubdtype(x0.dtype, jnp.floating):
        x0 = x0.astype(jnp.result_type(float))
    return x0


def _check_output(f, x0, args):
    """Trace-time check that f(x0, args) has the shape of x0."""
    fx0 = jax.eval_shape(f, x0, args)
    if fx0.shape != x0.shape:
        raise ValueError(f"f(x0, args) must have the shape of x0 {x0.shape}, got {fx0.shape}")


# --------------------------------------------------------------------------------------------------
# Route 1: Kuznetsov's projection formula
# --------------------------------------------------------------------------------------------------


def hopf_coefficients(
    f: VectorField,
    x0: RealVector,
    args: Any = None,
    *,
    omega0=None,
    q_scale=None,
    eigen_guess: tuple[Any, Any] | None = None,
    eigenpair: tuple[Any, Any] | None = None,
    newton_steps: int = 3,
    axis_tol: float = 1e-6,
    sep_tol: float = 1e-6,
    jacobian: Callable[[RealVector, Any], RealMatrix] | None = None,
    kinematic_pairs=None,
    throw: bool = True,
) -> HopfCoefficients:
    """Hopf coefficients by Kuznetsov's projection formula (route 1, the default).

    With `J = ∂f/∂x(x0)`, `J q = iω0 q`, `Jᵀ p = −iω0 p`, `⟨p, q⟩ = 1` and the multilinear forms
    `B`, `C` of `multilinear_form`,

        h20 = (2iω0 I − J)⁻¹ B(q, q),   h11 = −J⁻¹ B(q, q̄),
        c1(0) = ½ ⟨p, C(q, q, q̄) + B(q̄, h20) + 2 B(q, h11)⟩,
        l1(0) = Re c1 / ω0
              = (1/(2ω0)) Re[⟨p,C(q,q,q̄)⟩ − 2⟨p,B(q,J⁻¹B(q,q̄))⟩ + ⟨p,B(q̄,(2iω0 I−J)⁻¹B(q,q))⟩]

    (Kuznetsov Eq. 8.23; c1 here is the full complex coefficient). The g's and the projected w's
    are returned as well, so that c1 also equals paper Eq. 36. The function composes with `jit`,
    `vmap` (over `x0` and `args`) and `grad`: the eigenpair is refined differentiably by
    `critical_eigenpair`, and `jnp.linalg.eig` only supplies the (gradient-free) starting guess.

    **Arguments:**
    - `f`: the vector field `f(x, args) -> dx/dt`, real and pure JAX, at the critical parameter.
    - `x0`: the equilibrium, `f(x0, args) = 0`, shape `(n,)` (units of x).
    - `args`: parameters of `f` (any pytree); vmap or differentiate through it.
    - `omega0`: optional guess of ω0 [rad/s] to pick the pair (see `critical_eigenpair`).
    - `q_scale`: complex κ; the coefficients are computed with `q = κ q_K`, `p = p_K/κ̄`
      (default None, i.e. κ = 1: Kuznetsov normalisation).
    - `eigen_guess`, `eigenpair`, `newton_steps`, `axis_tol`, `sep_tol`, `throw`: see
      `critical_eigenpair`.
    - `jacobian`: optional `jacobian(x, args) -> ∂f/∂x`, exact, for a field with structure that
      `jax.jacfwd(f)` cannot see (a module-level function, so the compiled core is reused; e.g.
      `AbstractSystem.jacobian`). Default: `jax.jacfwd(f)`.
    - `kinematic_pairs`: optional `(displacements, velocities)`, index sequences that cover every
      state once, for a field in second-order form, `f(x)[displacements] = x[velocities]` exactly
      (a mechanical system; `StateIndex.displacements`/`.velocities`). The three linear solves
      then use the half-size quadratic pencil (exact; about 8× less work per factorisation; see
      `rotorjax.analysis._kinematic`). Default: dense solves, for any field.

    **Returns:** a `HopfCoefficients`; c1, g's and w's follow the scaling of `q`.

    **Raises:** `ValueError` (eagerly; `equinox.EquinoxRuntimeError` under jit) when J has no
    simple critical pair, with the eigenvalues in the message.
    """
    x0 = _check_field(f, x0, args)
    pairs = check_pairs(kinematic_pairs, x0.shape[0])
    args, omega0, q_scale = _arrayify(args, omega0, q_scale)
    guess, exact = _guess_or_pair(eigen_guess, eigenpair)
    result, eigenvalues, residual = _route1_core(
        f, x0, args, omega0, q_scale, guess, newton_steps, axis_tol, sep_tol, jacobian, exact, pairs
    )
    return _enforce(result, result.status, eigenvalues, residual, throw)


@_programs.jit
def _route1_core(
    f,
    x0,
    args,
    omega0,
    q_scale,
    eigen_guess,
    newton_steps,
    axis_tol,
    sep_tol,
    jacobian=None,
    exact=False,
    pairs=None,
):
    _check_output(f, x0, args)
    J = jax.jacfwd(f)(x0, args) if jacobian is None else jacobian(x0, args)
    pair, residual = _pair_core(
        J, omega0, eigen_guess, newton_steps, axis_tol, sep_tol, exact, pairs
    )
    cdtype = pair.q.dtype
    if q_scale is None:  # Kuznetsov normalisation (κ = 1; no conversion per call)
        q, p = pair.q, pair.p
    else:
        kappa = jnp.asarray(q_scale, dtype=cdtype)
        q = kappa * pair.q
        p = pair.p / jnp.conj(kappa)
    lam = pair.eigenvalue
    w0 = jnp.imag(lam)
    qb = jnp.conj(q)

    # The forms on the fewest real directions (f is real, B and C symmetric). With q = a + ib and
    # u(θ) = Re(q e^{-iθ}) = a cos θ + b sin θ, the pure derivatives along u are trigonometric
    # polynomials in θ:
    #   D²f[u,u]   = ½ B(q,q̄) + ½ Re(B(q,q) e^{-2iθ}),
    #   D³f[u,u,u] = ¾ Re(C(q,q,q̄) e^{-iθ}) + ¼ Re(C(q,q,q) e^{-3iθ}).
    # Sampled at θ_k = 2πk/3 (k = 0, 1, 2) the discrete Fourier sums separate the harmonics exactly
    # (e^{±3iθ_k} = 1 and Σ_k e^{±iθ_k} = Σ_k e^{±2iθ_k} = 0):
    #   B(q,q̄) = (2/3) Σ_k D²f[u_k,u_k],   B(q,q) = (4/3) Σ_k e^{2iθ_k} D²f[u_k,u_k],
    #   C(q,q,q̄) = (8/9) Σ_k e^{iθ_k} D³f[u_k,u_k,u_k].
    # So three third-order passes, whose primal outputs are the D²f[u_k,u_k], give all three forms
    # (instead of 8 + 8 passes for the complex forms).
    fx = lambda x: f(x, args)
    a, b = jnp.real(q), jnp.imag(q)
    theta = 2.0 * np.pi * np.arange(3) / 3.0
    u = np.cos(theta)[:, None] * a + np.sin(theta)[:, None] * b
    S2, T3 = _second_and_third(fx, x0, u)
    Bqqb = (2.0 / 3.0) * jnp.sum(S2, axis=0)
    Bqq = (4.0 / 3.0) * jnp.tensordot(jnp.asarray(np.exp(2j * theta), cdtype), S2, axes=1)
    Cqqqb = (8.0 / 9.0) * jnp.tensordot(jnp.asarray(np.exp(1j * theta), cdtype), T3, axes=1)

    dot = lambda u, v: jnp.vdot(u, v)  # ⟨u, v⟩ = ūᵀ v
    proj = lambda v: v - dot(p, v) * q - dot(jnp.conj(p), v) * qb
    g20 = dot(p, Bqq)
    g11 = dot(p, Bqqb)
    g02 = dot(p, jnp.conj(Bqq))  # B(q̄, q̄) = conj B(q, q) as f is real

    # One factorisation per matrix serves h and the projected w (h11 = (0·I − J)⁻¹ B(q, q̄)).
    h20, w20 = shifted_solve(J, 2j * w0, jnp.stack([Bqq, proj(Bqq)], axis=1), pairs).T
    h11, w11 = shifted_solve(J, 0.0, jnp.stack([Bqqb, jnp.real(proj(Bqqb))], axis=1), pairs).T

    # B(q̄, h20) + 2 B(q, h11) with h20 = c + id, h11 = e (real):
    #   = B(a, c + 2e) + B(b, d) + i (B(a, d) + B(b, 2e − c))   (four second-order passes).
    c, d, e = jnp.real(h20), jnp.imag(h20), h11
    B4 = _second(
        fx, x0, jnp.stack([jnp.stack(t) for t in [(a, c + 2 * e), (b, d), (a, d), (b, 2 * e - c)]])
    )
    rest = (B4[0] + B4[1]) + 1j * (B4[2] + B4[3])
    c1 = 0.5 * dot(p, Cqqqb + rest)
    # Eq. 36 read backwards: g21 = 2 c1 − i/ω0 (g20 g11 − 2|g11|² − |g02|²/3). This equals Eq. 33's
    # ⟨p, C⟩ + 2⟨p, B(q, w11)⟩ + ⟨p, B(q̄, w20)⟩ by linearity of B (w = h minus its q, q̄ parts);
    # tests check it against that form and against route 2's independent G21 + G110·w11 + G101·w20.
    g21 = 2.0 * c1 - 1j / w0 * (g20 * g11 - 2.0 * jnp.abs(g11) ** 2 - jnp.abs(g02) ** 2 / 3.0)
    return (
        HopfCoefficients(
            x0=x0,
            eigenvalue=lam,
            q=q,
            p=p,
            g20=g20,
            g11=g11,
            g02=g02,
            g21=g21,
            c1=c1,
            w20=w20,
            w11=w11,
            h20=h20,
            h11=h11,
            status=pair.status,
        ),
        pair.eigenvalues,
        residual,
    )


# --------------------------------------------------------------------------------------------------
# Route 2: the paper's Appendix 2 (Hassard, Kazarinoff & Wan)
# --------------------------------------------------------------------------------------------------


class HassardCoefficients(eqx.Module):
    """Hopf coefficients in the paper's real canonical basis (Appendix 2, Eqs. 23–36).

    The change of variables is `x = x0 + P y`, `F(y) = P⁻¹ f(x0 + P y)`, with
    `P = [Re v, −Im v, B_s]`, `J v = iω0 v`, `v[pivot] = 1` (the paper's Eq. 23 normalisation for
    pivot 0) and `B_s` a real basis of the invariant subspace of the other eigenvalues. Then
    `J_Y = [[0, −ω0, 0], [ω0, 0, 0], [0, 0, D]]` (Eq. 24), `z = y1 + i y2` obeys
    `dz/dt = iω0 z + ½ g20 z² + g11 z z̄ + ½ g02 z̄² + ½ g21 z² z̄ + …` and the stable coordinates
    on the centre manifold are `y_s = Re(w20 z²) + w11 |z|²` (Eq. 41). In the module docstring's
    form this is the normalisation `q_H = (P[:,0] − i P[:,1])/2 = v/2` with
    `p_H = conj(P⁻¹[0,:] + i P⁻¹[1,:])` (so `⟨p_H, q_H⟩ = 1`, `z = ⟨p_H, x − x0⟩`).

    **Fields** (indices 0-based; paper index k ↔ here k−1):
    - `x0`, `P`, `J_Y`: the equilibrium, the basis and `∂F/∂y(0)`.
    - `omega0`: `J_Y[1, 0]` [rad/s].
    - `D`: `J_Y[2:, 2:]`, real.
    - `g20`, `g11`, `g02`, `G21`: Eqs. 27, 25, 26, 28.
    - `h11`, `h20`, `w11`, `w20`: Eqs. 29–32 (length n − 2, in the y_s coordinates).
    - `G110`, `G101`: Eqs. 34–35.
    - `g21`, `c1`: Eqs. 33 and 36.
    - `q`, `p`: `q_H`, `p_H` above, in the original coordinates.
    - `canonical_residual`: max |J_Y − Eq. 24 form| (≈ rounding; a check on the basis).
    - `status`: 0 on success, else `NO_CRITICAL_PAIR`, `PAIR_NOT_SIMPLE` or
      `EIGENPAIR_NOT_REFINED` (`rotorjax._results.message` gives the words).
    """

    x0: RealVector
    P: RealMatrix
    J_Y: RealMatrix
    omega0: RealScalar
    D: StableMatrix
    g20: ComplexScalar
    g11: ComplexScalar
    g02: ComplexScalar
    G21: ComplexScalar
    h11: StableRealVector
    h20: StableComplexVector
    w11: StableRealVector
    w20: StableComplexVector
    G110: StableComplexVector
    G101: StableComplexVector
    g21: ComplexScalar
    c1: ComplexScalar
    q: ComplexVector
    p: ComplexVector
    canonical_residual: RealScalar
    status: IntScalar

    @property
    def l1(self) -> RealScalar:
        """Re c1 / ω0 in this (Hassard) normalisation; see `kuznetsov()` for l1(0)."""
        return jnp.real(self.c1) / self.omega0

    def mu2_tau2_beta2(self, alpha_prime, omega_prime):
        """Paper Eq. 38 with this result's c1 and ω0; see `hopf_mu2_tau2_beta2`."""
        return hopf_mu2_tau2_beta2(self.c1, self.omega0, alpha_prime, omega_prime)

    def kuznetsov(self) -> HopfCoefficients:
        """Convert to Kuznetsov normalisation (|q| = 1, ⟨p,q⟩ = 1, phase as in `hopf_coefficients`).

        With `q_H = κ q_K`, `κ = |q_H| e^{iθ}` (θ the phase of q_H's largest-modulus component),
        `z_K = κ z_H` and: `c1_K = c1_H/|q_H|²`, `g20_K = g20_H/κ`, `g11_K = g11_H/κ̄`,
        `g02_K = κ g02_H/κ̄²`, `g21_K = g21_H/|κ|²`, `w20_K = P_s w20_H/κ²`,
        `w11_K = P_s w11_H/|κ|²`, `p_K = κ̄ p_H`.
        """
        n = self.x0.shape[0]
        qh = self.q
        k = jnp.argmax(jnp.abs(jax.lax.stop_gradient(qh)))
        kappa = jnp.linalg.norm(qh) * qh[k] / jnp.abs(qh[k])
        Ps = self.P[:, 2:]
        if n > 2:
            w20 = Ps @ self.w20
            w11 = Ps @ self.w11
        else:
            w20 = jnp.zeros((n,), qh.dtype)
            w11 = jnp.zeros((n,), self.P.dtype)
        lam = 1j * self.omega0
        hassard = HopfCoefficients(
            x0=self.x0,
            eigenvalue=lam.astype(qh.dtype),
            q=qh,
            p=self.p,
            g20=self.g20,
            g11=self.g11,
            g02=self.g02,
            g21=self.g21,
            c1=self.c1,
            w20=w20,
            w11=w11,
            h20=w20 + self.g20 / lam * qh + jnp.conj(self.g02) / (3.0 * lam) * jnp.conj(qh),
            h11=w11 + jnp.real((1j / self.omega0) * (self.g11 * qh - jnp.conj(self.g11 * qh))),
            status=self.status,
        )
        return hassard.rescale(1.0 / kappa)


def _real_complement_basis(lams, V, c, partner):
    """Real basis of the other eigenvalues' invariant subspace: Re v_k (Im λ_k ≥ 0) or Im v_k.

    LAPACK returns exact conjugate pairs, so the pair (u, ū) contributes (Re u, −Im u), a real basis
    of its real invariant plane, and D is real. Columns are ordered by decreasing Re λ (Eq. 23).
    """
    n = lams.shape[0]
    idx = jnp.arange(n)
    crit = (idx == c) | (idx == partner)
    key = jnp.where(crit, -jnp.inf, -jnp.real(lams))
    order = jnp.argsort(key, stable=True)[2:]
    cols = jnp.where(jnp.imag(lams) >= 0, jnp.real(V), jnp.imag(V))
    return cols[:, order]


def hopf_coefficients_hassard(
    f: VectorField,
    x0: RealVector,
    args: Any = None,
    *,
    omega0=None,
    pivot: int | None = None,
    newton_steps: int = 3,
    axis_tol: float = 1e-6,
    sep_tol: float = 1e-6,
    throw: bool = True,
) -> HassardCoefficients:
    """Hopf coefficients by the paper's Appendix 2 (route 2: Hassard, Kazarinoff & Wan).

    Builds `P = [Re v, −Im v, B_s]` (Eq. 23, with real bases for the other eigenvalues instead of
    the paper's complex vectors), forms `F(y) = P⁻¹ f(x0 + P y)` and evaluates Eqs. 24–36 from the
    autodiff tensors `J_Y = jax.jacfwd(F)(0)` (n×n), `jax.hessian(F)(0)` (n×n×n) and the third
    derivatives of F in the centre plane (y1, y2) (n×2×2×2; Eq. 28 uses no others). This orientation
    of the columns is the one for which `J_Y[:2, :2] = [[0, −ω0], [ω0, 0]]` (Eq. 24) with v the
    eigenvector of +iω0: `J Re v = −ω0 Im v`, `J(−Im v) = −ω0 Re v`.

    The critical vector is refined as in `critical_eigenpair`, and `B_s` is projected with the
    spectral projector `I − q p̄ᵀ − q̄ pᵀ` of the refined pair, so the result is differentiable; the
    tensors cost O(n³) memory, so prefer `hopf_coefficients` for large n.

    **Arguments:**
    - `f`, `x0`, `args`, `omega0`, `newton_steps`, `axis_tol`, `sep_tol`, `throw`: as in
      `hopf_coefficients`.
    - `pivot`: the component of v set to 1 (the paper: 0, "the first element"). Default: the
      largest-modulus component, which is never 0.

    **Returns:** a `HassardCoefficients` in the paper's normalisation; `.kuznetsov()` converts.

    **Raises:** as `hopf_coefficients`.
    """
    x0 = _check_field(f, x0, args)
    args, omega0 = _arrayify(args, omega0)
    result, eigenvalues, residual = _route2_core(
        f, x0, args, omega0, pivot, newton_steps, axis_tol, sep_tol
    )
    return _enforce(result, result.status, eigenvalues, residual, throw)


@_programs.jit
def _route2_core(f, x0, args, omega0, pivot, newton_steps, axis_tol, sep_tol):
    _check_output(f, x0, args)
    n = x0.shape[0]
    J = jax.jacfwd(f)(x0, args)
    pair, residual = _pair_core(J, omega0, None, newton_steps, axis_tol, sep_tol)
    dtype = x0.dtype
    qk, pk = pair.q, pair.p
    piv = jnp.argmax(jnp.abs(jax.lax.stop_gradient(qk))) if pivot is None else pivot
    v = qk / qk[piv]
    cols = [jnp.real(v)[:, None], -jnp.imag(v)[:, None]]
    if n > 2:
        c, partner, _ = _select_pair(pair.eigenvalues, omega0, axis_tol, sep_tol)
        Bs = jax.lax.stop_gradient(
            _real_complement_basis(pair.eigenvalues, pair.eigenvectors, c, partner)
        )
        proj = jnp.eye(n, dtype=dtype) - 2.0 * jnp.real(jnp.outer(qk, jnp.conj(pk)))
        cols.append(proj @ Bs)
    P = jnp.concatenate(cols, axis=1).astype(dtype)
    Pinv = jnp.linalg.inv(P)

    F = lambda y: Pinv @ f(x0 + P @ y, args)
    zero = jnp.zeros((n,), dtype)
    J_Y = jax.jacfwd(F)(zero)
    H = jax.hessian(F)(zero)  # H[k, i, j] = ∂²F_k/∂y_i∂y_j
    Fc = lambda yc: F(jnp.concatenate([yc, jnp.zeros((n - 2,), dtype)]))
    T = jax.jacfwd(jax.jacfwd(jax.jacfwd(Fc)))(jnp.zeros((2,), dtype))  # T[k, i, j, l]

    w0 = J_Y[1, 0]
    canon = jnp.zeros((n, n), dtype).at[0, 1].set(-w0).at[1, 0].set(w0)
    canonical_residual = jnp.max(jnp.abs((J_Y - canon).at[2:, 2:].set(0.0)))
    D = J_Y[2:, 2:]

    F1, F2 = H[0], H[1]
    g11 = 0.25 * (F1[0, 0] + F1[1, 1] + 1j * (F2[0, 0] + F2[1, 1]))  # Eq. 25
    g02 = 0.25 * (
        F1[0, 0] - F1[1, 1] - 2 * F2[0, 1] + 1j * (F2[0, 0] - F2[1, 1] + 2 * F1[0, 1])
    )  # Eq. 26
    g20 = 0.25 * (
        F1[0, 0] - F1[1, 1] + 2 * F2[0, 1] + 1j * (F2[0, 0] - F2[1, 1] - 2 * F1[0, 1])
    )  # Eq. 27
    T1, T2 = T[0], T[1]
    G21 = 0.125 * (
        T1[0, 0, 0]
        + T1[0, 1, 1]
        + T2[0, 0, 1]
        + T2[1, 1, 1]
        + 1j * (T2[0, 0, 0] + T2[0, 1, 1] - T1[0, 0, 1] - T1[1, 1, 1])
    )  # Eq. 28

    Hs = H[2:]
    h11 = 0.25 * (Hs[:, 0, 0] + Hs[:, 1, 1])  # Eq. 29
    h20 = 0.25 * (Hs[:, 0, 0] - Hs[:, 1, 1] - 2j * Hs[:, 0, 1])  # Eq. 30
    G110 = 0.5 * (F1[0, 2:] + F2[1, 2:] + 1j * (F2[0, 2:] - F1[1, 2:]))  # Eq. 34
    G101 = 0.5 * (F1[0, 2:] - F2[1, 2:] + 1j * (F2[0, 2:] + F1[1, 2:]))  # Eq. 35
    if n > 2:
        w11 = -jnp.linalg.solve(D, h11)  # Eq. 31
        w20 = -jnp.linalg.solve(D - 2j * w0 * jnp.eye(n - 2), h20)  # Eq. 32
        g21 = G21 + jnp.sum(2.0 * G110 * w11 + G101 * w20)  # Eq. 33
    else:
        w11, w20 = h11, h20.astype(g20.dtype)
        g21 = G21
    c1 = _eq36(g20, g11, g02, g21, w0)  # Eq. 36

    qh = 0.5 * (P[:, 0] - 1j * P[:, 1])
    ph = jnp.conj(Pinv[0] + 1j * Pinv[1])
    return (
        HassardCoefficients(
            x0=x0,
            P=P,
            J_Y=J_Y,
            omega0=w0,
            D=D,
            g20=g20,
            g11=g11,
            g02=g02,
            G21=G21,
            h11=h11,
            h20=h20,
            w11=w11,
            w20=w20,
            G110=G110,
            G101=G101,
            g21=g21,
            c1=c1,
            q=qh,
            p=ph,
            canonical_residual=canonical_residual,
            status=pair.status,
        ),
        pair.eigenvalues,
        residual,
    )
