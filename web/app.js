// The ehsteer VT page: plain JavaScript, no libraries, no network but its own server.
// Reads the view from /api/events (Server-Sent Events), draws it, and sends start / stop as
// POST /api/autosteer with the access token taken from the URL's #token=... fragment.
"use strict";

const STALE_MS = 1000;         // no event for this long: the page says it is not live
const CHART_SPAN_S = 30;       // strip chart: the last 30 s of bus time
const TRACK_STEP_M = 0.25;

const token = new URLSearchParams(location.hash.slice(1)).get("token") || "";
let view = null;
let lastEventMs = 0;
let connected = false;
let chart = [];                // [t_s, target_deg, steered_deg]
let path = [];                 // [[east_m, north_m], ...]
let track = [];
let postNote = "";

const $ = (id) => document.getElementById(id);

// ---- formatting: every number with its unit, "—" when unknown ----------------------------
function fmt(v, digits, unit) {
  if (v === null || v === undefined || !isFinite(v)) return "\u2014";
  return v.toFixed(digits) + (unit ? "\u2009" + unit : "");
}
const FORMATS = {
  speed_kmh: (v) => [fmt(v, 2), "km/h"],
  steered_deg: (v) => [fmt(v, 2), "\u00b0"],
  target_deg: (v) => [fmt(v, 2), "\u00b0"],
  heading_deg: (v) => [fmt(v, 1), "\u00b0"],
  latitude_deg: (v) => [fmt(v, 7), "\u00b0" + (v >= 0 ? "N" : "S")],
  longitude_deg: (v) => [fmt(v, 7), "\u00b0" + (v >= 0 ? "E" : "W")],
  cross_track_m: (v) => [fmt(v === null ? null : v * 100, 1), "cm"],
  setpoint: (v) => [fmt(v, 0), "/250"],
};

function setValue(el, reading, key) {
  const [text, unit] = FORMATS[key](reading ? reading.value : null);
  el.textContent = text;
  if (text !== "\u2014") {
    const u = document.createElement("span");
    u.className = "unit";
    u.textContent = unit;
    el.appendChild(u);
  }
  el.classList.toggle("stale", !!reading && reading.value !== null && !reading.fresh);
}

// ---- tabs ---------------------------------------------------------------------------------
function showTab(name) {
  document.querySelectorAll(".tab").forEach((b) => b.classList.toggle("active", b.dataset.tab === name));
  document.querySelectorAll(".page").forEach((p) => p.classList.toggle("active", p.id === "page-" + name));
  draw();
}
document.querySelectorAll("[data-tab]").forEach((b) => b.addEventListener("click", () => showTab(b.dataset.tab)));

// ---- start / stop -------------------------------------------------------------------------
async function autosteer(on) {
  postNote = on ? "sending start\u2026" : "sending stop\u2026";
  render();
  try {
    const r = await fetch("/api/autosteer", {
      method: "POST",
      headers: { "Content-Type": "application/json", "X-VT-Token": token },
      body: JSON.stringify({ on: on }),
    });
    const body = await r.json().catch(() => ({}));
    postNote = r.ok ? "" : (body.error || ("refused: HTTP " + r.status));
  } catch (e) {
    postNote = "not sent: connection to the VT lost";
  }
  render();
}
$("btn-start").addEventListener("click", () => autosteer(true));
$("btn-stop").addEventListener("click", () => autosteer(false));

// ---- live data ----------------------------------------------------------------------------
function live() { return connected && view !== null && performance.now() - lastEventMs < STALE_MS; }

function onView(v) {
  const newSession = view === null || v.t_s < view.t_s;
  view = v;
  lastEventMs = performance.now();
  const t = v.t_s;
  chart.push([t, v.values.target_deg.fresh ? v.values.target_deg.value : null,
              v.values.steered_deg.fresh ? v.values.steered_deg.value : null]);
  while (chart.length && chart[0][0] < t - CHART_SPAN_S) chart.shift();
  const e = v.values.east_m, n = v.values.north_m;
  if (e.value !== null && n.value !== null) {
    const last = track[track.length - 1];
    if (!last || Math.hypot(e.value - last[0], n.value - last[1]) >= TRACK_STEP_M) track.push([e.value, n.value]);
  }
  if (newSession) loadHistory();
  render();
}

