"""A linear bearing or seal element: given stiffness and damping coefficients, constant or tabulated
against speed."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validation as v
from ._base import AbstractBearing, Scalar

NOMINAL_CLEARANCE = 100e-6
"""The default length scale [m] of a `LinearBearing` (see its `clearance`)."""


def _as_table(name: str, value, n_speeds: int | None):
    """`value` as an (S, 2, 2) table of coefficients (S = 1 without speeds).

    Accepted: a number (isotropic, the same on the diagonal, no cross terms), a 2×2 matrix
    [[xx, xy], [yx, yy]]; with `n_speeds`, also a sequence of S numbers or an (S, 2, 2) array."""
    arr = v.as_float(name, value)
    if n_speeds is None:
        if arr.ndim == 0:
            return (arr * jnp.eye(2, dtype=arr.dtype))[None]
        if arr.shape == (2, 2):
            return arr[None]
        raise ValueError(
            f"{name} has shape {arr.shape}, which is invalid: give a number (isotropic) or a 2×2 "
            "matrix [[xx, xy], [yx, yy]] (a table against speed needs speeds=)"
        )
    if arr.shape == (n_speeds,):
        return arr[:, None, None] * jnp.eye(2, dtype=arr.dtype)
    if arr.shape == (n_speeds, 2, 2):
        return arr
    if arr.ndim == 0 or arr.shape == (2, 2):  # the same at every speed
        return jnp.broadcast_to(_as_table(name, arr, None), (n_speeds, 2, 2))
    raise ValueError(
        f"{name} has shape {arr.shape}, which is invalid: with {n_speeds} speeds give a number, a "
        f"2×2 matrix, {n_speeds} numbers (isotropic) or an ({n_speeds}, 2, 2) array"
    )


SPEEDS_UNIT = "[rad/s]"  # the unit the rules name (a model file gives rpm)


class LinearBearing(AbstractBearing):
    """A linear bearing or seal: F = −K(Ω)·r − C(Ω)·ṙ on the journal, with r, ṙ its displacement
    and velocity relative to the housing (x, y) [m, m/s].

    K and C are the usual eight coefficients, rows and columns ordered (x, y), with the same
    convention as `rotorjax.bearing.coefficients` (`K[i, j] = −∂F_i/∂x_j`): a vendor's table, a
    seal, or a fluid film's own coefficients. With `speeds` they are tabulated against speed and
    interpolated linearly in Ω (`jnp.interp`: differentiable in Ω and in every table entry), and
    held at the end values outside the table.

    The element carries any static load by a static deflection r = K⁻¹·W. It has no shell: it never
    reports "the journal reaches the bearing shell", and it has no fluid (no viscosity, radius or
    length: the film outputs Γ, S_o, `static_solution` need a fluid-film bearing and say so).

    **Arguments:**
    - `stiffness` [N/m], `damping` [N·s/m]: a number (isotropic), a 2×2 matrix, or with `speeds`
      one of those per speed (S numbers, or an (S, 2, 2) array). `damping` defaults to zero.
    - `speeds`: the table's speeds [rad/s], S ≥ 2, strictly increasing, ≥ 0 (None: constant).
    - `clearance`: a length scale [m] only (default 100 µm): the equilibrium solve scales its
      unknowns by the smallest clearance of a system, and eccentricity ratios are reported in it.
    """

    stiffness: Float[Array, "s 2 2"]
    damping: Float[Array, "s 2 2"]
    speeds: Float[Array, " s"] | None
    clearance: Scalar
    check_shell: bool = eqx.field(static=True)

    def __init__(self, stiffness, damping=0.0, speeds=None, *, clearance=NOMINAL_CLEARANCE):
        n = None
        if speeds is not None:
            sp = v.as_float("speeds", speeds)
            if sp.ndim != 1 or sp.shape[0] < 2:
                raise v.FieldError(
                    "speeds",
                    np.asarray(sp).tolist() if v.is_concrete(sp) else f"shape {sp.shape}",
                    f"give at least 2 speeds {SPEEDS_UNIT} (None for constant coefficients)",
                )
            if v.is_concrete(sp):
                s = np.asarray(sp)
                if not (np.all(np.isfinite(s)) and np.all(s >= 0) and np.all(np.diff(s) > 0)):
                    raise v.FieldError(
                        "speeds",
                        s.tolist(),
                        f"must be finite, >= 0 and strictly increasing {SPEEDS_UNIT}",
                    )
            n = sp.shape[0]
            speeds = sp
        k = _as_table("stiffness", stiffness, n)
        c = _as_table("damping", damping, n)
        k = v.check("stiffness", k, ~jnp.all(jnp.isfinite(k)), "must be finite [N/m]")
        c = v.check("damping", c, ~jnp.all(jnp.isfinite(c)), "must be finite [N·s/m]")
        self.stiffness = k
        self.damping = c
        self.speeds = speeds
        self.clearance = v.positive("clearance", clearance)
        self.check_shell = True

    def coefficients_at(self, omega):
        """(K, C) at speed Ω [rad/s], each 2×2."""
        if self.speeds is None:
            return self.stiffness[0], self.damping[0]
        om = jnp.asarray(omega, self.stiffness.dtype)

        def interp(table):
            flat = table.reshape(table.shape[0], 4)
            return jnp.stack([jnp.interp(om, self.speeds, flat[:, i]) for i in range(4)]).reshape(
                2, 2
            )

        return interp(self.stiffness), interp(self.damping)

    def force(self, x, y, vx, vy, omega):
        k, c = self.coefficients_at(omega)
        r = jnp.stack([jnp.asarray(x), jnp.asarray(y)])
        rd = jnp.stack([jnp.asarray(vx), jnp.asarray(vy)])
        f = -k @ r - c @ rd
        return f[0], f[1]

    def min_film(self, x, y):
        """+∞: a linear element has no shell."""
        return jnp.full(jnp.shape(x), jnp.inf, jnp.result_type(x, float))

    def static_position(self, load, omega, *, max_steps: int = 128):
        """r = K(Ω)⁻¹·W, the deflection carrying `load` W = (Wx, Wy) [N]: `(x, y, converged)`,
        converged False where K is singular."""
        del max_steps
        k, _ = self.coefficients_at(omega)
        w = jnp.asarray(load, k.dtype)
        det = k[0, 0] * k[1, 1] - k[0, 1] * k[1, 0]
        ok = det != 0
        safe = jnp.where(ok, det, 1.0)
        x = (k[1, 1] * w[0] - k[0, 1] * w[1]) / safe
        y = (k[0, 0] * w[1] - k[1, 0] * w[0]) / safe
        return x, y, ok
