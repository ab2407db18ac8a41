"""Unbalance response in the frequency domain, linearised about the equilibrium at each speed.

At each speed Ω the rotor sits at its equilibrium q*(Ω), and the unbalance adds a forcing at 1×,
Re(b̂ e^{iΩt}). Linearised about q*(Ω) (J = ∂f/∂q, with the bearings' stiffness and damping at that
speed by autodiff), the steady state is Re(q̂ e^{iΩt}) with

    (iΩ·I − J(Ω)) q̂ = b̂(Ω),   b̂ = Σ_u U_u Ω² e^{iφ_u} (i·B_x + B_y),

B_x, B_y the columns that carry a unit force (F_x, F_y) at the unbalance's node into q̇ (an
unbalance U at phase φ pulls along (−sin(Ωt + φ), cos(Ωt + φ)), see `rotorjax.system.Unbalance`).
Every speed is one member of a `vmap`: equilibrium (Newton), Jacobian and the complex solve are
one compiled program.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optimistix as optx
from jaxtyping import Array

from .. import _programs, _validation as v
from .._results import EquilibriumError, Status
from ..system._base import AbstractSystem
from ..system._excitation import Unbalance
from ._equilibrium import _equilibrium_guess, _solve
from ._stability import jacobian

API_CRITICALLY_DAMPED_AF = 2.5
"""API 617 / API 684: a resonance with amplification factor below 2.5 is critically damped and
needs no separation margin."""


@dataclasses.dataclass(frozen=True)
class Probe:
    """A displacement probe at rotor `node`, reading the displacement along the direction `angle`
    [rad] in the x–y plane (from +x towards +y: 0 reads x, π/2 reads y). `name` labels it in tables
    and plots (default e.g. "node 4 disk x")."""

    node: int
    angle: float = 0.0
    name: str | None = None

    def label(self, kind: str = "") -> str:
        if self.name is not None:
            return self.name
        deg = math.degrees(self.angle) % 360.0
        axis = {0.0: "x", 90.0: "y"}.get(round(deg, 9), f"@{deg:g}°")
        return " ".join(s for s in (f"node {self.node}", kind, axis) if s)


def node_kinds(system: AbstractSystem) -> dict[int, str]:
    """`{node: "disk" | "journal"}` for the nodes that carry a disk or a journal (a node with
    both is a "disk")."""
    idx = system.index
    out: dict[int, str] = {}
    journals_x = {int(idx.journal(k)[0]) for k in range(len(system.bearings))}
    disks_x = {int(d[0]) for d in idx.disks}
    for i, states in enumerate(idx.nodes):
        if int(states[0]) in disks_x:
            out[i] = "disk"
        elif int(states[0]) in journals_x:
            out[i] = "journal"
    return out


def default_probes(system: AbstractSystem) -> tuple[Probe, ...]:
    """An x and a y probe at every disk and journal node, in node order."""
    return tuple(
        Probe(node, angle, f"node {node} {kind} {axis}")
        for node, kind in sorted(node_kinds(system).items())
        for angle, axis in ((0.0, "x"), (0.5 * math.pi, "y"))
    )


def _as_probes(system, probes) -> tuple[Probe, ...]:
    if probes is None:
        return default_probes(system)
    if isinstance(probes, Probe):
        probes = (probes,)
    kinds = node_kinds(system)
    out = []
    n_nodes = len(system.index.nodes)
    for k, p in enumerate(probes):
        if not isinstance(p, Probe):
            raise ValueError(f"probes[{k}] = {p!r} is invalid: must be a rotorjax.analysis.Probe")
        if not (isinstance(p.node, (int, np.integer)) and 0 <= p.node < n_nodes):
            raise ValueError(
                f"probes[{k}].node = {p.node!r} is invalid: must be an integer in [0, {n_nodes})"
            )
        out.append(
            p if p.name is not None else dataclasses.replace(p, name=p.label(kinds.get(p.node, "")))
        )
    return tuple(out)


def _as_unbalances(system, unbalance) -> tuple[Unbalance, ...]:
    if unbalance is None:
        unbalance = system.unbalances()
        if not unbalance:
            raise ValueError(
                "unbalance = None is invalid here: the system carries no unbalance; pass "
                "unbalance=rotorjax.system.Unbalance(node, magnitude [kg·m], phase [rad]) or a "
                "sequence of them"
            )
    if isinstance(unbalance, Unbalance):
        unbalance = (unbalance,)
    try:
        unbalance = tuple(unbalance)
    except TypeError:
        raise ValueError(
            f"unbalance = {unbalance!r} is invalid: must be a rotorjax.system.Unbalance or a "
            "sequence of them"
        ) from None
    for k, u in enumerate(unbalance):
        if not isinstance(u, Unbalance):
            raise ValueError(
                f"unbalance[{k}] = {u!r} is invalid: must be a rotorjax.system.Unbalance"
            )
    return unbalance


def unbalance_vector(system: AbstractSystem, unbalance) -> Array:
    """b̂/Ω² (complex, n): the unbalance forcing per Ω², Σ_u U_u e^{iφ_u} (i·B_x + B_y)."""
    out = 0.0
    for u in _as_unbalances(system, unbalance):
        cols = system.force_input(u.node)
        out = out + u.magnitude * jnp.exp(1j * u.phase) * (1j * cols[:, 0] + cols[:, 1])
    return out


class UnbalanceResponse(eqx.Module):
    """The steady unbalance response against speed.

    - `speeds` [rad/s], (S,). `states` (S, n) complex: q̂, the state's complex amplitude, with
      q(t) = q*(Ω) + Re(q̂ e^{iΩt}).
    - `amplitude` (S, P) [m, zero to peak] and `phase` (S, P) [rad] at each probe: the probe reads
      amplitude·cos(Ωt + phase), t = 0 when the unbalance reference (`Unbalance.phase` = 0) points
      along +y. `phase_lag` is −phase unwrapped along speed, in degrees, the Bode plot's axis.
    - `major`, `minor` (S, P) [m]: the semi-axes of the orbit at each probe's node; `tilt` [rad]
      the major axis' angle from +x; `forward` (S, P) bool, the orbit's sense (with the spin).
    - `probes`: the probe names; `probe_list`: the `Probe`s.
    - `status` (S,): `Status.SUCCESS`, or why the equilibrium at that speed failed.
    - `operating_range`: (lo, hi) [rad/s] or None, for `peaks`' separation margins.
    """

    speeds: Array
    states: Array
    amplitude: Array
    phase: Array
    major: Array
    minor: Array
    tilt: Array
    forward: Array
    status: Array
    probe_list: tuple[Probe, ...] = eqx.field(static=True)
    operating_range: tuple[float, float] | None = eqx.field(static=True, default=None)

    @property
    def probes(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.probe_list)

    @property
    def phase_lag(self) -> np.ndarray:
        return np.degrees(-np.unwrap(np.asarray(self.phase), axis=0))

    @property
    def peaks(self) -> tuple[ResponsePeak, ...]:
        """The resonance peaks at each probe (`find_peaks`), with their API 684 figures."""
        return find_peaks(self, operating_range=self.operating_range)


@dataclasses.dataclass(frozen=True)
class ResponsePeak:
    """A resonance peak of the unbalance response at one probe.

    - `probe`: its name; `speed` N_c [rad/s] and `amplitude` [m, 0-pk] at the peak (parabolic in
      the sampled speeds).
    - `half_power` (N₁, N₂) [rad/s]: where the amplitude crosses peak/√2 on either side (None
      when the response does not fall that far inside the speed range).
    - `amplification_factor` AF = N_c/(N₂ − N₁), the half-power method (None without both points).
    - `separation_margin` [%]: from the operating range, (N_min − N_c)/N_min below it,
      (N_c − N_max)/N_max above it, 0 inside (None without an operating range).
    - `required_margin` [%]: the API 617 / API 684 requirement for this AF (0 when AF < 2.5, the
      peak then being critically damped); `meets`: separation ≥ required (None when unknown).
    """

    probe: str
    speed: float
    amplitude: float
    half_power: tuple[float, float] | None
    amplification_factor: float | None
    separation_margin: float | None
    required_margin: float | None
    meets: bool | None


def required_separation_margin(amplification_factor, *, below: bool) -> float:
    """The API 617 (7th ed., §2.6.2.10; API 684 §2.8) separation margin [%] required of a
    resonance with amplification factor AF: none when AF < 2.5 (critically damped); else
    17·(1 − 1/(AF − 1.5)) for a resonance below the minimum operating speed (`below=True`), and
    10 + 17·(1 − 1/(AF − 1.5)) above the maximum continuous speed."""
    af = float(amplification_factor)
    if af < API_CRITICALLY_DAMPED_AF:
        return 0.0
    base = 17.0 * (1.0 - 1.0 / (af - 1.5))
    return base if below else 10.0 + base


def _half_power_point(s, a, i, level, step):
    """Walk from peak index i in direction `step` until a falls below `level`; the crossing speed
    by linear interpolation, or None when the edge comes first (or a higher peak)."""
    j = i
    while 0 <= j + step < len(a):
        k = j + step
        if a[k] > a[i]:
            return None
        if a[k] < level:
            t = (a[j] - level) / (a[j] - a[k])
            return float(s[j] + t * (s[k] - s[j]))
        j = k
    return None


def find_peaks(response: UnbalanceResponse, *, operating_range=None) -> tuple[ResponsePeak, ...]:
    """The local maxima of the amplitude at each probe, interior to the speed range, with the
    half-power amplification factor and the API 684 separation margins (on the host).

    A peak is kept when the response falls to peak/√2 on at least one side within the range
    (else it is a shoulder, not a resonance). The peak's speed and amplitude are refined by a
    parabola through the three samples around it."""
    s = np.asarray(response.speeds, float)
    amp = np.asarray(response.amplitude, float)
    out = []
    for p, name in enumerate(response.probes):
        a = amp[:, p]
        for i in range(1, len(s) - 1):
            if not (a[i] > a[i - 1] and a[i] >= a[i + 1]):
                continue
            level = a[i] / math.sqrt(2.0)
            n1 = _half_power_point(s, a, i, level, -1)
            n2 = _half_power_point(s, a, i, level, +1)
            if n1 is None and n2 is None:
                continue
            c2, c1, c0 = np.polyfit(s[i - 1 : i + 2] - s[i], a[i - 1 : i + 2], 2)
            if c2 < 0:
                dx = float(np.clip(-c1 / (2 * c2), s[i - 1] - s[i], s[i + 1] - s[i]))
                nc, ac = float(s[i] + dx), float(max(c0 + c1 * dx + c2 * dx * dx, a[i]))
            else:
                nc, ac = float(s[i]), float(a[i])
            hp = (n1, n2) if (n1 is not None and n2 is not None) else None
            af = nc / (n2 - n1) if hp is not None else None
            sm = req = meets = None
            if operating_range is not None:
                lo, hi = (float(x) for x in operating_range)
                if nc < lo:
                    sm = 100.0 * (lo - nc) / lo
                elif nc > hi:
                    sm = 100.0 * (nc - hi) / hi
                else:
                    sm = 0.0
                if af is not None:
                    req = required_separation_margin(af, below=nc < lo)
                    meets = sm >= req
            out.append(ResponsePeak(name, nc, ac, hp, af, sm, req, meets))
    return tuple(out)


def _ellipse(xh, yh):
    """Semi-axes, tilt and sense of the orbit Re[(x̂, ŷ) e^{iΩt}]: z = x + iy = a₊e^{iΩt} +
    a₋e^{−iΩt} with a₊ = (x̂ + iŷ)/2 (forward), a₋ = (x̂* + iŷ*)/2 (backward)."""
    af = 0.5 * (xh + 1j * yh)
    ab = 0.5 * (jnp.conj(xh) + 1j * jnp.conj(yh))
    mf, mb = jnp.abs(af), jnp.abs(ab)
    tilt = 0.5 * (jnp.angle(af) + jnp.angle(ab))
    return mf + mb, jnp.abs(mf - mb), jnp.mod(tilt, jnp.pi), mf >= mb


@_programs.jit
def _response_core(system, speeds, b_unit, readout, xy):
    """One program: the equilibrium and J at every speed (vmapped), then the complex solves."""
    plain = system.unchecked()
    solver = optx.Newton(rtol=1e-11, atol=1e-11)

    def linearise(om):
        q0 = _equilibrium_guess(plain, om)
        q, _, _, ok, inside = _solve(system, om, q0, solver, 64)
        status = jnp.where(
            ~inside, Status.SHELL, jnp.where(ok, Status.SUCCESS, Status.EQUILIBRIUM_NOT_CONVERGED)
        ).astype(jnp.int32)
        return jacobian(plain, q, om), status

    def respond(args):
        jac, om = args
        a = 1j * om * jnp.eye(jac.shape[0], dtype=jac.dtype) - jac
        return lx.linear_solve(
            lx.MatrixLinearOperator(a), om**2 * b_unit, lx.LU(), throw=False
        ).value

    jacs, status = jax.vmap(linearise)(speeds)
    # One complex LU per speed in a loop, not one batched LU: jaxlib's batched LAPACK LU
    # (`ParallelBatchMap`) deadlocked under XLA's multi-thread CPU pool (seen on 2 cores, a
    # second call never returning), as its batched tridiagonal solve did (`rotorjax/_xla.py`).
    qh = jax.lax.map(respond, (jacs, speeds))
    probe_amp = qh @ readout.T  # (S, P)
    major, minor, tilt, fwd = _ellipse(qh[:, xy[:, 0]], qh[:, xy[:, 1]])
    return qh, jnp.abs(probe_amp), jnp.angle(probe_amp), major, minor, tilt, fwd, status


def unbalance_response(
    system: AbstractSystem,
    speeds,
    unbalance: Unbalance | Sequence[Unbalance] | None = None,
    probes: Probe | Sequence[Probe] | None = None,
    *,
    operating_range=None,
    throw: bool = True,
) -> UnbalanceResponse:
    """The steady-state unbalance response against speed, linearised about the equilibrium at
    each speed (module docstring): amplitude, phase and orbit ellipse at each probe, and the
    resonance peaks with their API 684 figures.

    **Arguments:**
    - `system`: any system (fluid-film or `LinearBearing` bearings). Its own unbalance, speed
      profile and foundation motion play no part beyond the default `unbalance`.
    - `speeds`: spin speeds [rad/s] > 0, (S,).
    - `unbalance`: an `Unbalance` or a sequence of them (default: the system's own).
    - `probes`: a `Probe` or a sequence (default: x and y at every disk and journal).
    - `operating_range`: (N_min, N_max) [rad/s], for the separation margins of `peaks`.
    - `throw`: raise when the equilibrium fails at some speed (default); else read `status`.

    **Returns:** `UnbalanceResponse`.
    """
    speeds = v.positive("speeds", jnp.atleast_1d(jnp.asarray(speeds, jnp.result_type(float))))
    if speeds.ndim != 1:
        raise ValueError(f"speeds has shape {speeds.shape}, which is invalid: must be 1-D")
    if operating_range is not None:
        lo, hi = (float(x) for x in operating_range)
        if not 0 < lo <= hi:
            raise ValueError(
                f"operating_range = {tuple(operating_range)!r} is invalid: must be (lo, hi) "
                "[rad/s] with 0 < lo <= hi"
            )
        operating_range = (lo, hi)
    plist = _as_probes(system, probes)
    b_unit = unbalance_vector(system, unbalance)
    idx = system.index
    readout = np.zeros((len(plist), system.n_states), complex)
    xy = np.zeros((len(plist), 2), int)
    for k, p in enumerate(plist):
        sx, sy = int(idx.node(p.node)[0]), int(idx.node(p.node)[2])
        readout[k, sx] = math.cos(p.angle)
        readout[k, sy] = math.sin(p.angle)
        xy[k] = (sx, sy)
    qh, amp, ph, major, minor, tilt, fwd, status = _response_core(
        system, speeds, b_unit, jnp.asarray(readout), xy
    )
    if throw and v.is_concrete(status) and np.any(np.asarray(status) != 0):
        bad = np.flatnonzero(np.asarray(status) != 0)
        code = Status(int(np.asarray(status)[bad[0]]))
        raise EquilibriumError(
            f"unbalance_response: no equilibrium at {len(bad)} of {len(status)} speeds (first at "
            f"omega = {float(speeds[bad[0]]):.6g} rad/s: {code.name}); the linearisation needs "
            "one at every speed. Pass throw=False to read `status`.",
            status=code,
        )
    return UnbalanceResponse(
        speeds=speeds,
        states=qh,
        amplitude=amp,
        phase=ph,
        major=major,
        minor=minor,
        tilt=tilt,
        forward=fwd,
        status=status,
        probe_list=plist,
        operating_range=operating_range,
    )
