#!/usr/bin/env node
// Check diffobs MCAP files with Foxglove's own libraries.
//
//   cd tests/node && npm ci && node validate_mcap.mjs RUN.mcap [RUN2.mcap ...]
//
// For each file:
//   * open it with @mcap/core's McapIndexedReader (an @mcap/nodejs FileHandleReadable, the
//     decompressors of @mcap/support), read every message with readMessages() and count them per
//     topic; log_time must never decrease in that order, and the totals must equal the Statistics
//     record (messageCount and channelMessageCounts);
//   * read the file again front to back with McapStreamReader (CRCs checked): log_time must never
//     decrease in the file's own order, and that order must be the same messages, byte for byte,
//     as readMessages() gave;
//   * every message must be UTF-8 JSON that JSON.parse accepts (so no NaN/Infinity) with only
//     finite numbers; a foxglove.* channel is validated with ajv against the JSON Schema of that
//     type from @foxglove/schemas, every other channel against its own embedded jsonschema;
//   * a foxglove.* message with a top-level timestamp {sec, nsec} must have integer sec and nsec
//     with sec*1e9 + nsec == log_time; a message with a numeric `t` must have t == log_time/1e9
//     (to 1 ns), and publish_time must equal log_time (docs/mcap.md).
// Prints a summary per file, the problems found, and a last line `N passed, M failed` (files).
// Exit status: 0 when every file passed, 1 when any failed, 2 on bad usage.

import { open, stat } from "node:fs/promises";
import { createRequire } from "node:module";
import { basename } from "node:path";
import { isDeepStrictEqual } from "node:util";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import Ajv from "ajv";
import Ajv2019 from "ajv/dist/2019.js";
import Ajv2020 from "ajv/dist/2020.js";

const require = createRequire(import.meta.url);
// The documented entry point for the JSON Schemas: an object keyed by short type name
// (Log, FrameTransform, ...), each schema titled with its full name ("foxglove.Log").
const foxgloveJsonSchemas = require("@foxglove/schemas/jsonschema");
const FOXGLOVE_SCHEMAS = new Map(
  Object.values(foxgloveJsonSchemas)
    .filter((s) => s && typeof s === "object" && typeof s.title === "string")
    .map((s) => [s.title, s]),
);

const MAX_EXAMPLES_PER_CHANNEL = 3; // failing messages shown per channel and kind of problem
const STREAM_READ_BYTES = 1 << 20;
const T_TOLERANCE_S = 1e-9;

function makeAjv(schema) {
  const opts = { strict: false, allErrors: true, addUsedSchema: false };
  const draft = typeof schema?.$schema === "string" ? schema.$schema : "";
  if (draft.includes("2020-12")) return new Ajv2020(opts);
  if (draft.includes("2019-09")) return new Ajv2019(opts);
  return new Ajv(opts);
}

function compileSchema(schema) {
  return makeAjv(schema).compile(schema);
}

function formatAjvErrors(errors) {
  const list = errors ?? [];
  // A oneOf of consts (Foxglove's enums) fails with one `const` error per allowed value: fold them.
  const oneOfPaths = new Set(list.filter((e) => e.keyword === "oneOf").map((e) => e.instancePath));
  const allowed = new Map();
  const out = [];
  for (const e of list) {
    const where = e.instancePath === "" ? "(root)" : e.instancePath;
    if (e.keyword === "const" && oneOfPaths.has(e.instancePath)) {
      if (!allowed.has(where)) {
        allowed.set(where, []);
        out.push(where);
      }
      allowed.get(where).push(e.params.allowedValue);
      continue;
    }
    if (e.keyword === "oneOf" && allowed.has(where)) continue;
    const extra =
      e.keyword === "additionalProperties"
        ? ` '${e.params.additionalProperty}'`
        : e.keyword === "enum"
          ? ` ${JSON.stringify(e.params.allowedValues)}`
          : "";
    out.push(`${where} ${e.message}${extra}`);
  }
  return out
    .map((x) => (allowed.has(x) ? `${x} must be one of ${JSON.stringify(allowed.get(x))}` : x))
    .filter((x, i, a) => a.indexOf(x) === i)
    .slice(0, 5)
    .join("; ");
}

/** Path of the first number that is not finite (JSON.parse turns 1e400 into Infinity). */
function findNonFinite(value, path = "") {
  if (typeof value === "number") return Number.isFinite(value) ? undefined : path || "(root)";
  if (value && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) {
      const found = findNonFinite(v, `${path}/${k}`);
      if (found !== undefined) return found;
    }
  }
  return undefined;
}

