"""Interfaces instead of probing, and the defects seen on reading the code or trying the tool as a
new user: each test here fails on the code before its fix."""

import json
import re
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import rotorjax as rj
from rotorjax.cli import main
from rotorjax.cli._main import attach_negative_values

B = rj.bearing
ROOT = Path(__file__).resolve().parent.parent
R, C, MU = 0.1, 150e-6, 0.02


@pytest.fixture(scope="module")
def lemon():
    return B.LemonBoreBearing(radius=R, length=R, clearance=C, viscosity=MU, grid=(8, 32))


@pytest.fixture(scope="module")
def short():
    return B.ShortBearing(radius=R, length=R, clearance=C, viscosity=MU)


# ---------------------------------------------------------------------------------------------
# The shell error shows the journal position, and a NaN position says so.


@pytest.mark.parametrize("name", ["lemon", "short"])
def test_shell_error_shows_the_journal_position(name, request):
    b = request.getfixturevalue(name)
    with pytest.raises(ValueError) as info:
        b.force(0.0, 1.0001 * C, 0.0, 0.0, 300.0)
    msg = str(info.value)
    assert msg.startswith("journal position (x, y) = (0, 0.000150015) m = (0, 1.0001) c_b")
    assert "shell" in msg
    with pytest.raises(ValueError, match=r"= \(0, nan\) m is invalid: not finite"):
        b.force(0.0, float("nan"), 0.0, 0.0, 300.0)
    f = jax.jit(lambda y: jnp.stack(b.force(0.0, y, 0.0, 0.0, 300.0)))
    with pytest.raises(Exception, match="not finite"):
        jax.block_until_ready(f(jnp.nan))
    with pytest.raises(Exception, match="shell"):
        jax.block_until_ready(f(1.3 * C))


# ---------------------------------------------------------------------------------------------
# "must be > 0 (and finite)" refuses infinity.


def test_positive_and_nonnegative_refuse_infinity():
    with pytest.raises(ValueError, match=r"radius = inf is invalid: must be > 0 \(and finite\)"):
        B.ShortBearing(radius=np.inf, length=R, clearance=C, viscosity=MU)
    with pytest.raises(
        ValueError, match=r"damping_x = inf is invalid: must be >= 0 \(and finite\)"
    ):
        rj.system.Pedestal(
            mass_x=1.0, mass_y=1.0, stiffness_x=1e8, stiffness_y=1e8, damping_x=np.inf
        )


# ---------------------------------------------------------------------------------------------
# A model built inside `jit` from a traced group and constant defaults: the defaults are checked
# while tracing (a bad one is named with its value), the traced group when the program runs.


def test_groups_form_builds_inside_jit():
    def viscosity(gamma, **kw):
        system = rj.presets.jeffcott_from_groups(gamma=gamma, stiffness_bar=1.0, grid=(4, 16), **kw)
        return system.bearings[0].viscosity

    np.testing.assert_allclose(jax.jit(viscosity)(0.5), viscosity(0.5), rtol=1e-14)
    with pytest.raises(ValueError, match=r"rotor_mass = -1.0 is invalid: must be > 0"):
        jax.jit(lambda g: viscosity(g, rotor_mass=-1.0))(0.5)
    with pytest.raises(ValueError, match=r"journal_fraction = 0.7 is invalid: must lie in"):
        jax.jit(lambda g: viscosity(g, journal_fraction=0.7))(0.5)
    with pytest.raises(Exception, match="gamma is invalid: must be > 0"):
        jax.block_until_ready(jax.jit(viscosity)(-0.5))


# ---------------------------------------------------------------------------------------------
# Interfaces: min_film on every bearing, is_autonomous on every system.


def test_min_film_on_every_bearing(lemon, short):
    x, y = 20e-6, -90e-6
    assert float(short.min_film(x, y)) == pytest.approx(C - np.hypot(x, y), rel=1e-14)
    plain = B.PlainBearing(radius=R, length=R, clearance=C, viscosity=MU, grid=(8, 32))
    assert float(plain.min_film(x, y)) == pytest.approx(C - np.hypot(x, y), rel=1e-12)
    # A lemon bore (pad clearance c_p = 2 c_b) is thinnest where the journal points at a lobe:
    # at (0, y) the lower lobe, centred at +c_p − c_b above, leaves c_p − (|y| + c_p − c_b).
    assert float(lemon.min_film(0.0, -90e-6)) == pytest.approx(C - 90e-6, rel=1e-12)
    assert float(lemon.min_film(100e-6, 0.0)) > C - 100e-6  # sideways the bore is wider
    # The system's shell test and the rub ratios read the same interface.
    s = rj.presets.jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    iy = s.index.journal(0)[2]  # (x, ẋ, y, ẏ) of the journal
    q = jnp.zeros(s.n_states).at[iy].set(-0.99 * C)
    assert bool(s.inside_clearance(q))
    assert not bool(s.inside_clearance(q.at[iy].set(-1.01 * C)))
    eps_rub = rj.analysis.rub_ratios(s, q)
    np.testing.assert_allclose(np.asarray(eps_rub), 0.99, rtol=1e-12)


