"""The nonlinear verdict of many designs as one compiled program, under `jax.vmap`.

`nonlinear_verdict` continues one branch in a Python loop (adaptive steps, a corrector per fold)
and returns every orbit. For a sweep, `batched_verdict` runs the same continuation as one
program per model structure: the two amplitude-pinned first cycles from the Hopf point's normal
form, then pseudo-arclength steps in one `jax.lax.while_loop` (until every point has stopped, at
most a fixed budget of steps), each a harmonic-balance Newton solve (`hb_arclength`) with the
same step control (`STEP_CONTROL`), the Magnus multipliers and the truncation error at every
point, and the same stops (the wall, the speed range, the return to an equilibrium, the smallest
step, `max_points` cycles). A point whose continuation stops or
fails keeps its own record; its steps after that are masked, so it never poisons the batch.

The verdict is then read off each point's recorded cycles on the host by the same rules as
`nonlinear_verdict` (`_verdict.read_verdict`). One difference: a fold's speed is the vertex of
the parabola through the three cycles around the turn of Ω, where `nonlinear_verdict` corrects
extra cycles onto the turn. The two agree to the accuracy stated in the tests.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ... import _programs
from ._harmonic_balance import (
    DEFAULT_HARMONICS,
    DEFAULT_NEWTON_TOL,
    N_DENSE,
    _unpack,
    analyse,
    hb_config,
    synthesise,
)
from ._hb_continuation import hb_arclength, pinned_unknowns
from ._orbit import COLLAPSE_AMPLITUDE, _Problem, semi_amplitude
from ._steps import STEP_CONTROL

# why a point's continuation stopped
RUNNING, WALL, RANGE, EQUILIBRIUM, MIN_STEP, BUDGET, START_FAILED, MAX_POINTS = range(8)
STOP_MESSAGES = {
    MAX_POINTS: "max_points reached",
    WALL: "approached the bearing wall (film-based eccentricity ratio >= wall_limit)",
    RANGE: "Ω left omega_range",
    EQUILIBRIUM: "the branch returned to an equilibrium",
    MIN_STEP: "the corrector failed at the smallest step",
    BUDGET: "the step budget ran out",
    START_FAILED: "the first cycles near the Hopf point were not found",
}


def _problem_of(system):
    from .._simulate import state_scale

    scale, _ = state_scale(system, jnp.result_type(float))
    return _Problem(system.unchecked(), None, scale, None)


def _measure(problem, C, analysis):
    """Amplitude [m], ε_rub, size (scaled), spectral radius, dominant multiplier and truncation
    error of the cycle with coefficients C, whose multipliers and truncation error the corrector
    measured (`analysis`, a `CycleAnalysis`)."""
    us = synthesise(C, N_DENSE)
    qs = us * problem.scale
    amp = semi_amplitude(jax.vmap(problem.amplitude_signal)(qs))
    rub = jnp.max(jax.vmap(problem.rub)(qs))
    size = jnp.max(jnp.ptp(us, axis=0))
    mu = analysis.multipliers
    trivial = jnp.argmin(jnp.abs(mu - 1.0))
    mag = jnp.where(jnp.arange(mu.shape[0]) == trivial, -1.0, jnp.abs(mu))
    k = jnp.argmax(mag)
    return amp, rub, size, mag[k], mu[k], analysis.truncation_error


class BranchRecord(eqx.Module):
    """The recorded cycles of one branch (or, batched, of every point): per step `(K,)` arrays
    `omega` [rad/s], `amplitude` [m], `max_rub`, `spectral_radius`, `dominant` (the largest
    non-trivial multiplier), `truncation_error`, and `recorded` (False for rejected or masked
    steps); `stop` (a code of `STOP_MESSAGES`), `newton_steps`, `rejected_steps`."""

    omega: jax.Array
    amplitude: jax.Array
    max_rub: jax.Array
    spectral_radius: jax.Array
    dominant: jax.Array
    truncation_error: jax.Array
    recorded: jax.Array
    stop: jax.Array
    newton_steps: jax.Array
    rejected_steps: jax.Array


def _one_branch(hopf, lo, hi, first_amplitude, wall_limit, cfg, budget, max_points):
    """The branch of one design from its `HopfResult` (traced), as a `BranchRecord` whose first
    two entries are the pinned start cycles."""
    system = hopf.system
    problem = _problem_of(system)
    H, n = cfg.n_harmonics, problem.n
    w_th = hopf.omega_th
    side = jnp.sign(hopf.mu2)
    c = jnp.min(jnp.stack([jnp.asarray(b.clearance) for b in system.bearings]))
    a_ref = jnp.max(hopf.journal_amplitude(w_th * (1 + side * 0.01)))
    d1 = 0.01 * (first_amplitude * c / a_ref) ** 2
    n_fit = max(4 * H, 64)

    def pinned(omega):
        T = hopf.period(omega)
        t = jnp.arange(n_fit) * (T / n_fit)
        C0 = analyse(hopf.state(omega, t) / problem.scale, H)
        w0 = 2 * jnp.pi / T
        ref = (omega, w0, 0.1 * jnp.abs(omega))
        Z, tan = pinned_unknowns(C0)
        z, ok, res, steps, analysis = hb_arclength(problem, Z, tan, C0, ref, cfg)
        C, w = _unpack(z, H, n)
        return C, w * w0, omega + z[-1] * 0.1 * jnp.abs(omega), ok, steps, analysis

    C1, f1, om1, ok1, st1, a1 = pinned(w_th * (1 + side * d1))
    C2, f2, om2, ok2, st2, a2 = pinned(w_th * (1 + side * 2.25 * d1))
    omega_ref, whirl_ref, scale = om1, f1, 0.1 * jnp.abs(om1)
    ref = (omega_ref, whirl_ref, scale)

    def pack(C, f, om):
        return jnp.concatenate(
            [C.reshape(-1), jnp.stack([f / whirl_ref, (om - omega_ref) / scale])]
        )

    Z1, Z2 = pack(C1, f1, om1), pack(C2, f2, om2)
    m1 = _measure(problem, C1, a1)
    m2 = _measure(problem, C2, a2)
    start_ok = ok1 & ok2 & (m1[2] >= COLLAPSE_AMPLITUDE) & (m2[2] >= COLLAPSE_AMPLITUDE)
    ds0 = jnp.linalg.norm(Z2 - Z1)
    ds_max, ds_min = STEP_CONTROL.max_factor * ds0, STEP_CONTROL.min_fraction * ds0
    amp0 = m1[0]

    def step(carry):
        i, Z_prev, Z_cur, ds, stop, rejected, newton, rub_cur, n_rec, buf = carry
        alive = stop == RUNNING
        # the wall is checked on the last recorded cycle, before the next step (as the loop does)
        hit_wall = alive & (rub_cur >= wall_limit)
        stop = jnp.where(hit_wall, WALL, stop)
        alive = stop == RUNNING
        t = Z_cur - Z_prev
        t = t / jnp.linalg.norm(t)
        Z_pred = Z_cur + ds * t
        C_prev, _ = _unpack(Z_cur, H, n)
        z, ok, res, steps, analysis = hb_arclength(problem, Z_pred, t, C_prev, ref, cfg)
        ok = ok & jnp.all(jnp.isfinite(z)) & (jnp.linalg.norm(z - Z_pred) <= ds)
        C, _ = _unpack(z, H, n)
        om = omega_ref + z[-1] * scale
        amp, rub, size, rho, dom, trunc = _measure(problem, C, analysis)
        ok = ok & jnp.isfinite(amp) & (rub < 1.0)
        collapsed = ok & (size < COLLAPSE_AMPLITUDE)
        out_of_range = ok & ~collapsed & ((om < lo) | (om > hi))
        fell = ok & ~collapsed & ~out_of_range & (amp < 0.5 * jnp.abs(amp0))
        accept = alive & ok & ~collapsed & ~out_of_range & ~fell
        reject = alive & ~ok
        ds_new = jnp.where(reject, ds * STEP_CONTROL.shrink, ds)
        easy = steps <= STEP_CONTROL.easy_newton
        ds_new = jnp.where(accept & easy, jnp.minimum(STEP_CONTROL.grow * ds, ds_max), ds_new)
        stop = jnp.where(alive & collapsed, EQUILIBRIUM, stop)
        stop = jnp.where(alive & fell, EQUILIBRIUM, stop)
        stop = jnp.where(alive & out_of_range, RANGE, stop)
        stop = jnp.where(reject & (ds_new < ds_min), MIN_STEP, stop)
        n_rec = n_rec + accept.astype(int)
        stop = jnp.where((stop == RUNNING) & (n_rec >= max_points), MAX_POINTS, stop)
        row = (om, amp, rub, rho, dom, trunc, accept)
        buf = tuple(b.at[i].set(x) for b, x in zip(buf, row, strict=True))
        return (
            i + 1,
            jnp.where(accept, Z_cur, Z_prev),
            jnp.where(accept, z, Z_cur),
            ds_new,
            stop,
            rejected + reject.astype(int),
            newton + jnp.where(alive, steps, 0).astype(int),
            jnp.where(accept, rub, rub_cur),
            n_rec,
            buf,
        )

    def running(carry):
        return (carry[0] < budget) & (carry[4] == RUNNING)

    dtype = Z1.dtype
    zeros = jnp.zeros((budget,), dtype)
    buf = (zeros, zeros, zeros, zeros, jnp.zeros((budget,), m2[4].dtype), zeros)
    buf = buf + (jnp.zeros((budget,), bool),)
    stop0 = jnp.where(start_ok, RUNNING, START_FAILED)

    def count(x):
        return jnp.asarray(x).astype(int)

    init = (count(0), Z1, Z2, ds0, stop0, count(0), count(st1 + st2), m2[1], count(2), buf)
    out = jax.lax.while_loop(running, step, init)
    stop, rejected, newton, per = out[4], out[5], out[6], out[9]
    stop = jnp.where(stop == RUNNING, BUDGET, stop)

    def cat(i, first, second):
        return jnp.concatenate([jnp.stack([first, second]), per[i]])

    starts = (m1, m2)
    return BranchRecord(
        omega=cat(0, om1, om2),
        amplitude=cat(1, m1[0], m2[0]),
        max_rub=cat(2, m1[1], m2[1]),
        spectral_radius=cat(3, m1[3], m2[3]),
        dominant=cat(4, *(m[4] for m in starts)),
        truncation_error=cat(5, m1[5], m2[5]),
        recorded=jnp.concatenate([jnp.stack([start_ok, start_ok]), per[6]]),
        stop=stop,
        newton_steps=newton,
        rejected_steps=rejected,
    )


@_programs.jit
def _branches(hopf, lo, hi, first_amplitude, wall_limit, cfg, budget, max_points):
    return eqx.filter_vmap(
        lambda h, a, b: _one_branch(h, a, b, first_amplitude, wall_limit, cfg, budget, max_points)
    )(hopf, lo, hi)


def _fold_of(om, amp, k):
    """Ω and amplitude at the turn of Ω through recorded cycles k−1, k, k+1: the vertex of the
    parabola Ω(a) through them (the amplitude grows monotonically through a fold of cycles)."""
    a = amp[k - 1 : k + 2]
    w = om[k - 1 : k + 2]
    if np.ptp(a) == 0:
        return float(w[1]), float(a[1])
    p = np.polyfit(a - a[1], w, 2)
    if p[0] == 0:
        return float(w[1]), float(a[1])
    da = -p[1] / (2 * p[0])
    if not abs(da) <= float(np.ptp(a)):  # the vertex must lie among the three cycles
        return float(w[1]), float(a[1])
    return float(np.polyval(p, da)), float(a[1] + da)


def read_record(record, supercritical, w_th, amplitude_limit):
    """The verdict of one point from its recorded cycles (numpy), by `_verdict.read_verdict`."""
    from ._events import FOLD, NEIMARK_SACKER, PERIOD_DOUBLING
    from ._verdict import read_verdict

    keep = np.asarray(record.recorded, bool)
    om = np.asarray(record.omega, float)[keep]
    amp = np.asarray(record.amplitude, float)[keep]
    st = np.asarray(record.spectral_radius, float)[keep] < 1.0
    dom = np.asarray(record.dominant)[keep]
    trunc = np.asarray(record.truncation_error, float)[keep]
    stop = int(record.stop)
    events, fold = [], None
    for k in range(1, len(om) - 1):
        if (om[k] - om[k - 1]) * (om[k + 1] - om[k]) < 0:
            w, a = _fold_of(om, amp, k)
            events.append((k, FOLD, w, a))
            if fold is None:
                fold = (k, w, a)
    for k in range(1, len(om)):
        if st[k - 1] != st[k] and not any(e[0] in (k - 1, k) for e in events if e[1] == FOLD):
            mu = dom[k] if not st[k] else dom[k - 1]
            kind = NEIMARK_SACKER if abs(np.imag(mu)) > 1e-6 * abs(mu) else PERIOD_DOUBLING
            if np.real(mu) > 0 and kind == PERIOD_DOUBLING:
                continue  # a real multiplier through +1 off a turn: a branch point, not a jump
            events.append((k, kind, 0.5 * (om[k - 1] + om[k]), 0.5 * (amp[k - 1] + amp[k])))
    return read_verdict(
        om,
        amp,
        st,
        trunc,
        fold,
        [(k, kind, w) for k, kind, w, _ in events if kind != FOLD],
        bool(supercritical),
        float(w_th),
        float(amplitude_limit),
        STOP_MESSAGES.get(stop, "stopped"),
    )


def batched_verdict(
    hopf_results,
    *,
    amplitude_limit: float | None = None,
    omega_range=None,
    max_points: int = 60,
    n_harmonics: int | None = None,
    wall_limit: float = 0.9,
    first_amplitude: float = 0.05,
    budget: int | None = None,
):
    """`nonlinear_verdict` for a batch of designs as one compiled program (module docstring).

    **Arguments:**
    - `hopf_results`: a batched `HopfResult` (leading axis N, e.g. `SweepResult.hopf_results`)
      whose points all have a Hopf point and a normal form, one model structure.
    - `amplitude_limit` [m] (default 0.3 c_b of each point), `n_harmonics` (default 12),
      `wall_limit`: as in `nonlinear_verdict`; `omega_range`: `(N, 2)` [rad/s] (default
      (0.3, 2)·Ω_th per point); `first_amplitude`: the first cycle's semi-amplitude in units of
      c_b; `budget`: the continuation steps per point, rejected ones included (default
      2·`max_points`).

    **Returns:** `(verdicts, record)`: a list of N dicts (`outcome`, `omega_fold`, `omega_jump`,
    `omega_limit`, `jump_amplitude`, `message`) and the batched `BranchRecord`.
    """
    from ._verdict import DEFAULT_AMPLITUDE_LIMIT

    H = DEFAULT_HARMONICS if n_harmonics is None else int(n_harmonics)
    cfg = hb_config(H, None, DEFAULT_NEWTON_TOL, 12)
    budget = 2 * int(max_points) if budget is None else int(budget)
    if budget < 1:
        raise ValueError(f"budget = {budget!r} is invalid: must be an integer >= 1")
    w_th = np.asarray(hopf_results.omega_th, float)
    if w_th.ndim != 1:
        raise ValueError(
            f"hopf_results is invalid: must be a batched HopfResult (omega_th of shape (N,)), "
            f"got omega_th of shape {w_th.shape}"
        )
    n = w_th.shape[0]
    found = np.asarray(hopf_results.threshold.found, bool)
    normal = (np.asarray(hopf_results.coefficients.status) == 0) & np.isfinite(
        np.asarray(hopf_results.mu2, float)
    )
    bad = np.nonzero(~(found & normal))[0]
    if len(bad):
        raise ValueError(
            f"hopf_results is invalid: points {bad.tolist()} have no Hopf point or no normal "
            "form, so no branch of cycles to continue; pass the points with one"
        )
    if omega_range is None:
        rng = np.stack([0.3 * w_th, 2.0 * w_th], axis=1)
    else:
        rng = np.broadcast_to(np.asarray(omega_range, float), (n, 2))
    record = _branches(
        hopf_results,
        jnp.asarray(rng[:, 0]),
        jnp.asarray(rng[:, 1]),
        float(first_amplitude),
        float(wall_limit),
        cfg,
        budget,
        int(max_points),
    )
    record = jax.tree_util.tree_map(np.asarray, record)
    sup = np.asarray(hopf_results.mu2, float) > 0
    clear = np.min(
        np.stack([np.asarray(b.clearance, float) for b in hopf_results.system.bearings]), axis=0
    )
    out = []
    for i in range(n):
        rec = jax.tree_util.tree_map(lambda x, i=i: x[i], record)
        if int(rec.stop) == START_FAILED:
            out.append(
                dict(
                    outcome="failed",
                    omega_fold=math.nan,
                    omega_jump=math.nan,
                    omega_limit=math.nan,
                    jump_amplitude=math.nan,
                    message=f"no branch of cycles: {STOP_MESSAGES[START_FAILED]}",
                )
            )
            continue
        lim = DEFAULT_AMPLITUDE_LIMIT * clear[i] if amplitude_limit is None else amplitude_limit
        out.append(read_record(rec, sup[i], w_th[i], lim))
    return out, record
