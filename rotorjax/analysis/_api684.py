"""API 684 / API 617 stability: the Level I screening by applied cross-coupling, and Level II.

**Level I** (API 684 2nd ed. §2.9; API 617 8th ed.): a destabilising cross-coupled stiffness Q,
F_x = −Q·y, F_y = +Q·x (k_xy = +Q, k_yx = −Q: it drives forward whirl), is applied at the rotor's
mid-span or at the stages, and the log decrement δ of the first forward mode is followed from Q = 0
to 10·Q_A at the maximum continuous speed. Q_A is the anticipated cross-coupling of the
aerodynamic stages (`anticipated_cross_coupling`), Q_0 the Q at which δ = 0. The rotor passes the
screening when Q_0/Q_A ≥ 2 and δ_A = δ(Q_A) ≥ 0.1; otherwise a Level II analysis is required.
(API 617 also sends a rotor with 2 ≤ Q_0/Q_A < 10 to Level II when its critical speed ratio and
average gas density fall in "region B" of its figure; that criterion needs gas data not in the
model and is left to the user.)

**Level II**: the log decrements of the full model at the operating speed, with every
destabilising element the user has modelled (seals as `LinearBearing`s, ...): δ ≥ 0.1 passes.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from .. import _programs, _validation as v
from .._constants import MAX_WHIRL_RATIO
from ..system._base import AbstractSystem
from ._response import node_kinds
from ._stability import _mac, linear_stability, whirl_index

API_MIN_LOG_DECREMENT = 0.1
"""The log decrement API 684 / API 617 require of the first forward mode (δ_A, Level I) and of
every mode of the full model (Level II)."""

API_MIN_Q_RATIO = 2.0
"""The Level I screening ratio: Q_0/Q_A ≥ 2."""

MIN_PARTICIPATION = 0.1
"""The first forward mode is the lowest forward mode whose orbit at the node where Q acts is at
least this fraction of its largest orbit on the rotor: Q at a node of the mode (a conical mode
at mid-span) does no work on it, and API 684 means the mode that the stage forces excite."""

STAGE_FACTOR = {"compressor": 3.0, "turbine": 1.5}
"""B_c (centrifugal compressor impellers) and B_t (axial compressor and turbine stages)."""


def anticipated_cross_coupling(
    power, speed, diameter, restrictive_width, density_ratio=1.0, *, machine="compressor"
):
    """API 617 / API 684 anticipated cross-coupling Q_A [N/m] of a rotor's stages, summed.

    Per stage, q_A = B·C·P/(D·H·N)·(ρ_d/ρ_s) with C = 9.55 = 60/2π and N in rpm, which in SI is
    q_A = B·(P/Ω)/(D·H)·(ρ_d/ρ_s): B times the stage torque over D·H.

    **Arguments** (each a number or one per stage):
    - `power` P [W] per stage; `speed` Ω [rad/s] (the maximum continuous speed).
    - `diameter` D [m]: the impeller diameter (compressor) or blade pitch diameter (turbine).
    - `restrictive_width` H [m]: the smaller of the diffuser width and the impeller discharge
      width (compressor), or the effective blade height (turbine).
    - `density_ratio` ρ_d/ρ_s, discharge over suction density per impeller (compressor only;
      1 for a turbine).
    - `machine`: "compressor" (B_c = 3) or "turbine" (axial stages, B_t = 1.5).
    """
    if machine not in STAGE_FACTOR:
        raise ValueError(
            f"machine = {machine!r} is invalid: must be one of {', '.join(map(repr, STAGE_FACTOR))}"
        )
    p = np.atleast_1d(np.asarray(power, float))
    d = np.atleast_1d(np.asarray(diameter, float))
    h = np.atleast_1d(np.asarray(restrictive_width, float))
    r = np.atleast_1d(np.asarray(density_ratio, float))
    om = float(speed)
    for name, x in (("power", p), ("diameter", d), ("restrictive_width", h), ("density_ratio", r)):
        if not np.all(np.isfinite(x) & (x > 0)):
            raise ValueError(f"{name} = {x.tolist()!r} is invalid: must be > 0 (and finite)")
    if not (np.isfinite(om) and om > 0):
        raise ValueError(f"speed = {om!r} is invalid: must be > 0 [rad/s]")
    if machine == "turbine" and np.any(r != 1.0):
        raise ValueError(
            f"density_ratio = {r.tolist()!r} is invalid for machine='turbine': the axial-stage "
            "formula has no density ratio (leave it 1)"
        )
    b = STAGE_FACTOR[machine]
    p, d, h, r = np.broadcast_arrays(p, d, h, r)
    return float(np.sum(b * (p / om) / (d * h) * r))


def default_stage_node(system: AbstractSystem) -> int:
    """The node carrying the heaviest disk (the mid-span stage of a between-bearing rotor)."""
    kinds = node_kinds(system)
    disks = [n for n, k in kinds.items() if k == "disk"]
    if not disks:
        raise ValueError("node = None is invalid: the system has no disk; pass node=")
    idx = system.index
    w = np.asarray(system.generalized_inertia())
    pos = {int(s): i for i, s in enumerate(idx.displacements)}
    return max(disks, key=lambda n: w[pos[int(idx.node(n)[0])]])


@dataclasses.dataclass(frozen=True)
class Level1Result:
    """API 684 Level I screening.

    - `omega` [rad/s] the speed, `node` where Q acts, `q_a` Q_A [N/m] (None when not given: then
      `log_decrement_at_qa`, `ratio` and `passes` are None too).
    - `q` [N/m] (K,) the applied cross-coupling, `log_decrement` (K,) δ of the first forward mode
      at each, `frequency` (K,) its damped frequency [rad/s].
    - `log_decrement_at_qa` δ_A; `q_0` Q_0 [N/m] where δ = 0 (None when δ stays > 0 up to
      `q[-1]`, i.e. Q_0 > 10·Q_A); `ratio` Q_0/Q_A (≥ `q[-1]/q_a` when `q_0` is None).
    - `passes`: Q_0/Q_A ≥ 2 and δ_A ≥ 0.1 (`level2_required` is its negation).
    """

    omega: float
    node: int
    q_a: float | None
    q: np.ndarray
    log_decrement: np.ndarray
    frequency: np.ndarray
    log_decrement_at_qa: float | None
    q_0: float | None
    ratio: float | None
    passes: bool | None

    @property
    def level2_required(self) -> bool | None:
        return None if self.passes is None else not self.passes

    def as_dict(self) -> dict:
        return {
            "omega_rad_s": self.omega,
            "node": self.node,
            "q_a_N_m": self.q_a,
            "q_0_N_m": self.q_0,
            "q0_over_qa": self.ratio,
            "q0_beyond_range": self.q_0 is None,
            "log_decrement_at_qa": self.log_decrement_at_qa,
            "log_decrement_at_q0_zero": float(self.log_decrement[0]),
            "first_forward_frequency_rad_s": float(self.frequency[0]),
            "criteria": {
                "q0_over_qa_min": API_MIN_Q_RATIO,
                "log_decrement_min": API_MIN_LOG_DECREMENT,
            },
            "passes": self.passes,
            "level2_required": self.level2_required,
            "q_N_m": [float(x) for x in self.q],
            "log_decrement": [float(x) for x in self.log_decrement],
        }


@_programs.jit
def _spectra(jac, cols, rows, qs):
    """Eigen-decompositions of J + B·[[0, −Q], [Q, 0]]·C for every Q in `qs`."""
    kq = jnp.asarray([[0.0, -1.0], [1.0, 0.0]], jac.dtype)
    pert = cols @ kq @ rows  # per unit Q
    return jax.vmap(lambda q: jnp.linalg.eig(jac + q * pert))(qs)


def _eig_near(jac, pert, q, target):
    lam = jnp.linalg.eigvals(jac + q * pert)
    return lam[jnp.argmin(jnp.abs(lam - target))]


def api684_level1(
    system: AbstractSystem,
    omega_operating,
    *,
    q_a=None,
    node: int | None = None,
    power=None,
    diameter=None,
    restrictive_width=None,
    density_ratio=1.0,
    machine: str = "compressor",
    q_max_factor: float = 10.0,
    n_points: int = 41,
    max_frequency=None,
) -> Level1Result:
    """API 684 Level I stability screening at `omega_operating` [rad/s] (module docstring).

    **Arguments:**
    - `q_a`: the anticipated cross-coupling Q_A [N/m]; or give the stage data `power` [W],
      `diameter` [m], `restrictive_width` [m], `density_ratio`, `machine` and Q_A is computed by
      `anticipated_cross_coupling` at `omega_operating`. With neither, the sweep finds Q_0 alone
      (from the mode's modal stiffness M·ω² upwards), and the verdict fields are None.
    - `node`: where Q acts (default: the heaviest disk's node, `default_stage_node`).
    - `q_max_factor`: the sweep runs to this × Q_A (API: 10); `n_points` Q values.
    - `max_frequency` [rad/s]: modes above it are not candidates for the first forward mode
      (default: none).

    The first forward mode is the lowest-frequency oscillatory mode at Q = 0 whose orbit at the
    node and the journals turns with the spin and which moves at the node (`MIN_PARTICIPATION`);
    it is followed in Q by its eigenvector (MAC), and Q_0 is found by bisection (optimistix) on
    its log decrement.

    **Returns:** `Level1Result`. **Raises:** `ValueError` for bad input, and when the rotor has
    no forward mode below `max_frequency`.
    """
    omega = float(v.positive("omega_operating", omega_operating))
    stage_data = (power, diameter, restrictive_width)
    if q_a is None and all(x is not None for x in stage_data):
        q_a = anticipated_cross_coupling(
            power, omega, diameter, restrictive_width, density_ratio, machine=machine
        )
    elif q_a is None and any(x is not None for x in stage_data):
        raise ValueError(
            "the stage data is incomplete: Q_A by the API formula needs power [W], diameter [m] "
            "and restrictive_width [m] (or pass q_a [N/m])"
        )
    q_a = None if q_a is None else float(v.positive("q_a", q_a))
    if not (np.isfinite(q_max_factor) and q_max_factor > 1):
        raise ValueError(f"q_max_factor = {q_max_factor!r} is invalid: must be > 1 (API: 10)")
    if int(n_points) < 3:
        raise ValueError(f"n_points = {n_points!r} is invalid: must be >= 3")
    node = default_stage_node(system) if node is None else int(node)
    st = linear_stability(system, omega)
    jac = st.jacobian
    cols = system.force_input(node)
    ns = system.index.node(node)
    rows = np.zeros((2, system.n_states))
    rows[0, ns[0]] = rows[1, ns[2]] = 1.0
    rows = jnp.asarray(rows, jac.dtype)
    lam0, vec0 = (np.asarray(a) for a in jnp.linalg.eig(jac))

    def resolve(lam, vec):
        return _circular_pairs(system, node, lam, vec)

    vec0 = resolve(lam0, vec0)
    j = _first_forward_mode(system, node, lam0, vec0, max_frequency)
    if q_a is not None:
        qs = np.linspace(0.0, q_max_factor * q_a, int(n_points))
        if not np.any(np.isclose(qs, q_a)):
            qs = np.sort(np.append(qs, q_a))
        track = _track(jac, cols, rows, qs, vec0[:, j], resolve)
    else:
        # no Q_A: from the mode's modal stiffness M·ω² upwards until δ crosses 0
        q_hi = float(system.rotor_mass()) * float(lam0[j].imag) ** 2
        for _ in range(UNSCALED_EXPANSIONS):
            qs = np.linspace(0.0, q_hi, int(n_points))
            track = _track(jac, cols, rows, qs, vec0[:, j], resolve)
            if np.any(_log_decrement(track) <= 0):
                break
            q_hi *= 4.0
    logdec = _log_decrement(track)
    q0 = _zero_crossing(jac, cols, rows, qs, track)
    if q_a is None:
        delta_a = ratio = passes = None
    else:
        delta_a = float(logdec[int(np.argmin(np.abs(qs - q_a)))])
        ratio = float((q0 if q0 is not None else float(qs[-1])) / q_a)
        passes = bool(ratio >= API_MIN_Q_RATIO and delta_a >= API_MIN_LOG_DECREMENT)
    return Level1Result(
        omega=omega,
        node=node,
        q_a=q_a,
        q=qs,
        log_decrement=logdec,
        frequency=np.abs(track.imag),
        log_decrement_at_qa=delta_a,
        q_0=q0,
        ratio=ratio,
        passes=passes,
    )


UNSCALED_EXPANSIONS = 5
"""Without Q_A the sweep starts at the mode's modal stiffness M·ω² and grows ×4 at most this many
times (to 256·M·ω²) looking for δ = 0."""


def _log_decrement(lam):
    return -2 * np.pi * lam.real / np.abs(lam.imag)


def _stations(system, node):
    """The x and y state indices of `node` and of every journal: where whirl is judged."""
    idx = system.index
    ns = idx.node(node)
    xs = [int(ns[0])] + [int(idx.journal(k)[0]) for k in range(len(system.bearings))]
    ys = [int(ns[2])] + [int(idx.journal(k)[2]) for k in range(len(system.bearings))]
    return xs, ys


def _circular_pairs(system, node, lam, vec):
    """`vec` with every repeated eigenvalue's eigenvectors turned into the forward and the
    backward circular mode of their plane.

    An isotropic rotor at Q = 0 has each forward mode and its backward twin at the same
    eigenvalue, and LAPACK returns any basis of that plane: a vector part forward and part
    backward, whose whirl index says little and which the Q sweep (which splits the pair) may
    follow into either branch. In the plane spanned by V, the whirl index of V·c is the Rayleigh
    quotient of the 2×2 pencil (V^H P V, V^H D V), P the signed orbit area rate at the stations
    and D their mean squared amplitude: its eigenvectors are the circular modes (index ±1)."""
    xs, ys = _stations(system, node)
    out = vec.copy()
    tol = 1e-7 * (np.abs(lam).max() + 1.0)
    done = np.zeros(len(lam), bool)
    for i in range(len(lam)):
        group = np.flatnonzero(~done & (np.abs(lam - lam[i]) < tol))
        done[group] = True
        if len(group) != 2:
            continue
        v_ = vec[:, group]
        x, y = v_[xs], v_[ys]
        pr = 0.5j * (x.conj().T @ y - y.conj().T @ x)  # c^H pr c = -Σ Im(conj(x̂)·ŷ)
        dr = 0.5 * (x.conj().T @ x + y.conj().T @ y)
        if np.linalg.cond(dr) > 1e8:  # the stations do not see this plane
            continue
        mu, c = np.linalg.eig(np.linalg.solve(dr, pr))
        w = v_ @ c[:, np.argsort(-mu.real)]
        out[:, group] = w / np.linalg.norm(w, axis=0)
    return out


def _first_forward_mode(system, node, lam, vec, max_frequency) -> int:
    """The column of the first forward mode at Q = 0 (see `api684_level1`)."""
    idx = system.index
    ns = idx.node(node)
    xs, ys = _stations(system, node)
    fwd = whirl_index(np.asarray(vec), xs, ys)
    tol = 1e-9 * (np.abs(lam).max() + 1.0)
    # participation at the node: its orbit against the largest of any rotor node
    trans = np.asarray([[int(s[0]), int(s[2])] for s in idx.nodes])
    amp = np.abs(vec[trans[:, 0]]) ** 2 + np.abs(vec[trans[:, 1]]) ** 2
    here = np.abs(vec[int(ns[0])]) ** 2 + np.abs(vec[int(ns[2])]) ** 2
    share = np.sqrt(here / np.where(amp.max(axis=0) > 0, amp.max(axis=0), 1.0))
    cand = (lam.imag > tol) & (fwd > 0) & (share >= MIN_PARTICIPATION)
    if max_frequency is not None:
        cand &= lam.imag < float(max_frequency)
    if not np.any(cand):
        raise ValueError(
            f"api684_level1: no forward-whirling oscillatory mode that moves at node {node}"
            + (f" below max_frequency = {max_frequency}" if max_frequency is not None else "")
        )
    return int(np.flatnonzero(cand)[np.argmin(lam.imag[cand])])


def _track(jac, cols, rows, qs, start_vec, resolve):
    """The eigenvalue of the mode `start_vec` (at Q = 0) at every Q of `qs`, followed by MAC;
    `resolve(lam, vec)` fixes the basis of repeated eigenvalues (`_circular_pairs`)."""
    lam, vec = (np.asarray(a) for a in _spectra(jac, cols, rows, jnp.asarray(qs, jac.dtype)))
    out, ref = [], start_vec
    for s in range(len(qs)):
        vs = resolve(lam[s], vec[s])
        m = np.asarray(_mac(jnp.asarray(ref[:, None]), jnp.asarray(vs)))[0]
        k = int(np.argmax(np.where(lam[s].imag > 0, m, -1.0)))
        out.append(lam[s, k])
        ref = vs[:, k]
    return np.asarray(out)


def _zero_crossing(jac, cols, rows, qs, track):
    """Q_0, where the tracked log decrement first reaches 0 (bisection between the bracketing
    samples, the eigenvalue followed by nearness); None when it stays > 0, 0 when it starts ≤ 0."""
    logdec = _log_decrement(track)
    neg = np.flatnonzero(logdec <= 0)
    if not neg.size:
        return None
    i1 = int(neg[0])
    if i1 == 0:
        return 0.0
    i0 = i1 - 1
    pert = cols @ jnp.asarray([[0.0, -1.0], [1.0, 0.0]], jac.dtype) @ rows
    la, lb, q_lo, q_hi = track[i0], track[i1], float(qs[i0]), float(qs[i1])

    def delta(q, args):
        t = (q - q_lo) / (q_hi - q_lo)
        lam_q = _eig_near(jac, pert, q, (1 - t) * la + t * lb)
        return -2 * jnp.pi * lam_q.real / jnp.abs(lam_q.imag)

    sol = optx.root_find(
        delta,
        optx.Bisection(rtol=1e-10, atol=1e-10 * q_hi),
        jnp.asarray(0.5 * (q_lo + q_hi)),
        options={"lower": q_lo, "upper": q_hi},
        throw=False,
    )
    return float(sol.value)


@dataclasses.dataclass(frozen=True)
class Level2Result:
    """API 684 Level II: the oscillatory modes of the full model at `omega` [rad/s] whirling below
    `max_whirl_ratio`·Ω, least damped first: `frequency` [rad/s], `log_decrement`, `forward`
    (whirl with the spin); `passes` when every listed mode has δ ≥ 0.1."""

    omega: float
    frequency: np.ndarray
    log_decrement: np.ndarray
    forward: np.ndarray
    passes: bool

    def as_dict(self) -> dict:
        return {
            "omega_rad_s": self.omega,
            "log_decrement_min": API_MIN_LOG_DECREMENT,
            "passes": self.passes,
            "modes": [
                {"frequency_rad_s": float(f), "log_decrement": float(d), "forward": bool(w)}
                for f, d, w in zip(self.frequency, self.log_decrement, self.forward)
            ],
        }


def api684_level2(
    system: AbstractSystem, omega_operating, *, max_whirl_ratio: float = MAX_WHIRL_RATIO
) -> Level2Result:
    """API 684 Level II: the log decrements of the full model at `omega_operating` [rad/s], of
    the modes whirling below `max_whirl_ratio`·Ω (as `threshold_speed` counts them: a finely
    divided shaft has stiff, nearly undamped bending modes far above any excitation); passes when
    the least damped has δ ≥ 0.1."""
    omega = float(v.positive("omega_operating", omega_operating))
    ratio = float(v.positive("max_whirl_ratio", max_whirl_ratio))
    st = linear_stability(system, omega)
    modes = st.modes
    keep = modes.oscillatory(ratio * omega)
    vec = modes.eigenvectors[:, keep]
    idx = system.index
    xs = np.asarray([int(idx.journal(k)[0]) for k in range(len(system.bearings))])
    ys = np.asarray([int(idx.journal(k)[2]) for k in range(len(system.bearings))])
    fwd = whirl_index(np.asarray(vec), xs, ys) >= 0
    logdec = np.asarray(modes.log_decrement)[keep]
    return Level2Result(
        omega=omega,
        frequency=np.asarray(modes.frequency)[keep],
        log_decrement=logdec,
        forward=fwd,
        passes=bool(np.all(logdec >= API_MIN_LOG_DECREMENT)),
    )