class ChannelCheck {
  constructor(channel, schema) {
    this.channel = channel;
    this.schema = schema;
    this.count = 0n;
    this.invalid = 0n; // messages with at least one problem
    this.examples = new Map(); // kind -> [text]
    this.kindCounts = new Map(); // kind -> count
    this.validate = undefined;
    this.validatorSource = "none";
    this.isFoxglove = false;
    this.setupProblem = undefined;
    this.note = undefined;
    this.#setup();
  }

  #setup() {
    const { channel, schema } = this;
    if (channel.messageEncoding !== "json") {
      this.setupProblem = `message encoding '${channel.messageEncoding}', expected 'json'`;
      return;
    }
    if (!schema) {
      this.setupProblem = "no schema (schemaId 0); expected a jsonschema schema";
      return;
    }
    if (schema.encoding !== "jsonschema") {
      this.setupProblem = `schema '${schema.name}' has encoding '${schema.encoding}', expected 'jsonschema'`;
      return;
    }
    let embedded;
    try {
      embedded = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(schema.data));
    } catch (err) {
      this.setupProblem = `embedded schema '${schema.name}' is not JSON: ${err.message}`;
      return;
    }
    if (schema.name.startsWith("foxglove.")) {
      this.isFoxglove = true;
      const official = FOXGLOVE_SCHEMAS.get(schema.name);
      if (!official) {
        this.setupProblem = `schema name '${schema.name}' is not a type of @foxglove/schemas`;
        return;
      }
      this.validate = compileSchema(official);
      this.validatorSource = "@foxglove/schemas";
      if (!isDeepStrictEqual(embedded, official)) {
        this.note = "embedded schema differs from @foxglove/schemas' (validated against the latter)";
      }
    } else {
      if (embedded === null || typeof embedded !== "object" || Array.isArray(embedded)) {
        this.setupProblem = `embedded schema '${schema.name}' is not a JSON object`;
        return;
      }
      try {
        this.validate = compileSchema(embedded);
      } catch (err) {
        this.setupProblem = `embedded schema '${schema.name}' does not compile: ${err.message}`;
        return;
      }
      this.validatorSource = "embedded";
    }
  }

  #fail(kind, text, state) {
    state.bad = true;
    this.kindCounts.set(kind, (this.kindCounts.get(kind) ?? 0) + 1);
    const list = this.examples.get(kind) ?? [];
    if (list.length < MAX_EXAMPLES_PER_CHANNEL) list.push(text);
    this.examples.set(kind, list);
  }

  check(message) {
    this.count += 1n;
    const state = { bad: false };
    const at = `seq ${message.sequence} log_time ${message.logTime}`;
    if (message.publishTime !== message.logTime) {
      this.#fail("publish_time", `${at}: publish_time ${message.publishTime} != log_time`, state);
    }
    if (this.validate || this.channel.messageEncoding === "json") {
      this.#checkJson(message, at, state);
    }
    if (state.bad) this.invalid += 1n;
  }

  #checkJson(message, at, state) {
    let text;
    try {
      text = new TextDecoder("utf-8", { fatal: true }).decode(message.data);
    } catch {
      this.#fail("parse", `${at}: message bytes are not UTF-8`, state);
      return;
    }
    let value;
    try {
      value = JSON.parse(text);
    } catch (err) {
      const hint = /\b(NaN|-?Infinity)\b/.test(text) ? " (the text contains NaN/Infinity)" : "";
      this.#fail("parse", `${at}: JSON.parse failed: ${err.message}${hint}: ${text.slice(0, 120)}`, state);
      return;
    }
    const nonFinite = findNonFinite(value);
    if (nonFinite !== undefined) {
      this.#fail("non-finite", `${at}: ${nonFinite} is not a finite number`, state);
    }
    if (this.validate && !this.validate(value)) {
      this.#fail("schema", `${at}: ${formatAjvErrors(this.validate.errors)}`, state);
    }
    if (value === null || typeof value !== "object") return;
    if (this.isFoxglove && value.timestamp !== undefined) {
      const ts = value.timestamp;
      if (!ts || typeof ts !== "object" || !Number.isSafeInteger(ts.sec) || !Number.isSafeInteger(ts.nsec)) {
        this.#fail("timestamp", `${at}: timestamp ${JSON.stringify(ts)} needs integer sec and nsec`, state);
      } else {
        const ns = BigInt(ts.sec) * 1_000_000_000n + BigInt(ts.nsec);
        if (ns !== message.logTime) {
          this.#fail("timestamp", `${at}: timestamp ${ts.sec}s ${ts.nsec}ns = ${ns} ns != log_time`, state);
        }
      }
    }
    if (typeof value.t === "number" && Number.isFinite(value.t)) {
      if (Math.abs(value.t - Number(message.logTime) / 1e9) > T_TOLERANCE_S) {
        this.#fail("t", `${at}: t = ${value.t} s != log_time / 1e9`, state);
      }
    }
  }

  problems() {
    const out = [];
    const name = `${this.channel.topic} (${this.schema?.name ?? "no schema"})`;
    if (this.setupProblem) out.push(`${name}: ${this.setupProblem}`);
    for (const [kind, list] of this.examples) {
      const n = this.kindCounts.get(kind);
      out.push(`${name}: ${n} message(s) fail the ${kind} check; first: ${list.join(" | ")}`);
    }
    return out;
  }
}

