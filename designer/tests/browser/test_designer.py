"""The designer in a real browser: Debian's chromium driven by Python playwright.

Playwright is used through its own CDP connection to the system chromium
(executable_path=/usr/bin/chromium): it needs no browser download (never `playwright
install`) and its auto-waiting keeps the test free of sleeps. scripts/browser-test runs it.
"""

import os
import re
import subprocess
import tempfile
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[3]
BIN = os.environ.get("DELAYSTAB_BIN", str(ROOT / "target" / "release" / "delaystab"))
SHOTS = Path(os.environ.get("DESIGNER_SCREENSHOTS", ROOT / "target" / "browser-screenshots"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
CSTR = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)"


@pytest.fixture(scope="module")
def server():
    proc = subprocess.Popen(
        [BIN, "designer", "--no-open", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()
    m = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
    assert m, f"no URL printed: {line!r} {proc.stderr.read() if proc.poll() is not None else ''}"
    yield m.group(1)
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="module")
def browser_context():
    with tempfile.TemporaryDirectory(prefix="designer-chromium-") as profile, sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            headless=True,
            viewport={"width": 1280, "height": 900},
            # The page's CSP forbids eval; playwright's wait_for_function needs it.
            bypass_csp=True,
            args=[
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
        )
        yield ctx
        ctx.close()


def idle(page):
    page.wait_for_function("window.designerIdle && window.designerIdle()", timeout=60_000)


def verdict(page):
    v = page.locator("#verdict")
    return v.get_attribute("data-stable"), float(page.locator("#roots").get_attribute("data-rightmost"))


def shot(page, name):
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / f"{name}.png"), full_page=True)


def drag_gain(page, values):
    """Moves the gain slider through `values` as a drag does: one input event per step."""
    page.evaluate(
        """async (vals) => {
            const r = document.getElementById('k-range');
            for (const v of vals) {
                if (v > +r.max) r.max = v;
                r.value = v;
                r.dispatchEvent(new Event('input', {bubbles: true}));
                await new Promise((ok) => setTimeout(ok, 8));
            }
        }""",
        values,
    )


def test_designer_in_chromium(server, browser_context):
    page = browser_context.new_page()
    foreign = []
    page.on("request", lambda r: None if r.url.startswith(server) else foreign.append(r.url))
    page.goto(server)
    idle(page)

    # The paper's plant, typed.
    page.fill("#plant", "")
    page.type("#plant", CSTR, delay=2)
    idle(page)
    assert page.locator("#plant-error").is_hidden()
    assert "533.2" in page.locator("#plant-info").inner_text()

    page.fill("#k-num", "600")
    idle(page)
    stable, right600 = verdict(page)
    assert stable == "true"
    assert right600 < 0
    shot(page, "1-k600-stable")

    # A drag 600 → 1000: the page must end on k = 1000, not on a stale answer.
    drag_gain(page, list(range(600, 1001, 20)))
    idle(page)
    stable, right1000 = verdict(page)
    assert stable == "false"
    assert right1000 > 0 > right600
    assert page.input_value("#k-num") == "1000"
    assert "k=1000" in page.locator("#nyquist").inner_html()
    shot(page, "2-k1000-unstable")

    drag_gain(page, list(range(1000, 599, -20)))
    idle(page)
    stable, back = verdict(page)
    assert stable == "true"
    assert abs(back - right600) < 1e-9
    # The gain track is coloured by the exact set.
    intervals = page.locator("#k-range").get_attribute("data-intervals")
    assert "533.2" in intervals and "926.6" in intervals

    # A bad plant: the parse error inline, at its position.
    page.fill("#plant", "0.0646/((s-1.1772")
    idle(page)
    err = page.locator("#plant-error")
    assert err.is_visible()
    assert "parse error at position" in page.locator("#plant-message").inner_text()
    assert err.get_attribute("data-position") is not None
    shot(page, "3-bad-plant")

    # Back to the paper's plant with the predictor–controller; then the shared link.
    page.fill("#plant", CSTR)
    idle(page)
    page.check('input[value="predictor"]')
    idle(page)
    page.fill("#k-num", "650")
    idle(page)
    url = page.url
    text = page.locator("#verdict").inner_text()
    assert "F = [" in text
    shot(page, "4-predictor")

    other = browser_context.new_page()
    other.goto(url)
    idle(other)
    assert other.locator("#verdict").inner_text() == text
    assert other.input_value("#k-num") == "650"
    assert other.locator('input[value="predictor"]').is_checked()
    assert other.input_value("#plant") == CSTR
    shot(other, "5-shared-url")
    other.close()

    # The PID around the predictor: the paper's 108/0.3/0.8 lies in a stable region of the
    # (ki, kd) panel (issue 10); tune applies a design the verdict calls stable.
    page.check('input[value="pid_predictor"]')
    idle(page)
    page.wait_for_selector("#pid-point")
    assert page.locator("#pidregion").get_attribute("data-point-stable") == "true"
    assert page.locator("#pidregion polygon.stable-cell").count() >= 1
    shot(page, "6-pid-region")
    page.click("#tune")
    page.wait_for_function("document.getElementById('output').textContent.startsWith('tuned')", timeout=60000)
    idle(page)
    assert page.locator("#verdict").get_attribute("data-stable") == "true"
    page.check('input[value="pid"]')
    idle(page)
    page.wait_for_selector("#pid-point")
    page.check('input[value="static"]')
    idle(page)
    page.click("#copy")
    page.wait_for_selector("#cli")
    assert page.locator("#cli").inner_text().startswith("delaystab margins ")
    with page.expect_download() as dl:
        page.click("#export")
    assert dl.value.suggested_filename == "designer.toml"
    page.wait_for_selector("#toml")
    assert "[controller]" in page.locator("#toml").inner_text()

    assert not foreign, f"requests left the designer: {foreign}"
    page.close()
