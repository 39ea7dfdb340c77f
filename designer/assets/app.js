// delaystab designer: the page. It holds no numerics: it sends the design to the server,
// which computes every number with the library, and draws the JSON it gets back.
"use strict";

const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";

// ---- state --------------------------------------------------------------------------------

const PAPER = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)";
const state = {
  form: "expression",
  plant: PAPER,
  ctl: "static",
  k: 600,
  poles: [], // [{re, im}]
  that: null, // τ̂ (null: the plant's delay)
  tau: null, // true delay (null: the plant's delay)
  kp: 108, ki: 0.3, kd: 0.8,
  horizon: null,
  dist: -2,
};
let view = null; // the plant's cached view from /api/plant
let evaluation = null;
let robust = null; // the delay range and scan margins (/api/robustness), after each answer
let robustPending = 0;
let seq = 0; // last request sent
let applied = 0; // last answer drawn
let plantSeq = 0;
let nyqCurve = null; // the unit-gain Nyquist curve {key, points} (sent once per plant and delay)
let respGrid = null; // the response's time grid and reference {key, t, r} (sent once per horizon)
let nyqZoom = false; // the Nyquist window: the whole curve, or around −1
let fromUrlK = false; // k came with a shared link: kept on the first plant load
let timer = null;
let ptimer = null;

const num = (x) => (typeof x === "number" ? x : x === "inf" ? Infinity : x === "-inf" ? -Infinity : NaN);
const fmt = (x, d = 4) => {
  x = num(x);
  if (!isFinite(x)) return x > 0 ? "∞" : x < 0 ? "−∞" : "—";
  const a = Math.abs(x);
  let s = a !== 0 && (a < 1e-3 || a >= 1e5) ? x.toExponential(d - 1) : x.toPrecision(d);
  if (s.includes(".") && !s.includes("e")) s = s.replace(/0+$/, "").replace(/\.$/, "");
  return s.replace("-", "−");
};

// ---- URL ----------------------------------------------------------------------------------

function readUrl() {
  const q = new URLSearchParams(location.search);
  const f = (k) => (q.has(k) && q.get(k) !== "" && isFinite(+q.get(k)) ? +q.get(k) : null);
  if (q.has("form")) state.form = q.get("form");
  if (q.has("plant")) state.plant = q.get("plant");
  if (q.has("ctl")) state.ctl = q.get("ctl");
  for (const k of ["k", "kp", "ki", "kd", "dist"]) if (f(k) !== null) state[k] = f(k);
  state.that = f("that");
  state.tau = f("tau");
  state.horizon = f("T");
  if (q.has("poles")) {
    state.poles = q.get("poles").split(",").filter((s) => s).map((s) => {
      const [re, im] = s.split(":");
      return { re: +re, im: im ? +im : 0 };
    });
  }
  return q.has("plant");
}

function writeUrl() {
  const q = new URLSearchParams();
  q.set("form", state.form);
  q.set("plant", state.plant);
  q.set("ctl", state.ctl);
  q.set("k", state.k);
  if (state.poles.length) q.set("poles", state.poles.map((p) => (p.im ? `${p.re}:${p.im}` : `${p.re}`)).join(","));
  if (state.that !== null) q.set("that", state.that);
  if (state.tau !== null) q.set("tau", state.tau);
  q.set("kp", state.kp); q.set("ki", state.ki); q.set("kd", state.kd);
  if (state.horizon !== null) q.set("T", state.horizon);
  q.set("dist", state.dist);
  history.replaceState(null, "", "?" + q.toString());
}

// ---- requests -----------------------------------------------------------------------------

async function post(path, body) {
  const r = await fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  let data;
  try { data = await r.json(); } catch { data = { error: `HTTP ${r.status}`, field: "design" }; }
  return { ok: r.ok, status: r.status, data };
}

function designBody() {
  const hasPred = state.ctl === "predictor" || state.ctl === "pid_predictor";
  const hasPid = state.ctl === "pid" || state.ctl === "pid_predictor";
  return {
    plant: { form: state.form, text: state.plant },
    controller: {
      kind: state.ctl,
      gain: state.k,
      poles: hasPred ? state.poles : [],
      model_delay: hasPred ? state.that : null,
      pid: hasPid ? { kp: state.kp, ki: state.ki, kd: state.kd } : null,
    },
    delay: state.tau,
    horizon: state.horizon,
    disturbance: state.dist,
    seq: ++seq,
    nyquist_key: nyqCurve ? nyqCurve.key : null,
    grid_key: respGrid ? respGrid.key : null,
  };
}

