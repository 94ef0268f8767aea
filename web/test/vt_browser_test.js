// Browser test of the VT (docs/vt.md, "Tests"): Debian's Chromium, headless, driven by
// playwright-core, against the real ehsteer binary.
//   1. `ehsteer live` on Test 1 (EHPV) started 1 m beside the path: the page's speed, angles and
//      position update; start -> the bus shows auto-steer engaged (VT switch 00 00 01,
//      Guidance Machine Status ready, valve commanded) and the cross-track error falls;
//      stop -> disengaged (switch 00 00 00, valve blocked); the candump log has both frames;
//      the server killed -> the page says the connection is lost.
//   2. `ehsteer ecu` + `ehsteer plant` + `ehsteer vt` over the UDP bus: start engages, then the
//      ECU process is killed and the page shows the fault.
// Screenshots of each tab go to $SHOT_DIR. Exit 77 (ctest: skipped) only when Chromium cannot
// start, with the reason printed.
"use strict";

const { spawn, execFileSync } = require("child_process");
const fs = require("fs");
const os = require("os");
const path = require("path");

const EHSTEER = process.env.EHSTEER;
const SHOT_DIR = process.env.SHOT_DIR || path.join(os.tmpdir(), "ehsteer-vt-screens");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";
const SPEED = 8;                 // simulated seconds per wall second in part 1
const XTE_START_M = 1.0;         // initial lateral offset of the tractor (field.initial_lateral_m)
const XTE_CONVERGED_M = 0.15;    // "the tracking error falls": below this after start
const DEADLINE_MS = 100000;      // the whole test, hard stop

let failures = 0;
let passed = 0;
const children = [];

function log(msg) { console.log(msg); }
function check(ok, what) {
  if (ok) { passed++; log("ok   " + what); } else { failures++; log("FAIL " + what); }
  return ok;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function start(args, name) {
  const p = spawn(EHSTEER, args, { stdio: ["ignore", "pipe", "pipe"] });
  p.out = "";
  p.stdout.on("data", (d) => { p.out += d.toString(); });
  p.stderr.on("data", (d) => { p.out += d.toString(); });
  p.name = name;
  p.exited = new Promise((r) => p.on("exit", (code, sig) => r({ code, sig })));
  children.push(p);
  return p;
}

async function waitFor(what, fn, timeoutMs, stepMs = 100) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeoutMs) {
    try { last = await fn(); if (last) return last; } catch (e) { last = e.message; }
    await sleep(stepMs);
  }
  throw new Error("timed out waiting for " + what + (last !== undefined ? " (last: " + JSON.stringify(last) + ")" : ""));
}

async function urlOf(proc) {
  const m = await waitFor(proc.name + " to print its URL", () => /VT page: (http:\S+)/.exec(proc.out), 20000);
  return m[1];
}

async function state(base) {
  const r = await fetch(base + "/api/state");
  if (!r.ok) throw new Error("HTTP " + r.status);
  return r.json();
}

function num(text) {
  const m = /[-+]?\d+(\.\d+)?/.exec((text || "").replace("\u2212", "-"));
  return m ? parseFloat(m[0]) : NaN;
}

async function shot(page, tab, file) {
  await page.click("#tab-" + tab);
  await sleep(250);
  fs.mkdirSync(SHOT_DIR, { recursive: true });
  await page.screenshot({ path: path.join(SHOT_DIR, file) });
  log("     screenshot " + path.join(SHOT_DIR, file));
}

async function launch() {
  const { chromium } = require("playwright-core");
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "ehsteer-vt-chromium-"));
  try {
    return await chromium.launchPersistentContext(profile, {
      executablePath: CHROMIUM,
      headless: true,
      viewport: { width: 800, height: 480 },
      args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync"],
    });
  } catch (e) {
    log("SKIP: Chromium cannot start (" + CHROMIUM + "): " + e.message.split("\n")[0]);
    process.exit(77);
  }
}

