"""rotorjax: differentiable nonlinear rotordynamics in JAX.

Layers, each a namespace: `bearing`, `rotor`, `system`, `analysis`, `design`, `presets`, `plot`,
`cli`.
The library never changes `jax_enable_x64`; the CLI, tests and notebooks turn it on.

Importing rotorjax appends `_xla.SAFE_CPU_FLAGS` to `XLA_FLAGS` (unless `XLA_FLAGS` already sets
either option) and sets `NPROC=1` where unset (`_xla.SAFE_CPU_ENV`), so that XLA's CPU client
makes a one-thread intra-op pool. Without that, jaxlib 0.10's batched LAPACK tridiagonal solve can
deadlock the pool (two solves each wait on tasks that no thread is free to run; seen on a 2-core
host). Both take effect only if JAX has not yet started its CPU backend, so import rotorjax before
running any JAX computation.
"""

import importlib.metadata

from ._xla import apply_safe_cpu_flags as _apply_safe_cpu_flags

_apply_safe_cpu_flags()  # before any submodule can start JAX's backend

from . import (  # noqa: E402
    _dimensionless as dimensionless,  # noqa: F401  (public alias)
    analysis as analysis,
    bearing as bearing,
    design as design,
    presets as presets,
    rotor as rotor,
    system as system,
)

__version__ = importlib.metadata.version("rotorjax")
