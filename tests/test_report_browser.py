"""The HTML report in a real browser (issue 20): headless Chromium (Debian's `chromium`, which
scripts/test.sh installs) loads index.html and a probe script checks that there are no console
errors or uncaught exceptions, that every image has loaded (naturalWidth > 0), that the tables
are real HTML tables (thead/th header, tbody rows), and that the page is usable at 1280 and
800 px: nothing wider than the window (no sideways scrolling of the page; a wide table may
scroll inside its own box, `.table-wrap`, which must fit the window) and text not smaller than
10 px. A screenshot at each width is kept in build/test-artifacts/.

No extra Python package: the probe is injected into a copy of the page, writes its findings as
JSON into the DOM, and `chromium --headless --dump-dom` returns that DOM. Where Chromium is not
installed (and cannot be), the test is skipped with a message saying so; it never passes
without having run the browser.

All three HTML reports are covered, each built once by a short, cheap run: `coilspring report`
(linear and chain, coarse mesh, 4 s sweep), `coilspring ride` (linear spring model, 2 s at
120 km/h) and `coilspring study` (3 variants of the chain in this process). Each report has
its own least number of images and tables, from what its writer always puts on the page.
"""
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import coilspring.cli as cli

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "build" / "test-artifacts"

PROBE = r"""
<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push('error: ' + (e.message || e.target && e.target.src)), true);
window.addEventListener('unhandledrejection', e => window.__errors.push('rejection: ' + e.reason));
for (const k of ['error', 'warn']) {
  const f = console[k].bind(console);
  console[k] = (...a) => { window.__errors.push(k + ': ' + a.join(' ')); f(...a); };
}
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const tables = [...document.querySelectorAll('table')];
  const small = [...document.querySelectorAll('p, td, th, li, h1, h2, h3')]
      .filter(e => e.textContent.trim() && parseFloat(getComputedStyle(e).fontSize) < 10).length;
  const cw = document.documentElement.clientWidth;
  // Inside a box that scrolls sideways on its own (the report's .table-wrap) and fits the
  // window, an element may be wider than the window: it is reached by that box's scrollbar.
  const inScrollBox = e => {
    for (let a = e.parentElement; a && a !== document.body; a = a.parentElement) {
      const o = getComputedStyle(a).overflowX;
      if (o === 'auto' || o === 'scroll') return a.getBoundingClientRect().right <= cw + 1;
    }
    return false;
  };
  const beyond = [...document.querySelectorAll('body *')].filter(e => e.getBoundingClientRect().right > cw + 1);
  const wide = beyond.filter(e => !inScrollBox(e))
      .map(e => e.tagName + (e.className ? '.' + e.className : '')).slice(0, 5);
  const scrolling_tables = tables.filter(t => t.getBoundingClientRect().right > cw + 1).length;
  const result = {
    width: window.innerWidth,
    scroll_width: document.documentElement.scrollWidth,
    client_width: document.documentElement.clientWidth,
    images: imgs.length,
    broken_images: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt || i.src.slice(0, 40)),
    images_wider_than_window: imgs.filter(i => i.getBoundingClientRect().width > document.documentElement.clientWidth + 1).length,
    tables: tables.length,
    tables_with_header: tables.filter(t => t.querySelector('thead th') || t.querySelector('tr th')).length,
    tables_with_rows: tables.filter(t => t.querySelectorAll('tr').length >= 2).length,
    pseudo_tables: [...document.querySelectorAll('pre')].filter(p => /\|.*\|/.test(p.textContent)).length,
    small_text: small,
    wide_elements: wide,
    scrolling_tables: scrolling_tables,
    errors: window.__errors,
  };
  const pre = document.createElement('pre');
  pre.id = 'coilspring-probe';
  pre.textContent = JSON.stringify(result);
  document.body.appendChild(pre);
});
</script>
"""


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def run_browser(page: Path, width: int, screenshot: Path):
    """(probe result, stderr) for the page at this window width; saves a screenshot."""
    exe = chromium()
    common = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--hide-scrollbars",
              "--allow-file-access-from-files", f"--window-size={width},1000", "--virtual-time-budget=5000"]
    dom = subprocess.run(common + ["--enable-logging=stderr", "--v=0", "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=120)
    subprocess.run(common + [f"--screenshot={screenshot}", page.as_uri()], capture_output=True, timeout=120)
    m = re.search(r'<pre id="coilspring-probe">(.*?)</pre>', dom.stdout, re.S)
    assert m, f"the probe did not run; chromium said: {dom.stderr[-2000:]}"
    text = m.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
    return json.loads(text), dom.stderr


def build_report(folder: Path) -> Path:
    code = cli.main(["report", "--models", "linear,chain", "--mesh", "coarse", "--sweep-duration", "4",
                     "--out", str(folder), "--quiet"])
    assert code == 0
    return folder / "index.html"


def build_ride(folder: Path) -> Path:
    code = cli.main(["ride", "--models", "linear", "--duration", "2", "--speed", "120", "--out", str(folder), "--quiet"])
    assert code == 0
    return folder / "index.html"


def build_study(folder: Path) -> Path:
    code = cli.main(["study", "--vary", "active_coils=3.6,3.7,3.8", "--models", "chain", "--workers", "0",
                     "--quiet", "--out", str(folder)])
    assert code == 0
    return folder / "index.html"


#: builder, least images, least tables. report: figures and tables of every model section;
#: ride: 3 time histories, one stress chart per model, 3-4 spectra; tables of runs, fatigue and
#: frequencies; study: the scatter matrix (2 or more variants ran), tables of the varied fields
#: and the sensitivities.
REPORTS = {"report": (build_report, 3, 3), "ride": (build_ride, 7, 3), "study": (build_study, 1, 2)}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """Each report built once (for both widths)."""
    cache = {}

    def get(kind):
        if kind not in cache:
            cache[kind] = REPORTS[kind][0](tmp_path_factory.mktemp(kind) / kind)
        return cache[kind]

    return get


@pytest.fixture(scope="module")
def browser():
    exe = chromium()
    if exe is None:
        pytest.skip("Chromium is not installed and could not be installed here (scripts/test.sh tries "
                    "`apt-get install chromium`): the HTML report was NOT checked in a browser")
    return exe


@pytest.mark.parametrize("kind", sorted(REPORTS))
@pytest.mark.parametrize("width", [1280, 800])
def test_report_in_headless_chromium(browser, built, kind, width):
    index = built(kind)
    _, least_images, least_tables = REPORTS[kind]
    probed = index.with_name(f"probe-{width}.html")
    html = index.read_text(encoding="utf-8")
    probed.write_text(html.replace("<head>", "<head>" + PROBE, 1) if "<head>" in html else PROBE + html,
                      encoding="utf-8")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTIFACTS / f"{kind}-{width}px.png"
    result, log = run_browser(probed, width, shot)
    console = [line for line in log.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert result["errors"] == [] and console == [], (result["errors"], console)
    assert result["images"] >= least_images and result["broken_images"] == [], result
    assert result["images_wider_than_window"] == 0, result
    assert result["tables"] >= least_tables and result["tables_with_header"] == result["tables"], result
    assert result["tables_with_rows"] == result["tables"] and result["pseudo_tables"] == 0, result
    assert result["scroll_width"] <= result["client_width"] + 1, result  # no sideways scrolling
    assert result["wide_elements"] == [], result
    assert result["small_text"] == 0, result
    assert shot.is_file() and shot.stat().st_size > 10_000
