"""Sanity warnings on a bearing's static performance: the checks a bearing engineer makes before
trusting a design, as codes and messages (never exceptions: the solve itself succeeded)."""

from __future__ import annotations

import math

import numpy as np

EPSILON_LIMIT = 0.9
"""Above this eccentricity ratio the film is thin enough that misalignment, surface finish and
thermal distortion decide whether it survives."""

H_MIN_LIMIT = 10e-6
"""Default minimum film [m]: about ten times the combined roughness of a ground journal and a
bored white-metal liner."""

P_MAX_LIMIT = 5e6
"""Default peak film pressure [Pa] for white metal (Babbitt), a common design limit."""

DELTA_T_LIMIT = 30.0
"""Temperature rise [K] of the oil above which the isoviscous figures are not to be trusted."""

SLENDERNESS_RANGE = (0.1, 2.0)
CLEARANCE_RATIO_RANGE = (0.5e-3, 5e-3)

LOADED_ARC_DEG = 60.0
"""Half-width of the loaded arc about the load line [deg]: a groove there cuts the film where it
carries most of its load."""


def relative_to_load(angle, load_angle) -> float:
    """An angle [rad] measured from the load line, in [−180°, 180°) [deg], positive towards +θ."""
    return (math.degrees(angle - load_angle) + 180.0) % 360.0 - 180.0


UNLOADED_PAD_FRACTION = 1e-6
"""A tilting pad whose film's radial load is at most this fraction of the bearing load carries
no pressure (the solve leaves such a pad at the edge of its pressure-free tilts, with a radial
load of round-off size)."""


def checked_h_min_ratio(ratio) -> float:
    """The film limit as a fraction of c_b, in (0, 1). **Raises** `FieldError` otherwise."""
    from .._validation import FieldError

    r = float(ratio)
    if not (math.isfinite(r) and 0 < r < 1):
        raise FieldError("h_min_ratio", ratio, "must be a fraction of c_b in (0, 1)")
    return r


def unloaded_pads(bearing, result) -> np.ndarray:
    """Per pad of a tilting-pad bearing at its `StaticResult`, True where the film carries no
    pressure (radial load ≤ `UNLOADED_PAD_FRACTION` of the load)."""
    _, _, _, radial = bearing.pad_loads(
        result.x, result.y, 0.0, 0.0, result.omega, result.pad_states
    )
    limit = UNLOADED_PAD_FRACTION * float(np.linalg.norm(np.asarray(result.load, float)))
    return np.abs(np.asarray(radial, float)) <= limit


def sanity_warnings(
    bearing,
    result,
    *,
    h_min_limit: float | None = None,
    h_min_ratio: float | None = None,
    p_max_limit: float | None = None,
    delta_t: float | None = None,
    delta_t_limit: float = DELTA_T_LIMIT,
) -> list[tuple[str, str]]:
    """`[(code, message), …]` for a `StaticResult` of `bearing`, one per check that fails:

    - `eccentricity`: ε > 0.9;
    - `h_min`: h_min below `h_min_limit` [m], or below `h_min_ratio`·c_b (the bearing's radial
      clearance) when that is given instead (neither: `H_MIN_LIMIT`, 10 µm);
    - `p_max`: p_max above `p_max_limit` [Pa] (None: `P_MAX_LIMIT`, 5 MPa, white metal);
    - `temperature_rise`: `delta_t` [K], when given, above `delta_t_limit` (default 30 K);
    - `slenderness`: L/D outside 0.1–2;
    - `clearance_ratio`: c_b/R outside 0.5‰–5‰ (often a units slip);
    - `groove_in_load_zone`: a groove within ±60° of the load line;
    - `flow_balance`: side flow above the inlet flow (a film that reforms inside a pad);
    - `unloaded_pad`: a tilting pad whose film carries no pressure at the static solution (its
      tilt is undetermined and it may flutter; more preload keeps it loaded).
    """
    out = []
    eps = float(result.eccentricity_ratio)
    if eps > EPSILON_LIMIT:
        out.append(
            (
                "eccentricity",
                f"eccentricity ratio {eps:.3f} > {EPSILON_LIMIT}: the film is nearly closed",
            )
        )
    if h_min_limit is not None and h_min_ratio is not None:
        raise ValueError(
            f"h_min_limit = {h_min_limit!r} and h_min_ratio = {h_min_ratio!r}: give one of the two"
        )
    if h_min_ratio is not None:
        limit = checked_h_min_ratio(h_min_ratio) * float(bearing.clearance)
    else:
        limit = H_MIN_LIMIT if h_min_limit is None else float(h_min_limit)
    h_min = float(result.h_min)
    if h_min < limit:
        out.append(
            (
                "h_min",
                f"minimum film {h_min * 1e6:.3g} µm < the limit {limit * 1e6:.3g} µm",
            )
        )
    p_max_limit = P_MAX_LIMIT if p_max_limit is None else float(p_max_limit)
    if result.p_max is not None and float(result.p_max) > p_max_limit:
        out.append(
            (
                "p_max",
                f"peak pressure {float(result.p_max) / 1e6:.3g} MPa > the limit "
                f"{p_max_limit / 1e6:.3g} MPa (white metal: about 5 MPa)",
            )
        )
    if delta_t is not None and delta_t > delta_t_limit:
        out.append(
            (
                "temperature_rise",
                f"oil temperature rise {delta_t:.3g} K > {delta_t_limit:g} K",
            )
        )
    ld = float(bearing.length) / (2 * float(bearing.radius))  # L/D, on the host
    lo, hi = SLENDERNESS_RANGE
    if not lo <= ld <= hi:
        out.append(
            (
                "slenderness",
                f"L/D = {ld:.3g} is outside {lo:g}–{hi:g} (are the radius and length in metres?)",
            )
        )
    ratio = float(bearing.clearance / bearing.radius)
    lo, hi = CLEARANCE_RATIO_RANGE
    if not lo <= ratio <= hi:
        out.append(
            (
                "clearance_ratio",
                f"c_b/R = {ratio * 1e3:.3g}‰ is outside {lo * 1e3:g}‰–{hi * 1e3:g}‰ "
                "(often a units slip: the clearance and radius are in metres)",
            )
        )
    q_in, q_side = float(result.flow_inlet), float(result.flow_side)
    if q_side > q_in:
        out.append(
            (
                "flow_balance",
                f"side flow {q_side * 6e4:.3g} l/min > inlet flow {q_in * 6e4:.3g} l/min: the film "
                "reforms inside a pad, where neither cavitation model conserves mass; treat the "
                "flows (and a temperature from them) as estimates",
            )
        )
    load = np.asarray(result.load, float)
    load_angle = math.atan2(load[1], load[0])
    if result.pad_states is not None:
        for k, (th, free) in enumerate(zip(bearing.pivot_angles(), unloaded_pads(bearing, result))):
            if free:
                out.append(
                    (
                        "unloaded_pad",
                        f"pad {k} (pivot at θ = {math.degrees(th):.4g}°) carries no film "
                        "pressure: its tilt is undetermined and it may flutter; more preload "
                        "keeps it loaded",
                    )
                )
    for g in bearing.groove_angles():
        rel = relative_to_load(g, load_angle)
        if abs(rel) < LOADED_ARC_DEG:
            out.append(
                (
                    "groove_in_load_zone",
                    f"a groove at θ = {math.degrees(g) % 360:.4g}° lies {rel:+.4g}° from the load "
                    f"line, inside the loaded arc (±{LOADED_ARC_DEG:g}°): move it out of the load "
                    "zone",
                )
            )
    return out
