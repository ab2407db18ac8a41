"""The bifurcation diagram of limit cycles, from a `rotorjax.analysis.CycleBranch`.

matplotlib is imported inside the function, never at import; the figure sits on an Agg canvas and
no pyplot state is touched.
"""

from __future__ import annotations

import math

import numpy as np

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


def _runs(codes):
    """(start, stop, code) of the constant runs of an integer (or boolean) array, each run sharing
    its end point with the next so the drawn branch is continuous."""
    mask = np.asarray(codes)
    out, i = [], 0
    for j in range(1, len(mask) + 1):
        if j == len(mask) or mask[j] != mask[i]:
            out.append((i, min(j + 1, len(mask)), int(mask[i])))
            i = j
    return out


def bifurcation(
    branch,
    *,
    envelope=None,
    normal_form: bool = True,
    speed_unit: str = "rpm",
    title: str | None = None,
    figsize=(7.5, 5.0),
    ax=None,
    resolved_truncation: float | None = None,
):
    """The bifurcation diagram: limit-cycle amplitude against speed.

    - The cycle branch: stable cycles solid, unstable dashed (Floquet verdicts); folds marked ×.
      Harmonic-balance cycles whose truncation error exceeds `resolved_truncation` (default
      `rotorjax.analysis.periodic.RESOLVED_TRUNCATION`, 1e-3) are drawn grey: their harmonics do
      not resolve them, so their amplitude and stability are not trusted.
    - The equilibrium branch (amplitude 0): stable solid below Ω_th, unstable dashed above
      (α′ > 0), with the Hopf point marked ●.
    - The normal-form prediction (Eqs. 38–42, `HopfResult.journal_amplitude`) dotted near Ω_th.
    - With `envelope` (`rotorjax.analysis.Envelope`), the region below the unstable cycle, where
      a disturbance decays, is shaded.

    **Arguments:** `branch`: `rotorjax.analysis.CycleBranch`; `envelope`; `normal_form`: overlay
    the normal-form parabola (when the branch started from a `HopfResult`); `speed_unit`: "rpm"
    or "rad/s"; `title`; `ax`: a matplotlib `Axes` to draw into (default: a new figure of
    `figsize`); `resolved_truncation`.

    **Returns:** `matplotlib.figure.Figure` (`ax`'s figure when given). For a rotor system the
    amplitude is journal 0's x semi-amplitude relative to its housing in units of the bearing clearance c_b.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if speed_unit not in ("rpm", "rad/s"):
        raise ValueError(f"speed_unit = {speed_unit!r} is invalid: must be 'rpm' or 'rad/s'")
    k = RPM if speed_unit == "rpm" else 1.0
    h = branch.hopf
    c = 1.0
    ylabel = "cycle semi-amplitude"
    if h is not None:
        c = float(np.min([float(b.clearance) for b in h.system.bearings]))
        ylabel = "journal x semi-amplitude / $c_b$"

    if resolved_truncation is None:
        from ..analysis.periodic import RESOLVED_TRUNCATION as resolved_truncation
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.subplots()
    else:
        fig = ax.figure
    om = np.asarray(branch.omega, float) / k
    amp = np.asarray(branch.amplitude, float) / c
    stable = np.asarray(branch.stable, bool)
    trunc = np.array([float(o.truncation_error) for o in branch.orbits], float)
    resolved = ~(trunc > resolved_truncation)  # NaN (shooting) counts as resolved
    om_th = branch.omega_th
    has_hopf = np.isfinite(om_th)
    if has_hopf:  # the branch leaves the Hopf point at zero amplitude
        om = np.concatenate([[om_th / k], om])
        amp = np.concatenate([[0.0], amp])
        stable = np.concatenate([[stable[0]], stable])
        resolved = np.concatenate([[resolved[0]], resolved])
    labelled = set()
    # one code per run: 0/1 unstable/stable, +2 when not resolved
    for i, j, code in _runs(stable.astype(int) + 2 * (~resolved).astype(int)):
        st, unres = bool(code & 1), bool(code & 2)
        lab = ("stable cycles" if st else "unstable cycles") + (
            f" (not resolved: truncation > {resolved_truncation:g})" if unres else ""
        )
        ax.plot(
            om[i:j],
            amp[i:j],
            "-" if st else "--",
            color="0.6" if unres else ("C0" if st else "C3"),
            lw=1.2 if unres else 2,
            label=None if lab in labelled else lab,
        )
        labelled.add(lab)
    for e in branch.folds:
        ax.plot(e.omega / k, e.amplitude / c, "kx", ms=9, mew=2)
        ax.annotate(
            f"fold {e.omega / k:.5g} {speed_unit}",
            (e.omega / k, e.amplitude / c),
            textcoords="offset points",
            xytext=(8, -12),
            fontsize=9,
        )
    for e in branch.events:
        if e.kind != "fold":
            ax.plot(e.omega / k, e.amplitude / c, "ks", ms=6, mfc="none")
            ax.annotate(e.kind.replace("_", " "), (e.omega / k, e.amplitude / c), fontsize=8)

    lo, hi = float(np.min(om)), float(np.max(om))
    pad = 0.05 * (hi - lo if hi > lo else abs(hi) + 1.0)
    lo, hi = lo - pad, hi + pad
    if has_hopf:
        x0 = om_th / k
        ax.plot([lo, x0], [0, 0], "-", color="k", lw=1.5, label="equilibrium (stable)")
        ax.plot([x0, hi], [0, 0], "--", color="k", lw=1.5, label="equilibrium (unstable)")
        ax.plot([x0], [0], "ko", ms=7, label=f"Hopf point Ω_th = {x0:.5g} {speed_unit}")
        if normal_form and h is not None:
            sub = not bool(h.supercritical)
            edge = lo if sub else hi
            # the parabola only near Ω_th: up to the first cycles' amplitude range
            span = np.linspace(x0, edge, 200)[1:]
            pred = np.asarray(h.journal_amplitude(np.asarray(span) * k)) / c
            keep = pred <= 1.2 * max(float(np.max(amp)), 1e-12)
            ax.plot(span[keep], pred[keep], ":", color="C2", lw=2, label="normal form (Eq. 38)")
    if envelope is not None and envelope.exists:
        ax.fill_between(
            envelope.omega / k,
            0,
            envelope.amplitude / c,
            color="C3",
            alpha=0.12,
            label="disturbances that decay",
        )
    ax.set_xlim(lo, hi)
    ax.set_ylim(bottom=-0.02 * max(float(np.max(amp)), 1e-12))
    ax.set_xlabel(f"speed Ω [{speed_unit}]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    if title:
        ax.set_title(title)
    return fig
