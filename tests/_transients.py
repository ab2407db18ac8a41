"""A shared transient check for the periodic-orbit tests (shooting and harmonic balance)."""

from __future__ import annotations

import numpy as np

from rotorjax.analysis import simulate


def assert_unstable_cycle_separates(system, omega, orbit, q_eq, n_periods: int = 40):
    """Starts at 0.9× and 1.1× an unstable cycle (about the equilibrium q_eq) decay and grow:
    journal 0's x over the last two periods against the first two, over `n_periods` periods."""
    jx = system.index.journal(0)[0]
    for factor in (0.9, 1.1):
        q0 = q_eq + factor * (orbit.state - q_eq)
        ts = np.linspace(0, n_periods * orbit.period, 40 * n_periods)
        r = simulate(system, omega, q0, float(ts[-1]), saveat=ts, rtol=1e-8, rub_limit=0.9)
        x = np.asarray(r.qs[:, jx]) - float(q_eq[jx])
        tt, xx = np.asarray(r.ts)[np.asarray(r.valid)], x[np.asarray(r.valid)]
        first = np.max(np.abs(xx[tt < 2 * orbit.period]))
        last = np.max(np.abs(xx[tt > tt[-1] - 2 * orbit.period]))
        print(f"  {factor}×: first {first:.3e} m, last {last:.3e} m, {r.message}")
        if factor < 1:
            assert last < 0.7 * first
        else:
            assert last > 1.3 * first or r.event == "rub"
