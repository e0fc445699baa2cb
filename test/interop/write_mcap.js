#!/usr/bin/env node
// The other direction: the MCAP ecosystem's TypeScript writer (@mcap/core McapWriter) writes
// the messages of interop_none.mcap (read with its stream reader) again, so the project's reader
// can be checked on files it did not write (mcap_interop_reader).
//
// Usage: node write_mcap.js NODE_MODULES_PARENT DATA_DIR
// Writes DATA_DIR/ts_chunked.mcap (uncompressed chunks), ts_zstd.mcap (zstd chunks) and
// ts_unchunked.mcap (messages outside chunks), each with a Metadata record and an Attachment.
"use strict";

const fs = require("fs");
const path = require("path");
const { createRequire } = require("module");

const [nodeDir, dataDir] = process.argv.slice(2);
if (!nodeDir || !dataDir) {
  console.error("usage: node write_mcap.js NODE_MODULES_PARENT DATA_DIR");
  process.exit(2);
}
const req = createRequire(path.join(path.resolve(nodeDir), "package.json"));
const { McapStreamReader, McapWriter } = req("@mcap/core");
const zstd = req("@foxglove/wasm-zstd");

class FileWritable {
  constructor(file) {
    this.fd = fs.openSync(file, "w");
    this.pos = 0n;
  }
  async write(buffer) {
    fs.writeSync(this.fd, buffer);
    this.pos += BigInt(buffer.byteLength);
  }
  position() {
    return this.pos;
  }
  close() {
    fs.closeSync(this.fd);
  }
}

async function main() {
  await zstd.isLoaded;
  const reader = new McapStreamReader();
  reader.append(fs.readFileSync(path.join(dataDir, "interop_none.mcap")));
  const records = [];
  let r;
  while ((r = reader.nextRecord())) records.push(r);

  const variants = [
    { file: "ts_chunked.mcap", options: { useChunks: true, chunkSize: 4096 } },
    {
      file: "ts_zstd.mcap",
      options: {
        useChunks: true,
        chunkSize: 8192,
        compressChunk: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
      },
    },
    { file: "ts_unchunked.mcap", options: { useChunks: false } },
  ];
  for (const v of variants) {
    const out = new FileWritable(path.join(dataDir, v.file));
    const writer = new McapWriter({ writable: out, ...v.options });
    await writer.start({ profile: "", library: "@mcap/core interop" });
    const schemaIds = new Map();
    const channelIds = new Map();
    let messages = 0;
    for (const rec of records) {
      if (rec.type === "Schema") {
        schemaIds.set(rec.id, await writer.registerSchema({ name: rec.name, encoding: rec.encoding, data: rec.data }));
      } else if (rec.type === "Channel") {
        channelIds.set(rec.id, await writer.registerChannel({
          topic: rec.topic, schemaId: schemaIds.get(rec.schemaId), messageEncoding: rec.messageEncoding, metadata: rec.metadata,
        }));
      } else if (rec.type === "Message") {
        await writer.addMessage({
          channelId: channelIds.get(rec.channelId), sequence: rec.sequence, logTime: rec.logTime,
          publishTime: rec.publishTime, data: rec.data,
        });
        if (++messages === 100) {
          await writer.addAttachment({
            name: "notes.txt", mediaType: "text/plain", logTime: rec.logTime, createTime: 0n,
            data: new TextEncoder().encode("an attachment the reader must skip"),
          });
        }
      }
    }
    await writer.addMetadata({ name: "interop", metadata: new Map([["writer", "@mcap/core"]]) });
    await writer.end();
    out.close();
    console.log(`wrote ${v.file}: ${messages} messages`);
  }
}

main().catch((e) => {
  console.error("FAIL " + (e && e.stack ? e.stack : e));
  process.exit(1);
});
