"""Library defaults used by more than one layer, defined once. Pure Python (no JAX), so the model
layer and `rotorjax --help` can read them without starting JAX."""

STEEL_YOUNGS_MODULUS = 2.11e11
"""E [Pa]: the default shaft material."""
STEEL_SHEAR_MODULUS = 8.1e10
"""G [Pa]."""
STEEL_DENSITY = 7810.0
"""ρ [kg/m³]."""

MAX_WHIRL_RATIO = 2.0
"""The modes the stability analyses consider: damped frequency below this multiple of the speed
(`max_whirl_ratio`). Oil whirl and whip sit near half the speed and at the first critical; a
finely divided shaft's stiff, nearly undamped modes sit far above and are left out."""

DEFAULT_GRID = (16, 64)
"""The default finite-difference grid of a Reynolds bearing: (n_axial, n_theta per pad)."""

CAVITATION_MODELS = ("gumbel", "reynolds")
"""The film-rupture conditions of the finite-difference bearings (see `rotorjax.bearing`)."""

LEMON_DEFAULT_PADS_DEG = ((10.0, 170.0), (190.0, 350.0))
"""Default lemon-bore (and offset-halves) pads [deg]: two 160° lobes with 20° grooves centred on
the horizontal split line."""

PARTIAL_DEFAULT_PAD_DEG = ((195.0, 345.0),)
"""Default partial-arc pad [deg]: 150° centred under the load (θ = 270° is −y)."""

LEMON_DEFAULT_PRELOAD = 0.5
"""Default lemon-bore preload m = 1 − c_b/c_p."""

TILTING_PAD_DEFAULT_N_PADS = 4
"""Default number of pads of a tilting-pad bearing."""

TILTING_PAD_DEFAULT_ARC_DEG = 72.0
"""Default pad arc [deg] of a tilting-pad bearing: 80 % of the 90° pitch of four pads."""
