"""The dimensionless groups of the paper, in one place (the paper's Sect. 3 conventions).

All arguments are SI. `g` is the gravitational acceleration [m/s^2].

- Ω̄ = Ω·√(c_b/g)                       (`speed_bar`)
- K̄ = c_b·K_S/(M·g)                     (`stiffness_bar`)
- Γ = μ·R_b³·L_b/(M·c_b^2.5·g^0.5)      (`gamma`). The paper prints μ·R_b·L_b, which is not
  dimensionless; the R_b³ form is the one consistent with S_o = Γ·Ω̄/π.
- S_o = μ·R_b·L_b·Ω·(R_b/c_b)²/(2π·(M·g/2))   (`sommerfeld_o`, the paper's definition)
- S = μ·N·L·D·(R/c)²/W, N in rev/s      (`sommerfeld`, the textbook one; S = 2·S_o when W = M·g/2)

Each number is referred to the clearance passed in; for lemon-bore bearings pass c_b, the assembled
clearance, unless a source says it uses the pad clearance c_p.
"""

from __future__ import annotations

import jax.numpy as jnp

G = 9.80665
"""Standard gravity [m/s^2]."""


def speed_bar(omega, clearance, g=G):
    """Ω̄ = Ω·√(c_b/g). `omega` [rad/s], `clearance` [m]."""
    return omega * jnp.sqrt(clearance / g)


def speed_from_bar(omega_bar, clearance, g=G):
    """Ω [rad/s] from Ω̄."""
    return omega_bar / jnp.sqrt(clearance / g)


def stiffness_bar(shaft_stiffness, mass, clearance, g=G):
    """K̄ = c_b·K_S/(M·g). `shaft_stiffness` [N/m], `mass` [kg], `clearance` [m]."""
    return clearance * shaft_stiffness / (mass * g)


def gamma(viscosity, radius, length, mass, clearance, g=G):
    """Γ = μ·R³·L/(M·c^2.5·g^0.5). `viscosity` [Pa·s], `radius`, `length`, `clearance` [m],
    `mass` [kg] (the rotor mass M, carried by all bearings together)."""
    return viscosity * radius**3 * length / (mass * clearance**2.5 * jnp.sqrt(g))


def viscosity_from_gamma(gamma_value, radius, length, mass, clearance, g=G):
    """μ [Pa·s] that gives Γ."""
    return gamma_value * mass * clearance**2.5 * jnp.sqrt(g) / (radius**3 * length)


def sommerfeld_o(viscosity, radius, length, omega, clearance, mass, g=G):
    """S_o = μ·R·L·Ω·(R/c)²/(2π·(M·g/2)), the paper's Sommerfeld number (two bearings share M·g)."""
    return viscosity * radius * length * omega * (radius / clearance) ** 2 / (jnp.pi * mass * g)


def sommerfeld(viscosity, radius, length, omega, clearance, load):
    """S = μ·N·L·D·(R/c)²/W with N = Ω/2π [rev/s], D = 2R, and `load` W [N] on this bearing."""
    n = omega / (2 * jnp.pi)
    return viscosity * n * length * 2 * radius * (radius / clearance) ** 2 / load
