"""The ROSS side of the bearing benchmarks. Runs inside a ROSS environment, never in rotorjax's.

    benchmarks/.envs/ross31/bin/python benchmarks/ross_peer.py plainjournal '{"nx": 120, ...}'
    benchmarks/.envs/ross23/bin/python benchmarks/ross_peer.py fluidflow '{"nz": 41, ...}'

Both modes take one bearing (SI), one journal position (as fractions of the clearance, x horizontal,
y up) and a grid, and print one line `ROSS_PEER_JSON {...}` with the film force, the eight
linearised coefficients and the wall-clock timings (each a list over repeats, seconds). Everything
else ROSS or its dependencies print (CoolProp's REFPROP notice, warnings) is left on stdout/stderr
and ignored by `bench_bearing.py`, which reads only the marked line.

- `plainjournal` (ROSS 3.x): `ross.PlainJournal`, the fluid-film FE engine, isoviscous
  (`thermal_type=None`, a lubricant whose two-point viscosity law is flat), rigid
  (`deform_type=None`), journal held at the given position
  (`equilibrium_type="match_eccentricity"`),
  Reynolds (Swift–Stieber) cavitation as ROSS implements it (clamp to the cavitation pressure in
  the banded solve). The first construction compiles ROSS's numba kernels (cached on disk after the
  first ever run) and is reported apart from the timed repeats.

  Cross-film quadrature. ROSS solves the generalised (Safar–Szeri) Reynolds equation even when
  isoviscous: its Poiseuille coefficient is a double integral across the film taken by the
  trapezoidal rule over the `total_ey_film` radial film elements. For a uniform viscosity the
  rule gives h³/12·(1 − 1/n²) in place of h³/12 with n elements, so every pressure, the force and
  all eight coefficients come out exactly 1/(1 − 1/n²) too large: 4/3 at n = 2. The mode runs ROSS
  with `ny_film` elements (default 2, ROSS's cheapest, so the timing is ROSS's fastest) and
  reports `force` and `coefficients` multiplied by the exact factor (1 − 1/n²); the raw ROSS
  output is kept in `force_raw` / `coefficients_raw`. Checked: ROSS's |F| × (1 − 1/n²) at n = 2,
  4, 10, 20 agrees to 1e-5 (benchmark state), and all eight coefficients scale with it.

  Unloaded lands. ROSS sets the whole pressure field of a land to zero when that land's thinnest
  film is at its leading edge (`full_cavitate` in its film-thickness kernel; a flooded fixed pad
  whose film only diverges and then re-converges is treated as ruptured, with no reformation).
  At the benchmark state (x, y) = (0.2, −0.5)·c the upper land (10°–170°) is such a land: ROSS
  gives it p ≡ 0, while a Swift–Stieber solve re-pressurises its converging second half (rotorjax,
  peak ≈ 69 kPa).
- `fluidflow` (ROSS 2.x): the legacy `ross.bearings.fluid_flow.FluidFlow` dense finite-difference
  solve of a plain 360° bearing with the pressure clipped at zero afterwards (Gümbel), force by
  `calculate_oil_film_force(..., force_type="numerical")` and coefficients by
  `calculate_stiffness_and_damping_coefficients` (18 further solves of perturbed films, fitted).
"""

from __future__ import annotations

import json
import sys
import time
import warnings

import numpy as np

MARK = "ROSS_PEER_JSON"
COEFFS = ("kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy")


