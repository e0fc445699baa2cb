#!/usr/bin/env node
// Decodes the stack's MCAP recordings with the MCAP ecosystem's TypeScript reader
// (@mcap/core, indexed and streaming readers) and the OMG IDL CDR decoder
// (@foxglove/omgidl-parser + @foxglove/omgidl-serialization), and compares every message, field
// by field, with the values the C++ side serialized (expected.json).
//
// Usage: node check_mcap.js NODE_MODULES_PARENT DATA_DIR
//   NODE_MODULES_PARENT: the folder npm installed package.json's dependencies into
//   DATA_DIR: holds expected.json and the MCAP files it lists
// expected.json: {files, messages, and optionally compression: {FILE: "zstd" | "lz4" | ""},
// match: "topic_sequence" (messages compared per topic in sequence order, for recordings whose
// messages of one stamp came in any order; default: in log-time order), filter_topic (the topic
// read alone through the message indexes; default "imu")}.
// Exit status 0 only if every file decodes and every value matches.
"use strict";

const fs = require("fs");
const path = require("path");
const { createRequire } = require("module");

const [nodeDir, dataDir] = process.argv.slice(2);
if (!nodeDir || !dataDir) {
  console.error("usage: node check_mcap.js NODE_MODULES_PARENT DATA_DIR");
  process.exit(2);
}
const req = createRequire(path.join(path.resolve(nodeDir), "package.json"));
const { McapIndexedReader, McapStreamReader } = req("@mcap/core");
const { parseIDL } = req("@foxglove/omgidl-parser");
const { MessageReader } = req("@foxglove/omgidl-serialization");
const zstd = req("@foxglove/wasm-zstd");
const decompressLz4 = req("@foxglove/wasm-lz4");

const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => decompressLz4(buffer, Number(size)),
};

// ---- comparison ----

// Appends to `out` one line per difference between the expected JSON value and the decoded one.
// 64-bit integers are JSON strings on the expected side and BigInt on the decoded side.
function compare(expected, actual, where, out) {
  if (typeof expected === "string") {
    if (typeof actual === "bigint") {
      if (actual.toString() !== expected) out.push(`${where}: expected ${expected}n, got ${actual}n`);
    } else if (actual !== expected) {
      out.push(`${where}: expected ${JSON.stringify(expected)}, got ${String(actual)} (${typeof actual})`);
    }
  } else if (typeof expected === "number") {
    if (typeof actual !== "number" || !Object.is(actual, expected)) {
      out.push(`${where}: expected ${Object.is(expected, -0) ? "-0" : expected}, got ${Object.is(actual, -0) ? "-0" : String(actual)} (${typeof actual})`);
    }
  } else if (typeof expected === "boolean") {
    if (actual !== expected) out.push(`${where}: expected ${expected}, got ${String(actual)} (${typeof actual})`);
  } else if (Array.isArray(expected)) {
    const isList = Array.isArray(actual) || (ArrayBuffer.isView(actual) && !(actual instanceof DataView));
    if (!isList) {
      out.push(`${where}: expected an array of ${expected.length}, got ${typeof actual}`);
      return;
    }
    if (actual.length !== expected.length) {
      out.push(`${where}: expected ${expected.length} elements, got ${actual.length}`);
      return;
    }
    for (let i = 0; i < expected.length; ++i) compare(expected[i], actual[i], `${where}[${i}]`, out);
  } else if (expected !== null && typeof expected === "object") {
    if (actual === null || typeof actual !== "object") {
      out.push(`${where}: expected a struct, got ${String(actual)}`);
      return;
    }
    for (const k of Object.keys(expected)) {
      if (!(k in actual)) out.push(`${where}.${k}: missing in the decoded message`);
      else compare(expected[k], actual[k], `${where}.${k}`, out);
    }
    for (const k of Object.keys(actual)) {
      if (!(k in expected)) out.push(`${where}.${k}: decoded but not in the expected values`);
    }
  } else {
    out.push(`${where}: unexpected expected value ${String(expected)}`);
  }
}

// Every leaf path of a JSON value, for the negative control.
function leaves(v, p = []) {
  if (Array.isArray(v)) return v.flatMap((e, i) => leaves(e, [...p, i]));
  if (v !== null && typeof v === "object") return Object.keys(v).flatMap((k) => leaves(v[k], [...p, k]));
  return [p];
}
function perturbed(v, p) {
  const copy = structuredClone(v);
  let o = copy;
  for (const k of p.slice(0, -1)) o = o[k];
  const k = p[p.length - 1];
  const x = o[k];
  if (typeof x === "boolean") o[k] = !x;
  else if (typeof x === "number") o[k] = Object.is(x, 0) ? -0 : Object.is(x, -0) ? 0 : x === 0 ? 1 : -x;
  else if (typeof x === "string") o[k] = /^-?\d+$/.test(x) ? (BigInt(x) ^ 1n).toString() : x + "~";
  return copy;
}

