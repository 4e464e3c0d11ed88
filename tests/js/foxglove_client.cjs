// A Foxglove WebSocket client (@foxglove/ws-protocol's FoxgloveClient, the reference) on the
// monitor's live view: waits for the advertised channels, subscribes to the standard
// foxglove.LocationFix of every expected vehicle, the FrameTransforms and the chief's
// coopnav/nav/state, decodes each message through protobufjs from the advertised schema, then
// unsubscribes and checks that nothing more arrives. Prints one JSON line; exits 1 on failure.
//   node foxglove_client.cjs ws://127.0.0.1:PORT VEHICLE,VEHICLE,... [TIMEOUT_S]
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");

const [url, vehicleList, timeoutArg] = process.argv.slice(2);
const vehicles = (vehicleList || "").split(",").filter((v) => v);
const want = 5;  // messages of each kind before it is judged
const got = { location: {}, nav: 0, tf: 0, refused: 0 };
const channels = new Map();  // id -> {channel, type}
const subs = new Map();      // subscription id -> channel id
let phase = "collect", afterUnsubscribe = 0;

function done(ok, extra) {
  console.log(JSON.stringify({ ok, ...got, afterUnsubscribe, ...extra }));
  process.exit(ok ? 0 : 1);
}
setTimeout(() => done(false, { error: `timed out in phase ${phase}` }), Number(timeoutArg || 60) * 1000);

const socket = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws: socket });
client.on("error", (e) => done(false, { error: String(e && e.message ? e.message : e) }));
client.on("serverInfo", (info) => { got.server = info.name; });
client.on("status", (s) => {
  ++got.refused;
  if (phase === "unsubscribed") {
    // Answered after the unsubscribe was handled: every frame sent before it is in already.
    phase = "quiet";
    setTimeout(() => done(afterUnsubscribe === 0, {}), 1000);
  } else if (phase === "collect") {
    done(false, { error: `status: ${s.message}` });
  }
});
client.on("advertise", (list) => {
  for (const ch of list) {
    if (ch.encoding !== "protobuf" || ch.schemaEncoding !== "protobuf") done(false, { error: `channel ${ch.topic}: ${ch.encoding}` });
    const set = descriptor.FileDescriptorSet.decode(Buffer.from(ch.schema, "base64"));
    const type = protobuf.Root.fromDescriptor(set).lookupType(ch.schemaName);
    channels.set(ch.id, { ch, type });
    const wanted = ch.schemaName === "foxglove.LocationFix" || ch.schemaName === "foxglove.FrameTransform" ||
      (ch.topic === "coopnav/nav/state" && ch.schemaName === "coopnav.v1.NavState");
    if (wanted && phase === "collect") subs.set(client.subscribe(ch.id), ch.id);
  }
});

function complete() {
  return got.nav >= want && got.tf >= want && vehicles.every((v) => (got.location[v] || 0) >= want);
}

client.on("message", ({ subscriptionId, timestamp, data }) => {
  if (phase !== "collect") {
    if (phase === "quiet") ++afterUnsubscribe;
    return;
  }
  const channelId = subs.get(subscriptionId);
  if (channelId === undefined) done(false, { error: `a frame for subscription ${subscriptionId}` });
  const { ch, type } = channels.get(channelId);
  if (typeof timestamp !== "bigint" || timestamp <= 0n) done(false, { error: "bad timestamp" });
  const m = type.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  if (ch.schemaName === "foxglove.LocationFix") {
    if (!(Math.abs(m.latitude) <= 90 && Math.abs(m.longitude) <= 180 && m.latitude !== 0))
      done(false, { error: `LocationFix ${m.frame_id}: ${m.latitude} ${m.longitude}` });
    if (ch.topic !== `coopnav/location/${m.frame_id}`) done(false, { error: `LocationFix ${m.frame_id} on ${ch.topic}` });
    got.location[m.frame_id] = (got.location[m.frame_id] || 0) + 1;
    got.lat = m.latitude;
    got.lon = m.longitude;
  } else if (ch.schemaName === "foxglove.FrameTransform") {
    if (!m.child_frame_id.startsWith("deputy") || m.parent_frame_id !== "chief" || !m.translation)
      done(false, { error: `FrameTransform ${m.parent_frame_id} -> ${m.child_frame_id}` });
    ++got.tf;
    got.baseline_m = Math.hypot(m.translation.x, m.translation.y, m.translation.z);
  } else {
    const h = m.header;
    if (!h || h.message_type !== "coopnav.v1.NavState" || h.vehicle !== ch.metadata.vehicle)
      done(false, { error: `nav/state header ${JSON.stringify(h)}` });
    ++got.nav;
    got.imu_samples = Number(m.imu_samples);
  }
  if (complete()) {
    phase = "unsubscribed";
    for (const id of subs.keys()) client.unsubscribe(id);
    // A request the server does not know: its status answer marks the end of the frames in flight.
    socket.send(JSON.stringify({ op: "coopnavPing" }));
  }
});