async function loadHistory() {
  try {
    const [c, p, tr] = await Promise.all(["/api/chart", "/api/path", "/api/track"].map((u) => fetch(u).then((r) => r.json())));
    const t0 = view ? view.t_s : 0;
    chart = c.samples.map((s) => [t0 + s[0], s[1], s[2]]).concat(chart.filter((s) => s[0] > t0));
    path = p;
    track = tr;
    draw();
  } catch (e) { /* the next event retries */ }
}

function connect() {
  const es = new EventSource("/api/events");
  es.onopen = () => { connected = true; render(); };
  es.onmessage = (m) => { connected = true; onView(JSON.parse(m.data)); };
  es.onerror = () => { connected = false; render(); };  // EventSource reconnects by itself
}

// ---- rendering ----------------------------------------------------------------------------
function render() {
  const ok = live();
  const status = $("status");
  if (!ok) {
    status.className = "state-lost";
    $("state-badge").textContent = connected ? "STALE" : "NO LINK";
    const age = view ? ((performance.now() - lastEventMs) / 1000).toFixed(1) : "\u2014";
    $("state-reason").textContent = connected ? "no data from the VT for " + age + " s: values are old"
                                              : "connection to the VT lost: reconnecting";
    $("conn").textContent = "NOT LIVE";
    $("conn").className = "conn-bad";
    $("overlay").classList.remove("hidden");
    $("overlay-title").textContent = connected ? "STALE DATA" : "CONNECTION LOST";
    $("overlay-text").textContent = "This display is not live: its values are old. With no display connected for 2 s the VT switches auto-steer off."
      + (view ? " Last state: " + view.state.state.toUpperCase() + "." : "");
  } else {
    $("overlay").classList.add("hidden");
    status.className = "state-" + view.state.state;
    $("state-badge").textContent = view.state.state.toUpperCase();
    $("state-reason").textContent = view.state.reason;
    $("conn").textContent = "LIVE";
    $("conn").className = "conn-ok";
  }
  const startOk = ok && view.state.can_engage && !view.vt.switch_on;
  $("btn-start").disabled = !startOk;
  let note = postNote;
  if (!note && view) {
    if (!ok) note = "start disabled: the display is not live";
    else if (!view.state.can_engage) note = "start disabled: " + view.state.cannot_engage;
    else if (view.vt.switch_on) note = "auto-steer switch is ON";
    else note = "auto-steer switch is off";
  }
  $("engage-note").textContent = note;
  if (!view) return;
  const v = view.values;
  document.querySelectorAll("[data-key]").forEach((el) => setValue(el, v[el.dataset.key], el.dataset.key));
  $("steered-src").textContent = view.steered_from_curvature ? "from 44032 curvature" : "0x105";
  const s = view.source || {};
  $("v-rtk").textContent = s.rtk ? s.rtk : "n/a";
  $("v-load1").textContent = fmt(view.bus.ch1_load_pct, 1, "%");
  $("v-load2").textContent = view.bus.ch2_load_pct === null ? "not heard" : fmt(view.bus.ch2_load_pct, 1, "%");
  $("v-switch").textContent = view.vt.switch_on ? "ON" : "OFF";
  const ecu = view.ecu;
  $("n-ecu").textContent = ecu.heard ? "heard " + fmt(ecu.age_s, 2, "s") + " ago" : "not heard";
  $("n-ready").textContent = ecu.readiness;
  $("n-limit").textContent = ecu.limit + " (" + ecu.limit_code + ")";
  $("n-exit").textContent = ecu.exit + " (" + ecu.exit_code + ")" + (ecu.reset_requested ? ", reset requested" : "");
  $("n-vt").textContent = "address 0x" + view.vt.address.toString(16).toUpperCase() + " " + view.vt.claim
    + ", " + view.vt.switch_frames_sent + " switch frames sent";
  $("n-frames").textContent = "ch1 " + view.bus.frames_ch1 + ", ch2 " + view.bus.frames_ch2 + ", malformed " + view.bus.malformed;
  const src = s.mode === "live"
    ? "twin live: " + s.scenario + ", " + fmt(s.sim_time_s, 1, "s") + " simulated at " + fmt(s.achieved_speed, 1, "\u00d7") + " real time, " + s.twin
    : "bus: " + (s.can1 || "") + (s.can2 ? ", " + s.can2 : "");
  $("n-source").textContent = src;
  $("source-line").textContent = src + (s.rtk ? " \u2022 GNSS fix " + s.rtk + " (" + s.rtk_source + ")" : "");
  draw();
}

