"""The interactive views (cdpr show/workspace --html) in a real headless browser: the page loads
offline without console errors and draws the robot's cables. Needs Debian's `chromium`; outside
CI the test skips when it is absent, in CI (CI=true) it fails."""

import json
import os
import re
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("plotly")

BROWSER = next((b for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)

# Injected at the top of a copy of the page: records uncaught errors and console.error calls.
RECORDER = """<script>
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message)); });
var __error = console.error;
console.error = function () { window.__errors.push(Array.prototype.join.call(arguments, ' ')); __error.apply(console, arguments); };
window.addEventListener('load', function () {
  setTimeout(function () { document.documentElement.dataset.cdprErrors = JSON.stringify(window.__errors); }, 500);
});
</script>"""


def browser():
    if BROWSER is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is not installed (CI installs it from .ci/run)")
        pytest.skip("no chromium on this machine (apt-get install chromium): the page is not checked in a browser")
    return BROWSER


def load(page, tmp_path):
    """The page's DOM after it ran in headless chromium, with no network, and its console lines."""
    html = page.read_text()
    assert not re.search(r"<script[^>]+src=", html), "the page loads a script from elsewhere"
    checked = tmp_path / f"checked_{page.name}"
    checked.write_text(html.replace("<head>", "<head>" + RECORDER, 1))
    out = subprocess.run(
        [browser(), "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--no-proxy-server", "--proxy-server=127.0.0.1:9", "--enable-logging=stderr", "--v=0",
         "--virtual-time-budget=15000", "--dump-dom", checked.as_uri()],
        capture_output=True, text=True, timeout=180)
    assert out.returncode == 0, out.stderr[-2000:]
    console = [line for line in out.stderr.splitlines() if "CONSOLE" in line]
    return out.stdout, console


def attribute(dom, name):
    m = re.search(rf'data-{name}="([^"]*)"', dom)
    assert m, f"data-{name} is not in the page: plotly did not finish"
    return json.loads(m.group(1).replace("&quot;", '"')) if m.group(1).startswith(("[", "&quot;", "{")) \
        else m.group(1)


def check_page(page, tmp_path, n_cables):
    dom, console = load(page, tmp_path)
    errors = attribute(dom, "cdpr-errors")
    assert errors == [], errors
    assert not [line for line in console if "Uncaught" in line or "Error" in line], console
    traces = attribute(dom, "cdpr-traces")
    assert [t for t in traces if t.startswith("cable ")] == [f"cable {k}" for k in range(n_cables)]
    assert attribute(dom, "cdpr-rendered") == "true"
    return traces


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "cdpr", *map(str, args)], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def test_show_html_draws_the_cables(tmp_path):
    out = run("show", "seed_spatial:reflective", "--html", "view.html", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    page = tmp_path / "view.html"
    assert "interactive view written to view.html" in out.stderr
    traces = check_page(page, tmp_path, 8)
    assert {"frame pulleys", "platform pulleys", "platform"} <= set(traces)


def test_planar_show_html_draws_the_cables(tmp_path):
    out = run("show", "seed_planar", "--html", "planar.html", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    check_page(tmp_path / "planar.html", tmp_path, 2)


def test_workspace_html_draws_the_grid_and_the_cables(tmp_path):
    out = run("workspace", "seed_spatial", "--resolution", "0.05", "--html", "ws.html", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    traces = check_page(tmp_path / "ws.html", tmp_path, 8)
    assert traces[0] == "wrench-feasible"


def test_a_broken_page_is_caught(tmp_path):
    """The check itself: a page that throws fails it (so a passing page means something)."""
    page = tmp_path / "broken.html"
    page.write_text("<html><head></head><body><script>throw new Error('bad page');</script></body></html>")
    dom, _ = load(page, tmp_path)
    assert attribute(dom, "cdpr-errors") == ["Uncaught Error: bad page"]
