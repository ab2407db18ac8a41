"""Analyses: equilibrium, linear stability, threshold speed, Hopf normal form, periodic orbits
(shooting and harmonic balance), continuation and the nonlinear verdict."""

from ._api684 import (
    Level1Result as Level1Result,
    Level2Result as Level2Result,
    anticipated_cross_coupling as anticipated_cross_coupling,
    api684_level1 as api684_level1,
    api684_level2 as api684_level2,
)
from ._critical import (
    BearingCurves as BearingCurves,
    CriticalSpeed as CriticalSpeed,
    CriticalSpeedMap as CriticalSpeedMap,
    ModeShapes as ModeShapes,
    bearing_curves as bearing_curves,
    critical_speeds as critical_speeds,
    mode_shapes as mode_shapes,
    undamped_critical_speed_map as undamped_critical_speed_map,
)
from ._equilibrium import (
    EquilibriumResult as EquilibriumResult,
    equilibrium as equilibrium,
    equilibrium_branch as equilibrium_branch,
    equilibrium_guess as equilibrium_guess,
)
from ._hopf import (
    HopfResult as HopfResult,
    eigenvalue_derivative as eigenvalue_derivative,
    hopf as hopf,
)
from ._normal_form import (
    HassardCoefficients as HassardCoefficients,
    HopfCoefficients as HopfCoefficients,
    hopf_coefficients as hopf_coefficients,
    hopf_coefficients_hassard as hopf_coefficients_hassard,
)
from ._postprocess import (
    Departure as Departure,
    Orbits as Orbits,
    SettledWhirl as SettledWhirl,
    Spectrum as Spectrum,
    Waterfall as Waterfall,
    departure_speed as departure_speed,
    eccentricity_history as eccentricity_history,
    orbits as orbits,
    peak_to_peak as peak_to_peak,
    settled_whirl as settled_whirl,
    spectrum as spectrum,
    waterfall as waterfall,
)
from ._response import (
    Probe as Probe,
    ResponsePeak as ResponsePeak,
    UnbalanceResponse as UnbalanceResponse,
    find_peaks as find_peaks,
    required_separation_margin as required_separation_margin,
    unbalance_response as unbalance_response,
)
from ._simulate import (
    SimulationError as SimulationError,
    SimulationResult as SimulationResult,
    rub_ratios as rub_ratios,
    simulate as simulate,
)
from ._stability import (
    CampbellResult as CampbellResult,
    Modes as Modes,
    StabilityResult as StabilityResult,
    campbell as campbell,
    jacobian as jacobian,
    linear_stability as linear_stability,
    whirl_direction as whirl_direction,
)
from ._sweep import (
    NORMAL_FORM_FAILED as NORMAL_FORM_FAILED,
    SweepResult as SweepResult,
    SweepVerdict as SweepVerdict,
    sweep as sweep,
    sweep_verdict as sweep_verdict,
)
from ._threshold import ThresholdResult as ThresholdResult, threshold_speed as threshold_speed
from .periodic import (
    BranchEvent as BranchEvent,
    CycleBranch as CycleBranch,
    Envelope as Envelope,
    NonlinearVerdict as NonlinearVerdict,
    PeriodicOrbit as PeriodicOrbit,
    PeriodicOrbitError as PeriodicOrbitError,
    VectorField as VectorField,
    batched_verdict as batched_verdict,
    continue_cycles as continue_cycles,
    harmonic_balance as harmonic_balance,
    nonlinear_verdict as nonlinear_verdict,
    periodic_orbit as periodic_orbit,
    stability_envelope as stability_envelope,
)