function schedule(delay = 25) {
  writeUrl();
  clearTimeout(timer);
  timer = setTimeout(() => { timer = null; evaluate(); }, delay);
}

async function evaluate() {
  if (!view) return;
  const body = designBody();
  const mine = body.seq;
  document.body.dataset.pending = String(mine);
  const r = await post("/api/evaluate", body);
  if (mine < applied || mine !== seq) return; // a newer request is out: drop this answer
  applied = mine;
  document.body.dataset.pending = "";
  if (!r.ok) {
    showParamError(r.data);
    document.body.dataset.applied = String(mine);
    return;
  }
  showParamError(null);
  evaluation = r.data;
  const n = evaluation.nyquist;
  if (n && n.unit_points) nyqCurve = { key: n.key, points: n.unit_points };
  const rs = evaluation.response;
  if (rs && rs.t) respGrid = { key: rs.grid_key, t: rs.t, r: rs.r };
  robust = null;
  drawAll();
  document.body.dataset.applied = String(mine);
  robustPending = mine;
  // The scans are slower: ask only once the design has been still for a moment.
  await new Promise((ok) => setTimeout(ok, 150));
  if (mine !== applied || mine !== seq) return; // the design moved on
  const rb = await post("/api/robustness", body);
  if (mine !== applied || mine !== seq) return; // the design moved on: drop it
  robustPending = 0;
  if (rb.ok) { robust = rb.data; drawVerdict(); colourTrack($("tau-range"), robust.delay_intervals); }
}

let plantLoading = false;
// For tests: true when no request is scheduled or in flight and the last answer is drawn.
window.designerIdle = () => timer === null && ptimer === null && !plantLoading && applied === seq &&
  (robustPending === 0 || robustPending !== seq);

async function loadPlant() {
  const mine = ++plantSeq;
  plantLoading = true;
  try { await loadPlantInner(mine); } finally { if (mine === plantSeq) plantLoading = false; }
}

async function loadPlantInner(mine) {
  writeUrl();
  $("plant-info").textContent = "computing the exact gain set and the (τ, k) chart…";
  const r = await post("/api/plant", { form: state.form, text: state.plant });
  if (mine !== plantSeq) return;
  if (!r.ok) {
    view = null;
    showPlantError(r.data);
    $("plant-info").textContent = "";
    $("verdict").textContent = "—";
    $("verdict").dataset.stable = "";
    $("verdict").className = "";
    $("panels").classList.add("stale");
    return;
  }
  showPlantError(null);
  const first = !view || view.summary.order !== r.data.summary.order;
  const initial = !view && fromUrlK;
  view = r.data;
  reseedGain(initial);
  if (first && state.poles.length !== view.summary.order) state.poles = view.default_poles.map((p) => ({ ...p }));
  const gs = view.stabilizing_gains.map((i) => `${fmt(i.lo, 7)} < k < ${fmt(i.hi, 7)}`).join(" ∪ ");
  $("plant-info").textContent = `G(s) = ${view.pretty}   ·   exact stabilising gains: ${gs || "none"}` +
    (view.confirmed ? " (confirmed spectrally)" : "");
  buildParams();
  drawChart();
  schedule(0);
}

// A new plant whose stabilising set leaves k outside: k goes to the plant's best gain (the
// library's, in the plant view), said inline; an unstabilisable plant keeps k.
function reseedGain(initial) {
  const note = $("plant-note");
  note.textContent = "";
  note.hidden = true;
  const inside = view.stabilizing_gains.some((i) => num(i.lo) < state.k && state.k < num(i.hi));
  if (initial || inside) return;
  note.hidden = false;
  if (!view.stabilizable || !view.best_gain) {
    note.dataset.kind = "unstabilisable";
    note.textContent = `no static gain stabilises this plant (k kept at ${fmt(state.k, 6)})`;
    return;
  }
  const old = state.k;
  state.k = view.best_gain.k;
  note.dataset.kind = "reseeded";
  note.textContent = `k = ${fmt(old, 6)} is outside this plant's stabilising set: k set to its best gain ` +
    `${fmt(state.k, 6)} (spectral abscissa ${fmt(view.best_gain.spectral_abscissa, 4)})`;
}