def _plainjournal(p):
    from ross.bearings.plain_journal import PlainJournal

    mu = float(p["viscosity"])
    ny_film = int(p.get("ny_film", 2))
    if ny_film < 2:
        raise ValueError(f"ny_film must be >= 2, not {ny_film}")
    # Exact for a uniform viscosity: ROSS's trapezoidal Poiseuille coefficient over ny_film
    # elements is (1 - 1/ny_film²) times h³/12, so its pressures are 1/(1 - 1/ny_film²) too large.
    cross_film_factor = 1.0 - 1.0 / ny_film**2
    t_supply = 313.15
    # A flat two-point law (same viscosity at both temperatures): exactly isoviscous.
    lubricant = dict(
        liquid_viscosity1=mu,
        temperature1=t_supply,
        liquid_viscosity2=mu,
        temperature2=t_supply + 40.0,
        liquid_density=float(p.get("density", 850.0)),
        liquid_specific_heat=2000.0,
        liquid_thermal_conductivity=0.13,
    )
    kwargs = dict(
        n=0,
        pad_axial_length=float(p["length"]),
        journal_diameter=2.0 * float(p["radius"]),
        radial_clearance=float(p["clearance"]),
        n_pads=int(p["n_pads"]),
        pad_arc=np.deg2rad(float(p["pad_arc_deg"])),
        preload=0.0,
        oil_supply_temperature=t_supply,
        speed=[float(p["omega"])],
        lubricant=lubricant,
        oil_flow_v=1.0e-2,  # ample flooded supply
        thermal_type=None,
        deform_type=None,
        equilibrium_type="match_eccentricity",
        initial_position=(float(p["ex"]), float(p["ey"])),
        total_ex_film=int(p["nx"]),
        total_ez_film=int(p["nz"]),
        # Radial film elements: they set the cross-film quadrature of the Poiseuille term even
        # when isoviscous (see the module docstring); the factor below undoes its exact error.
        total_ey_film=ny_film,
        total_ey_pad=2,
    )

    def run():
        b = PlainJournal(**kwargs)
        out = b._results.outputs[0]
        return b, out

    t0 = time.perf_counter()
    b, out = run()
    first = time.perf_counter() - t0
    times = []
    for _ in range(int(p.get("repeats", 5))):
        t0 = time.perf_counter()
        b, out = run()
        times.append(time.perf_counter() - t0)
    coeffs_raw = {k: float(np.ravel(getattr(b, k))[0]) for k in COEFFS}
    force_raw = [float(out["fx_hydro"][0]), float(out["fy_hydro"][0])]
    return dict(
        api="ross.PlainJournal",
        kwargs={
            k: (list(v) if isinstance(v, tuple) else v)
            for k, v in kwargs.items()
            if k != "lubricant"
        },
        lubricant=lubricant,
        force=[cross_film_factor * f for f in force_raw],
        eccentricity=float(out["eccentricity"][0]),
        attitude=float(out["attitude"][0]),
        coefficients={k: cross_film_factor * v for k, v in coeffs_raw.items()},
        force_raw=force_raw,
        coefficients_raw=coeffs_raw,
        cross_film_elements=ny_film,
        cross_film_factor=cross_film_factor,
        first_call_s=first,
        force_and_coefficients_s=times,
    )


def _fluidflow(p):
    from ross.bearings.fluid_flow import FluidFlow
    from ross.bearings.fluid_flow_coefficients import (
        calculate_oil_film_force,
        calculate_stiffness_and_damping_coefficients,
    )

    c = float(p["clearance"])
    ex, ey = float(p["ex"]), float(p["ey"])
    # FluidFlow places the rotor at e·(cos, sin)(3π/2 + attitude): attitude measured from −y.
    e = float(np.hypot(ex, ey)) * c
    attitude = float(np.arctan2(ex, -ey))
    args = (
        int(p["nz"]),
        int(p["ntheta"]),
        float(p["length"]),
        float(p["omega"]),
        0.0,
        0.0,
        float(p["radius"]),
        float(p["radius"]) + c,
        float(p["viscosity"]),
        float(p.get("density", 850.0)),
    )
    kw = dict(
        attitude_angle=attitude,
        eccentricity=e,
        immediately_calculate_pressure_matrix_numerically=True,
    )

    def force_only():
        ff = FluidFlow(*args, **kw)
        _, _, fx, fy = calculate_oil_film_force(ff, force_type="numerical")
        return ff, (fx, fy)

    force_times, full_times = [], []
    for _ in range(int(p.get("repeats", 3))):
        t0 = time.perf_counter()
        ff, f = force_only()
        t1 = time.perf_counter()
        K, C = calculate_stiffness_and_damping_coefficients(ff)
        t2 = time.perf_counter()
        force_times.append(t1 - t0)
        full_times.append(t2 - t0)
    return dict(
        api="ross.bearings.fluid_flow.FluidFlow",
        args=dict(
            nz=args[0],
            ntheta=args[1],
            length=args[2],
            omega=args[3],
            p_in=0.0,
            p_out=0.0,
            radius_rotor=args[6],
            radius_stator=args[7],
            viscosity=args[8],
            density=args[9],
            attitude_angle=attitude,
            eccentricity=e,
            bearing_type=ff.bearing_type,
        ),
        position=[float(ff.xi), float(ff.yi)],
        force=[float(f[0]), float(f[1])],
        coefficients=dict(zip(COEFFS, [float(k) for k in K] + [float(x) for x in C], strict=True)),
        force_s=force_times,
        force_and_coefficients_s=full_times,
    )


def main(argv):
    if len(argv) != 3 or argv[1] not in ("plainjournal", "fluidflow"):
        print(__doc__, file=sys.stderr)
        return 2
    params = json.loads(argv[2])
    warnings.filterwarnings("ignore")
    import ross

    result = {"plainjournal": _plainjournal, "fluidflow": _fluidflow}[argv[1]](params)
    result["ross_version"] = ross.__version__
    result["python"] = sys.version.split()[0]
    sys.stdout.flush()
    print(MARK, json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
