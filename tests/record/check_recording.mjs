// Reads an avteleop recording with the reference TypeScript MCAP reader (@mcap/core), the
// reference zstd decoder in JS (fzstd) and Foxglove's ROS 2 message parser and CDR decoder
// (@foxglove/rosmsg, @foxglove/rosmsg2-serialization) — none of it written here — and checks it
// against the run's CSV log.
//
//   node check_recording.mjs FILE.mcap LOG.csv [--cut]
//
// Whole file: the indexed reader opens it (footer, summary, chunk and message indexes), the
// summary's CRC and the data section's CRC match, the statistics' counts equal the messages read
// per channel, the stream reader (chunk CRCs checked) sees the same messages, every schema parses,
// every message decodes, and the periods equal the CSV's rows (every row, its time, joints and
// tool position to the CSV's 6 decimals; the joint states and the tool pose agree with them).
// --cut: the file is a recovered recording of a killed run: every CSV row older than 1 s before
// the CSV's last row must be in it.
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32 } from "@foxglove/crc";
import { decompress } from "fzstd";
import lz4 from "lz4js";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const [file, csvFile, ...modes] = process.argv.slice(2);
const cut = modes.includes("--cut");
const expectCloud = modes.includes("--cloud");
const bytes = new Uint8Array(readFileSync(file));
let failures = 0;
const check = (ok, what) => {
  if (!ok) {
    failures++;
    console.error(`FAIL: ${what}`);
  }
};
const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
  lz4: (data, size) => {
    const out = lz4.decompress(data, Number(size));
    check(out.length === Number(size), `an LZ4 chunk of ${out.length} bytes, ${size} stated`);
    return out;
  },
};

const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
check(reader.header.profile === "ros2", `profile '${reader.header.profile}'`);
check(reader.chunkIndexes.length > 0, "chunk indexes");
const compression = modes.includes("--lz4") ? "lz4" : "zstd";
check(reader.chunkIndexes.every((c) => c.compression === compression), `every chunk ${compression}`);
const stats = reader.statistics;
check(stats !== undefined, "statistics in the summary");

// the CRCs the summary and the data end carry
const footer = reader.footer;
const footerAt = bytes.byteLength - 8 - (1 + 8 + 20);
const summaryCrc = crc32(bytes.subarray(Number(footer.summaryStart), footerAt + 1 + 8 + 16));
check(footer.summaryCrc === summaryCrc, `summary CRC ${footer.summaryCrc} vs computed ${summaryCrc}`);
let dataEnd;
let streamMessages = 0;
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Message") streamMessages++;
  if (record.type === "DataEnd") dataEnd = record;
}
check(stream.done(), "the stream reader reached the end");
const dataEndAt = Number(footer.summaryStart) - (1 + 8 + 4);
check(dataEnd !== undefined, "a DataEnd record");
if (dataEnd) {
  const computed = crc32(bytes.subarray(0, dataEndAt));
  check(dataEnd.dataSectionCrc === computed, `data section CRC ${dataEnd.dataSectionCrc} vs computed ${computed}`);
}

// every message, decoded by the schema's own definition
const decoders = new Map();
for (const [id, schema] of reader.schemasById) {
  check(schema.encoding === "ros2msg", `schema ${schema.name}: encoding ${schema.encoding}`);
  const text = new TextDecoder().decode(schema.data);
  decoders.set(id, new MessageReader(parse(text, { ros2: true })));
}
const perChannel = new Map();
const decoded = new Map();  // topic -> [message]
for await (const m of reader.readMessages()) {
  perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0n) + 1n);
  const channel = reader.channelsById.get(m.channelId);
  const value = decoders.get(channel.schemaId).readMessage(m.data);
  if (!decoded.has(channel.topic)) decoded.set(channel.topic, []);
  decoded.get(channel.topic).push({ logTime: m.logTime, value });
}
let total = 0n;
for (const [id, n] of perChannel) {
  total += n;
  check(stats.channelMessageCounts.get(id) === n, `channel ${id}: statistics ${stats.channelMessageCounts.get(id)} vs ${n} read`);
}
check(stats.messageCount === total, `statistics: ${stats.messageCount} messages, ${total} read`);
check(BigInt(streamMessages) === total, `stream reader: ${streamMessages} messages, indexed reader ${total}`);
check(reader.attachmentIndexes.length >= 1, "the cell file attached");
check(reader.metadataIndexes.length >= 1, "metadata");