// ---- errors -------------------------------------------------------------------------------

function showPlantError(e) {
  const box = $("plant-error");
  if (!e) { box.hidden = true; $("plant").classList.remove("bad"); return; }
  box.hidden = false;
  $("plant").classList.add("bad");
  $("plant-message").textContent = e.error;
  const echo = $("plant-echo");
  echo.textContent = "";
  if (typeof e.position === "number") {
    const t = [...state.plant];
    const p = Math.min(e.position, t.length);
    echo.append(t.slice(0, p).join(""));
    const mark = document.createElement("mark");
    mark.textContent = p < t.length ? t[p] : " ";
    echo.append(mark, t.slice(p + 1).join(""), "\n" + " ".repeat(p) + "^");
    box.dataset.position = String(e.position);
  } else {
    echo.textContent = state.plant;
    delete box.dataset.position;
  }
}

function showParamError(e) {
  const box = $("param-error");
  document.querySelectorAll(".param.bad").forEach((x) => x.classList.remove("bad"));
  if (!e) { box.hidden = true; return; }
  box.hidden = false;
  box.textContent = `${e.field}: ${e.error}`;
  box.dataset.field = e.field;
  document.querySelectorAll(`.param[data-field="${e.field}"]`).forEach((x) => x.classList.add("bad"));
  $("verdict").textContent = "—";
  $("verdict").dataset.stable = "";
  $("verdict").className = "";
  $("panels").classList.add("stale");
}

// ---- parameters ---------------------------------------------------------------------------

// A slider with a number box; `get`/`set` read and write the state.
function param(id, label, field, lo, hi, get, set) {
  const row = document.createElement("div");
  row.className = "param";
  row.dataset.field = field;
  const l = document.createElement("label");
  l.textContent = label;
  l.htmlFor = id + "-num";
  const range = document.createElement("input");
  range.type = "range";
  range.id = id + "-range";
  range.min = lo; range.max = hi;
  range.step = "any";
  const box = document.createElement("input");
  box.type = "number";
  box.id = id + "-num";
  box.step = "any";
  const v = get();
  range.value = v; box.value = v;
  range.addEventListener("input", () => { box.value = range.value; set(+range.value); schedule(); });
  box.addEventListener("input", () => {
    if (box.value === "" || !isFinite(+box.value)) return;
    set(+box.value);
    if (+box.value < +range.min) range.min = box.value;
    if (+box.value > +range.max) range.max = box.value;
    range.value = box.value;
    schedule();
  });
  row.append(l, range, box);
  return row;
}

function buildParams() {
  const p = $("params");
  p.textContent = "";
  if (!view) return;
  const g = view.gain_window, dw = view.delay_window;
  const tau0 = view.summary.delay;
  const hasPred = state.ctl === "predictor" || state.ctl === "pid_predictor";
  const hasPid = state.ctl === "pid" || state.ctl === "pid_predictor";
  if (state.ctl !== "pid") {
    p.append(param("k", hasPred ? "injection gain k" : "gain k", "gain", num(g.lo), num(g.hi),
      () => state.k, (v) => (state.k = v)));
  }
  if (hasPred) {
    state.poles.forEach((pole, i) => {
      p.append(param(`pole${i}`, `pole ${i + 1} (re)`, "poles", -20, 0, () => pole.re, (v) => (pole.re = v)));
      p.append(param(`pole${i}im`, `pole ${i + 1} (im)`, "poles", -20, 20, () => pole.im, (v) => (pole.im = v)));
    });
    p.append(param("that", "model delay τ̂", "model_delay", 0, num(dw.hi),
      () => (state.that ?? tau0), (v) => (state.that = v)));
  }
  if (hasPid) {
    p.append(param("kp", "PID kp", "pid", 0, 1500, () => state.kp, (v) => (state.kp = v)));
    p.append(param("ki", "PID ki", "pid", 0, 50, () => state.ki, (v) => (state.ki = v)));
    p.append(param("kd", "PID kd", "pid", 0, 50, () => state.kd, (v) => (state.kd = v)));
  }
  p.append(param("tau", "true delay τ", "delay", 0, num(dw.hi), () => (state.tau ?? tau0), (v) => (state.tau = v)));
  p.append(param("dist", "disturbance step", "disturbance", -10, 10, () => state.dist, (v) => (state.dist = v)));
  p.append(param("T", "horizon", "horizon", 0.1, 200, () => state.horizon ?? view.default_horizon, (v) => (state.horizon = v)));
}

