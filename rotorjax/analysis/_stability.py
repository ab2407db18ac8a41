"""Linear stability about q*(Ω): eigenvalues, damped frequencies, damping, log decrement, Campbell."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array

from .. import _programs, _validation as v
from ..bearing._base import Scalar
from ..system._base import AbstractSystem
from ._equilibrium import EquilibriumResult, equilibrium, equilibrium_branch


def jacobian(system: AbstractSystem, q, omega):
    """J = ∂f/∂q at (q, Ω), exact by forward-mode autodiff (the paper used 1e-6 finite
    differences), assembled from the bearings' linearised coefficients (`AbstractSystem.jacobian`)."""
    return system.jacobian(q, omega)


class Modes(eqx.Module):
    """The modes of J at one speed, least damped first.

    - `eigenvalues` λ = σ + iω_d [1/s] (complex), `eigenvectors` (columns).
    - `frequency` ω_d = |Im λ| [rad/s]; `damping_ratio` ζ = −σ/|λ|; `log_decrement`
      δ = −2πσ/ω_d (∞ for a real eigenvalue); `stable` = all σ < 0.
    Each complex pair is listed once (Im λ > 0), then the real eigenvalues.
    """

    eigenvalues: Array
    eigenvectors: Array
    omega: Scalar

    @property
    def frequency(self):
        return jnp.abs(self.eigenvalues.imag)

    @property
    def damping_ratio(self):
        return -self.eigenvalues.real / jnp.abs(self.eigenvalues)

    @property
    def log_decrement(self):
        im = jnp.abs(self.eigenvalues.imag)
        return jnp.where(
            im > 0, -2 * jnp.pi * self.eigenvalues.real / jnp.where(im > 0, im, 1.0), jnp.inf
        )

    @property
    def stable(self):
        return jnp.all(self.eigenvalues.real < 0)

    def oscillatory(self, max_frequency=None) -> np.ndarray:
        """Indices of the oscillatory modes (Im λ > 0), least damped first, whose damped frequency
        is below `max_frequency` [rad/s] (None: all). A finely divided shaft has stiff, nearly
        undamped modes far above any speed of interest; `threshold_speed` leaves them out the
        same way (its `max_whirl_ratio`)."""
        im = np.asarray(self.eigenvalues).imag
        keep = im > 0
        if max_frequency is not None:
            keep &= im < float(max_frequency)
        return np.flatnonzero(keep)


def whirl_direction(system: AbstractSystem, eigenvector) -> tuple[str, float]:
    """The whirl direction of a mode from the journal orbits of its eigenvector (Im λ > 0).

    Each journal moves on the ellipse Re[(x̂, ŷ)·e^{iωt}]; the signed area rate −Im(x̂*·ŷ) is > 0
    for forward whirl (the sense of spin, +x towards +y). Summed over the journals and divided by
    Σ(|x̂|² + |ŷ|²)/2 this is the whirl index in [−1, 1]: +1 circular forward, −1 circular
    backward, 0 planar.

    **Returns** `("forward" | "backward", index)` (on the host: the eigenvector must be concrete).
    """
    v = np.asarray(eigenvector)
    idx = system.index
    xs = [int(idx.journal(k)[0]) for k in range(len(system.bearings))]
    ys = [int(idx.journal(k)[2]) for k in range(len(system.bearings))]
    index = float(whirl_index(v, xs, ys))
    return ("forward" if index >= 0 else "backward"), index


def whirl_index(vec, xs, ys):
    """The whirl index of eigenvector `vec` (or of each column) over the stations whose x and y
    states are `xs` and `ys`: −Σ Im(x̂*·ŷ) / (Σ(|x̂|² + |ŷ|²)/2), in [−1, 1], > 0 forward (with the
    spin, +x towards +y); 0 where the stations do not move."""
    xs, ys = np.asarray(xs, int), np.asarray(ys, int)
    x, y = vec[xs], vec[ys]
    num = -np.sum(np.imag(np.conj(x) * y), axis=0)
    den = 0.5 * np.sum(np.abs(x) ** 2 + np.abs(y) ** 2, axis=0)
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def modes_of(jac, omega) -> Modes:
    """Eigen-decomposition of a Jacobian, one entry per complex pair, least damped first."""
    lam, vec = jnp.linalg.eig(jac)
    # one of each pair (Im ≥ 0), ordered by log decrement: oscillatory modes first
    tol = 1e-9 * (jnp.max(jnp.abs(lam)) + 1.0)
    keep_key = jnp.where(lam.imag > tol, 0, jnp.where(jnp.abs(lam.imag) <= tol, 1, 2))
    im = jnp.where(lam.imag > tol, lam.imag, 1.0)
    logdec = jnp.where(keep_key == 0, -2 * jnp.pi * lam.real / im, jnp.inf)
    order = jnp.lexsort((-lam.real, logdec, keep_key))
    return Modes(eigenvalues=lam[order], eigenvectors=vec[:, order], omega=jnp.asarray(omega))


