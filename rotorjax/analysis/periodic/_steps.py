"""The step-size rules of the continuation of cycles, in one place for both methods."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class StepControl:
    """Step-size rules of `continue_cycles` (arclength in the weighted unknowns): the first step is
    the distance between the first two cycles."""

    shrink: float = 0.5  # factor on a rejected step
    grow: float = 1.5  # factor after an easy correction
    easy_newton: int = 4  # Newton steps at most for a correction to count as easy
    min_fraction: float = 1 / 64  # smallest step, as a fraction of the first
    max_factor: float = 5.0  # default largest step, as a multiple of the first


STEP_CONTROL = StepControl()