// Colours a slider's track: green where `intervals` (JSON {lo, hi}) hold, red elsewhere.
function colourTrack(range, intervals) {
  if (!range) return;
  const lo = +range.min, hi = +range.max;
  const stops = [];
  const pct = (x) => (100 * (Math.min(Math.max(x, lo), hi) - lo)) / (hi - lo);
  let last = 0;
  for (const iv of intervals) {
    const a = pct(num(iv.lo)), b = pct(num(iv.hi));
    if (b <= a) continue;
    stops.push(`var(--bad) ${last}%`, `var(--bad) ${a}%`, `var(--good) ${a}%`, `var(--good) ${b}%`);
    last = b;
  }
  stops.push(`var(--bad) ${last}%`, "var(--bad) 100%");
  range.style.background = `linear-gradient(to right, ${stops.join(", ")})`;
  range.dataset.intervals = JSON.stringify(intervals);
}

// ---- drawing ------------------------------------------------------------------------------

function el(name, attrs, parent) {
  const e = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.append(e);
  return e;
}

function ticks(a, b, n = 5) {
  const span = b - a;
  if (!(span > 0) || !isFinite(span)) return [a];
  const step0 = span / n, mag = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => span / s <= n) || 10 * mag;
  const out = [];
  for (let t = Math.ceil(a / step) * step; t <= b + 1e-9 * span; t += step) out.push(Math.abs(t) < 1e-12 * span ? 0 : t);
  return out;
}

const tickLabel = (t) => (Math.abs(t) >= 1e-3 && Math.abs(t) < 1e6 ? String(+t.toPrecision(6)) : fmt(t, 3)).replace("-", "−");

// A frame with axes; returns the mapping functions.
function frame(svg, xr, yr, xlabel, ylabel) {
  svg.textContent = "";
  const W = 420, H = 320, L = 56, R = 12, T = 12, B = 40;
  const X = (x) => L + ((x - xr[0]) / (xr[1] - xr[0])) * (W - L - R);
  const Y = (y) => H - B - ((y - yr[0]) / (yr[1] - yr[0])) * (H - T - B);
  el("rect", { x: L, y: T, width: W - L - R, height: H - T - B, class: "plot-bg" }, svg);
  for (const t of ticks(xr[0], xr[1])) {
    el("line", { x1: X(t), x2: X(t), y1: T, y2: H - B, class: "grid" }, svg);
    el("text", { x: X(t), y: H - B + 14, class: "tick", "text-anchor": "middle" }, svg).textContent = tickLabel(t);
  }
  for (const t of ticks(yr[0], yr[1])) {
    el("line", { x1: L, x2: W - R, y1: Y(t), y2: Y(t), class: "grid" }, svg);
    el("text", { x: L - 4, y: Y(t) + 4, class: "tick", "text-anchor": "end" }, svg).textContent = tickLabel(t);
  }
  el("text", { x: (L + W - R) / 2, y: H - 6, class: "label", "text-anchor": "middle" }, svg).textContent = xlabel;
  el("text", { x: 12, y: (T + H - B) / 2, class: "label", "text-anchor": "middle",
    transform: `rotate(-90 12 ${(T + H - B) / 2})` }, svg).textContent = ylabel;
  const clip = "c" + svg.id;
  const defs = el("defs", {}, svg);
  const cp = el("clipPath", { id: clip }, defs);
  el("rect", { x: L, y: T, width: W - L - R, height: H - T - B }, cp);
  const g = el("g", { "clip-path": `url(#${clip})` }, svg);
  return { X, Y, g, L, R, T, B, W, H };
}

function polyline(f, xs, ys, cls) {
  let d = "";
  let pen = false;
  for (let i = 0; i < xs.length; i++) {
    const x = f.X(xs[i]), y = f.Y(ys[i]);
    if (!isFinite(x) || !isFinite(y) || Math.abs(y) > 1e6 || Math.abs(x) > 1e6) { pen = false; continue; }
    d += (pen ? "L" : "M") + x.toFixed(1) + " " + y.toFixed(1);
    pen = true;
  }
  return el("path", { d, class: cls }, f.g);
}

