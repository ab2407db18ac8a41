"""The named index map of a system's state vector."""

from __future__ import annotations

import equinox as eqx
import numpy as np


class StateIndex(eqx.Module):
    """Where each physical coordinate sits in the state vector q. Never use magic offsets.

    - `journal(k)`: the four positions (x, ẋ, y, ẏ) of bearing k's journal.
    - `pedestal(k)`: the four positions (y_P, ẏ_P, x_P, ẋ_P) of bearing k's pedestal (Eq. 6);
      raises for a rigid pedestal.
    - `node(i)`: the states of rotor node i (8 for a TTMM node: [x, ẋ, y, ẏ, φ_X, φ̇_X, φ_Y, φ̇_Y],
      Eq. 3; 4 for a Jeffcott mass: [x, ẋ, y, ẏ]).
    - `disk(k)`: (x, ẋ, y, ẏ) of disk k.
    - `displacements` / `velocities`: the index arrays of every displacement-like state and its
      time derivative, in matching order.
    """

    n: int = eqx.field(static=True)
    journals: tuple = eqx.field(static=True)
    pedestals: tuple = eqx.field(static=True)
    nodes: tuple = eqx.field(static=True)
    disks: tuple = eqx.field(static=True)
    pairs: tuple = eqx.field(static=True)

    def journal(self, k: int) -> np.ndarray:
        self._check("bearing", k, len(self.journals))
        return np.asarray(self.journals[k])

    def pedestal(self, k: int) -> np.ndarray:
        self._check("bearing", k, len(self.pedestals))
        if self.pedestals[k] is None:
            raise ValueError(f"bearing {k} has a rigid pedestal (no pedestal states)")
        return np.asarray(self.pedestals[k])

    def node(self, i: int) -> np.ndarray:
        self._check("node", i, len(self.nodes))
        return np.asarray(self.nodes[i])

    def disk(self, k: int) -> np.ndarray:
        self._check("disk", k, len(self.disks))
        return np.asarray(self.disks[k])

    @property
    def displacements(self) -> np.ndarray:
        return np.asarray([p[0] for p in self.pairs], dtype=int)

    @property
    def velocities(self) -> np.ndarray:
        return np.asarray([p[1] for p in self.pairs], dtype=int)

    @staticmethod
    def _check(what, k, n):
        if not (isinstance(k, (int, np.integer)) and 0 <= k < n):
            raise ValueError(f"{what} index = {k!r} is invalid: must be an integer in [0, {n})")
