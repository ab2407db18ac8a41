"""Post-processing of transients: orbits, ε(t), peak-to-peak amplitude, the settled whirl, spectra,
waterfalls, and the speed at which a run-up departs from the balanced equilibrium branch q*(Ω).

Every function takes one (unbatched) `SimulationResult` and uses only its valid rows (the run may
have stopped at an event). Results are NumPy arrays in SI units unless a name says otherwise.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ..system._excitation import AbstractSpeedProfile
from ._simulate import SimulationResult, rub_ratios


def _rows(result: SimulationResult, settle: float = 0.0):
    """(ts, qs) of the valid rows after the first fraction `settle` of the record [t0, t_final]."""
    if not 0.0 <= settle < 1.0:
        raise ValueError(
            f"settle = {settle!r} is invalid: must lie in [0, 1) (fraction of the record to skip)"
        )
    ts, qs = result.trimmed()
    if ts.size == 0:
        raise ValueError("the result holds no valid saved rows")
    t_start = ts[0] + settle * (ts[-1] - ts[0])
    keep = ts >= t_start
    return ts[keep], qs[keep]


def _vmap_over_rows(fn, qs, ts, autonomous):
    if autonomous:
        return np.asarray(jax.vmap(lambda q: fn(q, None))(jnp.asarray(qs)))
    return np.asarray(jax.vmap(fn)(jnp.asarray(qs), jnp.asarray(ts)))


@dataclasses.dataclass(frozen=True)
class Orbits:
    """Orbits over the saved times `ts` [s].

    - `journal` [m], shape `(n_bearings, T, 2)`: (x, y) of each journal relative to its housing
      (bearing centre: pedestal or moving ground); `clearance` [m] per bearing, so
      `journal / clearance[:, None, None]` is in units of c_b.
    - `disk` [m], shape `(n_disks, T, 2)`: absolute (x, y) of each disk.
    """

    ts: np.ndarray
    journal: np.ndarray
    disk: np.ndarray
    clearance: np.ndarray


def orbits(result: SimulationResult, *, settle: float = 0.0) -> Orbits:
    """Journal orbits relative to their bearings and disk orbits, after skipping the first
    fraction `settle` of the record. See `Orbits`."""
    system = result.system
    ts, qs = _rows(result, settle)
    t = None if result.autonomous else ts
    journal = np.stack([system.journal_path(qs, k, t) for k in range(len(system.bearings))])
    idx = system.index
    disks = [qs[:, [d[0], d[2]]] for d in (idx.disk(k) for k in range(len(idx.disks)))]
    disk = np.stack(disks) if disks else np.zeros((0, ts.size, 2))
    c = np.asarray([float(b.clearance) for b in system.bearings])
    return Orbits(ts=ts, journal=journal, disk=disk, clearance=c)


def eccentricity_history(result: SimulationResult, *, film_based: bool = False):
    """ε(t) of each journal relative to its housing: `(ts, eps)` with `eps` of shape
    `(T, n_bearings)`. `film_based=False`: ε = |e|/c_b; True: ε_rub = 1 − h_min/c_b, the measure
    of the rub event (`rub_ratios`; equal to ε for a circular bore)."""
    system = result.system
    ts, qs = _rows(result)
    if film_based:
        fn = lambda q, t: rub_ratios(system, q, t)
    else:
        fn = lambda q, t: system.eccentricity_ratios(q, t)
    return ts, _vmap_over_rows(fn, qs, ts, result.autonomous)


def peak_to_peak(result: SimulationResult, *, settle: float = 0.5):
    """Peak-to-peak amplitude [SI] of every state over the record after the first fraction
    `settle` (default: the second half), when transients have died.

    **Returns:** a dict: `states` (n,), `journal` (n_bearings, 2) for (x, y) relative to the
    housing [m], `disk` (n_disks, 2) for (x, y) [m].
    """
    ts, qs = _rows(result, settle)
    o = orbits(result, settle=settle)
    span = lambda a, axis: np.max(a, axis=axis) - np.min(a, axis=axis)
    return dict(states=span(qs, 0), journal=span(o.journal, 1), disk=span(o.disk, 1))


@dataclasses.dataclass(frozen=True)
class SettledWhirl:
    """The whirl of one journal over the tail of a transient (`settled_whirl`).

    - `amplitude` [m]: the semi-amplitude (max − min)/2 of the journal's x relative to its
      housing, the quantity `PeriodicOrbit.amplitude` measures on a cycle.
    - `frequency` [rad/s]: 2π × (upward crossings of x through its mid-range − 1) / (time from the
      first crossing to the last), each crossing placed by linear interpolation; NaN when the
      window holds fewer than two crossings (less than one whirl period, or no whirl).
    - `t_start` [s]: where the window begins; `samples`: the saved states in it.
    """

    amplitude: float
    frequency: float
    t_start: float
    samples: int


def settled_whirl(result: SimulationResult, *, settle: float = 0.5, journal: int = 0):
    """The whirl of journal `journal` after the first fraction `settle` of the record: its
    semi-amplitude and frequency (`SettledWhirl`). A run that has settled on a limit cycle gives
    that cycle's `PeriodicOrbit.amplitude` and `frequency`, which is how a harmonic-balance or
    shooting cycle is checked by simulation. Save a few tens of states per whirl period: the
    semi-amplitude of sampled data is at most the true one. **Raises** `ValueError` for a window
    with fewer than three saved states."""
    ts, qs = _rows(result, settle)
    if ts.size < 3:
        raise ValueError(
            f"settle = {settle!r} is invalid: the window from t = {ts[0]:.6g} s holds {ts.size} "
            "saved states (at least 3 needed)"
        )
    t = None if result.autonomous else ts
    x = result.system.journal_path(qs, journal, t)[:, 0]
    lo, hi = float(x.min()), float(x.max())
    xc = x - 0.5 * (lo + hi)
    up = np.nonzero((xc[:-1] < 0) & (xc[1:] >= 0))[0]
    tc = ts[up] - xc[up] * (ts[up + 1] - ts[up]) / (xc[up + 1] - xc[up])
    freq = 2 * np.pi * (len(tc) - 1) / (tc[-1] - tc[0]) if len(tc) >= 2 else float("nan")
    return SettledWhirl(0.5 * (hi - lo), float(freq), float(ts[0]), int(ts.size))


def _uniform(ts, ys):
    """Resample onto a uniform grid when `ts` is not (already) uniform."""
    dt = np.diff(ts)
    if dt.size and np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        return ts, ys
    tu = np.linspace(ts[0], ts[-1], ts.size)
    return tu, np.stack(
        [np.interp(tu, ts, y.real) + 1j * np.interp(tu, ts, y.imag) for y in ys.T], axis=1
    )


def _window(n, kind):
    if kind in (None, "rect", "boxcar"):
        return np.ones(n)
    if kind == "hann":
        return np.hanning(n)
    if kind == "hamming":
        return np.hamming(n)
    if kind == "blackman":
        return np.blackman(n)
    raise ValueError(f"window = {kind!r} is invalid: use 'hann', 'hamming', 'blackman' or 'rect'")


@dataclasses.dataclass(frozen=True)
class Spectrum:
    """The two-sided spectrum of the whirl z = x + i y (journal relative to its housing, or disk).

    - `frequency` [rad/s]: positive = forward whirl (towards +θ, with the spin for Ω > 0),
      negative = backward whirl. `amplitude` [m]: the whirl amplitude at each frequency (window
      corrected: a pure circular whirl of radius r shows r at its frequency).
    - `dominant_frequency` [rad/s] (signed; refined between bins by a parabola through the log
      amplitudes), `dominant_amplitude` [m], `omega` [rad/s]: the mean spin speed over the window,
      `whirl_ratio` = |dominant_frequency|/Ω.
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    dominant_frequency: float
    dominant_amplitude: float
    omega: float

    @property
    def whirl_ratio(self) -> float:
        return abs(self.dominant_frequency) / self.omega if self.omega > 0 else float("inf")


