// The operator console: watches the robot through `ascento bridge` and, with the bridge's token,
// commands it. Opened as http://BRIDGE:PORT/ (observer) or http://BRIDGE:PORT/?token=T (operator).
import { Connection } from "./connection.js";
import { Commander, LIMITS } from "./commands.js";
import { Plots } from "./plots.js";
import { RobotView } from "./robot3d.js";
import { MapView } from "./map_view.js";

const STALE_NS = 500e6; // a value older than this (robot time) is greyed
// The telemetry copies and the slow topics only: robot time comes with the bridge's Time frames,
// never from the 1 kHz clock topic.
const TOPICS = ["robot_mode", "state_estimate", "ground_truth", "actuator_command", "setpoint", "wheel_state",
  "hip_state", "heartbeat", "maneuver_status", "map", "path", "navigation_status", "goal"];
const $ = (id) => document.getElementById(id);

const params = new URLSearchParams(location.search);
const token = params.get("token");
const wsUrl = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/${token ? `?token=${encodeURIComponent(token)}` : ""}`;

// Everything the page knows, latest first; exposed as window.consoleState for inspection.
const state = {
  link: "connecting",
  nowNs: null, // robot time: the sim clock (Time frames) or the bridge's receive time
  nowAtMs: 0, // performance.now() when nowNs was set
  latest: new Map(), // topic -> {msg, ns}
  nodes: new Map(), // heartbeat name -> {msg, ns}
  log: [],
  view: null,
  commander: null,
  refusedSeen: 0,
  map: null, // the map panel: tiles received, known cells, size, resolution, origin (MapView.summary)
  mapView: null,
  lastGoal: null, // the last goal this page sent: {goal_id, command, x, y, heading, max_speed, ns}
};
window.consoleState = state;

function robotNow() {
  if (state.nowNs === null) return null;
  return state.nowNs + (performance.now() - state.nowAtMs) * 1e6;
}
function setNow(ns) {
  if (state.nowNs === null || ns >= state.nowNs || ns < state.nowNs - 5e9) {
    state.nowNs = ns;
    state.nowAtMs = performance.now();
  }
}

let consts = new Map();
function name(prefix, value) {
  for (const [k, v] of consts) if (k.startsWith(prefix) && v === value) return k.slice(prefix.length).toLowerCase();
  return String(value);
}

function log(text, cls = "") {
  const t = robotNow();
  state.log.push({ t, text, cls });
  const li = document.createElement("li");
  li.className = cls;
  li.textContent = `${t === null ? "" : (t / 1e9).toFixed(2) + " s  "}${text}`;
  const ol = $("log");
  ol.insertBefore(li, ol.firstChild);
  while (ol.children.length > 200) ol.removeChild(ol.lastChild);
}

// The link class, for scripts run in the page (the bridge benchmark measures with it).
window.AscentoConnection = Connection;

const conn = new Connection(wsUrl, {
  onState(s) {
    state.link = s;
    if (s === "connected" && conn.serverInfo) log(`connected as ${conn.role} (source ${conn.sourceId})`);
    if (s === "disconnected") log("disconnected from the bridge", "error");
    for (const t of TOPICS) conn.subscribe(t);
  },
  onChannels() {
    consts = conn.constants;
  },
  onTime(ns) {
    setNow(ns);
  },
  onStatus(level, text) {
    log(`bridge: ${text}`, level >= 2 ? "error" : level === 1 ? "warning" : "");
  },
  onMessage(topic, msg, ns) {
    setNow(ns);
    const prev = state.latest.get(topic);
    state.latest.set(topic, { msg, ns });
    if (topic === "robot_mode") onMode(msg, prev?.msg);
    else if (topic === "maneuver_status") onManeuver(msg);
    else if (topic === "heartbeat") state.nodes.set(msg.name, { msg, ns });
    else if (topic === "navigation_status") onNavigation(msg, prev?.msg);
    if (MAP_TOPICS.includes(topic)) feedMap(topic, msg);
    feedPlots(topic, msg, ns);
  },
});
const commander = new Commander(conn);
state.commander = commander;

function onMode(m, prev) {
  commander.onControlSource(m.control_source, conn.sourceId);
  if (!prev || prev.mode !== m.mode) {
    log(`mode ${name("MODE_", m.mode)}: ${name("REASON_", m.reason)}${m.detail ? " (" + m.detail + ")" : ""}`);
  }
  if (prev && m.refused_commands > prev.refused_commands) {
    log(`${m.refused_commands - prev.refused_commands} operator command(s) of a source not in control refused`, "refused");
  }
  if (prev && m.control_changes !== prev.control_changes) log(`control: ${sourceName(m.control_source)}`);
  if (prev && m.rejected_proposals > prev.rejected_proposals) log("controller proposals rejected", "warning");
  if (prev && m.safety_trips > prev.safety_trips) log(`safety trip: ${m.detail}`, "error");
}

// Who a header.source_id is: this page, a node that sends heartbeats (the planner), or a number.
function sourceName(id) {
  if (id === 0) return "nobody";
  if (id === conn.sourceId) return "this console";
  for (const [n, e] of state.nodes) if (e.msg.header.source_id === id) return n;
  return `source ${id}`;
}

function onNavigation(s, prev) {
  if (prev && prev.state === s.state && prev.goal_id === s.goal_id && prev.detail === s.detail) return;
  log(`navigation ${name("NAV_STATE_", s.state)}${s.goal_id ? ", goal " + s.goal_id : ""}${s.detail ? " (" + s.detail + ")" : ""}`);
}

function onManeuver(s) {
  const result = name("MANEUVER_RESULT_", s.result);
  const cls = result === "refused" || result === "aborted" ? "refused" : "";
  const value = s.value ? `, ${s.value.toFixed(3)}` : "";
  log(`${name("MANEUVER_", s.maneuver)} phase ${s.phase}: ${result}${s.detail ? " (" + s.detail + ")" : ""}${value}`, cls);
}

let plots = null;
let view = null;
function feedPlots(topic, m, ns) {
  if (!plots) return;
  const t = ns / 1e9;
  if (topic === "state_estimate") {
    plots.tilt.push(t, [m.theta_rad, m.theta_dot_rad_s]);
    const sp = state.latest.get("setpoint")?.msg;
    plots.velocity.push(t, [m.v_m_s, m.omega_rad_s, sp ? sp.v_m_s : NaN]);
    plots.height.push(t, [m.h_m, sp ? sp.h_m : NaN]);
  } else if (topic === "actuator_command") {
    const hip = state.latest.get("hip_state")?.msg;
    plots.torque.push(t, [m.targets.wheel_torque_nm[0], m.targets.wheel_torque_nm[1],
      hip ? hip.torque_nm[0] : NaN, hip ? hip.torque_nm[1] : NaN]);
  }
}

// ---- the page's widgets ----

function ageOf(ns) {
  const now = robotNow();
  return now === null || ns === undefined ? Infinity : now - ns;
}
function fmtAge(a) {
  if (!Number.isFinite(a)) return "never";
  return a < 1e9 ? `${(a / 1e6).toFixed(0)} ms` : `${(a / 1e9).toFixed(1)} s`;
}
function setText(id, text, stale) {
  const el = $(id);
  el.textContent = text;
  el.classList.toggle("stale", Boolean(stale));
}

const ESTIMATE_ROWS = [
  ["theta", "theta_rad", "rad", 3], ["theta_dot", "theta_dot_rad_s", "rad/s", 3], ["v", "v_m_s", "m/s", 2],
  ["omega", "omega_rad_s", "rad/s", 2], ["h", "h_m", "m", 3], ["roll", "roll_rad", "rad", 3], ["x", "x_m", "m", 2],
  ["y", "y_m", "m", 2], ["gamma", "gamma_rad", "rad", 2], ["contact", "contact_probability", "", 2],
];
function buildEstimateTable() {
  const t = $("estimate-table");
  for (const [label, , unit] of ESTIMATE_ROWS) {
    const tr = t.insertRow();
    tr.innerHTML = `<th>${label}${unit ? " [" + unit + "]" : ""}</th><td class="num" id="est-${label}">-</td>`;
  }
  const tr = t.insertRow();
  tr.innerHTML = `<th>age</th><td class="age" id="est-age">-</td>`;
}

function renderMode() {
  const e = state.latest.get("robot_mode");
  const a = ageOf(e?.ns);
  const stale = a > STALE_NS;
  if (e) {
    const m = e.msg;
    setText("mode", name("MODE_", m.mode), stale);
    setText("phase", String(m.phase), stale);
    setText("wheel-owner", name("CONTROLLER_", m.wheel_owner), stale);
    setText("hip-owner", name("CONTROLLER_", m.hip_owner), stale);
    setText("reason", name("REASON_", m.reason), stale);
    setText("detail", m.detail || "-", stale);
    setText("counters", `${m.refused_commands} / ${m.rejected_proposals} / ${m.safety_trips}`, stale);
    setText("holder", sourceName(m.control_source), stale);
  }
  setText("mode-age", fmtAge(a), stale);
}

function renderEstimate() {
  const e = state.latest.get("state_estimate");
  const a = ageOf(e?.ns);
  const stale = a > STALE_NS;
  if (e) for (const [label, field, , digits] of ESTIMATE_ROWS) setText(`est-${label}`, e.msg[field].toFixed(digits), stale);
  setText("est-age", fmtAge(a), stale);
}

function renderDrives() {
  const w = state.latest.get("wheel_state");
  const h = state.latest.get("hip_state");
  const rows = [];
  const cell = (v, stale) => `<td class="num${stale ? " stale" : ""}">${v}</td>`;
  rows.push("<tr><th></th><th>state</th><th>bus V / temp</th><th>error</th><th>age</th></tr>");
  for (const [label, e, kind] of [["wheel L", w, 0], ["wheel R", w, 1], ["hip L", h, 0], ["hip R", h, 1]]) {
    if (!e) {
      rows.push(`<tr><th>${label}</th><td colspan="4" class="stale">no data</td></tr>`);
      continue;
    }
    const a = ageOf(e.ns);
    const stale = a > STALE_NS;
    const ds = name("DRIVE_STATE_", e.msg.drive_state[kind]);
    const cls = ds === "enabled" ? "ok-text" : ds === "fault" || ds === "offline" ? "bad-text" : "warn-text";
    const extra = e.msg.bus_voltage_v ? `${e.msg.bus_voltage_v[kind].toFixed(1)} V` : `${e.msg.temperature_c[kind].toFixed(0)} C`;
    const err = e.msg.error_code[kind];
    rows.push(`<tr><th>${label}</th><td class="${stale ? "stale" : cls}">${ds}</td>${cell(extra, stale)}${cell(err ? "0x" + err.toString(16) : "-", stale)}<td class="age">${fmtAge(a)}</td></tr>`);
  }
  $("drives").innerHTML = rows.join("");
}

function renderNodes() {
  const rows = ["<tr><th>node</th><th>state</th><th>loop p99</th><th>age</th></tr>"];
  for (const [n, e] of [...state.nodes].sort()) {
    const a = ageOf(e.ns);
    const stale = a > 1.5e9; // heartbeats come at 10 Hz; the launcher's own timeout is 2 s
    const st = name("NODE_STATE_", e.msg.state);
    const p99 = e.msg.latency_count > 0 ? `${e.msg.latency[0].p99_us.toFixed(0)} us` : "-";
    const cls = stale || st === "error" ? "bad-text" : st === "active" ? "ok-text" : "warn-text";
    rows.push(`<tr><td>${n}</td><td class="${cls}">${stale ? "silent" : st}</td><td class="num">${p99}</td><td class="age">${fmtAge(a)}</td></tr>`);
  }
  $("nodes").innerHTML = rows.join("");
}

function holderId() {
  return state.latest.get("robot_mode")?.msg.control_source ?? 0;
}
function renderBar() {
  const link = $("link");
  link.textContent = state.link;
  link.className = `pill ${state.link === "connected" ? "ok" : "bad"}`;
  const role = $("role");
  role.textContent = conn.open && conn.serverInfo ? conn.role : "-";
  role.className = `pill ${conn.role === "operator" ? "warn" : ""}`;
  const now = robotNow();
  $("clock").textContent = now === null ? "-" : `${(now / 1e9).toFixed(2)} s`;
  const may = conn.mayPublish;
  for (const id of ["take-over", "enable", "disable", "stop", "jump", "stand-up", "sit-down", "jump-apply", "height"]) $(id).disabled = !may;
  $("release").disabled = !may || !commander.active;
  $("sending").textContent = !may ? "observer: watching only (open the page with ?token=T to command)"
    : commander.active ? `sending at 20 Hz (${commander.sent} sent)${commander.enable ? ", enabled" : ", disabled"}`
      : commander.lostControl ? (commander.lostControl.to === 0
        ? "control lost: the supervisor heard nothing from this page for its staleness time; press Take over"
        : `control taken by ${sourceName(commander.lostControl.to)}: press Take over to command`)
        : holderId() ? `not sending: ${sourceName(holderId())} holds control; press Take over to command`
          : "not sending: press Take over or Enable";
  $("v-ref").textContent = commander.v.toFixed(2);
  $("omega-ref").textContent = commander.omega.toFixed(2);
  $("h-value").textContent = commander.h.toFixed(2);
}

function renderView() {
  const e = state.latest.get("state_estimate");
  if (!view || !e) return;
  const truth = state.latest.get("ground_truth");
  view.update(e.msg, truth && ageOf(truth.ns) < STALE_NS ? truth.msg : null, e.msg.header.stamp_ns);
  state.view = view.shown;
  const a = ageOf(e.ns);
  $("view-age").textContent = a > STALE_NS ? `stale (${fmtAge(a)})` : "";
  view.render();
}

// ---- the map ----

// The planner's map, path, goal and navigation status, and the robot on them, in the planner's
// map frame: the odometry frame of state_estimate unless the planner loaded a map file
// (NavigationStatus.map_frame), in which case the robot is drawn at the planner's own pose.
const MAP_TOPICS = ["map", "path", "goal", "state_estimate", "navigation_status"];
let mapView = null;
const earlyTiles = []; // tiles that came before the page was built
function feedMap(topic, m) {
  if (!mapView) {
    if (topic === "map" && earlyTiles.length < 1024) earlyTiles.push(m);
    return;
  }
  if (topic === "map") {
    mapView.onTile(m);
  } else if (topic === "path") {
    const n = Math.min(m.num_points, m.x_m.length);
    mapView.setPath(Array.from({ length: n }, (_, k) => [m.x_m[k], m.y_m[k]]));
  } else if (topic === "goal") {
    if (m.command === consts.get("GOAL_COMMAND_GO") && m.num_waypoints > 0) {
      const n = Math.min(m.num_waypoints, m.x_m.length);
      mapView.setGoal({ id: m.goal_id, x: m.x_m.slice(0, n), y: m.y_m.slice(0, n), heading: m.use_final_heading ? m.gamma_rad : null });
    } else if (m.command === consts.get("GOAL_COMMAND_CANCEL") && (m.goal_id === 0 || m.goal_id === mapView.goal?.id)) {
      mapView.setGoal(null);
    }
  } else if (topic === "state_estimate") {
    if (!state.latest.get("navigation_status")?.msg.map_frame) mapView.setPose({ x: m.x_m, y: m.y_m, yaw: m.gamma_rad });
  } else if (topic === "navigation_status") {
    if (m.map_frame) mapView.setPose({ x: m.x_m, y: m.y_m, yaw: m.gamma_rad });
  }
}

// A new goal id per goal: a fresh page must not repeat an earlier page's.
let goalId = Math.floor(Math.random() * 1e9);
function nextGoalId() {
  goalId = (goalId % 0xfffffffe) + 1; // 1 .. 2^32 - 1: 0 is no goal
  return goalId;
}
function goalMsg(command, id, points, heading) {
  const x = new Array(16).fill(0); // double x_m[16]: the writer needs every element
  const y = new Array(16).fill(0);
  points.forEach(([px, py], k) => {
    x[k] = px;
    y[k] = py;
  });
  const speed = Math.min(LIMITS.v, Math.max(0, Number($("map-speed").value) || 0));
  return {
    header: { stamp_ns: 0n, seq: 0, source_id: 0 }, // the bridge writes the header
    goal_id: id,
    command,
    num_waypoints: points.length,
    x_m: x,
    y_m: y,
    use_final_heading: heading !== null,
    gamma_rad: heading ?? 0,
    max_speed_m_s: speed,
  };
}

// A click on the map: GO to that point (with the dragged heading). The planner drives only a
// robot nobody else holds (its take-over would be taken back by an operator's): a page holding
// control releases it first, and the goal follows the release.
function pickGoal(x, y, heading) {
  if (!conn.mayPublish) return;
  if (mapView.cell(x, y) === null) {
    log(`goal (${x.toFixed(2)}, ${y.toFixed(2)}) is outside the map: not sent`, "refused");
    return;
  }
  const id = nextGoalId();
  const msg = goalMsg(consts.get("GOAL_COMMAND_GO"), id, [[x, y]], heading);
  const send = () => {
    if (!conn.publish("goal", msg)) {
      log("goal not sent: the bridge takes no goals from this page", "error");
      return;
    }
    state.lastGoal = { goal_id: id, command: msg.command, x, y, heading, max_speed: msg.max_speed_m_s, ns: robotNow() };
    log(`goal ${id}: go to (${x.toFixed(2)}, ${y.toFixed(2)})${heading === null ? "" : ` heading ${heading.toFixed(2)} rad`}`);
  };
  if (commander.active) log("release control to the planner");
  commander.releaseThen(send);
}

function cancelGoal() {
  const msg = goalMsg(consts.get("GOAL_COMMAND_CANCEL"), 0, [], null); // goal_id 0: any goal
  if (!conn.publish("goal", msg)) return;
  state.lastGoal = { goal_id: 0, command: msg.command, x: null, y: null, heading: null, max_speed: 0, ns: robotNow() };
  log("goal cancelled");
}

function renderMap() {
  if (!mapView) return;
  const may = conn.mayPublish;
  mapView.setEnabled(may);
  $("map-cancel").disabled = !may;
  $("map-speed").disabled = !may;
  state.map = mapView.summary();
  const mp = state.map;
  $("map-info").textContent = mp.width ? `${mp.width} x ${mp.height} cells of ${(mp.resolution * 100).toFixed(0)} cm, ${mp.tilesHeld} tiles, ${mp.known} cells known`
    : "no map yet";
  const tile = state.latest.get("map");
  $("map-age").textContent = tile ? `tile ${fmtAge(ageOf(tile.ns))} ago` : "";
  const e = state.latest.get("navigation_status");
  const a = ageOf(e?.ns);
  const stale = a > STALE_NS;
  if (e) {
    const s = e.msg;
    setText("nav-state", name("NAV_STATE_", s.state), stale);
    const left = s.goal_id ? `${s.distance_remaining_m.toFixed(2)} m left, goal ${s.goal_id} ${name("MANEUVER_RESULT_", s.result)}` : "no goal";
    setText("nav-detail", `${left}${s.detail ? ": " + s.detail : ""}`, stale);
  }
  setText("nav-age", fmtAge(a), stale);
  mapView.render(performance.now());
}

// ---- inputs ----

// The height a take-over starts from: the robot's own while it balances (nothing moves), else
// the middle of the range (a resting robot's legs say nothing about the height to stand up to).
function currentHeight() {
  const mode = state.latest.get("robot_mode")?.msg.mode;
  return mode === consts.get("MODE_BALANCING") ? state.latest.get("state_estimate")?.msg.h_m : 0.45;
}
function wire() {
  const REQ = (n) => consts.get(n);
  $("take-over").onclick = () => {
    commander.takeOver(currentHeight());
    $("height").value = commander.h;
    log("take over");
  };
  $("release").onclick = () => {
    commander.release();
    log("release control");
  };
  $("enable").onclick = () => {
    if (!commander.active) commander.takeOver(currentHeight());
    $("height").value = commander.h;
    commander.setEnable(true);
    log("enable");
  };
  $("disable").onclick = () => {
    commander.setEnable(false);
    log("disable");
  };
  $("stop").onclick = () => {
    commander.stopMotion();
    resetPad();
    log("stop: velocity and yaw rate zero");
  };
  $("jump").onclick = () => {
    commander.ask(REQ("REQUEST_JUMP"));
    log("jump requested");
  };
  $("stand-up").onclick = () => {
    commander.ask(REQ("REQUEST_STAND_UP"));
    log("stand up requested");
  };
  $("sit-down").onclick = () => {
    commander.ask(REQ("REQUEST_SIT_DOWN"));
    log("sit down requested");
  };
  $("height").oninput = (ev) => commander.setHeight(Number(ev.target.value));
  $("map-cancel").onclick = cancelGoal;
  $("map-follow").onchange = (ev) => mapView?.setFollow(ev.target.checked);
  $("map-fit").onclick = () => {
    mapView?.fit();
    $("map-follow").checked = false;
  };
  $("record-start").onclick = () => recordRequest("POST", "/start");
  $("record-stop").onclick = () => recordRequest("POST", "/stop");
  $("jump-apply").onclick = () => {
    const num = (id, lo, hi) => Math.min(hi, Math.max(lo, Number($(id).value) || 0));
    const msg = {
      header: { stamp_ns: 0n, seq: 0, source_id: 0 },
      preset: Number($("jump-preset").value),
      height_m: num("jump-height", 0.05, 0.5),
      forward_velocity_m_s: num("jump-speed", 0, LIMITS.v),
      trigger_distance_m: num("jump-trigger", 0, 2),
    };
    if (conn.publish("jump_params", msg)) log(`jump parameters: preset ${msg.preset}, ${msg.height_m} m, ${msg.forward_velocity_m_s} m/s`);
  };

  // The velocity pad: up is forward, left turns left (positive yaw rate); letting go is zero.
  const pad = $("pad");
  const dot = $("pad-dot");
  let dragging = false;
  const move = (ev) => {
    const r = pad.getBoundingClientRect();
    const fx = Math.min(1, Math.max(-1, ((ev.clientX - r.left) / r.width) * 2 - 1));
    const fy = Math.min(1, Math.max(-1, ((ev.clientY - r.top) / r.height) * 2 - 1));
    dot.style.left = `${(fx + 1) * 50}%`;
    dot.style.top = `${(fy + 1) * 50}%`;
    commander.setVelocity(-fy * LIMITS.v, -fx * LIMITS.omega);
  };
  pad.onpointerdown = (ev) => {
    dragging = true;
    pad.setPointerCapture(ev.pointerId);
    move(ev);
  };
  pad.onpointermove = (ev) => dragging && move(ev);
  pad.onpointerup = pad.onpointercancel = () => {
    dragging = false;
    resetPad();
    commander.setVelocity(0, 0);
  };
}
// Recording: the bridge runs the project's recorder on what it serves (POST /api/record/...,
// operators only); GET /api/record says whether one runs, for every page.
const recording = { on: false, file: "", error: "" };
state.recording = recording;
async function recordRequest(method, what) {
  try {
    const r = await fetch(`/api/record${what}${token ? `?token=${encodeURIComponent(token)}` : ""}`, { method });
    const body = await r.json();
    if (!r.ok) {
      recording.error = body.error ?? `HTTP ${r.status}`;
      log(`recording: ${recording.error}`, "error");
      return;
    }
    recording.error = "";
    if (body.recording !== recording.on || body.file !== recording.file) {
      if (method === "POST") log(body.recording ? `recording to ${body.file}` : `recording ${body.file} done (status ${body.exit_status})`);
    }
    recording.on = body.recording;
    recording.file = body.file;
  } catch (e) {
    recording.error = String(e);
  }
}
function renderRecording() {
  const may = conn.mayPublish;
  $("record-start").disabled = !may || recording.on;
  $("record-stop").disabled = !may || !recording.on;
  $("record-state").textContent = recording.on ? `recording to ${recording.file}`
    : recording.file ? `last: ${recording.file}` : recording.error || "not recording";
}

function resetPad() {
  $("pad-dot").style.left = "50%";
  $("pad-dot").style.top = "50%";
}

// The browser's Gamepad API: left stick forward/back for v, right stick for the yaw rate, LB
// (button 4) the dead-man: released, the page commands zero velocity; A jumps.
const DEADZONE = 0.12;
let gamepadButtons = [];
function pollGamepad() {
  const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
  const gp = pads[0];
  if (!gp) {
    $("gamepad").textContent = "none: press a button on a game controller";
    return;
  }
  const held = gp.buttons[4]?.pressed;
  $("gamepad").textContent = `${gp.id.slice(0, 40)}: dead-man ${held ? "held" : "released"}`;
  if (!$("gamepad-use").checked) return;
  const dz = (x) => (Math.abs(x) < DEADZONE ? 0 : (x - Math.sign(x) * DEADZONE) / (1 - DEADZONE));
  if (held) commander.setVelocity(-dz(gp.axes[1] ?? 0) * LIMITS.v, -dz(gp.axes[2] ?? 0) * LIMITS.omega);
  else commander.setVelocity(0, 0);
  const pressed = (i) => gp.buttons[i]?.pressed && !gamepadButtons[i];
  if (held && pressed(0)) $("jump").click();
  gamepadButtons = gp.buttons.map((b) => b.pressed);
}

// ---- start ----

window.addEventListener("DOMContentLoaded", () => {
  buildEstimateTable();
  wire();
  try {
    view = new RobotView($("view"));
  } catch (e) {
    $("view").textContent = `no 3D view: ${e.message}`;
  }
  plots = new Plots($("plots"));
  mapView = new MapView($("map"), pickGoal);
  state.mapView = mapView;
  for (const m of earlyTiles.splice(0)) mapView.onTile(m);
  const frame = () => {
    pollGamepad();
    renderBar();
    renderMode();
    renderEstimate();
    renderView();
    renderMap();
    plots.draw();
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
  // Tables that change slowly: a few times a second is enough.
  setInterval(() => {
    renderDrives();
    renderNodes();
    renderRecording();
  }, 250);
  recordRequest("GET", "");
  setInterval(() => recordRequest("GET", ""), 2000);
});
