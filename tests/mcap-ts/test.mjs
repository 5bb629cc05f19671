// Logs written by `guidebot run --out`, read with the TypeScript MCAP reader Foxglove's apps are
// built on (@mcap/core, with @mcap/support's decompressors and protobuf descriptor loader), as
// a reader that knows nothing of guidebot would: every message of every channel is decoded with
// the schema the file carries (protobuf through its FileDescriptorSet, JSON with JSON.parse and
// checked against its JSON schema). Also held: no message is empty, rays that hit nothing are
// +Infinity, and /nav/state's schema is one Foxglove's JSON-schema reader takes.
//
// The CLI is $GUIDEBOT_CLI, else the debug build under $CARGO_TARGET_DIR (default: target/).
// Run with `npm ci && npm test` in this folder (scripts/test does).

import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { after, test } from "node:test";
import { fileURLToPath } from "node:url";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers, protobufFromBinaryDescriptor } from "@mcap/support";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const target = path.resolve(root, process.env.CARGO_TARGET_DIR ?? "target");
const cli = process.env.GUIDEBOT_CLI ?? path.join(target, "debug", "guidebot");
const scratch = mkdtempSync(path.join(tmpdir(), "guidebot-mcap-ts-"));
after(() => rmSync(scratch, { recursive: true, force: true }));

/** Runs the CLI on `world` for 4 s of simulation and returns the log's bytes. */
function cliLog(world, name) {
  assert.ok(existsSync(cli), `no guidebot binary at ${cli} (build it, or set GUIDEBOT_CLI)`);
  const out = path.join(scratch, `${name}.mcap`);
  const run = spawnSync(cli, ["run", world, "--set", "duration=4", "--out", out, "-q"], {
    cwd: root,
    encoding: "utf8",
  });
  assert.equal(run.status, 0, run.stderr);
  return readFileSync(out);
}