def _whirl_signal(result, ts, qs, target):
    kind, k = target
    if kind == "journal":
        xy = result.system.journal_path(qs, k, None if result.autonomous else ts)
    elif kind == "disk":
        d = result.system.index.disk(k)
        xy = qs[:, [d[0], d[2]]]
    else:
        raise ValueError(f"target = {target!r} is invalid: use ('journal', k) or ('disk', k)")
    return xy[:, 0] + 1j * xy[:, 1]


def _spectrum_of(ts, z, window, omega_mean):
    ts, z = _uniform(ts, z[:, None])
    z = z[:, 0] - np.mean(z[:, 0])
    n = z.size
    w = _window(n, window)
    dt = ts[1] - ts[0]
    zf = np.fft.fftshift(np.fft.fft(z * w)) / np.sum(w)
    freq = np.fft.fftshift(np.fft.fftfreq(n, dt)) * 2 * np.pi
    amp = np.abs(zf)
    i = int(np.argmax(amp))
    f_dom = freq[i]
    if 0 < i < n - 1 and amp[i - 1] > 0 and amp[i + 1] > 0:
        a, b, c = np.log(amp[i - 1]), np.log(amp[i]), np.log(amp[i + 1])
        den = a - 2 * b + c
        if den != 0:
            f_dom = freq[i] + 0.5 * (a - c) / den * (freq[1] - freq[0])
    return Spectrum(
        frequency=freq,
        amplitude=amp,
        dominant_frequency=float(f_dom),
        dominant_amplitude=float(amp[i]),
        omega=float(omega_mean),
    )


def spectrum(
    result: SimulationResult, *, target=("journal", 0), settle: float = 0.5, window="hann"
) -> Spectrum:
    """The whirl spectrum (FFT with a `window`) of a journal (`("journal", k)`, relative to its
    housing) or a disk (`("disk", k)`), over the record after the first fraction `settle`.

    Needs at least ~4 samples per period of the fastest whirl of interest (the saved rows are used;
    pass a fine `n_save`). The frequency resolution is 2π/(record length). See `Spectrum`.
    """
    ts, qs = _rows(result, settle)
    if ts.size < 8:
        raise ValueError(f"spectrum needs at least 8 saved rows after settling, got {ts.size}")
    z = _whirl_signal(result, ts, qs, target)
    om = float(np.mean(np.asarray(result.speed(jnp.asarray(ts)))))
    return _spectrum_of(ts, z, window, om)