function legend(svg, f, items) {
  items.forEach(([cls, text], i) => {
    const y = f.T + 14 + 14 * i, x = f.W - f.R - 150;
    el("line", { x1: x, x2: x + 18, y1: y - 4, y2: y - 4, class: cls }, svg);
    el("text", { x: x + 22, y, class: "tick" }, svg).textContent = text;
  });
}

function extent(vals, pad = 0.08) {
  let a = Infinity, b = -Infinity;
  for (const v of vals) if (isFinite(v)) { a = Math.min(a, v); b = Math.max(b, v); }
  if (!isFinite(a)) return [-1, 1];
  if (a === b) { a -= 1; b += 1; }
  const p = (b - a) * pad;
  return [a - p, b + p];
}

// The Nyquist window: the whole curve (both ω signs) with −1 and 0 in view, or a zoom
// around −1. A curve running off to infinity (an integrator) is fitted on its finite part:
// points beyond 10³ times the median modulus are left out of the fit.
function nyquistWindow(re, im) {
  if (nyqZoom) return [[-3, 1], [-2, 2]];
  const mods = re.map((x, i) => Math.hypot(x, im[i])).filter(isFinite).sort((a, b) => a - b);
  const cap = 1e3 * Math.max(1, mods.length ? mods[Math.floor(mods.length / 2)] : 1);
  const keep = (i) => Math.hypot(re[i], im[i]) <= cap;
  const rs = re.filter((x, i) => keep(i)).concat([-1, 0]);
  const is = im.filter((x, i) => keep(i)).flatMap((v) => [v, -v]).concat([0]);
  let xr = extent(rs, 0.06), yr = extent(is, 0.06);
  // Keep −1 visibly inside: at least a tenth of the window around it.
  const span = Math.max(xr[1] - xr[0], yr[1] - yr[0]);
  xr = [Math.min(xr[0], -1 - 0.05 * span), Math.max(xr[1], -1 + 0.05 * span)];
  return [xr, yr];
}

function drawNyquist() {
  const svg = $("nyquist");
  const n = evaluation.nyquist;
  $("nyquist-zoom").hidden = !n;
  if (!n || !nyqCurve || nyqCurve.key !== n.key) {
    svg.textContent = "";
    delete svg.dataset.window;
    el("text", { x: 210, y: 160, "text-anchor": "middle", class: "note" }, svg).textContent = n ?
      "Nyquist: curve missing" : "Nyquist: loops with a static gain k only (the PID's L(jω) is not in the library)";
    return;
  }
  // The loop's curve is k times the plant's unit-gain curve.
  const re = nyqCurve.points.map((p) => n.k * p[0]), im = nyqCurve.points.map((p) => n.k * p[1]);
  const [xr, yr] = nyquistWindow(re, im);
  const f = frame(svg, xr, yr, "Re L(jω)", "Im L(jω)");
  polyline(f, re, im.map((v) => -v), "mirror");
  polyline(f, re, im, "curve").id = "nyquist-curve";
  el("circle", { cx: f.X(-1), cy: f.Y(0), r: 4, class: "critical", id: "nyquist-critical" }, f.g);
  legend(svg, f, [["curve", n.basis === "injection" ? `k·G e^(−τ̂s), k=${fmt(n.k)}` : `k·G e^(−τs), k=${fmt(n.k)}`], ["mirror", "ω < 0"]]);
  svg.dataset.window = JSON.stringify({ x: xr, y: yr });
  svg.dataset.zoom = String(nyqZoom);
  $("nyquist-zoom").textContent = nyqZoom ? "whole curve" : "zoom around −1";
}

function drawRoots() {
  const svg = $("roots");
  const rs = evaluation.roots;
  if (!rs.length) {
    svg.textContent = "";
    svg.dataset.rightmost = "";
    el("text", { x: 210, y: 160, "text-anchor": "middle", class: "note" }, svg).textContent = "no certified roots";
    return;
  }
  const xr = extent(rs.map((r) => r.re).concat([0, 0.5]), 0.15);
  const yr = extent(rs.map((r) => r.im).concat(rs.map((r) => -r.im)), 0.15);
  const f = frame(svg, xr, yr, "Re s", "Im s");
  el("rect", { x: f.X(0), y: f.T, width: Math.max(0, f.W - f.R - f.X(0)), height: f.H - f.T - f.B, class: "rhp" }, f.g);
  el("line", { x1: f.X(0), x2: f.X(0), y1: f.T, y2: f.H - f.B, class: "axis" }, f.g);
  for (const r of rs) el("circle", { cx: f.X(r.re), cy: f.Y(r.im), r: 4.5, class: r.re > 0 ? "root bad" : "root" }, f.g);
  const right = Math.max(...rs.map((r) => r.re));
  svg.dataset.rightmost = String(right);
  el("text", { x: f.L + 6, y: f.T + 14, class: "tick" }, svg).textContent = `rightmost Re s = ${fmt(right, 5)}`;
}