/** Messages in file order, from McapStreamReader over the raw bytes (CRCs validated). */
async function* streamMessages(path, decompressHandlers) {
  const handle = await open(path, "r");
  try {
    const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
    const buffer = Buffer.alloc(STREAM_READ_BYTES);
    let eof = false;
    for (;;) {
      let record;
      while ((record = reader.nextRecord()) !== undefined) {
        if (record.type === "Message") yield record;
      }
      if (reader.done()) return;
      if (eof) throw new Error(`file ends inside a record (${reader.bytesRemaining()} bytes left over)`);
      const { bytesRead } = await handle.read(buffer, 0, buffer.length, null);
      if (bytesRead === 0) eof = true;
      else reader.append(new Uint8Array(buffer.subarray(0, bytesRead)));
    }
  } finally {
    await handle.close();
  }
}

function sameMessage(a, b) {
  return (
    a.channelId === b.channelId &&
    a.sequence === b.sequence &&
    a.logTime === b.logTime &&
    a.publishTime === b.publishTime &&
    Buffer.compare(Buffer.from(a.data.buffer, a.data.byteOffset, a.data.byteLength),
      Buffer.from(b.data.buffer, b.data.byteOffset, b.data.byteLength)) === 0
  );
}

async function checkFile(path, decompressHandlers) {
  const problems = [];
  const lines = [];
  let size;
  try {
    size = (await stat(path)).size;
  } catch (err) {
    return { problems: [`cannot stat: ${err.message}`], lines };
  }
  const handle = await open(path, "r");
  try {
    let reader;
    try {
      reader = await McapIndexedReader.Initialize({
        readable: new FileHandleReadable(handle),
        decompressHandlers,
      });
    } catch (err) {
      problems.push(`McapIndexedReader cannot open it (truncated or no summary?): ${err.message}`);
      return { problems, lines };
    }

    const checks = new Map();
    for (const [id, channel] of reader.channelsById) {
      checks.set(id, new ChannelCheck(channel, reader.schemasById.get(channel.schemaId)));
    }
    const compressions = new Set(reader.chunkIndexes.map((c) => c.compression || "none"));
    lines.push(
      `  ${size} bytes, profile '${reader.header.profile}', library '${reader.header.library}', ` +
        `${reader.chunkIndexes.length} chunk(s) [${[...compressions].join(", ")}], ` +
        `${reader.metadataIndexes.length} metadata [${reader.metadataIndexes.map((m) => m.name).join(", ")}], ` +
        `${reader.attachmentIndexes.length} attachment(s)`,
    );

    // 1. readMessages() in the reader's log-time order, lockstep with the file's own order.
    const fileOrder = streamMessages(path, decompressHandlers);
    let total = 0n;
    let lastLogTime = -1n;
    let lastFileLogTime = -1n;
    let decreases = 0;
    let fileDecreases = 0;
    let orderMismatch;
    let streamError;
    let streamEnded = false;
    try {
      for await (const message of reader.readMessages()) {
        total += 1n;
        if (message.logTime < lastLogTime) {
          if (decreases++ === 0) {
            problems.push(`readMessages(): log_time decreases at message #${total}: ${lastLogTime} -> ${message.logTime}`);
          }
        }
        lastLogTime = message.logTime;

        const check = checks.get(message.channelId);
        if (!check) {
          problems.push(`message #${total} on unknown channel id ${message.channelId}`);
        } else {
          check.check(message);
        }

        if (!streamEnded && streamError === undefined) {
          try {
            const next = await fileOrder.next();
            if (next.done) {
              streamEnded = true;
              orderMismatch ??= `the file holds fewer messages (${total - 1n}) than readMessages() gives`;
            } else {
              const fm = next.value;
              if (fm.logTime < lastFileLogTime && fileDecreases++ === 0) {
                problems.push(`file order: log_time decreases at message #${total}: ${lastFileLogTime} -> ${fm.logTime} (channel ${fm.channelId})`);
              }
              lastFileLogTime = fm.logTime;
              if (orderMismatch === undefined && !sameMessage(message, fm)) {
                orderMismatch =
                  `message #${total}: readMessages() gives channel ${message.channelId} seq ${message.sequence} ` +
                  `log_time ${message.logTime}, the file has channel ${fm.channelId} seq ${fm.sequence} log_time ${fm.logTime}`;
              }
            }
          } catch (err) {
            streamError = err;
          }
        }
      }
    } catch (err) {
      problems.push(`readMessages() failed after ${total} messages: ${err.message}`);
    }
    if (!streamEnded && streamError === undefined) {
      try {
        let extra = 0n;
        for (let n = await fileOrder.next(); !n.done; n = await fileOrder.next()) {
          extra += 1n;
          if (n.value.logTime < lastFileLogTime && fileDecreases++ === 0) {
            problems.push(`file order: log_time decreases after message #${total + extra - 1n}: ${lastFileLogTime} -> ${n.value.logTime}`);
          }
          lastFileLogTime = n.value.logTime;
        }
        if (extra > 0n) orderMismatch ??= `the file holds ${extra} more message(s) than readMessages() gives`;
      } catch (err) {
        streamError = err;
      }
    } else if (!streamEnded) {
      await fileOrder.return?.();
    }
    if (streamError !== undefined) problems.push(`McapStreamReader (file order) failed: ${streamError.message}`);
    if (decreases > 1) problems.push(`readMessages(): log_time decreases ${decreases} times in all`);
    if (fileDecreases > 1) problems.push(`file order: log_time decreases ${fileDecreases} times in all`);
    if (orderMismatch !== undefined) problems.push(`readMessages() order differs from the file's order: ${orderMismatch}`);

    // 2. Statistics.
    const stats = reader.statistics;
    if (!stats) {
      problems.push("no Statistics record in the summary");
    } else {
      if (stats.messageCount !== total) {
        problems.push(`Statistics.messageCount is ${stats.messageCount} but readMessages() gave ${total}`);
      }
      for (const [id, check] of checks) {
        const expected = stats.channelMessageCounts.get(id) ?? 0n;
        if (expected !== check.count) {
          problems.push(`${check.channel.topic}: Statistics.channelMessageCounts says ${expected}, read ${check.count}`);
        }
      }
      lines.push(`  ${total} messages, log_time ${stats.messageStartTime} .. ${stats.messageEndTime} ns`);
    }

    // 3. Per channel.
    const rows = [...checks.values()].sort((a, b) => a.channel.topic.localeCompare(b.channel.topic));
    const width = Math.max(5, ...rows.map((c) => c.channel.topic.length));
    for (const c of rows) {
      const status = c.setupProblem ? "FAIL" : c.invalid > 0n ? `FAIL (${c.invalid} bad)` : "ok";
      lines.push(
        `  ${c.channel.topic.padEnd(width)}  ${String(c.count).padStart(7)}  ` +
          `${c.schema?.name ?? "-"} [${c.channel.messageEncoding}/${c.schema?.encoding ?? "-"}] ` +
          `vs ${c.validatorSource}: ${status}`,
      );
      if (c.note) lines.push(`    note: ${c.note}`);
      problems.push(...c.problems());
    }
    if (checks.size === 0) problems.push("the file has no channels");
    return { problems, lines };
  } finally {
    await handle.close();
  }
}

async function main(argv) {
  const files = argv.filter((a) => a !== "--");
  if (files.length === 0 || files.some((a) => a === "-h" || a === "--help")) {
    console.error("usage: node validate_mcap.mjs FILE.mcap [FILE2.mcap ...]");
    return files.length === 0 ? 2 : 0;
  }
  const decompressHandlers = await loadDecompressHandlers();
  let passed = 0;
  let failed = 0;
  for (const path of files) {
    console.log(`== ${path}`);
    let result;
    try {
      result = await checkFile(path, decompressHandlers);
    } catch (err) {
      result = { problems: [`unexpected error: ${err.stack ?? err}`], lines: [] };
    }
    for (const line of result.lines) console.log(line);
    if (result.problems.length === 0) {
      passed += 1;
      console.log(`PASS ${basename(path)}`);
    } else {
      failed += 1;
      console.log(`FAIL ${basename(path)}: ${result.problems.length} problem(s)`);
      for (const p of result.problems) console.log(`  - ${p}`);
    }
  }
  console.log(`${passed} passed, ${failed} failed`);
  return failed > 0 ? 1 : 0;
}

process.exitCode = await main(process.argv.slice(2));
