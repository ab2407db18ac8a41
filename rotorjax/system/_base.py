"""The system: rotor + bearings + pedestals as one pure right-hand side f(q, Ω[, t])."""

from __future__ import annotations

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _dimensionless as dimensionless, _validation as v
from ..bearing._base import AbstractBearing, film_bearing, without_shell_check
from ._excitation import (
    AbstractFoundationMotion,
    AbstractSpeedProfile,
    Unbalance,
    as_speed_profile,
)
from ._index import StateIndex
from ._pedestal import Pedestal


class AbstractSystem(eqx.Module):
    """A rotor–bearing–foundation system, q̇ = f(q, Ω) (autonomous, balanced) or f(q, Ω, t).

    Gravity (−y) always acts. `f(q, omega)` is the balanced rotor at constant speed;
    `f(q, omega, t)` adds the system's unbalance, the speed profile when `omega` is an
    `AbstractSpeedProfile` (run-up/down: bearing forces and gyroscopics at the instantaneous speed),
    and the foundation motion.
    """

    bearings: eqx.AbstractVar[tuple[AbstractBearing, ...]]
    pedestals: eqx.AbstractVar[tuple[Pedestal | None, ...]]
    foundation: eqx.AbstractVar[AbstractFoundationMotion | None]
    g: eqx.AbstractVar[float]

    @property
    @abc.abstractmethod
    def index(self) -> StateIndex: ...

    @property
    def n_states(self) -> int:
        return self.index.n

    def replace(self, **changes) -> AbstractSystem:
        """A copy with fields changed by name, rebuilt and checked by the constructors.

        A name is a field of the system (`disk_mass`, `shaft_stiffness`, `rotor`, `unbalance`,
        ...), else a field of every bearing (`viscosity`, `clearance`, `preload`, ...: each
        bearing is changed), else a field of every pedestal (`stiffness_y`, ...). For example
        `system.replace(viscosity=0.03)` changes the oil of all the bearings. Bearings shared
        between journals stay shared.

        **Raises:** `ValueError` naming a field that neither the system nor all of its bearings
        (or pedestals) have.
        """
        own = {k: getattr(self, k) for k in v.constructor_fields(self)}
        mine = {k: x for k, x in changes.items() if k in own}
        rest = {k: x for k, x in changes.items() if k not in own}
        b_fields = set.intersection(*(set(v.constructor_fields(b)) for b in self.bearings))
        b_changes = {k: x for k, x in rest.items() if k in b_fields}
        p_changes = {k: x for k, x in rest.items() if k not in b_fields}
        unknown = [k for k in p_changes if k not in v.constructor_fields(Pedestal)]
        if unknown:
            raise ValueError(
                f"{unknown[0]} is invalid for {type(self).__name__}.replace: not a field of the "
                f"system ({', '.join(own)}), of every bearing ({', '.join(sorted(b_fields))}) or "
                f"of a pedestal ({', '.join(v.constructor_fields(Pedestal))})"
            )
        if p_changes and any(p is None for p in self.pedestals):
            raise ValueError(
                f"{next(iter(p_changes))} is invalid for {type(self).__name__}.replace: it is a "
                "pedestal field, and a bearing of this system sits on a rigid support (no "
                "pedestal)"
            )
        cache: dict[int, object] = {}

        def swap(objs, ch):
            return tuple(cache.setdefault(id(o), o.replace(**ch)) for o in objs)

        if b_changes:
            new = swap(self.bearings, b_changes)
            own.update({"bearings": new} if "bearings" in own else {"bearing": new[0]})
        if p_changes:
            new = swap(self.pedestals, p_changes)
            own.update({"pedestals": new} if "pedestals" in own else {"pedestal": new[0]})
        return type(self)(**{**own, **mine})

    @property
    @abc.abstractmethod
    def has_unbalance(self) -> bool:
        """True when the system carries an unbalance (a forcing at the spin speed)."""

    @abc.abstractmethod
    def unbalances(self) -> tuple[Unbalance, ...]:
        """The system's unbalances (empty for a balanced rotor)."""

    @abc.abstractmethod
    def with_unbalance(self, unbalance) -> AbstractSystem:
        """A copy carrying `unbalance` (a sequence of `Unbalance`; empty: balanced), checked by
        the constructor."""

    @property
    def is_autonomous(self) -> bool:
        """True when the system at constant speed is q̇ = f(q, Ω) with no explicit time: no
        unbalance and no foundation motion (a speed profile makes any system time-dependent:
        `rotorjax.analysis.simulate` checks that too)."""
        return not self.has_unbalance and self.foundation is None

    @abc.abstractmethod
    def rotor_mass(self):
        """Total rotor mass M [kg] (the mass in Γ, K̄ and S_o)."""

    @abc.abstractmethod
    def _rhs(self, q, omega, t, speed, forces=None):
        """The right-hand side; `t is None` for the autonomous system. `forces` (per bearing,
        (Fx, Fy)) replaces the film forces of `bearing_forces` when given (for `jacobian`)."""

    @abc.abstractmethod
    def _rotor_inertia(self):
        """`generalized_inertia` of the rotor and pedestal rows."""

    def generalized_inertia(self):
        """Mass or inertia [kg, kg·m²] of each acceleration row, in the order of
        `index.velocities`: solvers weight the residual q̈ by it, so that they balance forces and
        moments rather than accelerations (a light node otherwise dominates). A bearing's own
        states (tilting pads) come last, weighted by the bearing (`internal_inertia`)."""
        w = self._rotor_inertia()
        extra = [jnp.asarray(b.internal_inertia(), w.dtype) for b in self._internal_bearings()]
        return jnp.concatenate([w] + extra) if extra else w

    # ---- a bearing's own states (tilting pads) ----------------------------------------------
    def _internal_bearings(self):
        """The distinct bearings with states of their own, in the order their states sit in q."""
        shared = self._shared_bearings()
        return [b for k, b in enumerate(self.bearings) if shared[k] == k and b.n_internal_states]

    def _with_internal_states(self, idx: StateIndex) -> StateIndex:
        """`idx` (the rotor's and pedestals' states) with each distinct bearing's own states
        appended; bearings that share a journal share them too."""
        shared = self._shared_bearings()
        n = idx.n
        pairs = list(idx.pairs)
        blocks: dict[int, tuple[int, ...]] = {}
        internal, names = [], []
        for k in range(len(self.bearings)):
            j = shared[k]
            if j not in blocks:
                m = self.bearings[j].n_internal_states
                blocks[j] = tuple(range(n, n + m))
                pairs += [(n + a, n + v) for a, v in self.bearings[j].internal_pairs()]
                n += m
            internal.append(blocks[j])
            names.append(tuple(self.bearings[j].internal_state_names()))
        if n == idx.n:
            return idx
        return StateIndex(
            n=n,
            journals=idx.journals,
            pedestals=idx.pedestals,
            nodes=idx.nodes,
            disks=idx.disks,
            pairs=tuple(pairs),
            internal=tuple(internal),
            internal_names=tuple(names),
        )

    def _internal_states(self, q, k):
        """The own states of bearing k in q (empty for a fixed-geometry bearing)."""
        idx = self.index
        return q[idx.bearing_states(k)] if idx.internal else q[:0]

    def force_input(self, node: int):
        """The n×2 matrix that carries a unit force (F_x, F_y) [N] at rotor `node` into q̇ (the
        exact linear map; the force an unbalance, a seal or an applied cross-coupling puts on the
        shaft). This default reads it off the system's own unbalance term (an unbalance of 1 kg·m
        at 1 rad/s pulls with 1 N), rebuilding the system twice; the concrete systems give it in
        closed form. **Raises** `ValueError` naming a node that cannot carry a force."""
        excited = self.with_unbalance((Unbalance(node, 1.0, 0.0),)).replace(foundation=None)
        return _force_columns(excited.unchecked(), self.unchecked())

    @abc.abstractmethod
    def shaft_layout(self) -> tuple[np.ndarray, tuple[int, ...]]:
        """Where the rotor's nodes sit along the shaft, for mode-shape plots: `(z, nodes)`, the
        axial positions [m] of the stations from the left end and the node each shows (a node may
        show at two stations: the Jeffcott rotor's journal stands for both ends)."""

    def force_residual(self, q, omega):
        """The equilibrium residual: generalized forces w·q̈ per rotor weight M g (dimensionless)."""
        return (
            self.generalized_inertia()
            * self.f(q, omega)[self.index.velocities]
            / (self.rotor_mass() * self.g)
        )

    @abc.abstractmethod
    def static_bearing_loads(self):
        """Loads [N] (vectors (Wx, Wy) on each journal) that the films carry at equilibrium,
        computed as if the bearings were rigid supports. Used to start the equilibrium solve."""

    @abc.abstractmethod
    def _assemble_rotor_guess(self, journal_positions):
        """`assemble_static_guess` of the rotor's and pedestals' states."""

    def assemble_static_guess(self, journal_positions, internal=None):
        """A state with zero velocities, the journals at `journal_positions` (per bearing, (x, y)
        relative to the housing [m]) and the rest in static equilibrium with them. `internal`:
        per distinct bearing with states of its own (`_internal_bearings`), those states (default
        zero: tilting pads at rest)."""
        q = self._assemble_rotor_guess(journal_positions)
        own = self._internal_bearings()
        if not own:
            return q
        if internal is None:
            internal = [jnp.zeros((b.n_internal_states,), q.dtype) for b in own]
        return jnp.concatenate([q] + [jnp.asarray(s, q.dtype).reshape(-1) for s in internal])

    def f(self, q, omega, t=None):
        """q̇ [SI]. `omega` [rad/s] or a speed profile (then `t` is required)."""
        if t is None:
            if isinstance(omega, AbstractSpeedProfile):
                raise ValueError("omega is a speed profile, which needs t: call f(q, profile, t)")
            omega, speed = jnp.asarray(omega, q.dtype), None
        else:
            speed = as_speed_profile(omega)
            omega = speed.omega(t)
        if not self._internal_bearings():
            return self._rhs(q, omega, t, speed)
        forces, rates = self._bearing_loads(q, omega, t)
        return jnp.concatenate([self._rhs(q, omega, t, speed, forces=forces)] + rates)

    def _shared_bearings(self):
        """For each bearing k, the bearing j ≤ k whose film force it shares (same bearing, same
        journal and pedestal states), so that each distinct force is computed once. Default: none
        shared. The Jeffcott rotor's two ends share one journal (half the traced graph for every
        derivative the analyses take)."""
        return list(range(len(self.bearings)))

    def jacobian(self, q, omega):
        """J = ∂f/∂q at (q, Ω) of the autonomous system, exact (forward-mode autodiff); see
        `linearise`, whose second output it is."""
        return self.linearise(q, omega)[1]

    def linearise(self, q, omega, *, speed=False):
        """(f, J): q̇ = f(q, Ω) of the autonomous system and J = ∂f/∂q, exact (forward-mode
        autodiff), from one pass through each distinct bearing's film. An analysis that needs both
        (a Newton step on harmonic balance) takes them together; `f` and `jacobian` alone cost the
        film force and the force with its four tangents. With `speed=True`, (f, J, ∂f/∂Ω): the
        speed is a fifth tangent of the same pass (the arclength corrector of a cycle branch needs
        it at every Newton step; a separate `jax.jvp` in Ω would solve every film again).

        Only the bearings are nonlinear, and each film force depends on four numbers, its
        journal's (x, y, ẋ, ẏ) relative to the housing. So J is assembled as a rotordynamicist
        would: J = ∂f/∂q|_F + Σ_k ∂f/∂F_k · K_k · ∂r_k/∂q, with K_k = ∂F_k/∂r_k the bearing's 2×4
        linearised coefficients (`jax.jacfwd`, four tangents through each Reynolds solve) and the
        rest of f linear in q and F. A plain `jax.jacfwd(f)` would push all n tangents through every
        bearing solve; this costs four per distinct bearing (benchmarks/README.md has the figures
        on rotor class 4, n = 96). Differentiable to any order, like `f`.
        """
        q = jnp.asarray(q)
        omega = jnp.asarray(omega, q.dtype)
        rel = [jnp.stack(r) for r in self.journal_relative(q)]
        shared = self._shared_bearings()
        idx = self.index
        # k -> (∂(F_k, ṡ_k)/∂(r_k, s_k[, Ω]), (F_k, ṡ_k)): one Reynolds pass, 4 + (own states)
        # [+ 1] tangents
        lin = {}
        for k, b in enumerate(self.bearings):
            if shared[k] == k:
                m = b.n_internal_states

                def fb(z, b=b, m=m):
                    w = z[4 + m] if speed else omega
                    fx, fy, rates = b.film_loads(z[0], z[1], z[2], z[3], w, z[4 : 4 + m])
                    out = jnp.concatenate([jnp.stack([fx, fy]), rates])
                    return out, out

                z0 = jnp.concatenate(
                    [rel[k], self._internal_states(q, k)] + ([omega[None]] if speed else [])
                )
                lin[k] = jax.jacfwd(fb, has_aux=True)(z0)
        coeffs = [lin[j][0] for j in shared]
        forces = [lin[j][1][:2] for j in shared]
        g = lambda z, F, w: self._rhs(z, w, None, None, forces=[(Fk[0], Fk[1]) for Fk in F])
        # q̇: the rotor's rows from the forces, then each distinct bearing's own rates (as `f`)
        rates = [
            lin[k][1][2:] for k, b in enumerate(self.bearings) if k in lin and b.n_internal_states
        ]
        f = jnp.concatenate([g(q, forces, omega)] + rates)
        # ∂/∂q, ∂/∂F_k (per bearing, (n_rotor, 2)) and, with `speed`, ∂/∂Ω at fixed forces
        j_q, j_f, *f_w = jax.jacfwd(g, argnums=(0, 1, 2) if speed else (0, 1))(q, forces, omega)
        f_w = f_w[0] if speed else None
        # ∂r_k/∂q: the journals' relative states are a fixed ±1 selection of q (no parameters), so it
        # is evaluated at trace time, a constant of the compiled program; XLA otherwise rebuilds it
        # at every call. Traced values, if a subclass used any, still
        # trace as usual.
        rel_of = lambda z: jnp.stack([jnp.stack(r) for r in self.journal_relative(z)])
        with jax.ensure_compile_time_eval():
            dr = jax.jacfwd(rel_of)(np.zeros(q.shape, q.dtype))
        own_rows, own_w = [], []
        for k in range(len(self.bearings)):
            # ∂(r_k, s_k)/∂q: the journal's relative state, then the bearing's own states
            sel = dr[k]
            m = self.bearings[shared[k]].n_internal_states
            if m:
                pick = np.zeros((m, idx.n), q.dtype)
                pick[np.arange(m), idx.bearing_states(k)] = 1.0
                sel = jnp.concatenate([sel, pick])
            K = coeffs[k][:, : 4 + m]
            j_q = j_q + j_f[k] @ (K[:2] @ sel)
            if speed:
                f_w = f_w + j_f[k] @ coeffs[k][:2, 4 + m]
            if m and shared[k] == k:
                own_rows.append(K[2:] @ sel)
                if speed:
                    own_w.append(coeffs[k][2:, 4 + m])
        J = jnp.concatenate([j_q] + own_rows) if own_rows else j_q
        if not speed:
            return f, J
        return f, J, jnp.concatenate([f_w] + own_w) if own_w else f_w

    def housing_states(self, q, t):
        """Per bearing: the housing (bearing centre) position and velocity (x, y, ẋ, ẏ) [m, m/s]:
        the pedestal's states, or the ground's motion for a rigid pedestal."""
        idx = self.index
        if t is not None and self.foundation is not None:
            xs, ys = self.foundation.displacement(t)
            vxs, vys = self.foundation.velocity(t)
        else:
            xs = ys = vxs = vys = jnp.zeros((), q.dtype)
        out = []
        for k, ped in enumerate(self.pedestals):
            if ped is None:
                out.append((xs, ys, vxs, vys))
            else:
                yp, vyp, xp, vxp = (q[i] for i in idx.pedestal(k))
                out.append((xp, yp, vxp, vyp))
        return out, (xs, ys, vxs, vys)

    def journal_relative(self, q, t=None):
        """Per bearing: (x, y, ẋ, ẏ) of the journal relative to its housing [m, m/s]."""
        houses, _ = self.housing_states(q, t)
        rel = []
        for k, (xh, yh, vxh, vyh) in enumerate(houses):
            x, vx, y, vy = (q[i] for i in self.index.journal(k))
            rel.append((x - xh, y - yh, vx - vxh, vy - vyh))
        return rel

    def journal_path(self, qs, k: int = 0, ts=None) -> np.ndarray:
        """Journal `k`'s position (x, y) relative to its housing [m] along states `qs` (shape
        `(N, n)`, or `(n,)` for one state), shape `(N, 2)` (or `(2,)`): the coordinates in which
        eccentricity, orbit plots and `PeriodicOrbit.amplitude` are measured. `ts` [s] `(N,)`:
        the states' times, needed only for a moving foundation. **Raises** `ValueError` for a
        journal index outside `[0, bearings)` or states of the wrong length."""
        self.index.journal(k)  # the index's own range check
        q = np.asarray(qs, dtype=float)
        if q.shape[-1:] != (self.index.n,) or q.ndim > 2:
            raise ValueError(
                f"qs has shape {q.shape}: must be (N, {self.index.n}) or ({self.index.n},)"
            )
        t = None if ts is None else np.asarray(ts, dtype=float)
        x, y, _, _ = self.journal_relative(q.T, t)[k]  # one row per state: elementwise per time
        return np.stack([np.asarray(x), np.asarray(y)], axis=-1)

    def unchecked(self) -> AbstractSystem:
        """This system with the bearings' shell checks off, for solver iterations (see
        `rotorjax.bearing.without_shell_check`); solvers check their converged state with
        `inside_clearance`."""
        cache = {}
        new = tuple(cache.setdefault(id(b), without_shell_check(b)) for b in self.bearings)
        return eqx.tree_at(lambda s: s.bearings, self, new)

    def min_films(self, q, t=None):
        """The minimum film thickness h_min [m] of each bearing (tilting pads as they stand in
        q), shape `(bearings,)`."""
        out = []
        for k, (b, r) in enumerate(zip(self.bearings, self.journal_relative(q, t))):
            if b.n_internal_states:
                out.append(b.min_film(r[0], r[1], self._internal_states(q, k)))
            else:
                out.append(b.min_film(r[0], r[1]))
        return jnp.stack(out)

    def inside_clearance(self, q, t=None):
        """True when every journal is inside its bearing (film thickness > 0 on every pad)."""
        return jnp.all(self.min_films(q, t) > 0)

    def eccentricity_ratios(self, q, t=None):
        """ε of each journal relative to its housing, per the bearing's clearance c_b."""
        return jnp.stack(
            [
                jnp.sqrt(r[0] ** 2 + r[1] ** 2) / b.clearance
                for r, b in zip(self.journal_relative(q, t), self.bearings)
            ]
        )

    def bearing_forces(self, q, omega, t=None):
        """Per bearing: the film force (Fx, Fy) on the journal [N] (bearings that share their
        bearing, journal and pedestal are computed once)."""
        return self._bearing_loads(q, omega, t)[0]

    def _bearing_loads(self, q, omega, t):
        """`(forces, rates)`: per bearing the film force (Fx, Fy) on the journal, and per
        distinct bearing with states of its own the time derivative of those states."""
        rel = self.journal_relative(q, t)
        out, rates = [], []
        for k, (b, j) in enumerate(zip(self.bearings, self._shared_bearings())):
            if j != k:
                out.append(out[j])
            elif b.n_internal_states:
                fx, fy, r = b.film_loads(*rel[k], omega, self._internal_states(q, k))
                out.append((fx, fy))
                rates.append(r)
            else:
                out.append(b.force(*rel[k], omega))
        return out, rates

    def _pedestal_accelerations(self, q, forces, ground):
        """(ÿ_P, ẍ_P) for each flexible pedestal, Eq. 5."""
        xs, ys, vxs, vys = ground
        out = []
        idx = self.index
        for k, ped in enumerate(self.pedestals):
            if ped is None:
                continue
            yp, vyp, xp, vxp = (q[i] for i in idx.pedestal(k))
            fx, fy = forces[k]
            ay = (
                -ped.stiffness_y * (yp - ys) - ped.damping_y * (vyp - vys) - fy
            ) / ped.mass_y - self.g
            ax = (-ped.stiffness_x * (xp - xs) - ped.damping_x * (vxp - vxs) - fx) / ped.mass_x
            out.append((k, ax, ay))
        return out

    # --- dimensionless groups, per bearing ---------------------------------------------------
    def gamma(self, k: int = 0):
        """Γ_k = μ R³ L/(M c^2.5 g^0.5) of bearing k."""
        b = film_bearing(self.bearings[k], "Γ")
        return dimensionless.gamma(
            b.viscosity, b.radius, b.length, self.rotor_mass(), b.clearance, self.g
        )

    def speed_bar(self, omega, k: int = 0):
        """Ω̄_k = Ω √(c_b,k/g)."""
        return dimensionless.speed_bar(omega, self.bearings[k].clearance, self.g)

    def sommerfeld_o(self, omega, k: int = 0):
        """S_o of bearing k, with the paper's definition (M g/2 per bearing)."""
        return film_bearing(self.bearings[k], "S_o").sommerfeld_o(omega, self.rotor_mass(), self.g)


@eqx.filter_jit
def _force_columns(excited, plain):
    q = jnp.zeros((plain.n_states,), jnp.result_type(float))
    one = jnp.ones((), q.dtype)
    base = plain.f(q, one)
    col_y = excited.f(q, one, 0.0 * one) - base  # force (0, 1) at t = 0
    col_x = -(excited.f(q, one, 0.5 * jnp.pi * one) - base)  # force (−1, 0) at t = π/2
    return jnp.stack([col_x, col_y], axis=1)
