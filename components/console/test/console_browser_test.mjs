// The operator console in a real browser against the simulated robot: Debian's Chromium, driven
// by playwright-core, opens the page `ascento bridge` serves in the interactive simulation
// (config/deployments/sim-interactive.yaml: the simulator and the stack in lockstep, here paced to
// at most 0.5x wall time, and the bridge). Checks, with a second client of the bridge watching the
// simulation's ground truth (a @foxglove/ws-protocol client, as Foxglove itself connects):
//   - the page's 3D view tilts as the simulated robot does;
//   - the velocity pad drives the robot forward;
//   - a click on "Jump" makes it jump (robot mode JUMPING, the wheels' lowest point within 0.03 m
//     of the on_spot preset's 0.10 m);
//   - the map panel assembles the planner's map tiles (free cells around the robot), and after
//     Release a click on the map 1 m ahead sends a goal the planner takes and drives the robot to
//     (ground truth within 0.15 m);
//   - after the page closes while commanding a forward velocity, no non-zero command reaches
//     the supervisor and the robot comes to rest, still balancing.
// Every bound is in sim time (sample stamps), never in wall time: a loaded machine only slows the
// run down. Screenshots of the page are kept in ARTEFACTS.
//
// Usage: node console_browser_test.mjs BUILD_DIR SOURCE_DIR NODE_DIR ARTEFACTS
import { spawn, spawnSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import net from "node:net";
import path from "node:path";
import crypto from "node:crypto";

const [buildDir, sourceDir, nodeDir, artefacts] = process.argv.slice(2);
if (!artefacts) {
  console.error("usage: node console_browser_test.mjs BUILD_DIR SOURCE_DIR NODE_DIR ARTEFACTS");
  process.exit(2);
}
const req = createRequire(path.join(path.resolve(nodeDir), "package.json"));
const { chromium } = req("playwright-core");
const { FoxgloveClient } = req("@foxglove/ws-protocol");
const WebSocket = req("ws");
const { parseIDL } = req("@foxglove/omgidl-parser");
const { MessageReader } = req("@foxglove/omgidl-serialization");

const WALL_LIMIT_MS = 240_000; // only if the simulation stops altogether
const failures = [];
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
  return ok;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once("error", reject);
    s.listen(0, "127.0.0.1", () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

// ---- the simulation and the bridge ----
const port = await freePort();
const token = crypto.randomBytes(16).toString("hex");
let launchLog = "";
// The interactive deployment as people run it, paced to half real time: the supervisor drops an
// operator silent for 250 steps, and a browser starved beside a loaded CI machine's other tests
// stalled that long at 1x (0.25 s). Every bound here is in sim time, so the pace changes none.
const deploymentDir = fs.mkdtempSync(path.join(process.env.TMPDIR ?? "/tmp", "console-test-"));
const deploymentText = fs.readFileSync(path.join(sourceDir, "config/deployments/sim-interactive.yaml"), "utf8");
const paced = deploymentText.replace('simulator.lockstep.max_rate_factor: "1.0"', 'simulator.lockstep.max_rate_factor: "0.5"');
if (paced === deploymentText) throw new Error("sim-interactive.yaml no longer sets simulator.lockstep.max_rate_factor \"1.0\"");
const deploymentFile = path.join(deploymentDir, "sim-interactive.yaml");
fs.writeFileSync(deploymentFile, paced);
const launch = spawn(path.join(buildDir, "bin", "ascento"),
  ["launch", deploymentFile], {
    cwd: sourceDir,
    env: { ...process.env, ASCENTO_BRIDGE_PORT: String(port), ASCENTO_BRIDGE_TOKEN: token },
    stdio: ["ignore", "pipe", "pipe"],
    detached: true,
  });
launch.stdout.on("data", (d) => (launchLog += d));
launch.stderr.on("data", (d) => (launchLog += d));
let launchExited = false;
launch.on("exit", () => (launchExited = true));

let browser = null;
let watcher = null;
async function finish() {
  try {
    if (browser) await browser.close();
  } catch { /* closed already */ }
  try {
    watcher?.close();
  } catch { /* closed already */ }
  if (!launchExited) {
    process.kill(-launch.pid, "SIGINT");
    for (let i = 0; i < 100 && !launchExited; i++) await sleep(100);
    if (!launchExited) process.kill(-launch.pid, "SIGKILL");
  }
  fs.rmSync(deploymentDir, { recursive: true, force: true });
  if (failures.length) {
    console.log(`--- launch log (last 6000 characters) ---\n${launchLog.slice(-6000)}`);
    console.log(`${failures.length} check(s) failed`);
    process.exit(1);
  }
  console.log("all checks passed");
  process.exit(0);
}
process.on("uncaughtException", (e) => {
  failures.push(`exception: ${e.stack ?? e}`);
  console.log(`FAIL exception: ${e.stack ?? e}`);
  finish();
});

// The watcher: the simulation as a Foxglove client sees it, by sim time.
const seen = { robot_mode: [], ground_truth: [], operator_command: [], state_estimate: [], goal: [], navigation_status: [] };
let simNs = null;
const consts = new Map();
async function watch() {
  const deadline = Date.now() + WALL_LIMIT_MS;
  for (;;) {
    try {
      const c = await new Promise((resolve, reject) => {
        const ws = new WebSocket(`ws://127.0.0.1:${port}/`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
        ws.once("error", reject);
        ws.once("open", () => resolve(new FoxgloveClient({ ws })));
      });
      return c;
    } catch {
      if (Date.now() > deadline || launchExited) throw new Error("the bridge never answered");
      await sleep(200);
    }
  }
}
watcher = await watch();
// Every advertised channel is subscribed and every sample decoded, as Foxglove Studio does: CDR
// with the channel's omgidl schema, JSON for the Foxglove-native channels.
const subs = new Map();
const decoded = new Map(); // channel topic -> samples decoded
const decodeErrors = [];
let advertised = [];
watcher.on("advertise", (channels) => {
  advertised = channels;
  for (const ch of channels) {
    let reader;
    if (ch.encoding === "cdr" && ch.schemaEncoding === "omgidl") {
      for (const m of ch.schema.matchAll(/const\s+\w+\s+(\w+)\s*=\s*(-?\d+)\s*;/g)) consts.set(m[1], Number(m[2]));
      const r = new MessageReader(ch.schemaName, parseIDL(ch.schema));
      reader = (bytes) => r.readMessage(bytes);
    } else if (ch.encoding === "json" && ch.schemaEncoding === "jsonschema") {
      JSON.parse(ch.schema);
      reader = (bytes) => JSON.parse(new TextDecoder().decode(bytes));
    } else {
      decodeErrors.push(`${ch.topic}: unexpected encoding ${ch.encoding} / ${ch.schemaEncoding}`);
      continue;
    }
    decoded.set(ch.topic, 0);
    const id = watcher.subscribe(ch.id);
    subs.set(id, { id, channel: ch.topic, topic: ch.topic.replace(/^(rt|tm)\//, ""), reader });
  }
});
watcher.on("time", (t) => (simNs = Number(t.timestamp)));
watcher.on("message", (m) => {
  const s = subs.get(m.subscriptionId);
  if (!s) return;
  let msg;
  try {
    msg = s.reader(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));
  } catch (e) {
    if (decodeErrors.length < 20) decodeErrors.push(`${s.channel}: ${e.message}`);
    return;
  }
  decoded.set(s.channel, decoded.get(s.channel) + 1);
  if (!(s.topic in seen)) {
    // Decoded a few: enough to know it decodes (the full-rate ones would only load the machine).
    if (decoded.get(s.channel) === 20) watcher.unsubscribe(s.id);
    return;
  }
  const ns = Number(msg.header.stamp_ns);
  seen[s.topic].push({ ns, msg });
});
const last = (topic) => seen[topic][seen[topic].length - 1];

// Waits until `pred()` (or the promise it returns) holds or `simS` seconds of sim time have
// passed; true if it held.
async function waitSim(pred, simS, what) {
  const wallDeadline = Date.now() + WALL_LIMIT_MS;
  while (simNs === null) {
    if (Date.now() > wallDeadline || launchExited) throw new Error(`no sim time while waiting for ${what}`);
    await sleep(50);
  }
  const end = simNs + simS * 1e9;
  for (;;) {
    if (await pred()) return true;
    if (simNs >= end) return false;
    if (Date.now() > wallDeadline || launchExited) throw new Error(`simulation stalled waiting for ${what}`);
    await sleep(20);
  }
}
const modeIs = (name) => last("robot_mode")?.msg.mode === consts.get(name);

// ---- the page ----
browser = await chromium.launch({
  executablePath: process.env.ASCENTO_CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update",
    "--disable-sync"],
});
check(await waitSim(() => modeIs("MODE_RESTING"), 15, "resting"), "the robot rests before anyone commands it");

// An observer page (no token) watches the same robot and can command nothing.
const observer = await browser.newPage();
await observer.goto(`http://127.0.0.1:${port}/`);
await observer.waitForFunction(() => window.consoleState?.link === "connected" && window.consoleState.latest.has("robot_mode"), null, { timeout: WALL_LIMIT_MS });
const observed = await observer.evaluate(() => ({
  role: document.getElementById("role").textContent,
  disabled: ["take-over", "enable", "jump", "record-start", "map-cancel"].every((id) => document.getElementById(id).disabled)
    && document.getElementById("map").classList.contains("disabled") && !window.consoleState.mapView.enabled,
  mode: document.getElementById("mode").textContent,
}));
check(observed.role === "observer" && observed.disabled, `a page without the token is an observer with every command disabled (${JSON.stringify(observed)})`);
check(observed.mode === "resting", "the observer sees the robot resting");
await observer.close();

const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
// A game controller for the Gamepad API (headless Chromium has no devices): the page polls
// navigator.getGamepads() as it would a real one; the test moves its sticks and buttons.
await page.addInitScript(() => {
  const pad = { id: "test controller (STANDARD GAMEPAD)", index: 0, connected: true, mapping: "standard",
    axes: [0, 0, 0, 0], buttons: Array.from({ length: 17 }, () => ({ pressed: false, value: 0 })), timestamp: 0 };
  window.testGamepad = pad;
  navigator.getGamepads = () => [pad];
});
const setPad = (axes, lb) => page.evaluate(([a, b]) => {
  window.testGamepad.axes = a;
  window.testGamepad.buttons[4] = { pressed: b, value: b ? 1 : 0 };
}, [axes, lb]);
const pageErrors = [];
page.on("pageerror", (e) => pageErrors.push(String(e)));
page.on("console", (m) => m.type() === "error" && pageErrors.push(m.text()));
await page.goto(`http://127.0.0.1:${port}/?token=${token}`);
// The bar is drawn on the next animation frame after the handshake: wait for it to show a role.
await page.waitForFunction(() => window.consoleState?.link === "connected" && document.getElementById("role").textContent !== "-", null, { timeout: WALL_LIMIT_MS });
const role = await page.evaluate(() => document.getElementById("role").textContent);
check(role === "operator", `the page connects as the operator (${role})`);
check(await waitSim(() => last("state_estimate") !== undefined, 10, "the estimate"), "the simulation runs");

// The robot starts sitting (config/deployments/sim-interactive.yaml). Enable takes control;
// Stand up brings it up balancing.
await page.click("#enable");
await waitSim(() => false, 0.5, "the take-over");
await page.click("#stand-up");
check(await waitSim(() => modeIs("MODE_BALANCING"), 15, "balancing"), "enabled and stood up from the page, the robot balances");
const mySource = Number(await page.evaluate(() => window.consoleState.commander.conn.sourceId));
check(await waitSim(() => last("robot_mode")?.msg.control_source === mySource, 2, "control"), "the page holds control");

// The operator records what follows.
await page.click("#record-start");
await page.waitForFunction(() => window.consoleState.recording.on, null, { timeout: 20000 });
const recordFile = await page.evaluate(() => window.consoleState.recording.file);

// The velocity pad: hold the dot 40 % of the way up (0.4 x 2.2 m/s).
const pad = await page.locator("#pad").boundingBox();
const cx = pad.x + pad.width / 2;
const cy = pad.y + pad.height / 2;
await page.mouse.move(cx, cy);
await page.mouse.down();
await page.mouse.move(cx, cy - 0.4 * (pad.height / 2), { steps: 4 });
const tilt = [];
const driven = await waitSim(() => {
  const g = last("ground_truth");
  return g && g.msg.v_m_s > 0.6;
}, 8, "forward velocity");
check(driven, `the pad drives the robot forward (ground truth v ${last("ground_truth")?.msg.v_m_s.toFixed(2)} m/s)`);
// The tilt the page shows against the ground truth of the same stamp, while driving and braking.
async function sampleTilt(n) {
  for (let i = 0; i < n; i++) {
    const v = await page.evaluate(() => window.consoleState.view);
    if (v && v.stampNs !== null) tilt.push(v);
    await sleep(60);
  }
}
await sampleTilt(15);
await page.mouse.up();
await sampleTilt(25);
let compared = 0;
let worst = 0;
let lo = Infinity;
let hi = -Infinity;
for (const v of tilt) {
  const g = seen.ground_truth.find((s) => Math.abs(s.ns - v.stampNs) <= 10e6);
  if (!g) continue;
  compared++;
  worst = Math.max(worst, Math.abs(v.pitch - g.msg.theta_rad));
  lo = Math.min(lo, g.msg.theta_rad);
  hi = Math.max(hi, g.msg.theta_rad);
}
check(compared >= 10, `the page's tilt compared with the ground truth at ${compared} stamps`);
check(hi - lo > 0.03, `the robot tilted while driving and braking (${lo.toFixed(3)}..${hi.toFixed(3)} rad)`);
check(worst < 0.03, `the page's tilt follows the simulated robot's (worst difference ${worst.toFixed(4)} rad)`);

// Jump from rest.
check(await waitSim(() => Math.abs(last("ground_truth")?.msg.v_m_s ?? 1) < 0.1, 8, "rest"), "the robot comes to rest");
const beforeJump = simNs;
await page.click("#jump");
check(await waitSim(() => modeIs("MODE_JUMPING"), 3, "jumping"), "a click on Jump: robot mode JUMPING");
await waitSim(() => modeIs("MODE_BALANCING") && simNs > beforeJump + 1.5e9, 6, "landing");
const apex = Math.max(...seen.ground_truth.filter((s) => s.ns > beforeJump).map((s) => s.msg.lowest_point_z_m));
// The on_spot preset asks 0.10 m (config/jump.yaml); the jump promises +-0.03 m.
check(Math.abs(apex - 0.1) < 0.03, `the robot jumped as high as the preset asks: the wheels' lowest point reached ${apex.toFixed(3)} m (0.10 +- 0.03 m)`);
check(modeIs("MODE_BALANCING"), "balancing again after the landing");
// Jump parameters from the page reach the DDS topic (the watcher reads them back).
await page.fill("#jump-height", "0.12");
await page.click("#jump-apply");
fs.mkdirSync(artefacts, { recursive: true });
await page.screenshot({ path: path.join(artefacts, "console.png") });
// The game controller: the left stick forward without the dead-man commands nothing; with LB
// held the robot drives; released, the page commands zero again.
await page.check("#gamepad-use");
await setPad([0, -0.6, 0, 0], false);
await waitSim(() => false, 0.5, "the stick alone");
const noDeadMan = await page.evaluate(() => window.consoleState.commander.v);
check(noDeadMan === 0, `the stick without the dead-man commands v ${noDeadMan}`);
await setPad([0, -0.6, 0, 0], true);
check(await waitSim(() => (last("ground_truth")?.msg.v_m_s ?? 0) > 0.4, 6, "gamepad driving"),
  `with the dead-man held the game controller drives the robot (ground truth v ${last("ground_truth")?.msg.v_m_s.toFixed(2)} m/s)`);
await setPad([0, -0.6, 0, 0], false);
await waitSim(() => false, 0.2, "the release");
check(await page.evaluate(() => window.consoleState.commander.v) === 0, "releasing the dead-man commands zero velocity");
check(await waitSim(() => Math.abs(last("ground_truth")?.msg.v_m_s ?? 1) < 0.1, 8, "rest"), "the robot comes to rest after the release");
await page.uncheck("#gamepad-use");
await page.click("#record-stop");
await page.waitForFunction(() => !window.consoleState.recording.on, null, { timeout: 20000 });
{
  const info = spawnSync(path.join(buildDir, "bin", "ascento"), ["info", path.resolve(sourceDir, recordFile)], { encoding: "utf8" });
  const line = (info.stdout ?? "").split("\n").find((l) => l.includes("tm/state_estimate")) ?? "";
  const count = Number((line.match(/(\d+) msgs/) ?? [])[1] ?? 0);
  check(info.status === 0 && count > 100, `the console's recording ${recordFile} holds the drive and the jump (tm/state_estimate: ${line.trim() || info.stderr})`);
}

// The map panel. The planner maps what the ToF rays see (flat floor: free cells along the rays
// up to their 2 m range) and publishes changed tiles at 2 Hz plus 4 tiles in turn; the page joined
// well over one sweep of its 100 tiles (12.5 s) ago, and the robot's own surroundings are the
// tiles changed as it drove. The page assembles them: free cells around the robot, drawn in the
// free colour on the canvas.
const mapAround = () => page.evaluate(([colour]) => {
  const s = window.consoleState;
  const v = s.mapView;
  const p = v.pose;
  if (!p || !s.map || !s.map.resolution) return null;
  const r = s.map.resolution;
  let cells = 0;
  let free = 0;
  for (let dx = -1; dx <= 1; dx += r) {
    for (let dy = -1; dy <= 1; dy += r) {
      if (dx * dx + dy * dy > 1) continue;
      cells++;
      if (v.cell(p.x + dx, p.y + dy) === 0) free++;
    }
  }
  // The canvas's pixels in the ring 0.4..1 m around the robot (outside its arrow).
  const c = document.getElementById("map");
  const k = c.width / c.getBoundingClientRect().width;
  const o = v.toScreen(p.x, p.y);
  const rpx = v.scale * k;
  const x0 = Math.round(o.x * k - rpx);
  const y0 = Math.round(o.y * k - rpx);
  const n = Math.round(2 * rpx);
  const img = c.getContext("2d").getImageData(x0, y0, n, n).data;
  let shown = 0;
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const d = Math.hypot(i - rpx, j - rpx) / rpx;
      const q = (j * n + i) * 4;
      if (d >= 0.4 && d <= 1 && img[q] === colour[0] && img[q + 1] === colour[1] && img[q + 2] === colour[2]) shown++;
    }
  }
  return { ...s.map, cells, free, shown, pose: p };
}, [[86, 98, 122]]); // MAP_COLOURS.free (web/src/map_view.js)
let around = null;
await waitSim(async () => {
  around = await mapAround();
  return around && around.free > 0.2 * around.cells && around.shown > 200;
}, 3, "the map around the robot");
check(around && around.tiles > 0 && around.free > 0.2 * around.cells && around.shown > 200,
  `the map panel holds the planner's map around the robot: ${around?.tiles} tiles received (${around?.tilesHeld} of `
  + `${around ? Math.ceil(around.width / 32) * Math.ceil(around.height / 32) : "?"} held), ${around?.known} cells known, `
  + `${around?.width} x ${around?.height} cells of ${around?.resolution} m from (${around?.origin}); within 1 m of the robot `
  + `${around?.free} of ${around?.cells} cells free, ${around?.shown} pixels of the free colour drawn there`);

// The operator hands the robot to the planner (Release: control to nobody), then clicks on the
// map 1 m ahead of the robot.
await page.click("#release");
check(await waitSim(() => last("robot_mode")?.msg.control_source === 0, 1, "the release"), "Release: nobody holds control");
const mapCanvas = page.locator("#map");
await mapCanvas.scrollIntoViewIfNeeded();
const aim = await page.evaluate(() => {
  const v = window.consoleState.mapView;
  const p = v.pose;
  const x = p.x + Math.cos(p.yaw);
  const y = p.y + Math.sin(p.yaw);
  return { x, y, screen: v.toScreen(x, y), pose: p };
});
const box = await mapCanvas.boundingBox();
const clickNs = simNs;
const estAtClick = last("state_estimate").msg;
const truthAtClick = last("ground_truth").msg;
await page.mouse.click(box.x + aim.screen.x, box.y + aim.screen.y);
const sent = await page.evaluate(() => window.consoleState.lastGoal);
const res = around?.resolution ?? 0.05;
let goalSeen = null;
check(await waitSim(() => (goalSeen = seen.goal.find((g) => g.msg.goal_id === sent?.goal_id)) !== undefined, 1, "the goal"),
  `a click on the map sends goal ${sent?.goal_id} (the watcher reads it on the goal channel)`);
const gx = goalSeen?.msg.x_m[0];
const gy = goalSeen?.msg.y_m[0];
check(goalSeen?.msg.command === consts.get("GOAL_COMMAND_GO") && goalSeen?.msg.num_waypoints === 1
  && Math.hypot(gx - aim.x, gy - aim.y) < 2 * res,
  `the goal is GO to the clicked point: (${gx?.toFixed(3)}, ${gy?.toFixed(3)}) for (${aim.x.toFixed(3)}, ${aim.y.toFixed(3)}), `
  + `${(Math.hypot(gx - aim.x, gy - aim.y) * 100).toFixed(1)} cm off`);
const navOf = (id) => seen.navigation_status.filter((s) => s.msg.goal_id === id);
check(await waitSim(() => navOf(sent?.goal_id).some((s) => s.msg.state === consts.get("NAV_STATE_DRIVING")), 1, "driving"),
  "the planner takes the goal: navigation_status DRIVING");
const plannerSource = navOf(sent?.goal_id)[0]?.msg.header.source_id;
check(await waitSim(() => last("robot_mode")?.msg.control_source === plannerSource, 1, "the planner's control"),
  `the planner (source ${plannerSource}) holds control`);
// What the page shows of it (its render loop may lag the watcher a little on a loaded machine).
let shown = null;
await waitSim(async () => {
  shown = await page.evaluate(() => ({ path: window.consoleState.mapView.path?.length ?? 0,
    goal: window.consoleState.mapView.goal, nav: document.getElementById("nav-state").textContent,
    detail: document.getElementById("nav-detail").textContent, holder: document.getElementById("holder").textContent }));
  return shown.path >= 2 && shown.goal?.id === sent?.goal_id && shown.nav === "driving" && shown.holder === "planner";
}, 0.5, "the page's navigation panel");
check(shown.path >= 2 && shown.goal?.id === sent?.goal_id && shown.nav === "driving" && shown.holder === "planner",
  `the page shows the path (${shown.path} points), the goal, navigation "${shown.nav}" (${shown.detail}), control "${shown.holder}"`);
// 1 m from rest at the planner's 0.6 m/s^2 (a triangle under its 1.0 m/s): 2.6 s, plus its
// 0.3 s response and the approach to its 0.05 m tolerance: 6 s of sim time is twice that.
// The goal is in the odometry frame (the planner's map frame here), the ground truth in the
// world's: the estimate's drift since the start (the jump, the drives) is taken out as it was
// at the click, the goal placed in the world as it lay from the estimated pose then.
const drift = [truthAtClick.axle_midpoint_m[0] - estAtClick.x_m, truthAtClick.axle_midpoint_m[1] - estAtClick.y_m,
  truthAtClick.gamma_rad - estAtClick.gamma_rad];
const goalWorld = (() => {
  const dx = gx - estAtClick.x_m;
  const dy = gy - estAtClick.y_m;
  const c = Math.cos(drift[2]);
  const s = Math.sin(drift[2]);
  return [truthAtClick.axle_midpoint_m[0] + c * dx - s * dy, truthAtClick.axle_midpoint_m[1] + s * dx + c * dy];
})();
const errorOf = (truth) => Math.hypot(truth.axle_midpoint_m[0] - goalWorld[0], truth.axle_midpoint_m[1] - goalWorld[1]);
const goalError = () => errorOf(last("ground_truth").msg);
const estError = () => Math.hypot(last("state_estimate").msg.x_m - gx, last("state_estimate").msg.y_m - gy);
const arrived = await waitSim(() => goalError() < 0.15, 6, "arrival");
const arrivalNs = last("ground_truth").ns;
const arrivalS = (arrivalNs - clickNs) / 1e9;
check(arrived, `the robot arrives: ground truth ${goalError().toFixed(3)} m from the goal ${arrivalS.toFixed(2)} s (sim) after the click `
  + `(odometry drift at the click ${Math.hypot(drift[0], drift[1]).toFixed(3)} m, ${drift[2].toFixed(3)} rad)`);
await waitSim(() => navOf(sent?.goal_id).some((s) => s.msg.state === consts.get("NAV_STATE_HOLDING")), 2, "holding");
const held = navOf(sent?.goal_id).find((s) => s.msg.state === consts.get("NAV_STATE_HOLDING"));
check(held?.msg.result === consts.get("MANEUVER_RESULT_SUCCEEDED"),
  `the planner reports the arrival: holding, ${held ? ((held.ns - clickNs) / 1e9).toFixed(2) : NaN} s after the click (${held?.msg.detail}); `
  + `ground truth ${goalError().toFixed(3)} m from the goal, the estimate ${estError().toFixed(3)} m`);
// The follower calls the goal reached within 10 cm on its last segment, still rolling at about
// 0.3 m/s; its position controller then pulls the robot back onto the point: it overshoots by
// 0.1 m or more and settles within 1 cm some 3 s later (the planner's behaviour, not the
// console's: reported, not checked).
await waitSim(() => false, 1, "the hold");
const holdNs = held?.ns ?? arrivalNs;
const afterArrival = seen.ground_truth.filter((g) => g.ns >= holdNs).map((g) => errorOf(g.msg));
console.log(`info the planner's hold: ground truth at most ${Math.max(...afterArrival).toFixed(3)} m from the goal `
  + `over the ${((last("ground_truth").ns - holdNs) / 1e9).toFixed(1)} s after its arrival, ${goalError().toFixed(3)} m at the end `
  + `(the estimate ${estError().toFixed(3)} m)`);
await page.screenshot({ path: path.join(artefacts, "console_map.png") });
// Cancel: GOAL_COMMAND_CANCEL reaches the planner, which holds where it is.
await page.click("#map-cancel");
check(await waitSim(() => seen.goal.some((g) => g.msg.command === consts.get("GOAL_COMMAND_CANCEL")), 1, "the cancel"),
  "Cancel goal sends GOAL_COMMAND_CANCEL");
// The operator takes the robot back for what follows.
await page.click("#take-over");
check(await waitSim(() => last("robot_mode")?.msg.control_source === mySource, 1, "the take-over"), "Take over: the page holds control again");

// Close the page while it commands 0.4 x 2.2 m/s forward.
await page.mouse.move(cx, cy);
await page.mouse.down();
await page.mouse.move(cx, cy - 0.4 * (pad.height / 2), { steps: 4 });
check(await waitSim(() => (last("ground_truth")?.msg.v_m_s ?? 0) > 0.4, 6, "driving"), "driving again before the page closes");
const commandsBefore = seen.operator_command.length;
check(seen.operator_command.slice(-5).some((c) => c.msg.v_m_s > 0.5), "the page was commanding a forward velocity");
await page.close();
const closedNs = simNs;
check(await waitSim(() => Math.abs(last("ground_truth")?.msg.v_m_s ?? 1) < 0.05 && simNs > closedNs + 1e9, 6, "rest after close"),
  `after the page closes the robot comes to rest (ground truth v ${last("ground_truth")?.msg.v_m_s.toFixed(3)} m/s)`);
const late = seen.operator_command.slice(commandsBefore).filter((c) => c.ns > closedNs + 0.2e9);
check(late.length === 0, `no command reaches the supervisor 0.2 s after the page closed (${late.length} did)`);
check(modeIs("MODE_BALANCING") && !last("ground_truth").msg.body_contact, "still balancing, the body off the ground");
// What Foxglove would see: every channel decodes, and every topic this deployment publishes
// came through (nothing publishes a disturbance here).
await waitSim(() => (decoded.get("rt/jump_params") ?? 0) > 0, 2, "jump parameters");
const silent = advertised.map((c) => c.topic).filter((t) => decoded.get(t) === 0
  && !["rt/disturbance"].includes(t));
check(advertised.length >= 24, `${advertised.length} channels advertised`);
check(decodeErrors.length === 0, `every sample of every channel decodes${decodeErrors.length ? ": " + decodeErrors.join("; ") : ""}`);
check(silent.length === 0, `every published topic reached the Foxglove client${silent.length ? "; silent: " + silent.join(", ") : ""}`);
console.log(`decoded: ${[...decoded].map(([t, n]) => `${t} ${n}`).join(", ")}`);
check(pageErrors.length === 0, `no errors in the page${pageErrors.length ? ": " + pageErrors.join("; ") : ""}`);
await finish();
