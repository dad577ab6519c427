// node check.mjs FILE.mcap EXPECTED.json
// Reads an MCAP file written by `etdmpc export --mcap` with the reference reader @mcap/core,
// twice: McapStreamReader (start to end, CRCs checked) and McapIndexedReader (footer, summary,
// chunk indexes, CRCs checked), and checks
//   - both readers see the same messages, and the summary's statistics count them;
//   - every message decodes as JSON and validates against its channel's schema as the file
//     embeds it (see validate() below for the subset of JSON Schema checked);
//   - log_time = publish_time, the per-instant topics have one message per instant at the
//     expected times, the static ones one at the first instant;
//   - the numbers EXPECTED.json gives, worked out from the record by the caller:
//     {"times_ns": ["0", ...], "uavs": n, "zones": z, "solves_total": [per instant],
//      "record": the record's file name}
// Prints one line "ok: ..." and exits 0, or a line per problem and exits 1.
import { readFileSync } from "node:fs";
import { open } from "node:fs/promises";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";

const [file, expectedFile] = process.argv.slice(2);
if (!file || !expectedFile) {
  console.error("usage: node check.mjs FILE.mcap EXPECTED.json");
  process.exit(2);
}
const expected = JSON.parse(readFileSync(expectedFile, "utf8"));
const problems = [];
const fail = (text) => {
  if (problems.length < 20) problems.push(text);
};

// JSON Schema, the part the embedded schemas use: type (one or a list), properties, required,
// additionalProperties (false or a schema), items, minimum, maximum, oneOf of consts. Stricter
// than JSON Schema in one way: a property the schema does not declare is an error even where
// additionalProperties is not given (Foxglove's schemas leave it open; a misspelt field would
// be ignored by the viewers, not drawn). A keyword outside this list is an error, so that the
// check never passes by skipping what it does not know.
const annotations = new Set(["title", "description", "$comment", "contentEncoding"]);
const known = new Set([
  "type", "properties", "required", "additionalProperties", "items", "minimum", "maximum", "oneOf",
  "const",
]);
function typeOf(value) {
  if (value === null) return "null";
  if (Array.isArray(value)) return "array";
  if (typeof value === "number") return Number.isInteger(value) ? "integer" : "number";
  return typeof value;
}
function validate(value, schema, path, fail) {
  for (const key of Object.keys(schema)) {
    if (!annotations.has(key) && !known.has(key)) {
      fail(`${path}: schema keyword ${key} not checked`);
    }
  }
  if ("const" in schema && value !== schema.const) fail(`${path}: expected ${schema.const}`);
  if (schema.oneOf) {
    const matches = schema.oneOf.filter((s) => "const" in s && s.const === value).length;
    if (matches !== 1) fail(`${path}: ${JSON.stringify(value)} is none of the schema's constants`);
  }
  if (schema.type) {
    const types = Array.isArray(schema.type) ? schema.type : [schema.type];
    const t = typeOf(value);
    if (!types.includes(t) && !(t === "integer" && types.includes("number"))) {
      fail(`${path}: expected ${types.join(" or ")}, got ${t}`);
      return;
    }
  }
  if (typeof value === "number") {
    if (!Number.isFinite(value)) fail(`${path}: not a finite number`);
    if ("minimum" in schema && value < schema.minimum) fail(`${path}: below ${schema.minimum}`);
    if ("maximum" in schema && value > schema.maximum) fail(`${path}: above ${schema.maximum}`);
  }
  if (Array.isArray(value) && schema.items) {
    value.forEach((v, i) => validate(v, schema.items, `${path}[${i}]`, fail));
  }
  if (typeOf(value) === "object") {
    const properties = schema.properties ?? {};
    for (const name of schema.required ?? []) {
      if (!(name in value)) fail(`${path}: required field ${name} missing`);
    }
    for (const [name, v] of Object.entries(value)) {
      if (name in properties) {
        validate(v, properties[name], `${path}.${name}`, fail);
      } else if (typeof schema.additionalProperties === "object") {
        validate(v, schema.additionalProperties, `${path}.${name}`, fail);
      } else {
        fail(`${path}.${name}: not a field of the schema`);
      }
    }
  }
}

const bytes = readFileSync(file);

// 1. Start to end.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const streamed = [];
let streamMetadata = 0;
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Message") streamed.push(record);
  if (record.type === "Metadata") ++streamMetadata;
}
if (!stream.done()) fail("McapStreamReader: the file does not end as a complete MCAP file");

