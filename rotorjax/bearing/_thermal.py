"""The effective-temperature method: the film's friction heat, carried by the oil, sets the
temperature at which the viscosity is taken.

**Lubricant.** The kinematic viscosity follows ASTM D341 (Walther):
log₁₀ log₁₀(ν + 0.7) = A − B·log₁₀ T, with ν in mm²/s (cSt) and T in kelvin, fitted through two
points; the density ρ(T) = ρ₁₅·(1 − α(T − 15 °C)) with α = 6.5e-4 /K, and μ = ρν. An ISO VG grade
gives ν at 40 °C (the grade) and, for a mineral oil of viscosity index about 100, at 100 °C
(`ISO_VG`, typical values of VI-100 oils).

**Heat balance** (Raimondi and Boyd's, adiabatic by default). A fraction κ (`heat_fraction`,
default 1) of the friction power P goes into the oil; the rest is conducted away through journal
and shell. The side leakage Q_s leaves at the mean temperature rise and the rest of the inlet flow
Q at the full rise, so

    κ·P = ρ c_p (Q − Q_s/2) ΔT,   T_eff = T_supply + ΔT/2,

with c_p = 2000 J/(kg·K) by default. T_eff is the fixed point of T ↦ T_supply + ΔT(μ(T))/2,
found by optimistix (Newton on the fixed-point residual) and differentiable through it.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp

from .. import _validation as v
from .._results import EquilibriumError, Status

ISO_VG = {
    "VG22": (22.0, 4.3),
    "VG32": (32.0, 5.4),
    "VG46": (46.0, 6.8),
    "VG68": (68.0, 8.6),
    "VG100": (100.0, 11.1),
    "VG150": (150.0, 14.5),
    "VG220": (220.0, 18.7),
}
"""ISO VG grade: (ν at 40 °C, ν at 100 °C) [mm²/s], the latter typical of a VI ≈ 100 mineral oil."""

KELVIN = 273.15
MM2_PER_S = 1e-6
"""m²/s per mm²/s (cSt): ASTM D341 works in mm²/s."""
EXPANSION = 6.5e-4
SUPPLY_RANGE = (-30.0, 150.0)
"""Supply temperatures [°C] over which a mineral oil's Walther line is used."""


def _density(density_15, t):
    """ρ [kg/m³] at `t` [°C] from ρ at 15 °C."""
    return density_15 * (1 - EXPANSION * (t - 15.0))


def _walther(nu):
    """log₁₀ log₁₀(ν + 0.7), ν in mm²/s: the ordinate of the ASTM D341 line."""
    return math.log10(math.log10(nu + 0.7))


class Lubricant(eqx.Module):
    """An oil: its Walther line (`walther_a`, `walther_b`), density `density_15` [kg/m³] at 15 °C
    and specific heat `specific_heat` [J/(kg·K)]. Build it with `from_grade` or `from_points`."""

    walther_a: float
    walther_b: float
    density_15: float
    specific_heat: float

    @classmethod
    def from_points(cls, points, *, density_15=870.0, specific_heat=2000.0, dynamic=True):
        """Through two `(T [°C], viscosity)` points: dynamic μ [Pa·s] (`dynamic=True`, default)
        or kinematic ν [mm²/s]."""
        pts = [(float(t), float(val)) for t, val in points]
        if len(pts) != 2:
            raise ValueError(
                f"points = {points!r} is invalid: give two (temperature [°C], viscosity) points"
            )
        (t1, a), (t2, b) = pts
        if not (t1 != t2 and a > 0 and b > 0 and math.isfinite(t1 + t2 + a + b)):
            raise ValueError(
                f"points = {points!r} is invalid: need two distinct finite temperatures and "
                "viscosities > 0"
            )
        if (a - b) * (t1 - t2) >= 0:
            raise ValueError(
                f"points = {points!r} is invalid: the viscosity must fall as the temperature rises"
            )

        def nu(t, val):
            return val / _density(density_15, t) / MM2_PER_S if dynamic else val

        y1, y2 = _walther(nu(t1, a)), _walther(nu(t2, b))
        x1, x2 = math.log10(t1 + KELVIN), math.log10(t2 + KELVIN)
        bb = (y1 - y2) / (x2 - x1)
        return cls(y1 + bb * x1, bb, float(density_15), float(specific_heat))

    @classmethod
    def from_grade(cls, grade, **kw):
        """An ISO VG grade (`"VG32"`, …; see `ISO_VG`)."""
        key = str(grade).upper().replace(" ", "").replace("ISO", "")
        if key not in ISO_VG:
            raise ValueError(f"grade = {grade!r} is invalid: must be one of " + ", ".join(ISO_VG))
        nu40, nu100 = ISO_VG[key]
        return cls.from_points([(40.0, nu40), (100.0, nu100)], dynamic=False, **kw)

    def density(self, t):
        """ρ [kg/m³] at `t` [°C]."""
        return _density(self.density_15, t)

    def kinematic_viscosity(self, t):
        """ν [mm²/s] at `t` [°C] (ASTM D341)."""
        y = self.walther_a - self.walther_b * jnp.log10(t + KELVIN)
        return 10.0 ** (10.0**y) - 0.7

    def viscosity(self, t):
        """μ [Pa·s] at `t` [°C]."""
        return self.kinematic_viscosity(t) * MM2_PER_S * self.density(t)