function drawResponse() {
  const svg = $("response");
  const resp = evaluation.response;
  const grid = resp && respGrid && respGrid.key === resp.grid_key ? respGrid : null;
  if (!resp || !grid) {
    svg.textContent = "";
    el("text", { x: 210, y: 160, "text-anchor": "middle", class: "note" }, svg).textContent =
      "no response: " + (evaluation.response_error || (resp ? "time grid missing" : "the integrator failed"));
    return;
  }
  const r = { ...resp, t: grid.t, r: grid.r };
  const ys = r.y.concat(r.r).concat(r.y_hat || []);
  let yr = extent(ys);
  // An unstable response grows without bound: keep the window readable.
  yr = [Math.max(yr[0], -10), Math.min(yr[1], 10)];
  if (!(yr[1] > yr[0])) yr = [-1, 2];
  const f = frame(svg, [0, r.t[r.t.length - 1]], yr, "t", "y");
  polyline(f, r.t, r.r, "ref");
  if (r.y_hat) polyline(f, r.t, r.y_hat, "yhat");
  polyline(f, r.t, r.y, "curve");
  if (r.disturbance_at !== null) {
    el("line", { x1: f.X(r.disturbance_at), x2: f.X(r.disturbance_at), y1: f.T, y2: f.H - f.B, class: "dist" }, f.g);
  }
  const items = [["curve", "y"], ["ref", "r"]];
  if (r.y_hat) items.push(["yhat", "ŷ (predictor)"]);
  legend(svg, f, items);
}

let chartFrame = null;
function drawChart() {
  const svg = $("chart");
  if (state.ctl === "pid") {
    svg.textContent = "";
    $("chart-title").textContent = "(τ, k) stability chart";
    el("text", { x: 210, y: 160, "text-anchor": "middle", class: "note" }, svg).textContent =
      "no static gain in this loop: see the (ki, kd) region";
    chartFrame = null;
    return;
  }
  $("chart-title").textContent = "(τ, k) stability chart";
  if (!view) return;
  const c = view.chart;
  const xr = [num(c.tau_range.lo), num(c.tau_range.hi)], yr = [num(c.k_range.lo), num(c.k_range.hi)];
  const f = frame(svg, xr, yr, "delay τ", "gain k");
  const dx = (xr[1] - xr[0]) / c.nx, dy = (yr[1] - yr[0]) / c.ny;
  for (let i = 0; i < c.nx; i++) {
    let j = 0;
    while (j < c.ny) {
      if (c.stable[j * c.nx + i] !== "1") { j++; continue; }
      let j2 = j;
      while (j2 < c.ny && c.stable[j2 * c.nx + i] === "1") j2++;
      const x0 = f.X(xr[0] + i * dx), x1 = f.X(xr[0] + (i + 1) * dx);
      const y0 = f.Y(yr[0] + j2 * dy), y1 = f.Y(yr[0] + j * dy);
      el("rect", { x: x0, y: y0, width: x1 - x0 + 0.3, height: y1 - y0, class: "stable-cell" }, f.g);
      j = j2;
    }
  }
  for (const b of c.boundaries) polyline(f, b.map((p) => p[0]), b.map((p) => p[1]), "boundary");
  if (c.paper_tau_bound !== null) {
    const x = f.X(c.paper_tau_bound);
    el("line", { x1: x, x2: x, y1: f.T, y2: f.H - f.B, class: "dist" }, f.g);
  }
  chartFrame = f;
  el("g", { id: "chart-point" }, f.g);
}

function drawChartPoint() {
  if (!chartFrame) return;
  const g = $("chart-point");
  if (!g) return;
  g.textContent = "";
  const p = evaluation.chart_point;
  if (!p) return;
  const ok = evaluation.verdict && evaluation.verdict.stable;
  el("circle", { cx: chartFrame.X(p[0]), cy: chartFrame.Y(p[1]), r: 5, class: ok ? "point" : "point bad" }, g);
}

