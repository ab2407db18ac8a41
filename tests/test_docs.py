"""The documentation site builds with `--strict` (no broken link or reference), and its pages
render in a headless browser: the index and an executed notebook page have their title, a figure
and no console error. The screenshots are kept under `.pytest_cache/docs/` to look at."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from _browser import browser, find_browser, serve, visit

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK = "01_bearing.ipynb"  # executed at build time here (all nine take ~10 min on 2 cores)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    mkdocs = Path(sys.executable).with_name("mkdocs")
    if not mkdocs.exists():
        mkdocs = shutil.which("mkdocs")
    assert mkdocs, "mkdocs is not installed (it comes with the test extra)"
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, ROTORJAX_DOCS_EXECUTE_ONLY=NOTEBOOK, NO_MKDOCS_2_WARNING="1")
    proc = subprocess.run(
        [str(mkdocs), "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    return out


@pytest.mark.slow
def test_site_builds_with_every_page(site):
    for page in (
        "index.html",
        "getting-started/index.html",
        "model-files/index.html",
        "design/index.html",
        "validation/index.html",
        "benchmarks/index.html",
        "cli/index.html",
        "api/index.html",
        "notebooks/01_bearing/index.html",
        "notebooks/07_envelope/index.html",
    ):
        assert (site / page).is_file(), page
    # The model-file reference is generated from the schema: every key is on the page.
    from rotorjax import model

    text = (site / "model-files/index.html").read_text()
    for tables in model.schema().values():
        for keys in tables.values():
            for key in keys:
                assert f"<code>{key}</code>" in text, key
    assert "rotorjax.analysis.hopf" in (site / "api/index.html").read_text()


@pytest.mark.slow
def test_pages_render_in_a_browser(site):
    binary = find_browser()
    if binary is None:
        pytest.skip("no Chromium on this machine (Debian: apt-get install chromium-headless-shell)")
    shots = ROOT / ".pytest_cache" / "docs"
    shots.mkdir(parents=True, exist_ok=True)
    with serve(site) as base, browser(binary) as devtools:
        index = visit(devtools, f"{base}/index.html", shots / "index.png")
        nb = visit(devtools, f"{base}/notebooks/01_bearing/", shots / "notebook_01.png")
    assert index["title"].startswith("rotorjax"), index["title"]
    assert index["errors"] == [], index["errors"]
    assert nb["errors"] == [], nb["errors"]
    assert "bearing" in nb["title"].lower(), nb["title"]
    # A figure the notebook drew when the site was built: a PNG output, loaded and non-empty.
    figures = [i for i in nb["images"] if i["src"].startswith("data:image/png") and i["w"] > 100]
    assert figures, nb["images"]
