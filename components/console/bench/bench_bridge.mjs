// Benchmark of `ascento bridge` with the operator console open in Debian's Chromium, in one run
// on one machine. Prints one JSON object:
//   latency_{50hz,1khz}_p50/p99_us: from the DDS write() of an Imu sample (`ascento topic pub`)
//     to its decode in the browser (the console's own link: @foxglove/ws-protocol and the omgidl
//     decoder); the bridge's Message Data carries the DDS source timestamp (CLOCK_REALTIME) and
//     the page reads the same clock (performance.timeOrigin + performance.now()).
//   bridge_cpu_percent: the bridge's CPU time over wall time, the interactive simulation running
//     at 1x (config/deployments/sim-interactive.yaml) with the console open and commanding.
//   close_to_last_command_ms: from the page's close to the last operator_command the bridge
//     forwards for it (seen by a second client of the bridge); goal under 200 ms.
//   hop_*, hop_1khz_*: the control path's round trip (ascento_ping / ascento_pong: Imu out,
//     StateEstimate back), back to back and at the control loop's 1 kHz, without the bridge,
//     with the bridge as deployed (the telemetry copies tm/*) and with a --full-rate bridge, a
//     client of it (a process of its own, standing for the operator's browser) subscribed to both
//     topics, interleaved over rounds; the ratios to the run without (goal for the deployed
//     bridge: within 1.05).
//
// Usage: node bench_bridge.mjs BUILD_DIR SOURCE_DIR NODE_DIR [seconds per latency run, 5] [rounds, 3]
import { spawn, spawnSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

// `--client NODE_DIR PORT TOPIC...`: this script as the bridge's client in a process of its own
// (the hop runs: it stands for the operator's browser).
if (process.argv[2] === "--client") {
  const [nodeModules, clientPort, ...topics] = process.argv.slice(3);
  const r = createRequire(path.join(path.resolve(nodeModules), "package.json"));
  const { FoxgloveClient: Client } = r("@foxglove/ws-protocol");
  const Ws = r("ws");
  const ws = new Ws(`ws://127.0.0.1:${clientPort}/`, [Client.SUPPORTED_SUBPROTOCOL]);
  ws.on("open", () => {
    const c = new Client({ ws });
    c.on("advertise", (chs) => {
      for (const ch of chs) if (topics.includes(ch.topic)) c.subscribe(ch.id);
    });
    c.on("message", () => {});
    console.log("client subscribed");
  });
  ws.on("close", () => process.exit(0));
} else {
  await main();
}

async function main() {
const [buildDir, sourceDir, nodeDir, secondsArg, roundsArg] = process.argv.slice(2);
if (!nodeDir) {
  console.error("usage: node bench_bridge.mjs BUILD_DIR SOURCE_DIR NODE_DIR [seconds] [rounds]");
  process.exit(2);
}
const seconds = Number(secondsArg ?? 5);
const rounds = Number(roundsArg ?? 3);
const req = createRequire(path.join(path.resolve(nodeDir), "package.json"));
const { chromium } = req("playwright-core");
const { FoxgloveClient } = req("@foxglove/ws-protocol");
const WebSocket = req("ws");

const bin = (n) => path.join(buildDir, "bin", n);
const domain = process.env.ASCENTO_DOMAIN_ID ?? "150";
const env = { ...process.env, ASCENTO_DOMAIN_ID: domain, SKIP_DEFAULT_XML_FILE: "1" };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const log = (s) => process.stderr.write(`${s}\n`);
const children = [];
function start(argv, extraEnv = {}) {
  const c = spawn(argv[0], argv.slice(1), { env: { ...env, ...extraEnv }, stdio: ["ignore", "pipe", "pipe"], detached: true, cwd: sourceDir });
  c.out = "";
  c.stdout.on("data", (d) => (c.out += d));
  c.stderr.on("data", (d) => (c.out += d));
  c.exited = false;
  c.on("exit", () => (c.exited = true));
  children.push(c);
  return c;
}
async function stop(c) {
  if (c.exited) return;
  try {
    process.kill(-c.pid, "SIGINT");
  } catch { return; }
  for (let i = 0; i < 100 && !c.exited; i++) await sleep(50);
  if (!c.exited) process.kill(-c.pid, "SIGKILL");
}
async function waitFor(pred, ms, what) {
  const end = Date.now() + ms;
  while (!pred()) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await sleep(20);
  }
}
async function startBridge(args, extraEnv = {}) {
  const b = start([bin("ascento-bridge"), "--port", "0", ...args], extraEnv);
  await waitFor(() => /listening on [0-9.]+:([0-9]+)/.test(b.out) || b.exited, 20000, "the bridge");
  b.port = Number(b.out.match(/listening on [0-9.]+:([0-9]+)/)[1]);
  return b;
}
function percentile(sorted, q) {
  return sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : NaN;
}
function median(v) {
  const s = v.filter(Number.isFinite).sort((a, b) => a - b);
  return s.length ? s[Math.floor(s.length / 2)] : NaN;
}
function wsClient(port) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    ws.once("error", reject);
    ws.once("open", () => resolve(new FoxgloveClient({ ws })));
  });
}
const cpuTicks = (pid) => {
  const f = fs.readFileSync(`/proc/${pid}/stat`, "utf8").split(") ")[1].split(" ");
  return Number(f[11]) + Number(f[12]); // utime, stime
};
const CLK_TCK = Number(spawnSync("getconf", ["CLK_TCK"]).stdout.toString().trim() || 100);