// The exact (ki, kd) set at the design's kp (server: design::pid_region) and the current point.
function drawPidRegion() {
  const fig = $("pid-figure"), svg = $("pidregion");
  const p = evaluation.pid_region;
  fig.hidden = !p;
  if (!p) return;
  $("pid-title").textContent = `(ki, kd) region at kp = ${fmt(state.kp)}`;
  if (!p.available) {
    svg.textContent = "";
    el("text", { x: 210, y: 160, "text-anchor": "middle", class: "note" }, svg).textContent = p.message;
    return;
  }
  const r = p.region;
  const f = frame(svg, [r.window.x.lo, r.window.x.hi], [r.window.y.lo, r.window.y.hi], "ki", "kd");
  for (const reg of r.regions) {
    const pts = reg.boundary.map((q) => `${f.X(q[0])},${f.Y(q[1])}`).join(" ");
    el("polygon", { points: pts, class: reg.stable ? "stable-cell region" : "region" }, f.g);
  }
  const ok = p.point_stable === true;
  el("circle", { cx: f.X(p.point[0]), cy: f.Y(p.point[1]), r: 5, class: ok ? "point" : "point bad", id: "pid-point" }, f.g);
  svg.dataset.pointStable = String(p.point_stable);
}

function drawVerdict() {
  const v = evaluation.verdict;
  const box = $("verdict");
  if (!v) {
    // Undecided: the reason in place of a verdict.
    box.textContent = "UNDECIDED  ·  " + evaluation.undecided.map((u) => `${u.part.replace("_", " ")}: ${u.reason}`).join("  ·  ");
    box.dataset.stable = "undecided";
    box.dataset.abscissa = "";
    box.className = "undecided";
    return;
  }
  const m = (robust && robust.margins) ||
    { gain_margin: null, gain_margin_db: null, phase_margin_deg: null, delay_margin: null, ms: null, basis: "pending" };
  const parts = [
    v.stable ? "STABLE" : "UNSTABLE",
    `spectral abscissa ${fmt(v.spectral_abscissa, 5)}`,
  ];
  if (m.basis === "pending") parts.push("margins …");
  else if (m.gain_margin) parts.push(`gain margin ×${fmt(m.gain_margin.lo)} … ×${fmt(m.gain_margin.hi)}` +
    (m.gain_margin_db ? ` (${fmt(m.gain_margin_db.lo, 3)} … ${fmt(m.gain_margin_db.hi, 3)} dB)` : ""));
  else parts.push("gain margin —");
  if (m.basis !== "pending") {
    if (m.phase_margin_deg !== null) parts.push(`phase margin ${fmt(m.phase_margin_deg, 3)}° at ω = ${fmt(m.omega, 3)}`);
    else if (m.basis !== "static_loop") parts.push("phase margin — (static loops)");
    parts.push(m.delay_margin === null ? "delay margin —" : `delay margin ${fmt(m.delay_margin)}`);
    if (m.ms !== null && m.ms !== undefined) parts.push(`Ms ${fmt(m.ms, 4)}`);
  }
  if (robust) {
    const dr = robust.delay_range;
    parts.push(dr ? `true delay tolerated: ${fmt(dr.lo)} ≤ τ ≤ ${fmt(dr.hi)}` : "unstable at this true delay");
  }
  if (evaluation.feedback_gain) parts.push(`F = [${evaluation.feedback_gain.map((x) => fmt(x, 5)).join(", ")}], N̄ = ${fmt(evaluation.reference_gain, 5)}`);
  box.textContent = parts.join("  ·  ");
  box.dataset.stable = String(v.stable);
  box.dataset.abscissa = String(v.spectral_abscissa);
  box.className = v.stable ? "good" : "bad";
}

function drawAll() {
  $("panels").classList.remove("stale");
  drawVerdict();
  drawNyquist();
  drawRoots();
  drawResponse();
  drawChartPoint();
  drawPidRegion();
  colourTrack($("k-range"), evaluation.gain_set);
}

// ---- buttons ------------------------------------------------------------------------------

function download(name, text, type) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.textContent = name;
  return a;
}

function say(text, links) {
  const o = $("output");
  o.textContent = text;
  for (const l of links || []) { o.append(" "); o.append(l); }
}

