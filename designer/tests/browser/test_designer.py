"""The designer in a real browser: Debian's chromium driven by Python playwright.

Playwright is used through its own CDP connection to the system chromium
(executable_path=/usr/bin/chromium): it needs no browser download (never `playwright
install`) and its auto-waiting keeps the test free of sleeps. scripts/browser-test runs it.
"""

import json
import os
import re
import statistics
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


def nyquist_geometry(page):
    """The drawn Nyquist panel: plot rectangle, the curve's bounding box (SVG user units) and
    the critical point's centre."""
    return page.evaluate(
        """() => {
            const svg = document.getElementById('nyquist');
            const bg = svg.querySelector('rect.plot-bg');
            const c = document.getElementById('nyquist-curve').getBBox();
            const m = document.getElementById('nyquist-critical');
            return {
                plot: {x: +bg.getAttribute('x'), y: +bg.getAttribute('y'),
                       w: +bg.getAttribute('width'), h: +bg.getAttribute('height')},
                curve: {x: c.x, y: c.y, w: c.width, h: c.height},
                critical: {x: +m.getAttribute('cx'), y: +m.getAttribute('cy')},
                window: JSON.parse(svg.dataset.window),
                d: document.getElementById('nyquist-curve').getAttribute('d').length,
            };
        }"""
    )


def assert_curve_in_view(g):
    p, c, m = g["plot"], g["curve"], g["critical"]
    eps = 1.0
    assert g["d"] > 100, g  # a drawn path, not an empty one
    assert p["x"] - eps <= c["x"] and c["x"] + c["w"] <= p["x"] + p["w"] + eps, g
    assert p["y"] - eps <= c["y"] and c["y"] + c["h"] <= p["y"] + p["h"] + eps, g
    # Scaled to the curve: it spans most of the plot in one direction at least.
    assert c["w"] >= 0.5 * p["w"] or c["h"] >= 0.25 * p["h"], g
    assert p["x"] < m["x"] < p["x"] + p["w"] and p["y"] < m["y"] < p["y"] + p["h"], g


# Latency as the user feels it: performance.now() around fetch (request start to response
# end, body read), for the paper's static loop; sequential, then one request every 60 ms as a
# user typing gains does (overlapping when slow). The body is the page's own designBody()
# (nyquist_key included), so the server sends what the page would get.
LATENCY_JS = """async ([n, every]) => {
  const one = async (k) => {
    state.k = k;
    const body = designBody();
    const t0 = performance.now();
    const r = await fetch('/api/evaluate', {method: 'POST',
      headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
    const text = await r.text();
    const ms = performance.now() - t0;
    const v = r.ok ? JSON.parse(text) : null;
    return {ms, bytes: text.length, ok: r.ok && v.verdict !== null, timing: r.headers.get('server-timing')};
  };
  const seqv = [];
  for (let i = 0; i < n; i++) seqv.push(await one(600 + 3 * i));
  const typing = [], pending = [];
  for (let i = 0; i < n; i++) {
    pending.push(one(600 + 3 * i).then((x) => typing.push(x)));
    await new Promise((ok) => setTimeout(ok, every));
  }
  await Promise.all(pending);
  // The floor: the same round trip for a 40-byte answer computed by nothing.
  const floor = [];
  for (let i = 0; i < n; i++) {
    const t0 = performance.now();
    const r = await fetch('/api/config');
    await r.text();
    floor.push({ms: performance.now() - t0, bytes: 0, ok: r.ok, timing: null});
  }
  return {sequential: seqv, typing, floor};
}"""


def summary(xs):
    ms = sorted(x["ms"] for x in xs)
    q = lambda p: ms[min(len(ms) - 1, max(0, int(round(p * len(ms))) - 1))]
    return {"p50": statistics.median(ms), "p95": q(0.95), "max": ms[-1],
            "bytes": statistics.median(x["bytes"] for x in xs)}


