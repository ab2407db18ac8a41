"""Hopf bifurcation at the threshold speed: type, normal-form coefficients, limit-cycle prediction.

The paper's Appendix 2, with exact autodiff derivatives in place of its 1e-6 finite differences.

**Normalisation** (Kuznetsov; every coefficient below refers to it): at (q*, Ω_th), J q = iω0 q,
Jᵀ p = −iω0 p, |q| = 1 (Euclidean norm of the SI state vector), ⟨p, q⟩ = p̄ᵀq = 1, and the
largest-modulus component of q real and positive. The state near the Hopf point is
q = q* + 2Re(z q) + Re(w20 z²) + w11|z|² + …, with the complex coordinate z (units of the state:
|z| multiplies a unit vector) obeying

    ż = (α′ + iω′)(Ω − Ω_th) z + iω0 z + ½g20 z² + g11 z z̄ + ½g02 z̄² + ½g21 z² z̄ + …,
    c1(0) = i/(2ω0)(g20 g11 − 2|g11|² − |g02|²/3) + g21/2     (Eq. 36),

- α′ = Re λ′(Ω_th) [1/(rad/s)·1/s = 1/rad], ω′ = Im λ′(Ω_th) [1/rad], along the equilibrium branch;
- l1 = Re c1/ω0 [1/(s·unit²)·s], the first Lyapunov coefficient (Kuznetsov's l1(0));
- μ2 = −Re c1/α′, τ2 = −(Im c1 + μ2 ω′)/ω0, β2 = 2 Re c1 (Eq. 38);
- ε(Ω) = √((Ω − Ω_th)/μ2) (the cycle's |z|), T(Ω) = 2π(1 + τ2 ε²)/ω0, β = β2 ε² (Eq. 39).

Raw c1 scales with the eigenvector's normalisation (|κ|² for q → κq); the sign of Re c1, the
predicted physical amplitudes 2ε|q_i| and T do not. `supercritical` is Re c1 < 0 (β2 < 0: the
bifurcating cycle is stable and exists for Ω > Ω_th when α′ > 0).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array

from .. import _programs, _validation as v
from .._constants import MAX_WHIRL_RATIO
from .._results import HopfError, message, messages_by_code
from .._validation import is_concrete
from ..bearing._base import Scalar
from ..system._base import AbstractSystem
from ._kinematic import kinematic_pairs, shifted_solve
from ._normal_form import HopfCoefficients, hopf_coefficients, hopf_coefficients_hassard
from ._threshold import ThresholdResult, _enforce_found, threshold_speed


def _field(q, args):
    system, omega = args
    return system.f(q, omega)


def _field_jacobian(q, args):
    system, omega = args
    return system.jacobian(q, omega)


def system_pairs(system: AbstractSystem):
    """The system's (displacement, velocity) index pairs for the half-size solves of
    `rotorjax.analysis._kinematic`, or None when they do not cover every state. Every system here
    is in second-order form, f(q)[displacements] = q[velocities] (tests/test_kinematic.py checks
    J and f)."""
    return kinematic_pairs(system.index)


class HopfResult(eqx.Module):
    """The Hopf bifurcation at Ω_th (see the module docstring for every normalisation).

    Fields: `omega_th`, `omega0` [rad/s]; `alpha_prime`, `omega_prime` (Re, Im of dλ/dΩ);
    `c1` (complex), `l1`, `mu2`, `tau2`, `beta2`; `coefficients` (`HopfCoefficients`: q, p, g's,
    w's); `threshold` (`ThresholdResult`); `system` (for index maps).
    """

    omega_th: Scalar
    omega0: Scalar
    alpha_prime: Scalar
    omega_prime: Scalar
    c1: Array
    mu2: Scalar
    tau2: Scalar
    beta2: Scalar
    coefficients: HopfCoefficients
    threshold: ThresholdResult
    system: AbstractSystem

    @property
    def l1(self):
        """Re c1/ω0 in Kuznetsov's normalisation (|q| = 1, ⟨p, q⟩ = 1)."""
        return jnp.real(self.c1) / self.omega0

    @property
    def supercritical(self):
        """True when Re c1 < 0: the cycle born at Ω_th is stable (a benign, bounded whirl)."""
        return jnp.real(self.c1) < 0

    @property
    def whirl_ratio(self):
        return self.omega0 / self.omega_th

    @property
    def q_star(self):
        """The equilibrium at Ω_th."""
        return self.coefficients.x0

    def _check_side(self, omega):
        omega = jnp.asarray(omega, dtype=jnp.result_type(float))
        s = (omega - self.omega_th) / self.mu2
        return v.check(
            "omega",
            omega,
            ~(s >= 0),
            "the limit cycle exists only on one side of omega_th: Omega > omega_th when mu2 > 0 "
            "(supercritical, alpha' > 0), Omega < omega_th when mu2 < 0 (subcritical)",
        )

    def epsilon(self, omega):
        """ε(Ω) = √((Ω − Ω_th)/μ2) (Eq. 38); raises on the side of Ω_th without a cycle."""
        omega = self._check_side(omega)
        return jnp.sqrt((omega - self.omega_th) / self.mu2)

    def period(self, omega):
        """T(Ω) = 2π(1 + τ2 ε²)/ω0 [s] (Eq. 39)."""
        eps = self.epsilon(omega)
        return 2 * jnp.pi * (1 + self.tau2 * eps**2) / self.omega0

    def floquet_exponent(self, omega):
        """β = β2 ε² (Eq. 39): < 0 for a stable cycle."""
        return self.beta2 * self.epsilon(omega) ** 2

    def state(self, omega, t):
        """The predicted limit-cycle state q(Ω, t) (Eqs. 40–42), shape `t.shape + (n,)`.

        z = ε e^{2πit/T} + iε²/(6ω0)(g02 e^{−4πit/T} − 3g20 e^{4πit/T} + 6g11) (Eq. 42; the printed
        exponent lost its t), then q = q* + 2Re(z q) + Re(w20 z²) + w11|z|² (Kuznetsov
        coordinates: the paper's y-vector of Eq. 41 in this basis)."""
        co = self.coefficients
        eps = self.epsilon(omega)
        T = self.period(omega)
        t = jnp.asarray(t)
        e1 = jnp.exp(2j * jnp.pi * t / T)
        z = eps * e1 + 1j * eps**2 / (6 * self.omega0) * (
            co.g02 / e1**2 - 3 * co.g20 * e1**2 + 6 * co.g11
        )
        return co.centre_manifold(z)

    def amplitude(self, omega, indices):
        """First-order semi-amplitudes 2ε|q_i| [state units] of the states `indices`."""
        return 2 * self.epsilon(omega) * jnp.abs(self.coefficients.q[jnp.asarray(indices)])

    def journal_amplitude(self, omega, k: int = 0, direction: str = "x"):
        """The predicted orbit semi-amplitude [m] of journal k in x (or "y") at Ω, relative to its
        bearing housing (equal to the absolute motion for rigid pedestals)."""
        idx = self.system.index
        j = idx.journal(k)[0 if direction == "x" else 2]
        qv = self.coefficients.q
        rel = qv[j]
        if self.system.pedestals[k] is not None:
            p = idx.pedestal(k)[2 if direction == "x" else 0]
            rel = rel - qv[p]
        return 2 * self.epsilon(omega) * jnp.abs(rel)

    def disk_amplitude(self, omega, k: int = 0, direction: str = "x"):
        """The predicted orbit semi-amplitude [m] of disk k in x (or "y") at Ω."""
        i = self.system.index.disk(k)[0 if direction == "x" else 2]
        return 2 * self.epsilon(omega) * jnp.abs(self.coefficients.q[i])


def eigenvalue_derivative(system: AbstractSystem, q_star, omega, q, p, J=None):
    """λ′(Ω) = ⟨p, (dJ/dΩ) q⟩ along the equilibrium branch, with ⟨p, q⟩ = 1:
    dJ/dΩ = ∂J/∂Ω + ∂J/∂q·dq*/dΩ, dq*/dΩ = −J⁻¹ ∂f/∂Ω (all by autodiff). `J`: the Jacobian at
    (q*, Ω) when the caller has it (default: computed here)."""
    f = lambda z, w: system.f(z, w)
    J = system.jacobian(q_star, omega) if J is None else J
    df_dw = jax.jvp(lambda w: f(q_star, w), (omega,), (jnp.ones_like(omega),))[1]
    dq = shifted_solve(J, 0.0, df_dw, system_pairs(system))  # −J⁻¹ ∂f/∂Ω

    def jv(vec):
        def jac_vec(z, w):
            return jax.jvp(lambda zz: f(zz, w), (z,), (vec,))[1]

        return jax.jvp(jac_vec, (q_star, omega), (dq, jnp.ones_like(omega)))[1]

    djq = jv(q.real) + 1j * jv(q.imag)
    return jnp.vdot(p, djq)


def hopf(
    system: AbstractSystem,
    omega_range=(None, None),
    *,
    route: str = "kuznetsov",
    threshold: ThresholdResult | None = None,
    n_scan: int = 24,
    max_whirl_ratio: float = MAX_WHIRL_RATIO,
    throw: bool = True,
) -> HopfResult:
    """Classify the Hopf bifurcation at the threshold speed and predict the limit cycle.

    Finds Ω_th (`threshold_speed`, unless `threshold` is given), then computes the normal-form
    coefficients at (q*(Ω_th), Ω_th) by autodiff:
    - `route="kuznetsov"` (default): Kuznetsov's projection formula, with the multilinear forms
      B and C from nested `jax.jvp` and only linear solves with J and 2iω0 I − J;
    - `route="hassard"`: the paper's Appendix 2 (Hassard, Kazarinoff & Wan), with full
      `jax.jacfwd`/`jax.hessian` tensors of F = P⁻¹f in the real canonical basis (P from real and
      imaginary parts, so D is real), converted to Kuznetsov's normalisation.
    α′ and ω′ come from `eigenvalue_derivative`. Composes with `jax.vmap` (use `throw=False`) and
    `jax.grad`. See the module docstring for every normalisation.

    **Arguments:** `system`; `omega_range=(lo, hi)` [rad/s] for the threshold scan; `route`;
    `threshold` (a precomputed `ThresholdResult`); `n_scan`, `max_whirl_ratio` (as in
    `threshold_speed`); `throw`.

    **Returns:** `HopfResult`.
    """
    if route not in ("kuznetsov", "hassard"):
        raise ValueError(f"route = {route!r} is invalid: must be 'kuznetsov' or 'hassard'")
    if threshold is None:
        th = threshold_speed(
            system, omega_range, n_scan=n_scan, max_whirl_ratio=max_whirl_ratio, throw=throw
        )
    else:
        th = _enforce_found(threshold) if throw else threshold
    return _hopf_core(system, th, route, throw)


@_programs.jit
def _hopf_core(system, th, route, throw):
    om = th.omega_th
    found = th.found
    om_safe = jnp.where(found, om, th.scan_omegas[0])
    w0_safe = jnp.where(found, th.omega0, 1.0)
    args = (system.unchecked(), om_safe)
    J = _field_jacobian(th.q, args)  # one J serves the normal form and λ′
    if route == "kuznetsov":
        # The threshold solve's (iω0, v) is an exact eigenpair of this J, with the implicit
        # derivatives of that solve: no eig and no Newton refinement are needed.
        co = hopf_coefficients(
            _field,
            th.q,
            args,
            eigenpair=(1j * w0_safe, th.eigenvector),
            jacobian=lambda x, a: J,
            kinematic_pairs=system_pairs(system),
            throw=False,
        )
    else:
        co = hopf_coefficients_hassard(_field, th.q, args, omega0=w0_safe, throw=False).kuznetsov()
    lam_p = eigenvalue_derivative(system.unchecked(), th.q, om_safe, co.q, co.p, J=J)
    a, wp = jnp.real(lam_p), jnp.imag(lam_p)
    c1 = co.c1
    mu2 = -jnp.real(c1) / a
    tau2 = -(jnp.imag(c1) + mu2 * wp) / co.omega0
    beta2 = 2 * jnp.real(c1)
    if throw:
        if is_concrete(co.status):
            if int(co.status) != 0:
                raise HopfError(
                    f"hopf: the normal-form computation failed at omega_th = "
                    f"{float(om):.6g} rad/s: {message(co.status)}",
                    co.status,
                )
        else:
            c1 = eqx.branched_error_if(
                c1,
                co.status != 0,
                co.status,
                messages_by_code("hopf: the normal-form computation failed at omega_th: "),
            )
    return HopfResult(
        omega_th=om,
        omega0=th.omega0,
        alpha_prime=a,
        omega_prime=wp,
        c1=c1,
        mu2=mu2,
        tau2=tau2,
        beta2=beta2,
        coefficients=co,
        threshold=th,
        system=system,
    )
