"""Transient figures: orbits, ε(t), whirl spectrum and run-up waterfall.

Each function takes a `rotorjax.analysis.SimulationResult` (unbatched) and returns a
`matplotlib.figure.Figure` on an Agg canvas; no pyplot state is touched. matplotlib is imported
inside the functions, never at import.
"""

from __future__ import annotations

import functools

import numpy as np


def _new_figure(figsize):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _limit_contour(bearing, level, n=361):
    """Journal positions (x, y)/c_b where the film-based ratio ε_rub equals `level`, by bisection
    along rays from the bearing centre (the shell for level = 1)."""
    import jax.numpy as jnp

    from ..bearing._fdm import AbstractReynoldsBearing

    th = np.linspace(0.0, 2 * np.pi, n)
    if not isinstance(bearing, AbstractReynoldsBearing):
        return level * np.cos(th), level * np.sin(th)
    r = np.asarray(_contour_radii()(bearing, jnp.asarray(level, float), jnp.asarray(th)))
    return r * np.cos(th), r * np.sin(th)


@functools.cache
def _contour_radii():
    """The radius [c_b] along each ray `th` where ε_rub = `level`, `(bearing, level, th) →
    radii`: bracketed by doubling (a preloaded shell reaches past c_b), then bisected; one
    program per bearing structure, for every level (loops, not unrolled steps, so it traces in
    milliseconds). Built on first use: importing the plots imports no JAX."""
    import equinox as eqx

    return eqx.filter_jit(_contour_radii_impl)


def _contour_radii_impl(bearing, level, th):
    import jax
    import jax.numpy as jnp

    c = bearing.clearance

    def ratio(r, t):
        return 1.0 - bearing.min_film(r * c * jnp.cos(t), r * c * jnp.sin(t)) / c

    def one(t):
        one_ = jnp.ones_like(t)
        hi = jax.lax.fori_loop(
            0, 12, lambda _, hi: jnp.where(ratio(hi, t) >= level, hi, 2.0 * hi), one_
        )

        def bisect(_, bracket):
            lo, hi = bracket
            mid = 0.5 * (lo + hi)
            over = ratio(mid, t) >= level
            return jnp.where(over, lo, mid), jnp.where(over, mid, hi)

        lo, hi = jax.lax.fori_loop(0, 50, bisect, (jnp.zeros_like(t), hi))
        return 0.5 * (lo + hi)

    return jax.vmap(one)(th)


def orbit(
    result, *, bearing: int = 0, disk: bool = True, settle: float = 0.0, title: str | None = None
):
    """The journal orbit relative to its bearing, in units of c_b, inside the bearing's shell
    (ε_rub = 1) and the rub limit; and (with `disk`) the disk orbit [µm]. The equilibrium side of
    the record starts light and ends dark; the final point is marked."""
    from ..analysis._postprocess import orbits

    o = orbits(result, settle=settle)
    b = result.system.bearings[bearing]
    ncols = 2 if (disk and o.disk.shape[0]) else 1
    fig = _new_figure((5.2 * ncols, 5.0))
    axes = fig.subplots(1, ncols, squeeze=False)[0]
    ax = axes[0]
    xy = o.journal[bearing] / o.clearance[bearing]
    sx, sy = _limit_contour(b, 1.0)
    ax.plot(sx, sy, color="0.2", lw=1.2, label="shell (ε_rub = 1)")
    if result.rub_limit is not None:
        rx, ry = _limit_contour(b, float(result.rub_limit))
        ax.plot(
            rx, ry, color="tab:red", lw=0.8, ls="--", label=f"rub limit {float(result.rub_limit):g}"
        )
    t = (o.ts - o.ts[0]) / max(o.ts[-1] - o.ts[0], 1e-300)
    ax.scatter(xy[:, 0], xy[:, 1], c=t, cmap="viridis", s=1.5, lw=0)
    ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=0.4, alpha=0.5)
    ax.plot(xy[-1, 0], xy[-1, 1], "o", color="tab:orange", ms=5, label="end")
    ax.set_aspect("equal")
    ax.set_xlabel("x / c_b")
    ax.set_ylabel("y / c_b")
    ax.set_title(f"journal {bearing} relative to its bearing")
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.3)
    if ncols == 2:
        ax2 = axes[1]
        d = o.disk[0] * 1e6
        ax2.scatter(d[:, 0], d[:, 1], c=t, cmap="viridis", s=1.5, lw=0)
        ax2.plot(d[:, 0], d[:, 1], color="tab:green", lw=0.4, alpha=0.5)
        ax2.plot(d[-1, 0], d[-1, 1], "o", color="tab:orange", ms=5)
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.set_xlabel("x [µm]")
        ax2.set_ylabel("y [µm]")
        ax2.set_title("disk (absolute)")
        ax2.grid(alpha=0.3)
    fig.suptitle(title or _summary(result))
    return fig


