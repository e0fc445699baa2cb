// The page's link to `ascento bridge`: the Foxglove WebSocket protocol (@foxglove/ws-protocol's
// client, the one Foxglove Studio uses), CDR decoded and encoded in the browser from the omgidl
// schemas the bridge advertises (@foxglove/omgidl-parser, @foxglove/omgidl-serialization).
import { FoxgloveClient } from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";

// "rt/robot_mode" and "tm/state_estimate" are the manifest's robot_mode and state_estimate.
export function logicalName(ddsName) {
  return ddsName.replace(/^(rt|tm)\//, "");
}

// Every `const TYPE NAME = VALUE;` of a flattened IDL, by name.
export function idlConstants(schema) {
  const out = new Map();
  for (const m of schema.matchAll(/const\s+\w+\s+(\w+)\s*=\s*(-?\d+)\s*;/g)) out.set(m[1], Number(m[2]));
  return out;
}

// Converts what the CDR reader gives (BigInt for 64-bit integers, typed arrays) to plain numbers.
function plain(value) {
  if (typeof value === "bigint") return Number(value);
  if (ArrayBuffer.isView(value) && !(value instanceof DataView)) return Array.from(value, plain);
  if (Array.isArray(value)) return value.map(plain);
  if (value && typeof value === "object") {
    const o = {};
    for (const [k, v] of Object.entries(value)) o[k] = plain(v);
    return o;
  }
  return value;
}

export class Connection {
  // handlers: {onState(state), onMessage(topic, msg, receiveNs), onTime(ns), onStatus(level, text),
  //            onChannels(channels)}
  constructor(url, handlers) {
    this.url = url;
    this.h = handlers;
    this.channels = new Map(); // logical topic -> {id, schemaName, reader, constants}
    this.constants = new Map(); // every IDL constant seen in any schema
    this.subscriptions = new Map(); // subscription id -> logical topic
    this.clientChannels = new Map(); // logical topic -> {id, writer}
    this.wanted = new Set();
    this.serverInfo = null;
    this.open = false;
    this.connect();
  }

  connect() {
    const ws = new WebSocket(this.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    ws.binaryType = "arraybuffer";
    const client = new FoxgloveClient({ ws });
    this.client = client;
    // The socket is open before the bridge has said who this page is (serverInfo carries the
    // role and the source id): the link is "connected" only once it has.
    client.on("open", () => {
      this.open = true;
      this.h.onState("handshake");
    });
    client.on("close", () => {
      this.open = false;
      this.client = null;
      this.channels.clear();
      this.subscriptions.clear();
      this.clientChannels.clear();
      this.h.onState("disconnected");
      setTimeout(() => this.connect(), 1000);
    });
    client.on("error", () => this.h.onState("error"));
    client.on("serverInfo", (info) => {
      this.serverInfo = info;
      this.h.onState("connected");
    });
    client.on("status", (s) => this.h.onStatus(s.level, s.message));
    client.on("time", (t) => this.h.onTime(Number(t.timestamp)));
    client.on("advertise", (list) => {
      for (const ch of list) {
        if (ch.encoding !== "cdr" || ch.schemaEncoding !== "omgidl") continue;
        const topic = logicalName(ch.topic);
        let reader = null;
        try {
          reader = new MessageReader(ch.schemaName, parseIDL(ch.schema));
        } catch (e) {
          this.h.onStatus(2, `${ch.topic}: schema ${ch.schemaName} does not parse: ${e.message}`);
          continue;
        }
        const constants = idlConstants(ch.schema);
        for (const [k, v] of constants) this.constants.set(k, v);
        this.channels.set(topic, { id: ch.id, dds: ch.topic, schemaName: ch.schemaName, schema: ch.schema, reader });
      }
      for (const topic of this.wanted) this.subscribeNow(topic);
      this.h.onChannels(this.channels);
    });
    client.on("message", (m) => {
      const topic = this.subscriptions.get(m.subscriptionId);
      const ch = topic && this.channels.get(topic);
      if (!ch) return;
      const bytes = new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength);
      let msg;
      try {
        msg = plain(ch.reader.readMessage(bytes));
      } catch (e) {
        this.h.onStatus(2, `${ch.dds}: a sample does not decode: ${e.message}`);
        return;
      }
      this.h.onMessage(topic, msg, Number(m.timestamp));
    });
  }

  get role() {
    return this.serverInfo?.metadata?.role ?? "observer";
  }
  get sourceId() {
    return Number(this.serverInfo?.metadata?.source_id ?? 0);
  }
  get mayPublish() {
    return this.open && (this.serverInfo?.capabilities ?? []).includes("clientPublish");
  }

  subscribe(topic) {
    this.wanted.add(topic);
    if (this.client && this.channels.has(topic)) this.subscribeNow(topic);
  }
  subscribeNow(topic) {
    for (const t of this.subscriptions.values()) if (t === topic) return;
    const id = this.client.subscribe(this.channels.get(topic).id);
    this.subscriptions.set(id, topic);
  }

  // Publishes `msg` (a plain object of the topic's IDL type) on a client channel of the manifest
  // topic; false when this connection may not publish or the topic is not advertised.
  publish(topic, msg) {
    if (!this.mayPublish) return false;
    let cc = this.clientChannels.get(topic);
    if (!cc) {
      const ch = this.channels.get(topic);
      if (!ch) return false;
      const writer = new MessageWriter(ch.schemaName, parseIDL(ch.schema));
      const id = this.client.advertise({ topic, encoding: "cdr", schemaName: ch.schemaName });
      cc = { id, writer };
      this.clientChannels.set(topic, cc);
    }
    this.client.sendMessage(cc.id, cc.writer.writeMessage(msg));
    return true;
  }
}