// against the CSV
const lines = readFileSync(csvFile, "utf8").split("\n").filter((l) => l && !l.startsWith("#"));
const head = lines[0].split(",");
const col = (name) => head.indexOf(name);
const rows = lines.slice(1).map((l) => l.split(","));
const periods = decoded.get("/avteleop/period") ?? [];
const joints = decoded.get("/avteleop/joint_states") ?? [];
const poses = decoded.get("/avteleop/tool_pose") ?? [];
const events = decoded.get("/avteleop/events") ?? [];
const nq = head.filter((h) => /^q\d+$/.test(h)).length;
const close = (a, b, tol) => Math.abs(a - b) <= tol;
let wanted = rows;
if (cut) {
  const last = Number(rows[rows.length - 1][0]);
  wanted = rows.filter((r) => Number(r[0]) <= last - 1.0);
  check(wanted.length > 100, `a killed run with ${wanted.length} rows older than 1 s`);
} else {
  check(periods.length === rows.length, `${periods.length} periods recorded, ${rows.length} CSV rows`);
}
// a period's messages go out joint state first, period last: a cut may end between them
const slack = cut ? 1 : 0;
check(Math.abs(joints.length - periods.length) <= slack && Math.abs(poses.length - periods.length) <= slack,
  `one joint state and tool pose per period (${joints.length}, ${poses.length}, ${periods.length})`);
