"""The stability envelope of a subcritical design below Ω_th, from its branch of cycles."""

from __future__ import annotations

import equinox as eqx
import numpy as np

from ._events import CycleBranch


class Envelope(eqx.Module):
    """The stability envelope of a subcritical design below Ω_th (from `stability_envelope`).

    - `omega` [rad/s] (increasing) and `amplitude`: the unstable cycle's semi-amplitude (the
      branch's signal: journal 0's x relative to its housing [m]) from the fold (or the branch's
      end) up to the Hopf point (Ω_th, 0). A disturbance that puts the journal inside the
      unstable cycle decays to the equilibrium; one outside it does not: this is the largest
      disturbance that still decays (in the orbit's shape, measured by its amplitude).
    - `omega_fold`, `amplitude_fold`: the fold of cycles, below which no large cycle exists
      (None when the branch reached the wall or the range's end before folding).
    - `omega_th`; `exists` (False for a supercritical design, or a branch without unstable
      cycles below Ω_th); `message`; `branch`: the `CycleBranch`.
    """

    omega: np.ndarray
    amplitude: np.ndarray
    omega_fold: float | None
    amplitude_fold: float | None
    omega_th: float
    exists: bool = eqx.field(static=True)
    message: str = eqx.field(static=True)
    branch: CycleBranch

    def amplitude_at(self, omega):
        """The envelope's semi-amplitude at `omega` [rad/s] (linear interpolation); raises
        outside [omega.min(), Ω_th]."""
        w = np.asarray(omega, float)
        if not self.exists:
            raise ValueError(f"no stability envelope: {self.message}")
        lo, hi = float(self.omega[0]), float(self.omega[-1])
        if np.any((w < lo) | (w > hi)):
            raise ValueError(
                f"omega = {w!r} is invalid: the envelope covers [{lo:.6g}, {hi:.6g}] rad/s"
            )
        return np.interp(w, self.omega, self.amplitude)


def stability_envelope(branch: CycleBranch) -> Envelope:
    """The stability envelope below Ω_th from a branch continued from a subcritical Hopf point:
    the unstable cycles from the Hopf point to the first fold (or the branch's end), as amplitude
    against Ω, and the fold speed Ω_fold. See `Envelope`.

    **Arguments:** `branch`: a `CycleBranch` from `continue_cycles(system, hopf_result, …)`.

    **Returns:** an `Envelope` (`exists=False`, with the reason in `message`, when the design is
    supercritical or the branch has no unstable cycle below Ω_th).
    """
    if not isinstance(branch, CycleBranch):
        raise ValueError(f"branch = {branch!r} is invalid: must be a CycleBranch")
    om_th = branch.omega_th
    if not np.isfinite(om_th):
        raise ValueError(
            "branch is invalid: it did not start at a Hopf point (start it from a HopfResult)"
        )
    fold = branch.folds[0] if branch.folds else None
    end = fold.index if fold is not None else len(branch)
    om = branch.omega[: end + 1] if fold is not None else branch.omega
    amp = branch.amplitude[: end + 1] if fold is not None else branch.amplitude
    stable = branch.stable[: len(om)]
    below = om < om_th
    if not np.any(below & ~stable):
        why = (
            "the design is supercritical: the cycle born at Ω_th is stable and lies above it"
            if branch.hopf is not None and bool(branch.hopf.supercritical)
            else "the branch has no unstable cycle below Ω_th"
        )
        return Envelope(
            omega=np.zeros(0),
            amplitude=np.zeros(0),
            omega_fold=None,
            amplitude_fold=None,
            omega_th=om_th,
            exists=False,
            message=why,
            branch=branch,
        )
    keep = below & ~stable
    om, amp = om[keep], amp[keep]
    if fold is not None:
        om = np.append(om, fold.omega)
        amp = np.append(amp, fold.amplitude)
    om = np.append(om, om_th)
    amp = np.append(amp, 0.0)
    order = np.argsort(om)
    msg = (
        f"fold of cycles at Ω_fold = {fold.omega:.6g} rad/s"
        if fold is not None
        else f"no fold found before the branch stopped ({branch.stop_reason})"
    )
    return Envelope(
        omega=om[order],
        amplitude=amp[order],
        omega_fold=None if fold is None else float(fold.omega),
        amplitude_fold=None if fold is None else float(fold.amplitude),
        omega_th=om_th,
        exists=True,
        message=msg,
        branch=branch,
    )
