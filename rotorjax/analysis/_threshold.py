"""The threshold speed Ω_th: the root of the extended Hopf-point system."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.tree_util as jtu
import numpy as np
import optimistix as optx
from jaxtyping import Array

from .. import _programs, _validation as v
from .._constants import MAX_WHIRL_RATIO
from .._results import Status, ThresholdError, message, messages_for
from ..bearing._base import Scalar
from ..system._base import AbstractSystem
from ._equilibrium import _branch, _finite_or_zero, _implicit_root, equilibrium_guess
from ._stability import jacobian

# The statuses of `ThresholdResult.status` (one vocabulary for the package: `rotorjax._results`).
FOUND = Status.FOUND
NO_CROSSING = Status.NO_CROSSING
UNSTABLE_AT_START = Status.UNSTABLE_AT_START
NOT_CONVERGED = Status.HOPF_NOT_CONVERGED
NO_EQUILIBRIUM = Status.NO_EQUILIBRIUM
SUCCESS_MESSAGE = "Hopf point found"
STATUS_MESSAGES = messages_for(
    (FOUND, NO_CROSSING, UNSTABLE_AT_START, NOT_CONVERGED, NO_EQUILIBRIUM), success=SUCCESS_MESSAGE
)


class ThresholdResult(eqx.Module):
    """The threshold speed of instability.

    - `omega_th` Ω_th [rad/s] and `omega0` ω0 [rad/s] (the whirl frequency, Im λ at Ω_th);
      `whirl_ratio` = ω0/Ω_th.
    - `q`: the equilibrium at Ω_th; `eigenvector` v (complex, J v = iω0 v, normalised by c·v = 1
      with c from the scan's eigenvector).
    - `status`: `FOUND`, `NO_CROSSING`, `UNSTABLE_AT_START`, `NOT_CONVERGED` or `NO_EQUILIBRIUM`;
      `found`; `message`.
      When not found, `omega_th` and `omega0` are NaN: read `found` (or use `throw=True`).
    - `scan_omegas`, `scan_growth`: the scan used to bracket the crossing (max Re λ of the
      oscillatory modes at each speed) [rad/s, 1/s].
    - `scan_start`: the state that started the scan at `scan_omegas[0]` (the static equilibrium
      guess; no gradient). Analyses that must still run where no Hopf point was found (masked
      design quantities) use it as a stand-in point.
    """

    omega_th: Scalar
    omega0: Scalar
    q: Array
    eigenvector: Array
    status: Array
    scan_omegas: Array
    scan_growth: Array
    residual: Scalar
    scan_start: Array

    @property
    def whirl_ratio(self):
        return self.omega0 / self.omega_th

    @property
    def found(self):
        return self.status == FOUND

    @property
    def message(self) -> str:
        return message(self.status, success=SUCCESS_MESSAGE)


def _growth(jac, omega, max_whirl_ratio):
    """The largest real part among oscillatory modes whirling slower than `max_whirl_ratio`·Ω.

    The band keeps out the stiff, nearly undamped high-frequency modes of a finely discretised
    shaft, whose real parts sit at round-off distance from zero."""
    lam, vec = jnp.linalg.eig(jac)
    osc = (lam.imag > 1e-9 * (jnp.max(jnp.abs(lam)) + 1.0)) & (lam.imag < max_whirl_ratio * omega)
    re = jnp.where(osc, lam.real, -jnp.inf)
    j = jnp.argmax(re)
    return re[j], vec[:, j], lam[j]


def _extended_residual(system: AbstractSystem):
    idx = system.index
    disp = idx.displacements
    n = idx.n

    def residual(u, args):
        sys_, scale, om_ref, c_re, c_im = args
        q = jnp.zeros((n,), u.dtype).at[disp].set(u[: len(disp)] * scale)
        om = u[len(disp)] * om_ref
        w = u[len(disp) + 1] * om_ref
        vr = u[len(disp) + 2 : len(disp) + 2 + n]
        vi = u[len(disp) + 2 + n :]
        fq = lambda z: sys_.f(z, om)
        _, jvr = jax.jvp(fq, (q,), (vr,))
        _, jvi = jax.jvp(fq, (q,), (vi,))
        return jnp.concatenate(
            [
                sys_.force_residual(q, om),
                (jvr + w * vi) / om_ref,
                (jvi - w * vr) / om_ref,
                jnp.stack([c_re @ vr - c_im @ vi - 1.0, c_re @ vi + c_im @ vr]),
            ]
        )

    return residual


def _relative_residual(system, u, scale, om_ref, c):
    """max of the force residual (per M g) and the eigen-residual |Jv − iωv| relative to |Jv|."""
    idx = system.index
    disp, n = idx.displacements, idx.n
    q = jnp.zeros((n,), u.dtype).at[disp].set(u[: len(disp)] * scale)
    om = u[len(disp)] * om_ref
    w = u[len(disp) + 1] * om_ref
    vec = u[len(disp) + 2 : len(disp) + 2 + n] + 1j * u[len(disp) + 2 + n :]
    fq = lambda z: system.f(z, om)
    jvr = jax.jvp(fq, (q,), (vec.real,))[1]
    jvi = jax.jvp(fq, (q,), (vec.imag,))[1]
    jv = jvr + 1j * jvi
    eig = jnp.max(jnp.abs(jv - 1j * w * vec)) / (
        jnp.max(jnp.abs(jv)) + jnp.abs(w) * jnp.max(jnp.abs(vec))
    )
    return jnp.maximum(jnp.max(jnp.abs(system.force_residual(q, om))), eig)


@_programs.jit
def _threshold(system, lo, hi, n_scan, eq_solver, solver, max_steps, max_whirl_ratio):
    idx = system.index
    disp = idx.displacements
    n = idx.n
    scale = jnp.min(jnp.stack([b.clearance for b in system.bearings]))
    omegas = jnp.linspace(lo, hi, n_scan)

    # 1. Scan (no gradient needed: it only starts Newton).
    sys_s = jax.lax.stop_gradient(system).unchecked()
    q0 = equilibrium_guess(sys_s, omegas[0])
    qs, _, _, oks = _branch(sys_s, omegas, q0, eq_solver, max_steps)
    jacs = jax.vmap(lambda q, w: jacobian(sys_s, q, w))(qs, omegas)
    # One eig per call (lax.map, not vmap): jaxlib's batched eig splits a batch over the CPU
    # runtime's shared thread pool, which deadlocks when several host devices run it at once
    # (a sweep sharded over CPU host devices, with one point per device).
    growth, vecs, lams = jax.lax.map(lambda a: _growth(a[0], a[1], max_whirl_ratio), (jacs, omegas))
    growth = jnp.where(oks, growth, jnp.nan)
    # A bracket needs an equilibrium at both ends (NaN compares False).
    cross = (growth[:-1] < 0) & (growth[1:] >= 0)
    k = jnp.argmax(cross)
    any_cross = jnp.any(cross)
    g0, g1 = growth[k], growth[k + 1]
    t = jnp.clip(g0 / (g0 - g1), 0.0, 1.0)
    om_guess = omegas[k] + t * (omegas[k + 1] - omegas[k])
    q_guess = qs[k] + t * (qs[k + 1] - qs[k])
    kk = jnp.where(t < 0.5, k, k + 1)
    v0 = vecs[kk]
    v0 = v0 / jnp.linalg.norm(v0)
    c = jnp.conj(v0)  # c·v0 = 1
    w0 = lams[kk].imag

    # 2. Newton on the extended system, differentiable by the implicit function theorem.
    om_ref = hi
    u0 = jnp.concatenate(
        [q_guess[disp] / scale, jnp.stack([om_guess / om_ref, w0 / om_ref]), v0.real, v0.imag]
    )
    args = (system.unchecked(), scale, om_ref, c.real, c.imag)
    args_s = jax.lax.stop_gradient(args)
    residual = _extended_residual(system)
    sol = optx.root_find(
        residual, solver, jax.lax.stop_gradient(u0), args=args_s, max_steps=max_steps, throw=False
    )

    def unpack(u, scale, om_ref):
        q = jnp.zeros((n,), u.dtype).at[disp].set(u[: len(disp)] * scale)
        vec = u[len(disp) + 2 : len(disp) + 2 + n] + 1j * u[len(disp) + 2 + n :]
        return q, u[len(disp)] * om_ref, u[len(disp) + 1] * om_ref, vec

    res = _relative_residual(args_s[0], sol.value, args_s[1], args_s[2], c)
    last = unpack(sol.value, args_s[1], args_s[2])  # the last iterate, without gradient
    q_last, om_last = last[0], last[1]
    ok = (sol.result == optx.RESULTS.successful) & (res < 1e-8) & (om_last >= lo) & (om_last <= hi)
    ok = ok & system.inside_clearance(q_last)
    start_unstable = growth[0] >= 0
    status = jnp.where(
        any_cross,
        jnp.where(ok, FOUND, NOT_CONVERGED),
        jnp.where(
            jnp.all(oks),
            jnp.where(start_unstable, UNSTABLE_AT_START, NO_CROSSING),
            NO_EQUILIBRIUM,
        ),
    )
    found = status == FOUND
    # Without a Hopf point the implicit derivative is taken at a finite stand-in (the scan's start
    # q, Ω = lo, ω = 0, v = 0), and the last iterate is reported with no gradient (the double
    # `where`; see `_equilibrium._implicit_root`): the masked outputs' cotangents are exactly 0.
    u_stand = jnp.concatenate(
        [
            _finite_or_zero(q0[disp] / args_s[1]),
            jnp.stack([lo / om_ref, jnp.zeros_like(lo)]),
            jnp.zeros((2 * n,), u0.dtype),
        ]
    )
    u = _implicit_root(residual, jnp.where(found, sol.value, jax.lax.stop_gradient(u_stand)), args)
    q, om_th, w_th, vec = jtu.tree_map(
        lambda a, b: jnp.where(found, a, b),
        unpack(u, scale, om_ref),
        last,
    )
    return ThresholdResult(
        omega_th=jnp.where(found, om_th, jnp.nan),
        omega0=jnp.where(found, jnp.abs(w_th), jnp.nan),
        q=q,
        eigenvector=vec,
        status=status,
        scan_omegas=omegas,
        scan_growth=growth,
        residual=res,
        scan_start=jax.lax.stop_gradient(q0),
    )


def threshold_speed(
    system: AbstractSystem,
    omega_range=(None, None),
    *,
    n_scan: int = 24,
    solver: optx.AbstractRootFinder | None = None,
    max_steps: int = 64,
    max_whirl_ratio: float = MAX_WHIRL_RATIO,
    throw: bool = True,
) -> ThresholdResult:
    """The threshold speed of instability Ω_th, with the whirl frequency ω0 and ratio ω0/Ω_th.

    Ω_th is the root of the extended Hopf-point system
        f(q, Ω) = 0,  J(q, Ω)·v = iω·v,  c·v = 1
    (in real form: 3n + 2 equations for q, Ω, ω, Re v, Im v), solved by optimistix Newton from a
    scan of `n_scan` speeds over `omega_range` (equilibrium continuation and eigenvalues; the first
    speed where the least-damped oscillatory mode's real part changes sign brackets the root).
    `jax.grad` of Ω_th with respect to any field of the system goes through the implicit function
    theorem (optimistix `ImplicitAdjoint`), not through the Newton iterations. Without a Hopf
    point (`throw=False`) every field's gradient is exactly zero.

    **Arguments:**
    - `system`: any system. `omega_range=(lo, hi)` [rad/s], 0 < lo < hi.
    - `n_scan`: scan points (the bracket must be finer than the distance between crossings).
    - `max_whirl_ratio`: only modes whirling below this multiple of Ω are scanned (oil whirl and
      whip sit below 1); stiff shaft modes far above are left out.
    - `throw`: raise a clear error when no crossing is found or Newton fails (default). With
      `throw=False`, read `status`/`found` (for sweeps under `vmap`).

    **Returns:** `ThresholdResult`.
    """
    lo, hi = omega_range
    if lo is None or hi is None:
        raise ValueError(f"omega_range = {omega_range!r} is invalid: give (lo, hi) in rad/s")
    lo = v.positive("omega_range[0]", jnp.asarray(lo, dtype=jnp.result_type(float)))
    hi = v.as_float("omega_range[1]", hi)
    hi = v.check("omega_range[1]", hi, ~(hi > lo), "must be larger than omega_range[0]")
    if int(n_scan) < 2:
        raise ValueError(f"n_scan = {n_scan!r} is invalid: must be >= 2")
    eq_solver = optx.Newton(rtol=1e-11, atol=1e-11)
    if solver is None:
        solver = optx.Newton(rtol=1e-11, atol=1e-11)
    out = _threshold(
        system, lo, hi, int(n_scan), eq_solver, solver, max_steps, float(max_whirl_ratio)
    )
    if throw:
        out = _enforce_found(out)
    return out


def _enforce_found(out: ThresholdResult) -> ThresholdResult:
    """Raise (eagerly, with the scan's end values) or attach a runtime error (under jit) when
    `out` holds no Hopf point; else return `out` unchanged."""
    lo, hi = out.scan_omegas[0], out.scan_omegas[-1]
    if v.is_concrete(out.status):
        if int(out.status) != FOUND:
            g = out.scan_growth
            extra = ""
            if int(out.status) == NO_EQUILIBRIUM:
                bad = np.asarray(out.scan_omegas)[np.isnan(np.asarray(g))]  # −∞: no modes
                extra = "; no equilibrium at Ω = " + ", ".join(f"{w:.6g}" for w in bad[:6])
                extra += " …" if bad.size > 6 else ""
                extra += " rad/s"
            raise ThresholdError(
                f"threshold_speed: {out.message} (omega_range = ({float(lo):.6g}, "
                f"{float(hi):.6g}) rad/s; max Re λ = {float(g[0]):.4g} 1/s at the lower end "
                f"and {float(g[-1]):.4g} 1/s at the upper end{extra})",
                out.status,
            )
    else:
        om = v.check(
            "threshold_speed",
            out.omega_th,
            out.status != FOUND,
            "no Hopf point found in omega_range (or Newton failed)",
        )
        out = eqx.tree_at(lambda r: r.omega_th, out, om)
    return out