const browser = await chromium.launch({
  executablePath: process.env.ASCENTO_CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
    "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
const out = { benchmark: "bridge" };
try {
  // ---- latency: DDS write to the browser's decode ----
  {
    const bridge = await startBridge(["--full-rate"]);
    const page = await browser.newPage();
    await page.goto(`http://127.0.0.1:${bridge.port}/`);
    await page.waitForFunction(() => window.consoleState?.link === "connected");
    await page.evaluate((port) => {
      window.benchLatencies = [];
      window.benchConn = new window.AscentoConnection(`ws://127.0.0.1:${port}/`, {
        onState() {}, onChannels() {}, onTime() {}, onStatus() {},
        onMessage(topic, msg, ns) {
          if (topic === "imu") window.benchLatencies.push((performance.timeOrigin + performance.now()) * 1e3 - ns / 1e3);
        },
      });
      window.benchConn.subscribe("imu");
    }, bridge.port);
    for (const [name, rate] of [["50hz", 50], ["1khz", 1000]]) {
      const pub = start([bin("ascento-topic"), "pub", "imu", "{temperature_c: 30}", "--rate", String(rate), "--count", "0"]);
      await sleep(1000); // discovery, warm-up
      await page.evaluate(() => (window.benchLatencies = []));
      await sleep(seconds * 1000);
      const lat = (await page.evaluate(() => window.benchLatencies)).sort((a, b) => a - b);
      await stop(pub);
      out[`latency_${name}_samples`] = lat.length;
      out[`latency_${name}_p50_us`] = Number(percentile(lat, 0.5).toFixed(1));
      out[`latency_${name}_p99_us`] = Number(percentile(lat, 0.99).toFixed(1));
      log(`latency ${name}: ${lat.length} samples, p50 ${out[`latency_${name}_p50_us`]} us, p99 ${out[`latency_${name}_p99_us`]} us`);
    }
    await page.close();
    await stop(bridge);
  }

  // ---- CPU with the console open, and the close-to-silence time, on the interactive sim ----
  {
    const port = 20000 + (Number(domain) % 200) * 50 + 7;
    const launch = start([bin("ascento"), "launch", path.join(sourceDir, "config/deployments/sim-interactive.yaml")],
      { ASCENTO_BRIDGE_PORT: String(port), ASCENTO_BRIDGE_TOKEN: "bench" });
    await waitFor(() => /started bridge \(pid ([0-9]+)\)/.test(launch.out) && /listening on/.test(launch.out), 30000, "the deployment");
    const bridgePid = Number(launch.out.match(/started bridge \(pid ([0-9]+)\)/)[1]);
    const watcher = await wsClient(port);
    const arrivals = [];
    watcher.on("advertise", (chs) => {
      for (const ch of chs) if (ch.topic === "rt/operator_command") watcher.subscribe(ch.id);
    });
    watcher.on("message", () => arrivals.push(performance.now()));
    const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
    await page.goto(`http://127.0.0.1:${port}/?token=bench`);
    await page.waitForFunction(() => window.consoleState?.link === "connected");
    await page.click("#enable");
    await sleep(2000);
    const t0 = cpuTicks(bridgePid);
    const w0 = performance.now();
    await sleep(10000);
    out.bridge_cpu_percent = Number(((100 * (cpuTicks(bridgePid) - t0)) / CLK_TCK / ((performance.now() - w0) / 1000)).toFixed(1));
    log(`bridge CPU with the console open: ${out.bridge_cpu_percent} %`);
    const sent = arrivals.length;
    const closedAt = performance.now();
    await page.close();
    await sleep(1000);
    const last = arrivals[arrivals.length - 1];
    out.close_to_last_command_ms = Number(Math.max(0, last - closedAt).toFixed(1));
    out.commands_after_close_200ms = arrivals.filter((t) => t > closedAt + 200).length;
    log(`page closed: last command forwarded ${out.close_to_last_command_ms} ms later (${sent} before)`);
    watcher.close();
    await stop(launch);
  }

  // ---- the control path's hop with and without the bridge ----
  {
    // withBridge: "" (none), "tm" (the default bridge: the telemetry copies), "rt" (--full-rate).
    // rate: "" back-to-back round trips, else pings at that rate (the control loop's 1 kHz).
    const hop = async (withBridge, rate) => {
      let bridge = null;
      let client = null;
      if (withBridge) {
        bridge = await startBridge(withBridge === "rt" ? ["--full-rate"] : []);
        client = start([process.execPath, new URL(import.meta.url).pathname, "--client",
          nodeDir, String(bridge.port), `${withBridge}/imu`, `${withBridge}/state_estimate`]);
        await waitFor(() => client.out.includes("client subscribed") || client.exited, 20000, "the client");
      }
      const pong = start([bin("ascento_pong")]);
      await sleep(500);
      const mode = rate ? ["-p", "ping.mode=rate", "-p", `ping.rate_hz=${rate}`] : [];
      const ping = start([bin("ascento_ping"), "-p", "ping.count=3000", "-p", "ping.warmup=200", ...mode]);
      await waitFor(() => ping.exited, 120000, "ascento_ping");
      await stop(pong);
      if (client) await stop(client);
      if (bridge) await stop(bridge);
      const num = (k) => Number((ping.out.match(new RegExp(`"${k}": ([-0-9.]+)`)) ?? [])[1] ?? NaN);
      if (!Number.isFinite(num("rtt_p50_us"))) log(`ascento_ping gave no figures: ${ping.out.slice(-400)}`);
      return { p50: num("rtt_p50_us"), p99: num("rtt_p99_us") };
    };
    const ratio = (a, b) => Number((a / b).toFixed(3));
    out.hop_rounds = rounds;
    for (const [prefix, rate] of [["hop", ""], ["hop_1khz", 1000]]) {
      const runs = { without: [], tm: [], rt: [] };
      for (let r = 0; r < rounds; r++) {
        for (const k of ["without", "tm", "rt"]) runs[k].push(await hop(k === "without" ? "" : k, rate));
        log(`${prefix} round ${r + 1}: p50/p99 without ${runs.without[r].p50}/${runs.without[r].p99}, bridge on the telemetry copies ${runs.tm[r].p50}/${runs.tm[r].p99}, full-rate bridge ${runs.rt[r].p50}/${runs.rt[r].p99} us`);
      }
      for (const [k, name] of [["without", "without_bridge"], ["tm", "with_bridge"], ["rt", "with_full_rate_bridge"]]) {
        out[`${prefix}_${name}_p50_us`] = median(runs[k].map((x) => x.p50));
        out[`${prefix}_${name}_p99_us`] = median(runs[k].map((x) => x.p99));
      }
      out[`${prefix}_with_over_without_p50`] = ratio(out[`${prefix}_with_bridge_p50_us`], out[`${prefix}_without_bridge_p50_us`]);
      out[`${prefix}_with_over_without_p99`] = ratio(out[`${prefix}_with_bridge_p99_us`], out[`${prefix}_without_bridge_p99_us`]);
      out[`${prefix}_full_rate_over_without_p50`] = ratio(out[`${prefix}_with_full_rate_bridge_p50_us`], out[`${prefix}_without_bridge_p50_us`]);
      out[`${prefix}_full_rate_over_without_p99`] = ratio(out[`${prefix}_with_full_rate_bridge_p99_us`], out[`${prefix}_without_bridge_p99_us`]);
    }
  }
} finally {
  await browser.close();
  for (const c of children) await stop(c);
}
console.log(JSON.stringify(out));
process.exit(0);
}
