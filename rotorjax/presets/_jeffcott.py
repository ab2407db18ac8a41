"""The Jeffcott rotor of the paper's Sect. 3.1, in SI or from the paper's dimensionless groups."""

from __future__ import annotations

from .. import _dimensionless as dimensionless, _validation as v
from ..bearing import LemonBoreBearing
from ..system import JeffcottSystem, Pedestal


def jeffcott(
    *,
    disk_mass,
    journal_mass,
    shaft_stiffness,
    bearing,
    pedestal=None,
    unbalance=None,
    foundation=None,
):
    """The Jeffcott rotor (Sect. 3.1): a disk of `disk_mass` m_d [kg] at mid-span of a massless
    shaft of lateral stiffness `shaft_stiffness` K_S [N/m] (disk to journals), two identical
    `bearing`s, each with a journal of `journal_mass` m_j [kg], and optional identical `pedestal`s
    (rigid when None). See `rotorjax.system.JeffcottSystem` for the equations."""
    return JeffcottSystem(
        disk_mass=disk_mass,
        journal_mass=journal_mass,
        shaft_stiffness=shaft_stiffness,
        bearing=bearing,
        pedestal=pedestal,
        unbalance=unbalance,
        foundation=foundation,
    )


# The built-in default: a 2 t rotor on 100 mm lemon-bore bearings. Documented choices (the paper
# gives only dimensionless groups): c_b/R = 1.5e-3, L/D = 0.5, preload 0.5, journals 5% of the mass.
DEFAULT_ROTOR_MASS = 2000.0  # M [kg]
DEFAULT_RADIUS = 0.1  # R [m]
DEFAULT_CLEARANCE_RATIO = 1.5e-3  # c_b/R
DEFAULT_SLENDERNESS = 0.5  # L/D
DEFAULT_PRELOAD = 0.5
DEFAULT_JOURNAL_FRACTION = 0.05  # m_j/M for each journal


def jeffcott_from_groups(
    *,
    gamma,
    stiffness_bar,
    rotor_mass=DEFAULT_ROTOR_MASS,
    radius=DEFAULT_RADIUS,
    clearance_ratio=DEFAULT_CLEARANCE_RATIO,
    slenderness=DEFAULT_SLENDERNESS,
    preload=DEFAULT_PRELOAD,
    journal_fraction=DEFAULT_JOURNAL_FRACTION,
    pedestal_ratios=None,
    grid=(16, 64),
    bearing_type=LemonBoreBearing,
    cavitation="gumbel",
):
    """The Jeffcott rotor on lemon-bore bearings from the paper's groups.

    - `gamma` Γ = μR³L/(M c_b^2.5 g^0.5) fixes the viscosity; `stiffness_bar` K̄ = c_b K_S/(M g)
      fixes K_S.
    - SI realisation (documented defaults): M = `rotor_mass` [kg], R = `radius` [m],
      c_b = `clearance_ratio`·R, L = 2R·`slenderness`, each journal `journal_fraction`·M.
    - `pedestal_ratios`: None (rigid) or a dict with the Table 3 ratios `mass_x`, `mass_y` (M_P/M),
      `stiffness_x`, `stiffness_y` (K_P/K_S), `zeta_x`, `zeta_y` (C_P/√(K_P M_P)).
    - `cavitation`: the finite-difference bearings' film-rupture condition (`"gumbel"`, the
      paper's, or `"reynolds"`; `rotorjax.bearing.CAVITATION_MODELS`).
    """
    gamma = v.positive("gamma", gamma)
    stiffness_bar = v.positive("stiffness_bar", stiffness_bar)
    rotor_mass = v.positive("rotor_mass", rotor_mass)
    journal_fraction, jf, _ = v.host_float("journal_fraction", journal_fraction)
    journal_fraction = v.check(
        "journal_fraction",
        journal_fraction,
        ~((jf > 0) & (jf < 0.5)),
        "must lie in (0, 0.5): each journal's share m_j/M of the rotor mass",
        shown=jf,
    )
    c = clearance_ratio * radius
    length = 2.0 * radius * slenderness
    mu = dimensionless.viscosity_from_gamma(gamma, radius, length, rotor_mass, c)
    ks = stiffness_bar * rotor_mass * dimensionless.G / c
    kwargs = dict(radius=radius, length=length, clearance=c, viscosity=mu)
    if bearing_type is LemonBoreBearing:
        bearing = LemonBoreBearing(preload=preload, grid=grid, cavitation=cavitation, **kwargs)
    elif grid is None:
        bearing = bearing_type(**kwargs)
    else:
        bearing = bearing_type(grid=grid, cavitation=cavitation, **kwargs)
    mj = journal_fraction * rotor_mass
    pedestal = None
    if pedestal_ratios is not None:
        pedestal = Pedestal.from_ratios(
            rotor_mass=rotor_mass, shaft_stiffness=ks, **pedestal_ratios
        )
    return JeffcottSystem(
        disk_mass=rotor_mass - 2 * mj,
        journal_mass=mj,
        shaft_stiffness=ks,
        bearing=bearing,
        pedestal=pedestal,
    )


def default_jeffcott(grid=(16, 64)):
    """The built-in default model (`rotorjax demo`): Γ = 0.5, K̄ = 1, rigid pedestals."""
    return jeffcott_from_groups(gamma=0.5, stiffness_bar=1.0, grid=grid)