// 2. Through the index.
const handle = await open(file, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    await handle.read(buffer, 0, Number(length), Number(offset));
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });
const decoder = new TextDecoder("utf-8", { fatal: true });
const schemas = new Map();
for (const [id, schema] of reader.schemasById) {
  if (schema.encoding !== "jsonschema") fail(`schema ${schema.name}: encoding ${schema.encoding}`);
  schemas.set(id, JSON.parse(decoder.decode(schema.data)));
}
const topics = new Map();  // topic -> [log times]
const messages = new Map();  // topic -> [decoded]
let indexed = 0;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  ++indexed;
  const channel = reader.channelsById.get(m.channelId);
  if (channel.messageEncoding !== "json") {
    fail(`${channel.topic}: encoding ${channel.messageEncoding}`);
  }
  if (m.logTime !== m.publishTime) fail(`${channel.topic}: publish_time differs from log_time`);
  let message;
  try {
    message = JSON.parse(decoder.decode(m.data));
  } catch (e) {
    fail(`${channel.topic} at ${m.logTime}: not JSON (${e.message})`);
    continue;
  }
  validate(message, schemas.get(channel.schemaId), `${channel.topic}@${m.logTime}`, fail);
  if (!topics.has(channel.topic)) {
    topics.set(channel.topic, []);
    messages.set(channel.topic, []);
  }
  topics.get(channel.topic).push(m.logTime);
  messages.get(channel.topic).push(message);
}
if (indexed !== streamed.length) {
  fail(`indexed reader: ${indexed} messages, stream reader: ${streamed.length}`);
}
if (reader.statistics === undefined) fail("no Statistics record");
else if (reader.statistics.messageCount !== BigInt(indexed)) {
  fail(`statistics count ${reader.statistics.messageCount} messages, the file holds ${indexed}`);
}
if (reader.metadataIndexes.length !== streamMetadata || streamMetadata !== 2) {
  fail(`metadata: ${reader.metadataIndexes.length} indexed, ${streamMetadata} in the file, ` +
    "expected 2");
}
for await (const md of reader.readMetadata({ name: "etdmpc.export" })) {
  const record = md.metadata.get("record");
  if (record !== expected.record) fail(`etdmpc.export names ${record}, not ${expected.record}`);
}
await handle.close();

// The validator can fail: the first message of each topic spoilt three ways must be refused.
for (const [topic, list] of messages) {
  const channel = [...reader.channelsById.values()].find((c) => c.topic === topic);
  const schema = schemas.get(channel.schemaId);
  const spoilt = [
    ["an unknown field", (m) => ({ ...m, bogus: 1 })],
    ["a string for a number or an object", (m) => {
      const key = Object.keys(m).find((k) => typeof m[k] !== "string");
      return { ...m, [key]: "x" };
    }],
    ["a field's entry of the wrong type", (m) => {
      const copy = structuredClone(m);
      const walk = (v) => {  // the first number met becomes a boolean
        for (const [k, x] of Object.entries(v)) {
          if (typeof x === "number") { v[k] = true; return true; }
          if (x && typeof x === "object" && walk(x)) return true;
        }
        return false;
      };
      return walk(copy) ? copy : null;
    }],
  ];
  for (const [what, spoil] of spoilt) {
    const bad = spoil(list[0]);
    if (bad === null) continue;
    let refused = false;
    validate(bad, schema, topic, () => { refused = true; });
    if (!refused) fail(`${topic}: the validator let ${what} through`);
  }
}

// 3. What the record says.
const times = expected.times_ns.map(BigInt);
const same = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);
for (const topic of ["/uavs", "/slots", "/poses", "/metrics"]) {
  if (!same(topics.get(topic) ?? [], times)) {
    const n = topics.get(topic)?.length ?? 0;
    fail(`${topic}: ${n} messages, not one per instant at the record's times`);
  }
}
for (const topic of ["/zones", "/reference"]) {
  if (!same(topics.get(topic) ?? [], [times[0]])) {
    fail(`${topic}: not one message at the first instant`);
  }
}
if (topics.size !== 6) fail(`${topics.size} topics, expected 6`);
(messages.get("/uavs") ?? []).forEach((m, k) => {
  if (m.entities.length !== expected.uavs) fail(`/uavs[${k}]: ${m.entities.length} entities`);
});
(messages.get("/poses") ?? []).forEach((m, k) => {
  if (m.poses.length !== expected.uavs) fail(`/poses[${k}]: ${m.poses.length} poses`);
});
(messages.get("/metrics") ?? []).forEach((m, k) => {
  if (m.solves_total !== expected.solves_total[k]) {
    fail(`/metrics[${k}]: solves_total ${m.solves_total}, the record ${expected.solves_total[k]}`);
  }
  const solves = Object.values(m.solves).reduce((a, b) => a + b, 0);
  if (solves !== m.solves_total) fail(`/metrics[${k}]: solves by condition add up to ${solves}`);
  if (BigInt(Math.round(m.t * 1e9)) !== times[k]) {
    fail(`/metrics[${k}]: t ${m.t} is not its log time`);
  }
});
const zones = messages.get("/zones")?.[0]?.entities ?? [];
if (zones.length !== expected.zones) {
  fail(`/zones: ${zones.length} zones, the record ${expected.zones}`);
}

if (problems.length > 0) {
  for (const p of problems) console.log(`FAILED: ${p}`);
  process.exit(1);
}
console.log(
  `ok: ${indexed} messages on ${topics.size} topics, ` +
    `${expected.uavs} UAV(s) over ${times.length} instants, ` +
    `${reader.chunkIndexes.length} chunk(s), every message valid against its schema`,
);