// ---- reading ----

const failures = [];
function fail(msg) {
  failures.push(msg);
}

const decoders = new Map();
function decoderFor(schema) {
  const key = `${schema.id}:${schema.name}`;
  if (!decoders.has(key)) {
    if (schema.encoding !== "omgidl") throw new Error(`schema ${schema.name}: encoding ${schema.encoding}, expected omgidl`);
    const text = new TextDecoder().decode(schema.data);
    decoders.set(key, new MessageReader(schema.name, parseIDL(text)));
  }
  return decoders.get(key);
}

function checkMessages(label, got, expected) {
  if (got.length !== expected.length) {
    fail(`${label}: ${got.length} messages decoded, ${expected.length} expected`);
  }
  let mismatches = 0;
  for (let i = 0; i < Math.min(got.length, expected.length); ++i) {
    const g = got[i];
    const e = expected[i];
    const diffs = [];
    if (g.topic !== e.topic) diffs.push(`topic ${g.topic}, expected ${e.topic}`);
    if (g.schema !== e.schema) diffs.push(`schema ${g.schema}, expected ${e.schema}`);
    if (g.sequence !== e.sequence) diffs.push(`sequence ${g.sequence}, expected ${e.sequence}`);
    if (g.logTime.toString() !== e.log_time) diffs.push(`log time ${g.logTime}, expected ${e.log_time}`);
    if (g.publishTime.toString() !== e.publish_time) diffs.push(`publish time ${g.publishTime}, expected ${e.publish_time}`);
    if (g.size !== e.size) diffs.push(`payload ${g.size} bytes, expected ${e.size}`);
    compare(e.value, g.value, "value", diffs);
    if (diffs.length) {
      if (++mismatches <= 5) fail(`${label}: message ${i} (${e.topic}): ${diffs.slice(0, 8).join("; ")}`);
    }
  }
  if (mismatches > 5) fail(`${label}: ${mismatches} messages differ in all`);
}

