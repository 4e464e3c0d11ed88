// The reference readers on a coopnav recording: @mcap/core's indexed reader (opens the summary,
// reads every message with CRC checks, a time window, in reverse) and its streaming reader,
// each message decoded by protobufjs from the schema embedded in the file. Prints one JSON line;
// exits 1 with the reason when a check fails.
//   node read_mcap.cjs FILE        a complete file: indexed and streaming
//   node read_mcap.cjs FILE --cut  a file cut by a kill: streaming only, up to the cut
"use strict";
const fs = require("node:fs/promises");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");
const zstd = require("@foxglove/wasm-zstd");

const decompressHandlers = { zstd: (buffer, size) => zstd.decompress(buffer, Number(size)) };

function fail(why) {
  console.log(JSON.stringify({ ok: false, error: why }));
  process.exit(1);
}

// One decoder per schema id, from its FileDescriptorSet (imports included).
function decoders(schemasById) {
  const out = new Map();
  for (const [id, schema] of schemasById) {
    if (schema.encoding !== "protobuf") fail(`schema ${schema.name}: encoding ${schema.encoding}`);
    const root = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(schema.data));
    out.set(id, root.lookupType(schema.name));
  }
  return out;
}

// Decodes a message and checks it against its channel: the header names the message type and
// the channel's vehicle, and the publish time is the header's stamp.
function decode(types, channel, message) {
  const type = types.get(channel.schemaId);
  if (!type) fail(`channel ${channel.topic}: no schema ${channel.schemaId}`);
  const m = type.decode(message.data);
  if (type.fullName.startsWith(".foxglove.")) {
    // The standard messages (LocationFix, FrameTransform) carry the source stamp as a Timestamp.
    const t = m.timestamp;
    if (!t) fail(`${channel.topic}: a ${type.fullName} without timestamp`);
    const ns = BigInt(t.seconds.toString()) * 1000000000n + BigInt(t.nanos);
    if (ns !== message.publishTime) fail(`${channel.topic}: publish time ${message.publishTime} is not the timestamp ${ns}`);
    return m;
  }
  const h = m.header;
  if (!h) fail(`${channel.topic}: a message without header`);
  if (h.message_type !== type.fullName.slice(1)) fail(`${channel.topic}: header type ${h.message_type}`);
  if (h.vehicle !== channel.metadata.get("vehicle")) fail(`${channel.topic}: vehicle ${h.vehicle}`);
  if (BigInt(h.t_gps_ns.toString()) !== message.publishTime)
    fail(`${channel.topic}: publish time ${message.publishTime} is not the header's ${h.t_gps_ns}`);
  return m;
}

async function streamRead(path) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const bytes = await fs.readFile(path);
  const channels = new Map(), schemas = new Map();
  let types = null, messages = 0;
  for (let at = 0; at < bytes.length; at += 65536) {
    reader.append(bytes.subarray(at, Math.min(bytes.length, at + 65536)));
    for (let r; (r = reader.nextRecord()); ) {
      if (r.type === "Schema") {
        schemas.set(r.id, r);
        types = null;
      } else if (r.type === "Channel") {
        channels.set(r.id, r);
      } else if (r.type === "Message") {
        if (!types) types = decoders(schemas);
        decode(types, channels.get(r.channelId), r);
        ++messages;
      }
    }
  }
  return { messages, done: reader.done(), channels: channels.size };
}

async function main() {
  const [path, flag] = process.argv.slice(2);
  await zstd.isLoaded;
  if (flag === "--cut") {
    const s = await streamRead(path);
    console.log(JSON.stringify({ ok: true, stream: s.messages, stream_done: s.done }));
    return;
  }
  const handle = await fs.open(path, "r");
  const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle), decompressHandlers });
  // What Lichtblick requires before it reads a file through its index.
  if (reader.chunkIndexes.length === 0 || reader.channelsById.size === 0) fail("no chunk indexes or channels");
  if (!reader.statistics) fail("no Statistics record");
  const types = decoders(reader.schemasById);
  const topics = {};
  const logTimes = [];
  let last = -1n;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(m.channelId);
    decode(types, channel, m);
    topics[channel.topic] = (topics[channel.topic] || 0) + 1;
    if (m.logTime < last) fail("messages out of log-time order");
    last = m.logTime;
    logTimes.push(m.logTime);
  }
  const total = logTimes.length;
  if (BigInt(total) !== reader.statistics.messageCount)
    fail(`read ${total} messages, Statistics says ${reader.statistics.messageCount}`);
  // Seek by time: the middle third of the recording.
  const t0 = reader.statistics.messageStartTime, t1 = reader.statistics.messageEndTime;
  const start = t0 + (t1 - t0) / 3n, end = t0 + (2n * (t1 - t0)) / 3n;
  let window = 0;
  for await (const m of reader.readMessages({ startTime: start, endTime: end })) {
    if (m.logTime < start || m.logTime > end) fail("a message outside the time window");
    ++window;
  }
  const expected = logTimes.filter((t) => t >= start && t <= end).length;
  if (window !== expected) fail(`time window: ${window} messages, expected ${expected}`);
  let reverse = 0;
  for await (const m of reader.readMessages({ reverse: true })) {
    void m;
    ++reverse;
  }
  if (reverse !== total) fail(`reverse read ${reverse} of ${total}`);
  await handle.close();
  const s = await streamRead(path);
  if (s.messages !== total || !s.done) fail(`streaming reader: ${s.messages} messages, done ${s.done}`);
  console.log(JSON.stringify({ ok: true, indexed: total, stream: s.messages, window, reverse, chunks: reader.chunkIndexes.length,
    channels: reader.channelsById.size, schemas: reader.schemasById.size, topics }));
}

main().catch((e) => fail(String(e && e.stack ? e.stack : e)));