let compared = 0;
for (let i = 0; i < wanted.length && i < periods.length; i++) {
  const r = wanted[i];
  const p = periods[i].value;
  if (!close(p.t, Number(r[0]), 5e-7)) {
    check(false, `row ${i}: t ${r[0]} vs recorded ${p.t}`);
    break;
  }
  for (let k = 0; k < nq; k++) check(close(p.q[k], Number(r[col(`q${k + 1}`)]), 5e-7), `row ${i}: q${k + 1}`);
  check(close(p.pose[0], Number(r[col("x")]), 5e-7) && close(p.pose[2], Number(r[col("z")]), 5e-7), `row ${i}: x, z`);
  check(p.state === r[col("state")], `row ${i}: state '${p.state}' vs '${r[col("state")]}'`);
  check(p.indicator_name === r[col("indicator")], `row ${i}: indicator`);
  const j = joints[i].value;
  for (let k = 0; k < nq; k++) check(j.position[k] === p.q[k], `row ${i}: joint_states position ${k}`);
  check(poses[i].value.pose.position.x === p.pose[0], `row ${i}: tool_pose x`);
  compared++;
  if (failures > 20) break;
}
check(compared === wanted.length, `${compared} of ${wanted.length} rows compared`);
// beyond the CSV: the raw F/T reading on its own channel, as in the period; the deadman
const raw = decoded.get("/avteleop/wrench_raw") ?? [];
const withRaw = periods.filter((p) => p.value.has_raw_wrench);
check(Math.abs(raw.length - withRaw.length) <= slack && raw.length > 0, `${raw.length} raw wrenches, ${withRaw.length} periods with one`);
for (let i = 0; i < Math.min(raw.length, withRaw.length); i++) {
  const w = raw[i].value.wrench, p = withRaw[i].value;
  if (!(w.force.z === p.raw_force[2] && w.torque.x === p.raw_torque[0] && raw[i].logTime === withRaw[i].logTime)) {
    check(false, `raw wrench ${i}: ${w.force.z} vs the period's ${p.raw_force[2]}`);
    break;
  }
}
check(periods.some((p) => p.value.deadman) && periods.some((p) => !p.value.deadman), "the deadman held and released");
check(events.some((e) => e.value.name === "supervisor"), "the supervisor's transitions in /avteleop/events");
// vision's clouds: PointCloud2 with x y z distance as float32, every point finite, within the cell
const clouds = decoded.get("/avteleop/cloud") ?? [];
let cloudPoints = 0;
if (expectCloud) check(clouds.length > 0, "clouds recorded");
for (const { value: c } of clouds) {
  const names = c.fields.map((f) => `${f.name}:${f.offset}:${f.datatype}`).join(",");
  check(names === "x:0:7,y:4:7,z:8:7,distance:12:7", `cloud fields ${names}`);
  check(c.point_step === 16 && c.data.length === c.width * 16 && c.height === 1, "cloud layout");
  const view = new DataView(c.data.buffer, c.data.byteOffset, c.data.byteLength);
  for (let i = 0; i < c.width; i++) {
    const x = view.getFloat32(16 * i, true), z = view.getFloat32(16 * i + 8, true);
    if (!(Number.isFinite(x) && Math.abs(x) < 10 && Number.isFinite(z) && Math.abs(z) < 10)) {
      check(false, `cloud point ${i}: (${x}, ${z})`);
      break;
    }
  }
  cloudPoints += c.width;
}
// the scene: one MarkerArray at the start, a triangle list per mesh in the base frame or in a
// frame /tf moves; placed by its frame's transform, the robot's meshes are around the tool and
// the workpiece's vertices within reach of the tool where it came closest to the door
const scenes = decoded.get("/avteleop/scene") ?? [];
check(scenes.length === 1, `one scene message (${scenes.length})`);
const rotate = (q, v) => {  // v rotated by the unit quaternion q
  const { x, y, z, w } = q;
  const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
};
const place = (t, p) => {
  const r = rotate(t.rotation, p);
  return [r[0] + t.translation.x, r[1] + t.translation.y, r[2] + t.translation.z];
};
let sceneTriangles = 0;
if (scenes.length === 1) {
  const markers = scenes[0].value.markers;
  check(markers.length >= 3, `${markers.length} scene meshes`);
  const tfs = decoded.get("/tf") ?? [];
  const linkTf = tfs.find((m) => m.value.transforms.length > 1);
  check(linkTf !== undefined, "/tf carries the robot's link frames");
  const frames = new Map(linkTf ? linkTf.value.transforms.map((t) => [t.child_frame_id, t.transform]) : []);
  const base = linkTf ? linkTf.value.transforms[0].header.frame_id : "";
  const toolAt = linkTf ? linkTf.value.transforms[0].transform.translation : { x: 0, y: 0, z: 0 };
  let nearestRobot = Infinity;
  let workpiece = null;
  for (const m of markers) {
    check(m.type === 11 && m.points.length > 0 && m.points.length % 3 === 0, `marker ${m.ns}: a triangle list`);
    const inBase = m.header.frame_id === base;
    check(inBase || frames.has(m.header.frame_id), `marker ${m.ns}: frame ${m.header.frame_id} in /tf`);
    sceneTriangles += m.points.length / 3;
    const pose = { translation: m.pose.position, rotation: m.pose.orientation };
    const frame = inBase ? { translation: { x: 0, y: 0, z: 0 }, rotation: { x: 0, y: 0, z: 0, w: 1 } } : frames.get(m.header.frame_id);
    if (!frame) continue;
    const world = m.points.map((p) => place(frame, place(pose, [p.x, p.y, p.z])));
    if (m.ns.startsWith("robot/")) {
      for (const w of world) nearestRobot = Math.min(nearestRobot, Math.hypot(w[0] - toolAt.x, w[1] - toolAt.y, w[2] - toolAt.z));
    }
    if (m.ns === "workpiece") workpiece = world;
  }
  check(nearestRobot < 0.05, `the robot's meshes ${nearestRobot.toFixed(3)} m from the tool`);
  check(workpiece !== null, "the workpiece in the scene");
  if (workpiece && periods.length) {
    const closest = periods.reduce((a, b) => (b.value.d < a.value.d ? b : a)).value;
    let nearest = Infinity;
    for (const w of workpiece) nearest = Math.min(nearest, Math.hypot(w[0] - closest.pose[0], w[1] - closest.pose[1], w[2] - closest.pose[2]));
    check(nearest < closest.d + 0.02, `the workpiece's vertices ${nearest.toFixed(4)} m from the tool at d = ${closest.d.toFixed(4)} m`);
  }
}
console.log(
  `${file}: ${total} messages on ${reader.channelsById.size} channels in ${reader.chunkIndexes.length} chunks; ` +
    `${compared} periods equal to the CSV's rows; ${events.length} events; ${clouds.length} clouds ` +
    `(${clouds.length ? Math.round(cloudPoints / clouds.length) : 0} points each); scene ${sceneTriangles} triangles; ` +
    `CRCs checked; ${failures} failures`,
);
process.exit(failures ? 1 : 0);