class ThermalResult(eqx.Module):
    """The bearing at its effective temperature.

    - `static`: the `StaticResult` with μ = μ_eff.
    - `temperature_effective` T_eff and `temperature_supply` [°C]; `temperature_rise` ΔT [K];
      `viscosity_effective` μ_eff [Pa·s].
    - `heat_carried` = ρ c_p (Q − Q_s/2) ΔT and `heat_conducted` = (1 − κ)·P [W]: their sum is
      `static.power_loss`.
    """

    static: object
    temperature_effective: object
    temperature_supply: object
    temperature_rise: object
    viscosity_effective: object
    heat_carried: object
    heat_conducted: object


def thermal_solution(
    bearing, load, omega, lubricant: Lubricant, supply_temperature, *, heat_fraction=1.0
) -> ThermalResult:
    """The static solution at the effective temperature (module docstring): `bearing` with its
    viscosity replaced by the lubricant's at T_eff. `supply_temperature` [°C], in `SUPPLY_RANGE`;
    `heat_fraction` κ in (0, 1]. **Raises** `EquilibriumError` when the temperature iteration does not converge."""
    # optimistix here, not at the top: `rotorjax.bearing` imports this module, and a warm run
    # of a stored static program needs no optimistix (`rotorjax.bearing._static`).
    import optimistix as optx

    from ._static import static_solution

    t_in = v.as_float("supply_temperature", supply_temperature)
    t_in = v.check(
        "supply_temperature",
        t_in,
        ~((t_in >= SUPPLY_RANGE[0]) & (t_in <= SUPPLY_RANGE[1])),
        f"must be a temperature in [{SUPPLY_RANGE[0]:g}, {SUPPLY_RANGE[1]:g}] °C (mineral oil)",
    )
    kappa = v.as_float("heat_fraction", heat_fraction)
    kappa = v.check("heat_fraction", kappa, ~((kappa > 0) & (kappa <= 1)), "must lie in (0, 1]")

    def at(t):
        b = bearing.replace(viscosity=lubricant.viscosity(t))
        return static_solution(b, load, omega)

    def heat_per_kelvin(res, t):
        """ρ c_p (Q − Q_s/2) [W/K]: what the oil carries away per kelvin of rise."""
        return (
            lubricant.density(t) * lubricant.specific_heat * (res.flow_inlet - 0.5 * res.flow_side)
        )

    def rise(res, t):
        return kappa * res.power_loss / heat_per_kelvin(res, t)

    def fn(t, _):
        return t_in + 0.5 * rise(at(t), t)

    sol = optx.fixed_point(
        fn, optx.Newton(rtol=1e-10, atol=1e-8), t_in + 10.0, max_steps=64, throw=False
    )
    t_eff = v.check(
        "thermal_solution",
        sol.value,
        sol.result != optx.RESULTS.successful,
        "the effective-temperature iteration did not converge (is the bearing overloaded, or the "
        "oil too thin at the supply temperature?)",
        error=lambda text: EquilibriumError(text, status=Status.STATIC_NOT_CONVERGED),
    )
    res = at(t_eff)
    dt = rise(res, t_eff)
    carried = heat_per_kelvin(res, t_eff) * dt
    return ThermalResult(
        static=res,
        temperature_effective=t_eff,
        temperature_supply=t_in,
        temperature_rise=dt,
        viscosity_effective=lubricant.viscosity(t_eff),
        heat_carried=carried,
        heat_conducted=(1 - kappa) * res.power_loss,
    )