async function onExport() {
  const r = await post("/api/export", designBody());
  if (!r.ok) return showParamError(r.data);
  const a = download("designer.toml", r.data.toml, "application/toml");
  say("scenario: ", [a]);
  const pre = document.createElement("pre");
  pre.id = "toml";
  pre.textContent = r.data.toml;
  $("output").append(pre);
  a.click();
}

async function onCopy() {
  const r = await post("/api/export", designBody());
  if (!r.ok) return showParamError(r.data);
  const cmd = r.data.cli;
  let copied = false;
  try { await navigator.clipboard.writeText(cmd); copied = true; } catch { copied = false; }
  say(copied ? "copied: " : "command: ");
  const code = document.createElement("code");
  code.id = "cli";
  code.textContent = cmd;
  $("output").append(code);
}

async function onDownload() {
  say("drawing the figures with the library's plot module…");
  const r = await post("/api/figures", designBody());
  if (!r.ok) return showParamError(r.data);
  const links = r.data.files.map((f) => download(f.name, f.content, f.name.endsWith(".svg") ? "image/svg+xml" : "text/csv"));
  say("figures and data:", links);
  for (const a of links) a.click();
}

async function onTune() {
  const objective = $("objective").value;
  say(`tuning (${objective}) over the exact stabilising set…`);
  const r = await post("/api/tune", { design: designBody(), objective });
  if (!r.ok) return showParamError(r.data);
  const t = r.data.tuning, c = t.controller;
  if ("kp" in c) { state.kp = c.kp; state.ki = c.ki; state.kd = c.kd; }
  else if ("poles" in c) { state.k = c.k; state.poles = c.poles.map((re) => ({ re, im: 0 })); }
  else state.k = c.k;
  buildParams();
  schedule(0);
  const what = "kp" in c ? `kp = ${fmt(c.kp)}, ki = ${fmt(c.ki)}, kd = ${fmt(c.kd)}` :
    "poles" in c ? `k = ${fmt(c.k)}, poles ${c.poles.map((x) => fmt(x)).join(", ")}` : `k = ${fmt(c.k)}`;
  say(`tuned (${t.objective} = ${fmt(t.value, 5)}): ${what}; spectral abscissa ${fmt(t.spectral_abscissa, 5)}, Ms ${fmt(t.margins && t.margins.ms ? t.margins.ms.value : null, 4)}`);
}

// ---- start --------------------------------------------------------------------------------

function syncInputs() {
  $("form").value = state.form;
  $("plant").value = state.plant;
  document.querySelectorAll('input[name="ctl"]').forEach((r) => (r.checked = r.value === state.ctl));
}

async function start() {
  const fromUrl = readUrl();
  fromUrlK = fromUrl && new URLSearchParams(location.search).has("k");
  if (!fromUrl) {
    try {
      const c = await (await fetch("/api/config")).json();
      if (c.plant) { state.form = c.plant.form; state.plant = c.plant.text; }
    } catch { /* defaults */ }
  }
  syncInputs();
  $("plant").addEventListener("input", () => {
    state.plant = $("plant").value;
    clearTimeout(ptimer);
    ptimer = setTimeout(() => { ptimer = null; loadPlant(); }, 250);
  });
  $("form").addEventListener("change", () => {
    state.form = $("form").value;
    if (state.form === "third_order" && !/^[\d.,\s+-e]+$/.test(state.plant)) state.plant = "0.0646,1.1772,0.97,5.4,0.25";
    if (state.form === "first_order" && !/^[\d.,\s+-e]+$/.test(state.plant)) state.plant = "1,1,0.5";
    $("plant").value = state.plant;
    state.tau = null; state.that = null;
    loadPlant();
  });
  document.querySelectorAll('input[name="ctl"]').forEach((r) => r.addEventListener("change", () => {
    state.ctl = r.value;
    buildParams();
    drawChart();
    schedule(0);
  }));
  $("export").addEventListener("click", onExport);
  $("copy").addEventListener("click", onCopy);
  $("download").addEventListener("click", onDownload);
  $("tune").addEventListener("click", onTune);
  $("nyquist-zoom").addEventListener("click", () => { nyqZoom = !nyqZoom; if (evaluation) drawNyquist(); });
  loadPlant();
}

document.addEventListener("DOMContentLoaded", start);