class StabilityResult(eqx.Module):
    """Linear stability at one speed: `equilibrium` (EquilibriumResult), `jacobian`, `modes`
    (`Modes`, least damped first; the complex-conjugate partners sit at the end)."""

    equilibrium: EquilibriumResult
    jacobian: Array
    modes: Modes

    @property
    def n_pairs(self):
        return int(jnp.sum(self.modes.eigenvalues.imag > 0))


def linear_stability(system: AbstractSystem, omega, *, equilibrium_result=None) -> StabilityResult:
    """Eigenvalues and eigenvectors of J = ∂f/∂q at the equilibrium q*(Ω)."""
    eq = equilibrium(system, omega) if equilibrium_result is None else equilibrium_result
    q = v.check(
        "equilibrium_result",
        eq.q,
        ~system.inside_clearance(eq.q),
        "a journal lies at or outside its bearing clearance",
    )
    jac, modes = _jacobian_modes(system, q, eq.omega)
    return StabilityResult(equilibrium=eq, jacobian=jac, modes=modes)


@_programs.jit
def _jacobian_modes(system, q, omega):
    """J and its modes as one compiled program (run eagerly, each operation is a program of its
    own). The caller checks that `q` lies inside the clearance; the bearings' own check would be
    a host callback, which the persistent compilation cache cannot keep."""
    jac = jacobian(system.unchecked(), q, omega)
    return jac, modes_of(jac, omega)


class CampbellResult(eqx.Module):
    """Modes tracked across speed (not re-sorted at each speed).

    - `omegas` [rad/s], shape (S,); `eigenvalues` (S, M) complex, column m = the same mode at every
      speed, matched by eigenvector similarity (MAC) to the previous speed.
    - `frequency`, `log_decrement`: (S, M). Only modes with Im λ > 0 at the first speed are tracked.
    """

    omegas: Array
    eigenvalues: Array
    eigenvectors: Array

    @property
    def frequency(self):
        return jnp.abs(self.eigenvalues.imag)

    @property
    def log_decrement(self):
        im = jnp.abs(self.eigenvalues.imag)
        return jnp.where(
            im > 0, -2 * jnp.pi * self.eigenvalues.real / jnp.where(im > 0, im, 1.0), jnp.inf
        )


def _mac(a, b):
    """|aᴴb|²/((aᴴa)(bᴴb)) between every column of a and of b."""
    num = jnp.abs(a.conj().T @ b) ** 2
    return num / (jnp.sum(jnp.abs(a) ** 2, 0)[:, None] * jnp.sum(jnp.abs(b) ** 2, 0)[None, :])


def campbell(system: AbstractSystem, omegas, *, n_modes: int | None = None) -> CampbellResult:
    """The Campbell diagram: damped natural frequencies and log decrements of the modes against
    speed, each mode followed by the best MAC match (greedy, one-to-one) with its state at the
    previous speed, so crossing and veering modes keep their identity."""
    omegas = jnp.asarray(omegas, dtype=jnp.result_type(float))
    br = equilibrium_branch(system, omegas)
    jacs = jax.jit(jax.vmap(lambda q, w: jacobian(system, q, w)))(br.q, omegas)
    lam, vec = jnp.linalg.eig(jacs)
    lam, vec = np.asarray(lam), np.asarray(vec)
    first = np.where(lam[0].imag > 1e-9 * (np.abs(lam[0]).max() + 1))[0]
    first = first[np.argsort(-lam[0, first].real / np.abs(lam[0, first]))]
    if n_modes is not None:
        first = first[:n_modes]
    lam_t = [lam[0, first]]
    vec_t = [vec[0][:, first]]
    for s in range(1, len(omegas)):
        cand = np.where(lam[s].imag > 0)[0]
        m = np.asarray(_mac(jnp.asarray(vec_t[-1]), jnp.asarray(vec[s][:, cand])))
        # penalise frequency jumps lightly, so equal-shape modes (e.g. x/y twins) stay apart
        df = np.abs(lam_t[-1][:, None] - lam[s, cand][None, :]) / (
            np.abs(lam_t[-1])[:, None] + 1e-30
        )
        score = m - 0.1 * df
        chosen = -np.ones(len(first), int)
        used = set()
        for flat in np.argsort(-score, axis=None):
            i, j = np.unravel_index(flat, score.shape)
            if chosen[i] < 0 and j not in used:
                chosen[i] = j
                used.add(j)
            if (chosen >= 0).all():
                break
        lam_t.append(lam[s, cand[chosen]])
        vec_t.append(vec[s][:, cand[chosen]])
    return CampbellResult(
        omegas=omegas,
        eigenvalues=jnp.asarray(np.stack(lam_t)),
        eigenvectors=jnp.asarray(np.stack(vec_t)),
    )
