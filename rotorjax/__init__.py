"""rotorjax: differentiable nonlinear rotordynamics in JAX.

Layers, each a namespace: `bearing`, `rotor`, `system`, `analysis`, `design`, `presets`, `plot`,
`cli`.

Importing rotorjax changes nothing in the process: no environment variable, no XLA flag, no jax
config. The library never changes `jax_enable_x64`; the CLI, tests and notebooks turn it on.
`rotorjax.configure_cpu` sets XLA's fast-compile flags (and optionally the intra-op thread count)
for users who want them, before JAX starts its backend.
"""

import importlib.metadata

from . import (
    _dimensionless as dimensionless,  # noqa: F401  (public alias)
    analysis as analysis,
    bearing as bearing,
    design as design,
    presets as presets,
    rotor as rotor,
    system as system,
)
from ._xla import configure_cpu as configure_cpu

__version__ = importlib.metadata.version("rotorjax")
