"""Periodic orbits: shooting, harmonic balance, continuation of the branch of cycles, the events
along it (folds, period doubling, Neimark–Sacker), the stability envelope and the nonlinear verdict.
"""

from ._batch_verdict import BranchRecord as BranchRecord, batched_verdict as batched_verdict
from ._continuation import continue_cycles as continue_cycles
from ._envelope import Envelope as Envelope, stability_envelope as stability_envelope
from ._events import BranchEvent as BranchEvent, CycleBranch as CycleBranch
from ._harmonic_balance import harmonic_balance as harmonic_balance
from ._orbit import (
    PeriodicOrbit as PeriodicOrbit,
    PeriodicOrbitError as PeriodicOrbitError,
    VectorField as VectorField,
)
from ._shooting import periodic_orbit as periodic_orbit
from ._steps import STEP_CONTROL as STEP_CONTROL, StepControl as StepControl
from ._verdict import (
    RESOLVED_TRUNCATION as RESOLVED_TRUNCATION,
    NonlinearVerdict as NonlinearVerdict,
    nonlinear_verdict as nonlinear_verdict,
)
