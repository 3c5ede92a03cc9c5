#!/usr/bin/env node
// Independent reader for aar-recorder's MCAP files: Foxglove's @mcap/core readers and
// @foxglove/omgidl-serialization, decoding every message from the schema embedded in
// the file alone (no aarsim code). Writes a JSON report the C++ tests compare with what
// the federation published.
//
//   node check.js indexed FILE OUT.json [--payloads TOPIC,...]
//       McapIndexedReader: summary, channels/schemas/encodings, statistics, every
//       message decoded in log-time order, a time-range read, selected fields and
//       (for --payloads topics) the raw payloads in hex.
//   node check.js stream FILE OUT.json
//       McapStreamReader fed the file in 64 KiB pieces (works on truncated files):
//       what a reader that scans records recovers.
//   node check.js decode FILE OUT.json
//       McapIndexedReader: every message fully decoded, in file order per channel:
//       {messages: [{topic, log_time_ns, sequence, data}]}, enums by enumerator name,
//       64-bit integers as numbers (what aar-mcap export --json is compared with).
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

const [mode, file, out, ...rest] = process.argv.slice(2);
if (!mode || !file || !out) {
  console.error("usage: check.js indexed|stream|decode FILE OUT.json [--payloads T1,T2]");
  process.exit(2);
}
let payloadTopics = new Set();
for (let i = 0; i < rest.length; ++i) {
  if (rest[i] === "--payloads") payloadTopics = new Set(rest[++i].split(","));
}

const readers = new Map(); // schema id -> MessageReader
function readerFor(schema) {
  if (!readers.has(schema.id)) {
    if (schema.encoding !== "omgidl") throw new Error(`schema ${schema.name}: encoding ${schema.encoding}`);
    const defs = parseIDL(new TextDecoder().decode(schema.data));
    readers.set(schema.id, new MessageReader(schema.name, defs));
  }
  return readers.get(schema.id);
}

function hex(u8) {
  return Buffer.from(u8.buffer, u8.byteOffset, u8.byteLength).toString("hex");
}

// Per-topic accumulation shared by both modes.
function makeReport() {
  return { channels: {}, messages: 0, decode_failures: 0, log_time_mismatches: 0, fields: {}, payloads: {} };
}
function keyOf(topic, m) {
  if ("receiver_id" in m) return m.receiver_id;
  if ("drogue_id" in m) return m.drogue_id;
  if ("tanker_id" in m) return m.tanker_id;
  if ("kind" in m && "body_id" in m) return m.kind * 65536 + m.body_id;
  if ("participant" in m) return m.participant;
  return 0;
}
function account(report, channel, schema, msg) {
  const topic = channel.topic;
  let c = report.channels[topic];
  if (!c) {
    c = report.channels[topic] = {
      schema_name: schema ? schema.name : "",
      schema_encoding: schema ? schema.encoding : "",
      message_encoding: channel.messageEncoding,
      metadata: Object.fromEntries(channel.metadata),
      count: 0,
      decoded: 0,
      first_step: null,
      last_step: null,
      keys: {},
    };
  }
  c.count++;
  report.messages++;
  let m;
  try {
    m = readerFor(schema).readMessage(msg.data);
  } catch (e) {
    report.decode_failures++;
    if (report.decode_failures < 5) console.error(`decode failed on ${topic}: ${e.message}`);
    return;
  }
  c.decoded++;
  const step = m.header.step;
  c.first_step = c.first_step === null ? step : Math.min(c.first_step, step);
  c.last_step = c.last_step === null ? step : Math.max(c.last_step, step);
  const key = keyOf(topic, m);
  c.keys[key] = (c.keys[key] || 0) + 1;
  const ns = BigInt(Math.round(m.header.sim_time * 1e9));
  if (ns !== msg.logTime || msg.publishTime !== msg.logTime) report.log_time_mismatches++;
  // A few decoded fields per topic, as rows [step, key, ...].
  let row = null;
  if (topic === "aar/GuidanceCommand")
    row = [step, key, m.probe_reference_d.x, m.probe_reference_d.y, m.probe_reference_d.z, m.phase, m.attempt];
  else if (topic === "aar/RelativeMeasurement")
    row = [step, key, m.relative_d.x, m.relative_d.y, m.relative_d.z, m.valid ? 1 : 0];
  else if (topic === "aar/ReceiverState")
    row = [step, key, m.position_ned.x, m.position_ned.y, m.position_ned.z, m.airspeed];
  else if (topic === "aar/DrogueState")
    row = [step, key, m.position_d.x, m.position_d.y, m.position_d.z, m.hose_nodes_ned.length];
  else if (topic === "aar/WindSample") row = [step, key, m.points.length, m.points[0].wind_ned.x, m.points[0].density];
  else if (topic === "aar/TestSignal") row = [step, key, Number(m.value), m.real_value];
  else if (topic === "aar/DockingEvent") row = [step, key, m.attempt, m.radial_error, m.success ? 1 : 0];
  else if (topic === "aar/TankerState") row = [step, key, m.position_ned.x, m.airspeed];
  if (row) (report.fields[topic] = report.fields[topic] || []).push(row);
  if (payloadTopics.has(topic)) (report.payloads[topic] = report.payloads[topic] || {})[`${step}:${key}`] = hex(msg.data);
}