// ---- 1. the twin live --------------------------------------------------------------------
async function partLive(ctx, work, port) {
  const canLog = path.join(work, "live.log");
  const live = start(["live", "scenarios/thesis/path-test1-ehpv.toml", "--speed", String(SPEED),
                      "--listen", "127.0.0.1:" + port, "--set", "field.initial_lateral_m=" + XTE_START_M,
                      "--can-log", canLog, "--duration", "60"], "live");
  const url = await urlOf(live);
  const base = url.split("/#")[0];
  check(/#token=[0-9a-f]{32}$/.test(url), "live prints the page URL with its access token: " + url);
  const page = await ctx.newPage();
  await page.goto(url);

  await waitFor("the page to show STANDBY", async () => (await page.textContent("#state-badge")) === "STANDBY", 15000);
  check(true, "page shows STANDBY before start: " + await page.textContent("#state-reason"));
  check(await page.isDisabled("#btn-start") === false, "start is enabled while the ECU reports ready");

  // Values update: speed is the scenario's 2 km/h; the position moves.
  await page.click("#tab-steer");
  const speed = num(await page.textContent("#v-speed"));
  check(Math.abs(speed - 2.0) < 0.1, "speed (128259) shows 2 km/h: " + await page.textContent("#v-speed"));
  check(/\u00b0/.test(await page.textContent("#v-steered")), "steered angle (0x105) shown in degrees: " + await page.textContent("#v-steered"));
  check(/\u00b0/.test(await page.textContent("#v-target")), "target angle (0x600) shown in degrees: " + await page.textContent("#v-target"));
  await page.click("#tab-pos");
  const lon1 = await page.textContent("#v-lon");
  const heading = num(await page.textContent("#v-heading"));
  await sleep(600);
  const lon2 = await page.textContent("#v-lon");
  check(lon1 !== lon2, "longitude (129025) updates: " + lon1 + " -> " + lon2);
  check(Math.abs(heading - 90) < 10, "heading (127250) about 90 deg (Test 1 starts east): " + heading);
  check(/\u00b0N/.test(await page.textContent("#v-lat")), "latitude shown: " + await page.textContent("#v-lat"));
  const before = await state(base);
  // The driver holds the wheel: nothing corrects the offset (the disturbances make it drift).
  check(Math.abs(before.values.cross_track_m.value) > 0.8 * XTE_START_M,
        "before start nothing steers back to the path: cross-track " + before.values.cross_track_m.value.toFixed(3) + " m");
  check(before.values.setpoint.value === 0, "before start the ECU blocks the valve (set-point 0)");
  await shot(page, "main", "vt-main.png");

  // Start.
  await page.click("#tab-steer");
  await page.click("#btn-start");
  const engaged = await waitFor("auto-steer to engage on the bus", async () => {
    const s = await state(base);
    return s.state.state === "engaged" && s.vt.switch_on && s.ecu.readiness === "ready" && s.target_requested ? s : null;
  }, 5000, 50);
  check(true, "after start: VT switch on, ECU ready, tracker requesting -> " + engaged.state.reason);
  await waitFor("the page to show ENGAGED", async () => (await page.textContent("#state-badge")) === "ENGAGED", 3000);
  check(true, "page shows ENGAGED");
  let maxSetpoint = 0;
  const converged = await waitFor("the cross-track error to fall", async () => {
    const s = await state(base);
    maxSetpoint = Math.max(maxSetpoint, Math.abs(s.values.setpoint.value || 0));
    return Math.abs(s.values.cross_track_m.value) < XTE_CONVERGED_M && s.source.sim_time_s > engaged.source.sim_time_s + 8 ? s : null;
  }, 30000, 100);
  check(maxSetpoint > 0, "the ECU commands the valve while engaged (|set-point| up to " + maxSetpoint + ")");
  check(true, "cross-track error fell from " + engaged.values.cross_track_m.value.toFixed(3) + " m to " +
        converged.values.cross_track_m.value.toFixed(3) + " m in " +
        (converged.source.sim_time_s - engaged.source.sim_time_s).toFixed(1) + " s simulated");
  await shot(page, "steer", "vt-autosteer.png");
  await shot(page, "pos", "vt-position.png");
  await shot(page, "net", "vt-network.png");

  // Stop.
  await page.click("#tab-steer");
  await page.click("#btn-stop");
  const stopped = await waitFor("auto-steer to disengage", async () => {
    const s = await state(base);
    return s.state.state === "standby" && !s.vt.switch_on && s.values.setpoint.value === 0 ? s : null;
  }, 5000, 50);
  check(true, "after stop: switch off, valve blocked (set-point 0), " + stopped.state.reason);
  await sleep(300);
  const later = await state(base);
  check(later.values.setpoint.value === 0 && later.state.state === "standby", "still blocked 0.3 s later");
  await waitFor("the page to show STANDBY", async () => (await page.textContent("#state-badge")) === "STANDBY", 3000);

  // Bad requests from the page's own origin but without the token change nothing.
  const status = await page.evaluate(async () => (await fetch("/api/autosteer", {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ on: true }) })).status);
  check(status === 403, "a start without the token is refused (HTTP " + status + ")");

  // The server goes away: the page must say it is not live.
  live.kill("SIGTERM");
  await live.exited;
  await waitFor("the page to show the lost connection", async () => {
    const b = await page.textContent("#state-badge");
    return (b === "NO LINK" || b === "STALE") && await page.isVisible("#overlay") ? b : null;
  }, 3000);
  check(true, "server stopped: page shows " + await page.textContent("#state-badge") + ", start disabled: " +
        await page.isDisabled("#btn-start"));
  await shot(page, "steer", "vt-lost.png");
  await page.close();

  const dump = fs.readFileSync(canLog, "utf8");
  const on = (dump.match(/can1 0CAD1938#000001\b/g) || []).length;
  const off = (dump.match(/can1 0CAD1938#000000\b/g) || []).length;
  check(on >= 10, "candump log: the thesis's switch frame 0CAD1938#000001 on can1 (" + on + " frames)");
  check(off >= 10, "candump log: 0CAD1938#000000 on can1 (" + off + " frames)");
  check(/can1 0CAC..19#/.test(dump), "candump log: Guidance Machine Status from the ECU 0x19 on can1");
}

// ---- 2. the real processes over the UDP bus ------------------------------------------------
async function partProcesses(ctx, work, port, udp) {
  const S = "scenarios/thesis/path-test2-ehpv.toml";
  const [e1, e2, p1, p2, v1, v2] = [0, 1, 2, 3, 4, 5].map((i) => udp + i);
  // The ECU process takes tau_DT from its config: the value `identify deadtime` finds on the twin.
  const tau = JSON.parse(execFileSync(EHSTEER, ["identify", "deadtime", "--scenario", S, "--json"])).dead_time_s;
  const ecu = start(["ecu", "--config", S, "--set", `controller.tau_dt_s=${tau}`, "--duration", "40",
                     "--can1", `udp:127.0.0.1:${e1},${p1},${v1}`, "--can2", `udp:127.0.0.1:${e2},${p2},${v2}`], "ecu");
  const plant = start(["plant", "--config", S, "--duration", "40", "--out", work,
                       "--can1", `udp:127.0.0.1:${p1},${e1},${v1}`, "--can2", `udp:127.0.0.1:${p2},${e2},${v2}`], "plant");
  const vt = start(["vt", "--config", S, "--listen", "127.0.0.1:" + port, "--duration", "40",
                    "--can1", `udp:127.0.0.1:${v1},${e1},${p1}`, "--can2", `udp:127.0.0.1:${v2},${e2},${p2}`], "vt");
  const url = await urlOf(vt);
  const page = await ctx.newPage();
  await page.goto(url);
  await waitFor("the page (separate processes) to show STANDBY with the ECU ready",
                async () => (await page.textContent("#state-badge")) === "STANDBY" && !(await page.isDisabled("#btn-start")), 15000);
  check(true, "separate processes: page shows STANDBY, start enabled");
  await page.click("#tab-steer");
  check(Math.abs(num(await page.textContent("#v-speed")) - 5.5) < 0.2, "separate processes: speed " + await page.textContent("#v-speed"));
  await page.click("#btn-start");
  await waitFor("ENGAGED (separate processes)", async () => (await page.textContent("#state-badge")) === "ENGAGED", 5000);
  check(true, "separate processes: start engages the real ECU process: " + await page.textContent("#state-reason"));

  ecu.kill("SIGKILL");
  await ecu.exited;
  const t0 = Date.now();
  await waitFor("the page to show the ECU fault", async () => (await page.textContent("#state-badge")) === "FAULT", 3000, 50);
  const reason = await page.textContent("#state-reason");
  check(/silent/.test(reason), "ECU process killed: page shows FAULT after " + (Date.now() - t0) + " ms: " + reason);
  check(await page.isDisabled("#btn-start"), "start is disabled while the ECU cannot engage: " + await page.textContent("#engage-note"));
  const s = await state(url.split("/#")[0]);
  check(!s.vt.switch_on && s.state.last_auto_off === "steering ECU went silent", "the VT switched itself off: " + s.state.last_auto_off);
  await shot(page, "steer", "vt-fault.png");
  await page.close();
  for (const p of [plant, vt]) p.kill("SIGTERM");
  await Promise.all([plant.exited, vt.exited]);
}

async function main() {
  if (!EHSTEER) throw new Error("set EHSTEER to the ehsteer binary");
  const timer = setTimeout(() => { log("FAIL the test took longer than " + DEADLINE_MS / 1000 + " s"); cleanup(); process.exit(1); }, DEADLINE_MS);
  const work = fs.mkdtempSync(path.join(os.tmpdir(), "ehsteer-vt-test-"));
  // Ports from the process id, so that parallel runs on one machine do not collide.
  const basePort = 30000 + (process.pid % 2000) * 10;
  const ctx = await launch();
  try {
    await partLive(ctx, work, basePort);
    await partProcesses(ctx, work, basePort + 1, basePort + 2);
  } catch (e) {
    failures++;
    log("FAIL " + e.message);
    for (const p of children) log("---- " + p.name + " output:\n" + p.out.split("\n").slice(-15).join("\n"));
  } finally {
    await ctx.close();
    cleanup();
    clearTimeout(timer);
  }
  log(`${passed} passed, ${failures} failed`);
  process.exit(failures ? 1 : 0);
}

function cleanup() {
  for (const p of children) if (p.exitCode === null && p.signalCode === null) p.kill("SIGKILL");
}

main().catch((e) => { console.error(e); cleanup(); process.exit(1); });
