"""Without `jax_enable_x64`, a failed solve names float32 as the cause (not the load)."""

import subprocess
import sys

SCRIPT = """
import jax, rotorjax as rj
assert not jax.config.jax_enable_x64
b = rj.bearing.LemonBoreBearing(radius=0.1, length=0.1, clearance=150e-6, viscosity=0.02,
                                preload=0.5)
for name, solve in [
    ("static_solution", lambda: rj.bearing.static_solution(b, 20e3, 314.0)),
    ("equilibrium", lambda: rj.analysis.equilibrium(rj.presets.jeffcott_from_groups(
        gamma=0.1, stiffness_bar=5.0), 300.0)),
]:
    try:
        solve()
        print(name, "converged")
    except ValueError as e:
        print(name, str(e).splitlines()[0])
"""


def test_float32_failure_says_float64_is_needed():
    out = (
        subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True)
        .stdout.strip()
        .splitlines()
    )
    assert len(out) == 2
    for line in out:
        name, message = line.split(" ", 1)
        assert message.startswith(f"{name} = ") and "did not converge" in message, line
        assert 'jax.config.update("jax_enable_x64", True)' in line, line
        assert "float32" in line and "load may be too large" not in line, line