def test_is_autonomous():
    s = rj.presets.jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    assert s.is_autonomous and not s.has_unbalance
    u = s.replace(unbalance=rj.system.Unbalance(node=0, magnitude=1e-3))
    assert u.has_unbalance and not u.is_autonomous
    rotor = rj.model.load(ROOT / "examples/rotor.toml")
    assert rotor.is_autonomous


def test_no_probing_of_models_in_the_library():
    """Models are asked through their interfaces, not probed with hasattr/getattr(default)."""
    offenders = []
    for path in (ROOT / "rotorjax").rglob("*.py"):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if re.search(r"hasattr\((b|bearing|system|sys|s|result|field)\b", line) or re.search(
                r"getattr\((system|bearing|b|s), \"[a-z_]+\", ", line
            ):
                offenders.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


# ---------------------------------------------------------------------------------------------
# Changing one field: system.replace reaches the bearings and pedestals.


def test_system_replace_reaches_bearings_and_pedestals():
    s = rj.presets.jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    t = s.replace(viscosity=0.03, disk_mass=500.0)
    assert float(t.bearing.viscosity) == 0.03 and float(t.disk_mass) == 500.0
    assert t.bearings[0] is t.bearings[1]  # the shared bearing stays shared
    assert float(s.bearing.viscosity) != 0.03  # the original is untouched
    rotor = rj.model.load(ROOT / "examples/rotor.toml")
    r2 = rotor.replace(stiffness_y=1e9, preload=0.3)
    assert all(float(p.stiffness_y) == 1e9 for p in r2.pedestals)
    assert all(float(b.preload) == 0.3 for b in r2.bearings)
    with pytest.raises(ValueError, match="viscosity = -1.0 is invalid"):
        s.replace(viscosity=-1.0)  # checked by the constructor
    with pytest.raises(ValueError, match="visc is invalid for JeffcottSystem.replace"):
        s.replace(visc=1.0)
    with pytest.raises(ValueError, match="rigid support"):
        s.replace(stiffness_y=1e9)
    # It composes with grad: the equilibrium eccentricity against the viscosity.
    eps = jax.grad(
        lambda mu: rj.analysis.equilibrium(s.replace(viscosity=mu), 300.0).eccentricity[0]
    )
    d = float(eps(s.bearing.viscosity))
    assert np.isfinite(d) and d < 0  # thicker oil lifts the journal


# ---------------------------------------------------------------------------------------------
# The CLI as a new user meets it.