def analyze_json(plant):
    out = subprocess.run([BIN, "analyze", plant, "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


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
    # (ki, kd) panel; tune applies a design the verdict calls stable.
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


def test_new_plant_reseeds_the_gain_and_nyquist_shows_the_curve(server, browser_context):
    page = browser_context.new_page()
    page.goto(server)
    idle(page)
    page.fill("#k-num", "700")
    idle(page)
    assert page.locator("#plant-note").is_hidden()
    # 2/(3s − 1)e^(−0.8s): stabilising set 0.5 < k < 2.635 leaves k = 700 outside; k goes to
    # the best gain `delaystab analyze` reports (the same library, another front end).
    plant = "2/(3*s-1)*exp(-0.8*s)"
    best = analyze_json(plant)["best_gain"]["k"]
    page.fill("#plant", plant)
    idle(page)
    note = page.locator("#plant-note")
    assert note.is_visible() and note.get_attribute("data-kind") == "reseeded"
    assert "best gain" in note.inner_text() and "700" in note.inner_text()
    assert abs(float(page.input_value("#k-num")) - best) < 1e-9 * best
    assert page.locator("#verdict").get_attribute("data-stable") == "true"
    g = nyquist_geometry(page)
    assert_curve_in_view(g)
    assert g["window"]["x"][0] < -1 < g["window"]["x"][1]
    shot(page, "7-reseeded-nyquist")
    # The zoom toggle: a window around −1, and back.
    page.click("#nyquist-zoom")
    z = nyquist_geometry(page)
    assert z["window"] == {"x": [-3, 1], "y": [-2, 2]}
    assert page.locator("#nyquist").get_attribute("data-zoom") == "true"
    shot(page, "8-nyquist-zoom")
    page.click("#nyquist-zoom")
    assert nyquist_geometry(page)["window"] == g["window"]

    # A large gain on the paper's plant (unstable, curve far out): still the whole curve.
    page.fill("#plant", CSTR)
    idle(page)
    # k = 0.9 is outside 533 < k < 927: re-seeded to the paper plant's best gain.
    assert page.locator("#plant-note").get_attribute("data-kind") == "reseeded"
    assert abs(float(page.input_value("#k-num")) - analyze_json(CSTR)["best_gain"]["k"]) < 1e-6
    page.fill("#k-num", "5000")
    idle(page)
    assert page.locator("#verdict").get_attribute("data-stable") == "false"
    assert_curve_in_view(nyquist_geometry(page))

    # No static gain stabilises 1/(s − 1)e^(−2s) (Lemma 1: τ ≥ 1/a): k is kept, and said.
    page.fill("#plant", "1/(s-1)*exp(-2*s)")
    idle(page)
    note = page.locator("#plant-note")
    assert note.get_attribute("data-kind") == "unstabilisable"
    assert "no static gain stabilises this plant" in note.inner_text()
    assert page.input_value("#k-num") == "5000"
    shot(page, "9-unstabilisable")
    page.close()


def test_undecided_answer_shows_no_verdict(server, browser_context):
    """An answer with an undecided part (here the server's own answer with its verdict taken
    away, as the engine returns when the library cannot certify) shows the reason in place of
    a verdict."""
    page = browser_context.new_page()

    def undecide(route):
        resp = route.fetch()
        body = resp.json()
        body["verdict"] = None
        body["undecided"] = [{"part": "spectrum", "reason": "numerical failure: roots not certified: test"}]
        route.fulfill(response=resp, body=json.dumps(body))

    page.route("**/api/evaluate", undecide)
    page.goto(server)
    idle(page)
    v = page.locator("#verdict")
    assert v.get_attribute("data-stable") == "undecided"
    assert "UNDECIDED" in v.inner_text() and "not certified" in v.inner_text()
    assert "STABLE" not in v.inner_text().replace("UNDECIDED", "")
    shot(page, "10-undecided")
    page.close()


def test_latency_as_the_user_feels_it(server, browser_context, capsys):
    """Prints p50/p95 of POST /api/evaluate from the browser (BENCHMARKS.md); fails only on
    functional errors, never on time."""
    page = browser_context.new_page()
    page.goto(server)
    idle(page)
    page.evaluate(LATENCY_JS, [10, 60])  # warm-up
    r = page.evaluate(LATENCY_JS, [100, 60])
    for name in ("sequential", "typing", "floor"):
        xs = r[name]
        assert all(x["ok"] for x in xs), [x for x in xs if not x["ok"]][:3]
        s = summary(xs)
        with capsys.disabled():
            print(f"\nlatency {name} (100 requests{', one every 60 ms' if name == 'typing' else ', GET /api/config' if name == 'floor' else ''}): "
                  f"p50 {s['p50']:.1f} ms, p95 {s['p95']:.1f} ms, max {s['max']:.1f} ms, "
                  f"answer {s['bytes'] / 1024:.1f} KB; server {xs[len(xs) // 2]['timing']}")
    page.close()
