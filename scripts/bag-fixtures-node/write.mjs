// Writes MCAP files and CDR-serialized messages with others' writers (@mcap/core's McapWriter,
// @foxglove/rosmsg2-serialization's MessageWriter over @foxglove/rosmsg's ROS 2 parser), for
// the bag reader's tests. Run by scripts/bag-fixtures-ros2, which prepares the job:
//
//   node write.mjs JOB_DIR
//
// JOB_DIR/jobs.json:
//   { "messages": [ { "id": "kitti/0", "type": "sensor_msgs/msg/PointCloud2",
//                     "msg": { ...every field but the big byte array... },
//                     "payload": "raw/kitti_0.bin", "payload_field": "data" }, ... ],
//     "outputs": [ { "kind": "mcap", "path": "kitti_zstd.mcap", "compression": "zstd",  // none | zstd | lz4
//                    "summary": true, "chunk_size": 1048576,
//                    "messages": [ { "id": "kitti/0", "topic": "/velodyne_points", "log_time_ns": "1700000000000000000" } ] },
//                  { "kind": "cdr", "path": "cdr/kitti", "messages": [ "kitti/0", ... ] } ] }
// Paths are relative to JOB_DIR (or absolute). A "cdr" output writes each message's CDR bytes (with their
// 4-byte encapsulation header, as rosbag2 stores them) to PATH/<k>.cdr, k its rank in the list.
import fs from "node:fs";
import path from "node:path";

import { McapWriter } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";
import lz4 from "lz4js";

const SEP = "\n================================================================================\n";

// The standard ROS 2 definitions (rosidl .msg files of sensor_msgs, std_msgs, builtin_interfaces).
const MSG = {
  "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
  "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
  "sensor_msgs/PointField":
    "uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n" +
    "uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n" +
    "string name\nuint32 offset\nuint8 datatype\nuint32 count\n",
  "sensor_msgs/RegionOfInterest": "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
  "sensor_msgs/PointCloud2":
    "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n" +
    "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
  "sensor_msgs/Image":
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n",
  "sensor_msgs/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
  "sensor_msgs/CameraInfo":
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n" +
    "float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nRegionOfInterest roi\n",
};
const DEPS = {
  "sensor_msgs/PointCloud2": ["std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/PointField"],
  "sensor_msgs/Image": ["std_msgs/Header", "builtin_interfaces/Time"],
  "sensor_msgs/CompressedImage": ["std_msgs/Header", "builtin_interfaces/Time"],
  "sensor_msgs/CameraInfo": ["std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/RegionOfInterest"],
};

/// "sensor_msgs/msg/Image" -> "sensor_msgs/Image".
const shortName = (t) => t.replace("/msg/", "/");

/// The schema text rosbag2 writes: the type's definition, then each dependency after a separator.
function definitionText(type) {
  const t = shortName(type);
  if (!MSG[t]) throw new Error(`no definition for ${type}`);
  return MSG[t] + DEPS[t].map((d) => `${SEP}MSG: ${d}\n${MSG[d]}`).join("");
}

const writers = new Map();
function writerFor(type) {
  if (!writers.has(type)) writers.set(type, new MessageWriter(parse(definitionText(type), { ros2: true })));
  return writers.get(type);
}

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

function compressor(kind) {
  if (kind === "none") return undefined;
  if (kind === "zstd") return (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) });
  if (kind === "lz4") return (data) => ({ compression: "lz4", compressedData: Uint8Array.from(lz4.compress(data)) });
  throw new Error(`unknown compression ${kind}`);
}

async function main() {
  const jobDir = process.argv[2];
  if (!jobDir) throw new Error("usage: node write.mjs JOB_DIR");
  await zstd.isLoaded;
  const job = JSON.parse(fs.readFileSync(path.join(jobDir, "jobs.json"), "utf8"));
  const specs = new Map(job.messages.map((m) => [m.id, m]));
  const cdrCache = new Map();
  const cdrOf = (id) => {
    if (cdrCache.has(id)) return cdrCache.get(id);
    const m = specs.get(id);
    if (!m) throw new Error(`no message ${id}`);
    const msg = { ...m.msg };
    if (m.payload) msg[m.payload_field] = new Uint8Array(fs.readFileSync(path.resolve(jobDir, m.payload)));
    const bytes = writerFor(m.type).writeMessage(msg);
    if (cdrCache.size > 64) cdrCache.clear();  // bounded: the payloads are megabytes
    cdrCache.set(id, bytes);
    return bytes;
  };

  for (const out of job.outputs) {
    const target = path.resolve(jobDir, out.path);
    if (out.kind === "cdr") {
      fs.mkdirSync(target, { recursive: true });
      out.messages.forEach((id, k) => fs.writeFileSync(path.join(target, `${k}.cdr`), cdrOf(id)));
      continue;
    }
    if (out.kind !== "mcap") throw new Error(`unknown output kind ${out.kind}`);
    fs.mkdirSync(path.dirname(target), { recursive: true });
    const summary = out.summary !== false;
    const writable = new FileWritable(target);
    const writer = new McapWriter({
      writable,
      chunkSize: out.chunk_size ?? 1024 * 1024,
      compressChunk: compressor(out.compression),
      useStatistics: summary,
      useSummaryOffsets: summary,
      useChunkIndex: summary,
      useMessageIndex: summary,
      useAttachmentIndex: summary,
      useMetadataIndex: summary,
      repeatSchemas: summary,
      repeatChannels: summary,
    });
    await writer.start({ profile: "ros2", library: "terramap bag-fixtures (@mcap/core)" });
    const schemaIds = new Map(), channelIds = new Map(), sequence = new Map();
    for (const e of out.messages) {
      const type = specs.get(e.id).type;
      if (!schemaIds.has(type)) {
        const data = new TextEncoder().encode(definitionText(type));
        schemaIds.set(type, await writer.registerSchema({ name: type, encoding: "ros2msg", data }));
      }
      const key = `${e.topic}\0${type}`;
      if (!channelIds.has(key)) {
        channelIds.set(key, await writer.registerChannel({
          topic: e.topic,
          schemaId: schemaIds.get(type),
          messageEncoding: "cdr",
          metadata: new Map([["offered_qos_profiles", ""]]),
        }));
      }
      const channelId = channelIds.get(key);
      const seq = sequence.get(channelId) ?? 0;
      sequence.set(channelId, seq + 1);
      const t = BigInt(e.log_time_ns);
      await writer.addMessage({ channelId, sequence: seq, logTime: t, publishTime: t, data: cdrOf(e.id) });
    }
    await writer.end();
    writable.close();
  }
}

main().catch((e) => {
  console.error(`write.mjs: ${e.message}`);
  process.exit(1);
});