@dataclasses.dataclass(frozen=True)
class Waterfall:
    """Short-time spectra along a run-up/down: `omega` [rad/s] (S,) the mean speed in each window,
    `time` [s] (S,) the window centres, `frequency` [rad/s] (F,) signed as in `Spectrum`,
    `amplitude` [m] (S, F)."""

    omega: np.ndarray
    time: np.ndarray
    frequency: np.ndarray
    amplitude: np.ndarray


def waterfall(
    result: SimulationResult,
    *,
    target=("journal", 0),
    n_windows: int = 40,
    overlap: float = 0.5,
    window="hann",
) -> Waterfall:
    """Spectra of consecutive (overlapping) windows of the record, for run-ups and run-downs."""
    ts, qs = _rows(result)
    z = _whirl_signal(result, ts, qs, target)
    ts, zz = _uniform(ts, z[:, None])
    z = zz[:, 0]
    n = ts.size
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap = {overlap!r} is invalid: must lie in [0, 1)")
    length = int(n / (1 + (n_windows - 1) * (1 - overlap)))
    if length < 16:
        raise ValueError(
            f"n_windows = {n_windows} leaves {length} samples per window: save more rows or use "
            "fewer windows"
        )
    hop = max(1, int(length * (1 - overlap)))
    starts = range(0, n - length + 1, hop)
    amps, oms, tcs = [], [], []
    for s0 in starts:
        sl = slice(s0, s0 + length)
        om = float(np.mean(np.asarray(result.speed(jnp.asarray(ts[sl])))))
        sp = _spectrum_of(ts[sl], z[sl], window, om)
        amps.append(sp.amplitude)
        oms.append(om)
        tcs.append(float(np.mean(ts[sl])))
    return Waterfall(
        omega=np.asarray(oms),
        time=np.asarray(tcs),
        frequency=sp.frequency,
        amplitude=np.stack(amps),
    )


@dataclasses.dataclass(frozen=True)
class Departure:
    """Where a run-up leaves the balanced equilibrium branch.

    - `departed` (bool); `time` [s] and `omega` [rad/s]: the first saved time at which the distance
      exceeds `threshold` (NaN-free: None when it never does).
    - `ts` [s], `omegas` [rad/s], `distance` (T,): max over displacement states of
      |q − q*(Ω(t))|/c_b (c_b the smallest clearance); `branch_omegas`, `branch_q`: the branch used.
    """

    departed: bool
    time: float | None
    omega: float | None
    threshold: float
    ts: np.ndarray
    omegas: np.ndarray
    distance: np.ndarray
    branch_omegas: np.ndarray
    branch_q: np.ndarray


def departure_speed(
    result: SimulationResult,
    *,
    threshold: float = 0.05,
    n_branch: int = 64,
    settle_time: float = 0.0,
    omega_min: float | None = None,
) -> Departure:
    """The speed at which a run-up (or run-down) departs from the balanced branch q*(Ω).

    q*(Ω) is computed on `n_branch` speeds spanning the run (`equilibrium_branch`, natural
    continuation) and interpolated at Ω(t). The distance is max_i |q_i − q*_i(Ω(t))|/c_b over the
    displacement-like states; the departure is the first saved time after `t0 + settle_time` at
    which it exceeds `threshold` (in units of c_b). With unbalance, choose `threshold` above the
    synchronous response. `omega_min` [rad/s] floors the branch (equilibrium needs Ω > 0; default
    1% of the top speed).
    """
    from ._equilibrium import equilibrium_branch
    from ._simulate import state_scale

    if not isinstance(result.omega, AbstractSpeedProfile):
        raise ValueError(
            "departure_speed needs a run with a speed profile (e.g. LinearRamp) as omega"
        )
    ts, qs = _rows(result)
    om_t = np.asarray(result.speed(jnp.asarray(ts)))
    top = float(np.max(om_t))
    lo = max(float(np.min(om_t)), 0.01 * top if omega_min is None else omega_min)
    grid = np.linspace(lo, top, n_branch)
    br = equilibrium_branch(result.system, grid)
    bq = np.asarray(br.q)
    disp = result.system.index.displacements
    c = float(state_scale(result.system)[0][disp[0]])
    om_c = np.clip(om_t, lo, top)
    q_star = np.stack([np.interp(om_c, grid, bq[:, i]) for i in disp], axis=1)
    dist = np.max(np.abs(qs[:, disp] - q_star), axis=1) / c
    after = ts >= ts[0] + settle_time
    hits = np.where(after & (dist > threshold))[0]
    if hits.size == 0:
        return Departure(False, None, None, threshold, ts, om_t, dist, grid, bq)
    i = int(hits[0])
    return Departure(True, float(ts[i]), float(om_t[i]), threshold, ts, om_t, dist, grid, bq)