def eccentricity(result, *, title: str | None = None):
    """ε(t) = |e|/c_b and the film-based ε_rub(t) of each journal, with the rub limit and the
    event (if any) marked."""
    from ..analysis._postprocess import eccentricity_history

    ts, eps = eccentricity_history(result)
    _, rub = eccentricity_history(result, film_based=True)
    fig = _new_figure((7.5, 4.0))
    ax = fig.subplots()
    seen = set()
    for k in range(eps.shape[1]):
        key = (tuple(np.round(eps[:, k], 12)),)
        if key in seen:  # identical journals (the symmetric Jeffcott rotor): draw once
            continue
        seen.add(key)
        ax.plot(ts, eps[:, k], lw=1.0, label=f"ε = |e|/c_b, bearing {k}")
        ax.plot(ts, rub[:, k], lw=1.0, ls="--", label=f"ε_rub = 1 − h_min/c_b, bearing {k}")
    if result.rub_limit is not None:
        ax.axhline(float(result.rub_limit), color="tab:red", lw=0.8, ls=":", label="rub limit")
    if result.event is not None:
        ax.axvline(
            float(result.t_final), color="k", lw=0.8, ls="-.", label=f"event: {result.event}"
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("eccentricity ratio")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or _summary(result))
    return fig


def spectrum(
    result, *, target=("journal", 0), settle: float = 0.5, window="hann", title: str | None = None
):
    """The whirl spectrum of z = x + i y (forward whirl at positive frequency), against the
    frequency ratio ω/Ω, with the dominant whirl marked."""
    from ..analysis._postprocess import spectrum as spectrum_of

    sp = spectrum_of(result, target=target, settle=settle, window=window)
    fig = _new_figure((7.5, 4.0))
    ax = fig.subplots()
    om = sp.omega if sp.omega > 0 else 1.0
    ax.semilogy(sp.frequency / om, np.maximum(sp.amplitude * 1e6, 1e-12), lw=0.9)
    ax.plot(
        sp.dominant_frequency / om,
        sp.dominant_amplitude * 1e6,
        "v",
        color="tab:red",
        label=(
            f"dominant: ω = {sp.dominant_frequency:.4g} rad/s, "
            f"ω/Ω = {sp.dominant_frequency / om:.3f}"
        ),
    )
    ax.set_xlim(-2.0, 2.0)
    top = np.max(sp.amplitude) * 1e6
    ax.set_ylim(max(top * 1e-7, 1e-9), top * 3)
    ax.set_xlabel("whirl frequency / Ω (> 0 forward, < 0 backward)")
    ax.set_ylabel("amplitude [µm]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title or f"{target[0]} {target[1]} spectrum, Ω = {sp.omega:.4g} rad/s")
    return fig


def waterfall(result, *, target=("journal", 0), n_windows: int = 40, title: str | None = None):
    """The run-up waterfall: the forward-whirl spectrum [µm] of each window against its mean speed,
    with the 1× and ½× lines."""
    from ..analysis._postprocess import waterfall as waterfall_of

    wf = waterfall_of(result, target=target, n_windows=n_windows)
    keep = wf.frequency >= 0
    f = wf.frequency[keep]
    a = wf.amplitude[:, keep] * 1e6
    fig = _new_figure((7.5, 5.0))
    ax = fig.subplots()
    floor = np.max(a) * 1e-4
    im = ax.pcolormesh(f, wf.omega, np.log10(np.maximum(a, floor)), shading="nearest", cmap="magma")
    fig.colorbar(im, ax=ax, label="log10 amplitude [µm]")
    om = np.linspace(wf.omega.min(), wf.omega.max(), 2)
    ax.plot(om, om, color="w", lw=0.8, ls="--", label="1× (synchronous)")
    ax.plot(0.5 * om, om, color="c", lw=0.8, ls=":", label="½×")
    ax.set_xlim(0, min(f.max(), 1.5 * wf.omega.max()))
    ax.set_xlabel("whirl frequency [rad/s]")
    ax.set_ylabel("spin speed Ω [rad/s]")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title or "run-up waterfall")
    return fig


def _summary(result):
    from ..system._excitation import AbstractSpeedProfile

    om = result.omega
    speed = (
        "speed profile" if isinstance(om, AbstractSpeedProfile) else f"Ω = {float(om):.4g} rad/s"
    )
    ev = f", {result.event} at t = {float(result.t_final):.4g} s" if result.event else ""
    return f"{speed}, t = {float(result.t0):.3g} … {float(result.t_final):.4g} s{ev}"