async function readIndexed(file, compression, expectedCount, filterTopic) {
  const handle = await fs.promises.open(file, "r");
  try {
    const size = BigInt((await handle.stat()).size);
    const readable = {
      size: async () => size,
      read: async (offset, length) => {
        const buf = new Uint8Array(Number(length));
        await handle.read(buf, 0, Number(length), Number(offset));
        return buf;
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    const label = `${path.basename(file)} (indexed)`;
    if (reader.header.profile !== "") fail(`${label}: header profile ${JSON.stringify(reader.header.profile)}, expected ""`);
    if (!reader.statistics) fail(`${label}: no Statistics record in the summary`);
    else if (reader.statistics.messageCount !== BigInt(expectedCount)) {
      fail(`${label}: statistics count ${reader.statistics.messageCount}, expected ${expectedCount}`);
    }
    if (reader.chunkIndexes.length < 2) fail(`${label}: ${reader.chunkIndexes.length} chunk indexes, expected several`);
    for (const ci of reader.chunkIndexes) {
      if (ci.compression !== compression) fail(`${label}: chunk at ${ci.chunkStartOffset} compression "${ci.compression}", expected "${compression}"`);
      if (ci.messageIndexOffsets.size === 0) fail(`${label}: chunk at ${ci.chunkStartOffset} has no message indexes`);
    }
    for (const ch of reader.channelsById.values()) {
      if (ch.messageEncoding !== "cdr") fail(`${label}: channel ${ch.topic} encoding ${ch.messageEncoding}`);
    }
    const got = [];
    for await (const m of reader.readMessages()) {
      const ch = reader.channelsById.get(m.channelId);
      const schema = reader.schemasById.get(ch.schemaId);
      got.push({
        topic: ch.topic, schema: schema.name, sequence: m.sequence, logTime: m.logTime,
        publishTime: m.publishTime, size: m.data.byteLength, value: decoderFor(schema).readMessage(m.data),
      });
    }
    // The message indexes must also allow reading a single topic.
    let imu = 0;
    for await (const m of reader.readMessages({ topics: [filterTopic] })) {
      if (reader.channelsById.get(m.channelId).topic !== filterTopic) fail(`${label}: topic filter let another topic through`);
      ++imu;
    }
    return { got, imu };
  } finally {
    await handle.close();
  }
}

function readStreaming(file) {
  const label = `${path.basename(file)} (streaming)`;
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(fs.readFileSync(file));
  const schemas = new Map();
  const channels = new Map();
  const got = [];
  const seen = new Set();
  let record;
  while ((record = reader.nextRecord())) {
    seen.add(record.type);
    if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") channels.set(record.id, record);
    else if (record.type === "Message") {
      const ch = channels.get(record.channelId);
      const schema = schemas.get(ch.schemaId);
      got.push({
        topic: ch.topic, schema: schema.name, sequence: record.sequence, logTime: record.logTime,
        publishTime: record.publishTime, size: record.data.byteLength, value: decoderFor(schema).readMessage(record.data),
      });
    }
  }
  if (!reader.done()) fail(`${label}: the stream reader did not reach the end of the file`);
  for (const t of ["Header", "Schema", "Channel", "Message", "MessageIndex", "DataEnd", "Statistics", "ChunkIndex", "SummaryOffset", "Footer"]) {
    if (!seen.has(t)) fail(`${label}: no ${t} record seen`);
  }
  return got;
}

async function main() {
  await zstd.isLoaded;
  await decompressLz4.isLoaded;
  const expected = JSON.parse(fs.readFileSync(path.join(dataDir, "expected.json"), "utf8"));
  // Per topic in sequence order: the order both sides agree on whatever the ties in log time.
  const byTopicSequence = expected.match === "topic_sequence";
  if (expected.match !== undefined && !byTopicSequence) throw new Error(`expected.json: unknown match ${expected.match}`);
  const ordered = (list) => (byTopicSequence
    ? [...list].sort((a, b) => (a.topic < b.topic ? -1 : a.topic > b.topic ? 1 : a.sequence - b.sequence))
    : list);
  const msgs = ordered(expected.messages);
  if (msgs.length === 0) throw new Error("expected.json lists no messages");
  const compressionOf = { "interop_none.mcap": "", "interop_zstd.mcap": "zstd", "interop_lz4.mcap": "lz4", ...(expected.compression ?? {}) };
  const filterTopic = expected.filter_topic ?? "imu";
  let firstDecoded = null;
  for (const name of expected.files) {
    const file = path.join(dataDir, name);
    if (!(name in compressionOf)) throw new Error(`expected.json: no compression given for ${name}`);
    const { got, imu } = await readIndexed(file, compressionOf[name], msgs.length, filterTopic);
    const gotOrdered = ordered(got);
    checkMessages(`${name} (indexed)`, gotOrdered, msgs);
    const imuExpected = msgs.filter((m) => m.topic === filterTopic).length;
    if (imuExpected === 0) fail(`${name}: no ${filterTopic} message expected, the topic filter is not checked`);
    if (imu !== imuExpected) fail(`${name} (indexed): ${imu} ${filterTopic} messages with a topic filter, expected ${imuExpected}`);
    checkMessages(`${name} (streaming)`, ordered(readStreaming(file)), msgs);
    firstDecoded = firstDecoded ?? gotOrdered;
  }

  // Negative control: changing any single expected leaf of the first message of every topic must
  // be noticed, so no field escapes the comparison.
  const topicsDone = new Set();
  let controls = 0;
  for (let i = 0; i < msgs.length && firstDecoded && i < firstDecoded.length; ++i) {
    if (topicsDone.has(msgs[i].topic)) continue;
    topicsDone.add(msgs[i].topic);
    for (const p of leaves(msgs[i].value)) {
      const diffs = [];
      compare(perturbed(msgs[i].value, p), firstDecoded[i].value, "value", diffs);
      ++controls;
      if (diffs.length === 0) fail(`negative control: changing ${msgs[i].topic} ${p.join(".")} went unnoticed`);
    }
  }

  const topics = new Set(msgs.map((m) => m.topic));
  if (failures.length) {
    for (const f of failures) console.error("FAIL " + f);
    console.error(`${failures.length} failure(s)`);
    process.exit(1);
  }
  console.log(`OK: ${expected.files.length} files x ${msgs.length} messages on ${topics.size} topics decoded by @mcap/core ` +
    `(indexed and streaming) and @foxglove/omgidl-serialization; every field matches; ${controls} negative controls caught`);
}

main().catch((e) => {
  console.error("FAIL " + (e && e.stack ? e.stack : e));
  process.exit(1);
});