/** The file as @mcap/core's indexed reader wants it. */
function readable(bytes) {
  return {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
}

/**
 * Foxglove's JSON-schema reader: every property of an object has one type, and an array's
 * items are not arrays (a union such as ["number", "null"], or an array of arrays, drops the
 * topic there).
 */
function assertFoxgloveTakes(schema, at) {
  const kinds = ["boolean", "string", "number", "integer", "object", "array"];
  assert.equal(schema.type, "object", at);
  for (const [name, prop] of Object.entries(schema.properties ?? {})) {
    assert.ok(kinds.includes(prop.type), `${at}.${name}: type ${JSON.stringify(prop.type)}`);
    if (prop.type === "object") assertFoxgloveTakes(prop, `${at}.${name}`);
    if (prop.type === "array") {
      const item = prop.items?.type;
      assert.ok(kinds.includes(item) && item !== "array", `${at}.${name}[]: ${JSON.stringify(item)}`);
      if (item === "object") assertFoxgloveTakes(prop.items, `${at}.${name}[]`);
    }
  }
}

/** `value` keeps to `schema` (the keywords the log's schema uses: type, properties, required, items). */
function assertConforms(value, schema, at) {
  const is = {
    object: (v) => typeof v === "object" && v !== null && !Array.isArray(v),
    array: Array.isArray,
    number: (v) => typeof v === "number" && Number.isFinite(v),
    integer: Number.isInteger,
    string: (v) => typeof v === "string",
    boolean: (v) => typeof v === "boolean",
  };
  assert.ok(is[schema.type]?.(value), `${at}: ${JSON.stringify(value)} is not ${schema.type}`);
  if (schema.type === "object") {
    for (const key of schema.required ?? []) assert.ok(key in value, `${at}.${key} missing`);
    for (const [key, v] of Object.entries(value)) {
      const prop = schema.properties?.[key];
      assert.ok(prop !== undefined || schema.additionalProperties !== false, `${at}.${key} unknown`);
      if (prop) assertConforms(v, prop, `${at}.${key}`);
    }
  }
  if (schema.type === "array") value.forEach((v, i) => assertConforms(v, schema.items, `${at}[${i}]`));
}

/** Every message of a log decoded by its channel's schema: the decoded messages by topic. */
async function decodeAll(bytes) {
  const decompressHandlers = await loadDecompressHandlers();
  const reader = await McapIndexedReader.Initialize({ readable: readable(bytes), decompressHandlers });
  const decoders = new Map();
  for (const channel of reader.channelsById.values()) {
    const schema = reader.schemasById.get(channel.schemaId);
    assert.ok(schema, `${channel.topic} has no schema`);
    if (channel.messageEncoding === "protobuf") {
      assert.equal(schema.encoding, "protobuf", channel.topic);
      const type = protobufFromBinaryDescriptor(schema.data).lookupType(schema.name);
      decoders.set(channel.id, (data) => type.toObject(type.decode(data), { longs: Number }));
    } else {
      assert.equal(channel.messageEncoding, "json", channel.topic);
      assert.equal(schema.encoding, "jsonschema", channel.topic);
      const document = JSON.parse(new TextDecoder().decode(schema.data));
      assertFoxgloveTakes(document, schema.name);
      decoders.set(channel.id, (data) => {
        const value = JSON.parse(new TextDecoder().decode(data));
        assertConforms(value, document, channel.topic);
        return value;
      });
    }
  }
  const topics = new Map();
  let count = 0;
  for await (const message of reader.readMessages()) {
    const channel = reader.channelsById.get(message.channelId);
    assert.ok(message.data.length > 0, `an empty message on ${channel.topic}`);
    const decoded = decoders.get(message.channelId)(message.data);
    if (!topics.has(channel.topic)) topics.set(channel.topic, []);
    topics.get(channel.topic).push(decoded);
    count += 1;
  }
  // The file read front to back, as a stream, holds the same messages.
  const stream = new McapStreamReader({ decompressHandlers });
  stream.append(bytes);
  let streamed = 0;
  for (let record; (record = stream.nextRecord()); ) if (record.type === "Message") streamed += 1;
  assert.ok(stream.done(), "the stream reader reached the footer");
  assert.equal(streamed, count);
  return topics;
}

/** Nothing drawn is empty: a scene update changes something, a line has points. */
function assertNoEmptyDrawing(topics) {
  for (const topic of ["/scene", "/scene/people", "/scene/robots", "/ranges"]) {
    for (const update of topics.get(topic) ?? []) {
      assert.ok((update.entities?.length ?? 0) + (update.deletions?.length ?? 0) > 0, topic);
      for (const entity of update.entities ?? []) {
        for (const line of entity.lines ?? []) assert.ok(line.points?.length > 0, `${topic}: an empty line`);
      }
    }
  }
}

test("a log of a run with people decodes, every message, with the schemas in the file", async () => {
  const topics = await decodeAll(cliLog("table2-test5", "people"));
  const ticks = topics.get("/nav/state").length;
  assert.equal(ticks, 400);
  for (const topic of ["/pose/true", "/pose/estimate", "/ranges", "/scene/people"]) {
    assert.equal(topics.get(topic).length, ticks, topic);
  }
  assert.equal(topics.get("/scene").length, 1);
  assert.equal(topics.get("/pose/true")[0].frame_id, "world");
  assert.equal(topics.get("/nav/state")[0].tick, 0);
  assert.ok(topics.get("/log").some((line) => line.message.includes("table2-test5")));
  assertNoEmptyDrawing(topics);
});

test("a lidar's rays that hit nothing read +Infinity, not its reach", async () => {
  const topics = await decodeAll(cliLog("benches/peer/worlds/b16.yaml", "lidar"));
  const scans = topics.get("/lidar");
  assert.equal(scans.length, topics.get("/nav/state").length);
  const ranges = scans.flatMap((scan) => scan.ranges);
  assert.ok(ranges.some((r) => r === Infinity), "no ray without a return");
  assert.ok(ranges.every((r) => r === Infinity || (Number.isFinite(r) && r >= 0)));
  assertNoEmptyDrawing(topics);
});