function draw() {
  if (document.querySelector("#page-steer.active")) drawChart();
  if (document.querySelector("#page-pos.active")) drawMap();
}

function drawChart() {
  const c = $("chart"), g = c.getContext("2d");
  const w = c.width, h = c.height, left = 44, right = 8, top = 6, bottom = 20;
  g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
  const t1 = view ? view.t_s : 0, t0 = t1 - CHART_SPAN_S;
  let lim = 5;
  for (const s of chart) for (const y of [s[1], s[2]]) if (y !== null && Math.abs(y) > lim) lim = Math.abs(y);
  lim = Math.ceil(lim / 5) * 5;
  const X = (t) => left + (t - t0) / CHART_SPAN_S * (w - left - right);
  const Y = (d) => top + (lim - d) / (2 * lim) * (h - top - bottom);
  g.strokeStyle = "#999"; g.lineWidth = 1; g.font = "bold 13px sans-serif"; g.fillStyle = "#000";
  for (const d of [-lim, 0, lim]) {
    g.beginPath(); g.moveTo(left, Y(d)); g.lineTo(w - right, Y(d)); g.stroke();
    g.fillText((d > 0 ? "+" : "") + d + "\u00b0", 2, Y(d) + 5);
  }
  for (let k = 0; k < 30; k += 10) g.fillText("\u2212" + (30 - k) + " s", X(t0 + k) - 14, h - 4);
  g.fillText("now", w - right - 28, h - 4);
  for (const [i, colour] of [[1, "#0047ff"], [2, "#d00000"]]) {
    g.strokeStyle = colour; g.lineWidth = 3; g.beginPath();
    let pen = false;
    for (const s of chart) {
      if (s[i] === null || s[0] < t0) { pen = false; continue; }
      if (pen) g.lineTo(X(s[0]), Y(s[i])); else g.moveTo(X(s[0]), Y(s[i]));
      pen = true;
    }
    g.stroke();
  }
}

function drawMap() {
  const c = $("map"), g = c.getContext("2d"), w = c.width, h = c.height, pad = 14;
  g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
  const pts = path.concat(track);
  const here = view && view.values.east_m.value !== null ? [view.values.east_m.value, view.values.north_m.value] : null;
  if (here) pts.push(here);
  g.fillStyle = "#000"; g.font = "bold 14px sans-serif";
  if (!pts.length) { g.fillText("no position yet", 20, h / 2); return; }
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
  const span = Math.max(x1 - x0, y1 - y0, 20);
  const k = Math.min(w - 2 * pad, h - 2 * pad - 20) / span;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const X = (x) => w / 2 + (x - cx) * k, Y = (y) => (h - 20) / 2 - (y - cy) * k;
  const line = (p, colour, width, dash) => {
    if (p.length < 2) return;
    g.strokeStyle = colour; g.lineWidth = width; g.setLineDash(dash); g.beginPath();
    g.moveTo(X(p[0][0]), Y(p[0][1]));
    for (const q of p) g.lineTo(X(q[0]), Y(q[1]));
    g.stroke(); g.setLineDash([]);
  };
  line(path, "#0047ff", 3, [8, 5]);
  line(track, "#d00000", 3, []);
  if (here && view.values.heading_deg.value !== null) {
    const a = view.values.heading_deg.value * Math.PI / 180;  // clockwise from north
    g.save(); g.translate(X(here[0]), Y(here[1])); g.rotate(a);
    g.fillStyle = "#000"; g.beginPath(); g.moveTo(0, -12); g.lineTo(8, 9); g.lineTo(-8, 9); g.closePath(); g.fill();
    g.restore();
  }
  const bar = Math.pow(10, Math.floor(Math.log10(span / 3)));
  g.fillStyle = "#000"; g.fillRect(pad, h - 12, bar * k, 5);
  g.fillText(bar + " m", pad + bar * k + 6, h - 6);
  g.fillStyle = "#0047ff"; g.fillText(path.length ? "path" : "no path known", w - 150, h - 6);
  g.fillStyle = "#d00000"; g.fillText("driven", w - 60, h - 6);
}

setInterval(render, 200);  // staleness is judged even when no event arrives
connect();
render();