def test_json_speed_reads_as_given(capsys):
    assert main(["bearing", "--json", "--grid", "8x32"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["operating"]["speed_rpm"] == 3000.0
    assert main(["bearing", "--json", "--grid", "8x32", "--speed", "3600"]) == 0
    assert json.loads(capsys.readouterr().out)["operating"]["speed_rpm"] == 3600.0


def test_negative_value_in_exponent_form_reaches_its_check(capsys):
    assert attach_negative_values(["bearing", "--clearance", "-75e-6", "--json"]) == [
        "bearing",
        "--clearance=-75e-6",
        "--json",
    ]
    assert attach_negative_values(["--grid", "8x32", "-x"]) == ["--grid", "8x32", "-x"]
    assert main(["bearing", "--clearance", "-75e-6"]) == 2
    err = capsys.readouterr().err
    assert "--clearance = -75e-6 is invalid: must be > 0" in err, err


@pytest.mark.parametrize(
    "argv",
    [
        ["demo", "--quick"],
        ["sweep", str(ROOT / "examples/jeffcott_groups.toml"), "--vary", "gamma=0.1:1:2"],
        [
            "optimise",
            str(ROOT / "examples/jeffcott.toml"),
            "--vary",
            "preload",
            "--maximise",
            "threshold",
        ],
        ["response", str(ROOT / "examples/rotor.toml")],
        ["simulate", str(ROOT / "examples/jeffcott.toml"), "--t1", "0.01"],
    ],
    ids=lambda argv: argv[0],
)
def test_out_must_name_a_folder_that_can_be_made(argv, tmp_path, capsys):
    """`--out ''` (which would write into the current directory) and a folder under a file both
    fail at once, naming `--out`, before any analysis runs."""
    assert main([*argv, "--out", ""]) == 2
    assert "--out = '' is invalid: must name a folder" in capsys.readouterr().err
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main([*argv, "--out", str(blocker / "sub")]) == 2
    assert f"--out = {blocker / 'sub'} is invalid: cannot create it" in capsys.readouterr().err


def test_notebooks_use_public_names_only():
    private = re.compile(r"(from|import) rotorjax(\.\w+)*\._\w+")
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        for cell in json.loads(nb.read_text())["cells"]:
            src = "".join(cell["source"])
            assert not private.search(src), f"{nb.name}: {private.search(src).group(0)}"


# ---------------------------------------------------------------------------------------------
# Physics out of the CLI: the attitude angle, the whirl direction and the listed modes.


def test_attitude_angle_whirl_direction_and_oscillatory_modes(lemon):
    res = B.static_solution(lemon, 20e3, 314.0)
    att = B.attitude_angle(res.x, res.y, res.load, res.omega)
    assert float(att) == pytest.approx(float(res.attitude_angle), abs=1e-15)
    # Under a downward load: a journal displaced along +x sits 90° round in the sense of spin.
    assert float(B.attitude_angle(1e-6, 0.0, (0.0, -1.0), 300.0)) == pytest.approx(np.pi / 2)
    assert float(B.attitude_angle(1e-6, 0.0, (0.0, -1.0), -300.0)) == pytest.approx(-np.pi / 2)
    assert float(B.attitude_angle(0.0, -1e-6, (0.0, -1.0), 300.0)) == pytest.approx(0.0)

    s = rj.presets.jeffcott_from_groups(gamma=0.1, stiffness_bar=5.0, grid=(8, 32))
    jx, _, jy, _ = s.index.journal(0)
    v = np.zeros(s.n_states, complex)
    v[jx], v[jy] = 1.0, -1j  # x = cos ωt, y = sin ωt: forward, circular
    assert rj.analysis.whirl_direction(s, v) == ("forward", pytest.approx(1.0))
    v[jy] = 1j
    assert rj.analysis.whirl_direction(s, v) == ("backward", pytest.approx(-1.0))
    v[jy] = 0.0
    assert rj.analysis.whirl_direction(s, v)[1] == pytest.approx(0.0)  # planar

    lam = jnp.asarray([-1.0 + 50.0j, -2.0 + 5.0j, -3.0 + 0.0j, -0.5 + 900.0j])
    modes = rj.analysis.Modes(eigenvalues=lam, eigenvectors=jnp.eye(4, dtype=complex), omega=1.0)
    np.testing.assert_array_equal(modes.oscillatory(), [0, 1, 3])
    np.testing.assert_array_equal(modes.oscillatory(100.0), [0, 1])


def test_campbell_shows_every_listed_mode_and_numbers_its_curves():
    """A mode with log decrement ≈ 9 (a heavily damped journal mode) is on the δ panel, and
    each frequency curve carries the number of its δ-panel line."""
    om = np.linspace(200.0, 1000.0, 9)
    sigma = np.stack([-0.02 * om + 8.0, -1.0 + 0 * om, -600.0 + 0 * om], axis=1)
    wd = np.stack([0.38 * om, 250.0 + 0 * om, 0.5 * om + 300.0], axis=1)
    lam = jnp.asarray(sigma + 1j * wd)
    camp = rj.analysis.CampbellResult(
        omegas=jnp.asarray(om), eigenvalues=lam, eigenvectors=jnp.zeros((9, 6, 3), complex)
    )
    fig = rj.plot.campbell(camp)
    ax, ax2 = fig.axes[0], fig.axes[1]
    lo, hi = ax2.get_ylim()
    logdec = np.asarray(camp.log_decrement)
    assert logdec.max() > 5  # the case the fixed ±2.2 panel clipped
    for line in ax2.get_lines():
        y = np.asarray(line.get_ydata(), float)
        y = y[np.isfinite(y)]
        if y.size > 1:
            assert lo <= y.min() and y.max() <= hi, (line.get_label(), y.min(), y.max(), lo, hi)
    labels = sorted(t.get_text() for t in ax.texts)
    assert labels == ["1", "2", "3"]
    modes = sorted(
        line.get_label() for line in ax2.get_lines() if line.get_label().startswith("mode")
    )
    assert modes == ["mode 1", "mode 2", "mode 3"]


def test_class_chart_keeps_the_type_key_apart_from_the_class_colours():
    from matplotlib.colors import to_rgb

    from rotorjax.analysis import SweepResult

    g = np.geomspace(0.05, 5, 8)
    results = []
    for c in range(6):
        ob = (2 + 0.8 * c) * np.exp(-g) + 1
        l1 = np.where((g > 0.3) & (g < 2), 1.0, -1.0)
        n = g.size
        results.append(
            SweepResult(
                params={"gamma": g},
                omega_th=100 * ob,
                omega0=40 * ob,
                alpha_prime=np.ones(n),
                re_c1=l1,
                l1=l1,
                mu2=-l1,
                beta2=2 * l1,
                omega_bar_th=ob[:, None],
                gamma=g[:, None],
                sommerfeld_o=(g * ob / np.pi)[:, None],
                status=np.zeros(n, int),
                hopf_results=None,
            )
        )
    fig = rj.plot.threshold_chart(results, [f"class {c + 1}" for c in range(6)])
    ax = fig.axes[0]
    key = ax.get_legend()
    assert [t.get_text() for t in key.get_texts()] == ["supercritical", "subcritical"]
    key_colours = {to_rgb(h.get_color()) for h in key.legend_handles}
    assert key_colours == {(0.0, 0.0, 0.0)}
    class_colours = {
        to_rgb(line.get_color()) for line in ax.get_lines() if line.get_label().startswith("class")
    }
    assert len(class_colours) == 6 and not class_colours & key_colours
    lines_legend = [a for a in ax.artists if a is not key]
    assert lines_legend and [t.get_text() for t in lines_legend[0].get_texts()] == [
        f"class {c + 1}" for c in range(6)
    ]
