"""The Reynolds (Swift–Stieber) cavitation model against Gümbel's on the same bearing and grid.

Rows (per call, medians, compile excluded; ratios Reynolds / Gümbel measured in this run):
1. the force, `LemonBoreBearing(preload=0.5)`, 16×64, at (0.15, −0.45)·c_b;
2. the force and its 8 coefficients (`jax.jacfwd`), same state;
3. the static solution (`static_solution`), W = 5 kN at 3000 rpm, from the same start.

The ROSS `PlainJournal` comparison of the issue is not run here (ROSS is set up by
`setup_ross.sh` for `bench_bearing.py`); its target (≥ 300× ROSS for F + 8 coefficients) is open.

    .venv/bin/python benchmarks/bench_cavitation.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402

from rotorjax.bearing import LemonBoreBearing, coefficients, static_solution  # noqa: E402

R, L, C, MU = 0.05, 0.05, 100e-6, 0.02
OMEGA = 3000 * 2 * jnp.pi / 60


def _median(fn, repeats):
    jax.block_until_ready(fn())
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    repeats = 5 if args.quick else 30
    x, y = 0.15 * C, -0.45 * C
    rows = {}
    for cav in ("gumbel", "reynolds"):
        b = LemonBoreBearing(radius=R, length=L, clearance=C, viscosity=MU, cavitation=cav)
        force = jax.jit(lambda x, y, b=b: jnp.stack(b.force(x, y, 0.0, 0.0, OMEGA)))
        coef = jax.jit(lambda x, y, b=b: coefficients(b, x, y, OMEGA))
        rows[cav] = {
            "force_s": _median(lambda f=force: f(x, y), repeats),
            "force_and_coefficients_s": _median(lambda f=coef: f(x, y), repeats),
            "static_solution_s": _median(
                lambda b=b: static_solution(b, 5e3, OMEGA).x, max(3, repeats // 5)
            ),
        }
    out = {"rows": rows, "device": str(jax.devices()[0]), "quick": args.quick}
    print(f"{'row':<28}{'gumbel':>12}{'reynolds':>12}{'ratio':>8}")
    for key in rows["gumbel"]:
        g, r = rows["gumbel"][key], rows["reynolds"][key]
        out.setdefault("ratios", {})[key] = r / g
        print(f"{key:<28}{g * 1e3:>10.3f}ms{r * 1e3:>10.3f}ms{r / g:>8.1f}")
    path = Path(__file__).parent / "out" / "cavitation.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