// The file opened for McapIndexedReader (reads by offset); the caller closes fd.
async function openIndexed() {
  const fd = fs.openSync(file, "r");
  const size = fs.fstatSync(fd).size;
  const readable = {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const b = Buffer.alloc(Number(length));
      fs.readSync(fd, b, 0, Number(length), Number(offset));
      return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  return { fd, reader };
}

async function indexed() {
  const { fd, reader } = await openIndexed();
  const report = makeReport();
  report.mode = "indexed";
  report.profile = reader.header.profile;
  report.library = reader.header.library;
  report.chunk_count = reader.chunkIndexes.length;
  report.attachments = reader.attachmentIndexes.map((a) => a.name);
  report.metadata = reader.metadataIndexes.map((m) => m.name);
  const st = reader.statistics;
  report.statistics = st
    ? {
        message_count: Number(st.messageCount),
        channel_count: st.channelCount,
        schema_count: st.schemaCount,
        chunk_count: st.chunkCount,
        start_ns: st.messageStartTime.toString(),
        end_ns: st.messageEndTime.toString(),
        channel_message_counts: Object.fromEntries(
          [...st.channelMessageCounts].map(([id, n]) => [reader.channelsById.get(id).topic, Number(n)])),
      }
    : null;
  let last = -1n;
  let outOfOrder = 0;
  for await (const msg of reader.readMessages()) {
    if (msg.logTime < last) outOfOrder++;
    last = msg.logTime;
    const ch = reader.channelsById.get(msg.channelId);
    account(report, ch, reader.schemasById.get(ch.schemaId), msg);
  }
  report.out_of_order = outOfOrder;
  // Seek by time: read only the middle of the recording.
  if (st && st.messageEndTime > st.messageStartTime) {
    const span = st.messageEndTime - st.messageStartTime;
    const t0 = st.messageStartTime + span / 4n;
    const t1 = st.messageStartTime + span / 2n;
    const range = { start_ns: t0.toString(), end_ns: t1.toString(), counts: {}, min_ns: null, max_ns: null };
    for await (const msg of reader.readMessages({ startTime: t0, endTime: t1 })) {
      const topic = reader.channelsById.get(msg.channelId).topic;
      range.counts[topic] = (range.counts[topic] || 0) + 1;
      const t = msg.logTime.toString();
      if (range.min_ns === null || msg.logTime < BigInt(range.min_ns)) range.min_ns = t;
      if (range.max_ns === null || msg.logTime > BigInt(range.max_ns)) range.max_ns = t;
    }
    report.range = range;
  }
  // Data section CRC (DataEnd): CRC32 of every byte before the DataEnd record, checked
  // with @foxglove/crc (the reader itself does not check it).
  if (reader.dataSectionCrc !== undefined && reader.footer.summaryStart > 0n) {
    const { crc32 } = require("@foxglove/crc");
    const end = Number(reader.footer.summaryStart) - 13; // DataEnd = opcode + length + uint32
    const b = Buffer.alloc(end);
    fs.readSync(fd, b, 0, end, 0);
    report.data_section_crc_ok = crc32(b) === reader.dataSectionCrc;
  }
  // Attachments (the effective scenario).
  report.attachment_sizes = {};
  for await (const a of reader.readAttachments()) report.attachment_sizes[a.name] = a.data.length;
  fs.closeSync(fd);
  return report;
}

async function stream() {
  const data = fs.readFileSync(file);
  const reader = new McapStreamReader({ includeChunks: true });
  const report = makeReport();
  report.mode = "stream";
  report.chunk_count = 0;
  const schemas = new Map();
  const channels = new Map();
  let error = null;
  for (let off = 0; off < data.length && !error; off += 65536) {
    reader.append(new Uint8Array(data.buffer, data.byteOffset + off, Math.min(65536, data.length - off)));
    try {
      for (let rec; (rec = reader.nextRecord()); ) {
        if (rec.type === "Schema") schemas.set(rec.id, rec);
        else if (rec.type === "Channel") channels.set(rec.id, rec);
        else if (rec.type === "Chunk") report.chunk_count++;
        else if (rec.type === "Message") {
          const ch = channels.get(rec.channelId);
          account(report, ch, schemas.get(ch.schemaId), rec);
        }
      }
    } catch (e) {
      error = e.message;
    }
  }
  report.error = error;
  report.done = reader.done();
  report.bytes = data.length;
  return report;
}

// Enum fields by enumerator name: the parser turns an IDL enum into a module of uint32
// constants and marks each field of that type with enumType.
function namedEnums(defs, typeName, value) {
  const byName = new Map(defs.map((d) => [d.name, d]));
  function conv(type, v) {
    const d = byName.get(type);
    if (!d || typeof v !== "object" || v === null) return v;
    const out = {};
    for (const f of d.definitions) {
      if (f.isConstant) continue;
      let x = v[f.name];
      const one = (e) => {
        if (f.enumType) {
          const en = byName.get(f.enumType);
          const c = en && en.definitions.find((k) => k.isConstant && k.value === e);
          return c ? c.name : e;
        }
        if (typeof e === "bigint") return Number(e);
        return f.isComplex ? conv(f.type, e) : e;
      };
      out[f.name] = f.isArray ? Array.from(x, one) : one(x);
    }
    return out;
  }
  return conv(typeName, value);
}

async function decode() {
  const { fd, reader } = await openIndexed();
  const report = { mode: "decode", messages: [], channels: {} };
  const parsed = new Map();
  for await (const msg of reader.readMessages()) {
    const ch = reader.channelsById.get(msg.channelId);
    const schema = reader.schemasById.get(ch.schemaId);
    if (!parsed.has(schema.id)) parsed.set(schema.id, parseIDL(new TextDecoder().decode(schema.data)));
    const data = namedEnums(parsed.get(schema.id), schema.name, readerFor(schema).readMessage(msg.data));
    report.messages.push({ topic: ch.topic, log_time_ns: msg.logTime.toString(), sequence: msg.sequence, data });
    report.channels[ch.topic] = (report.channels[ch.topic] || 0) + 1;
  }
  fs.closeSync(fd);
  report.chunk_count = reader.chunkIndexes.length;
  report.decode_failures = 0;
  return report;
}

(mode === "indexed" ? indexed() : mode === "decode" ? decode() : stream())
  .then((r) => {
    fs.writeFileSync(out, JSON.stringify(r));
    const topics = Object.entries(r.channels).map(([t, c]) => `${t} ${c.count === undefined ? c : c.count}`).join(", ");
    console.log(`${mode}: ${Array.isArray(r.messages) ? r.messages.length : r.messages} messages (${topics}), ${r.decode_failures} decode failures, ` +
      `${r.chunk_count} chunks` + (r.mode === "stream" ? `, done=${r.done}` : ""));
  })
  .catch((e) => {
    console.error(`check.js ${mode} ${file}: ${e.stack || e}`);
    process.exit(1);
  });
