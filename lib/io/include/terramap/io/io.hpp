#pragma once
// Readers and writers of every point/label format terramap uses. The only library code that
// touches files. Every failure throws terramap::FileError("<path>: <problem>").
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "terramap/core/types.hpp"

namespace terramap::io {

/// How readScan() chooses the local origin.
struct ReadOptions {
  /// Subtract (floor(min x), floor(min y), 0) when any |x| or |y| exceeds this (m); UTM-sized
  /// coordinates then keep their precision in float32. <= 0: never subtract.
  double origin_threshold = 1.0e4;
  /// Every x and y, and every z, is multiplied by these (metres per unit of the file's CRS: see
  /// readCloudUnits) before the origin shift, in double: thresholds in metres then apply to a file
  /// in feet as to the same file in metres. > 0.
  double scale_xy = 1.0, scale_z = 1.0;
};

/// Reads a scan by extension: KITTI `.bin` (float32 x y z intensity, 16 bytes a point),
/// `.pcd` (ascii / binary / binary_compressed; x y z required, intensity optional; float32 or
/// float64 fields), `.ply` (ascii or binary; x y z required, intensity optional).
/// Points stay in file order (NaN and (0,0,0) points are kept: they become "not classified").
/// Throws on: unreadable file, unknown extension, size not a multiple of 16 (.bin), missing
/// x/y/z, truncated data, zero points.
Scan readScan(const std::string& path, const ReadOptions& opt = {});

/// A scan from n points of `cols` doubles each (x y z, then intensity when cols >= 4), shifted as
/// readScan() shifts a file's points (ReadOptions): the same local frame, hence the same labels, as
/// the file read from disk. For arrays handed in by the Python module.
Scan scanFromDoubles(const double* xyz, size_t n, size_t cols, const ReadOptions& opt = {});

/// Reads a `.label` file (uint32 a point, SemanticKITTI / RELLIS layout). The raw values are
/// returned; the class is the low 16 bits (see labelClass()). Throws if the size is not a
/// multiple of 4. When expected_count > 0, throws if the count differs ("N labels, scan has M").
std::vector<uint32_t> readLabelFile(const std::string& path, size_t expected_count = 0);

/// Class id of a raw SemanticKITTI label (low 16 bits).
inline uint32_t labelClass(uint32_t raw) { return raw & 0xFFFFu; }

/// Values of one scalar field of a PCD or PLY file (e.g. "classification", "label"), in point
/// order, converted to uint32. Throws if the field is absent (naming the fields present).
std::vector<uint32_t> readScanField(const std::string& path, const std::string& field);

/// ISPRS filter-test pair: 1 for every point of `all_path` whose exact float32 (x, y, z) appears
/// in `ground_path`, 0 otherwise. Coordinates are compared as stored (before any origin shift).
std::vector<uint32_t> readGroundPointList(const std::string& all_path,
                                          const std::string& ground_path);

/// Writes a `.label` file (uint32 a point, input order). Atomic: a temporary file is renamed.
void writeLabelFile(const std::string& path, const std::vector<uint32_t>& labels);

/// Writes a cloud with a uint32 `label` field, format by extension: `.pcd` (binary; fields
/// x y z intensity label) or `.ply` (binary little endian; same properties). Coordinates are
/// written local (the origin goes into the PCD VIEWPOINT-free header comment / PLY comment as
/// "origin X Y Z"). labels may be empty (no label field then). Atomic.
void writeLabeledCloud(const std::string& path, const Scan& scan,
                       const std::vector<uint32_t>& labels);

/// Writes a KITTI `.bin` (float32 x y z intensity). Atomic.
void writeBin(const std::string& path, const Scan& scan);

/// LAS (ASPRS 1.0 - 1.4, point formats 0 - 10) and LAZ (LASzip compressed LAS, point formats
/// 0 - 3 and 6 - 8, our own decoder) are read by readScan() (x y z, intensity; the scaled
/// coordinates in double, then the ReadOptions origin shift) and readScanField() (the standard
/// fields: classification, intensity, return_number, ...), both by the `.las` / `.laz`
/// extension. True when `path` ends in `.las` or `.laz` (any case).
bool isLasPath(const std::string& path);

/// A length unit: a short name ("m", "ft" = international foot, "us-ft" = US survey foot, or the
/// CRS's own name for another) and its size in metres (0: unknown).
struct LengthUnit {
  std::string name;
  double metres = 0;
  bool known() const { return metres > 0; }
};

/// The units of a cloud's coordinates, horizontal (x y) and vertical (z), and where they came from.
struct CloudUnits {
  LengthUnit horizontal, vertical;
  std::string source;  ///< e.g. "GeoTIFF ProjLinearUnitsGeoKey 9002", "OGC WKT", "--units"
  std::string note;    ///< what the file did not say and what was assumed (empty: nothing)
  bool geographic = false;  ///< x y are degrees of a geographic CRS (no projected one)
};

/// The units of `path`'s coordinates. LAS: from its CRS records, the OGC WKT (VLR or EVLR,
/// preferred when the LAS 1.4 global encoding says WKT, or when there are no GeoTIFF keys) or
/// the GeoTIFF keys; a vertical unit the file does not give is taken to be the horizontal one,
/// and a file that names no unit is taken to be in metres; both are said in `note`. Other
/// formats (.bin .pcd .ply, bags) are metres by their convention (ROS REP 103, KITTI).
CloudUnits readCloudUnits(const std::string& path);

/// "m", "ft" (0.3048 m) or "us-ft" (1200 / 3937 m), as `--units` takes them; throws Error otherwise.
LengthUnit parseLengthUnit(const std::string& s);

/// A LAS / LAZ tile read with the points of its neighbours near it (readBufferedTile).
struct BufferedTile {
  Scan scan;           ///< the tile's own points first (file order), then the buffer's
  size_t own = 0;      ///< the tile's own points
  struct Neighbour {
    std::string path;
    uint64_t points = 0;  ///< its points
    size_t taken = 0;     ///< of them, inside the buffer
  };
  std::vector<Neighbour> neighbours;  ///< the files whose header bounds reach into the buffer
  std::vector<std::string> copies;    ///< files with the tile's bounds and point count (left out)
};

/// The LAS / LAZ tile `path` and, from the other .las / .laz files of its folder, every point
/// within `buffer` (in the files' horizontal unit) of the tile's header bounds in x and y.
/// Neighbours are chosen by their headers' bounds; each is streamed a block at a time, so memory
/// holds the tile and its buffer only. A neighbour whose CRS unit differs from the tile's is an
/// error naming it. The points are scaled by `opt`'s unit scales (as readScan does; `buffer` is
/// in the files' own unit) and shifted by the tile's own origin (as readScan gives it).
BufferedTile readBufferedTile(const std::string& path, double buffer, const ReadOptions& opt = {});

/// Writes `path` as a byte-for-byte copy of the LAS file `las_input` (header, VLRs, every field
/// of every record, EVLRs) with only the ASPRS classification set from terramap labels (a LAZ
/// input gives the decompressed LAS: the compression bit, the LASzip VLR and the offsets change,
/// nothing else): 2 ground
/// (label 1), 1 unclassified (labels 0 and 2). Formats 0-5: the low 5 bits of the classification
/// byte (the 3 flag bits kept); 6-10: the whole byte. Throws unless labels.size() equals the
/// file's point count. Atomic.
void writeLasClassified(const std::string& path, const std::string& las_input,
                        const std::vector<uint32_t>& labels);
/// writeLasClassified, compressed: `path` is LAZ (our LASzip encoder, 50 000-point chunks) with
/// the header, VLRs (a LASzip one replaced) and EVLRs of the LAS or LAZ file `las_input`, and its
/// records with only the classification set. Point formats 0-3 and 6-8. Atomic.
void writeLazClassified(const std::string& path, const std::string& las_input,
                        const std::vector<uint32_t>& labels);

/// Writes a LAS 1.2 point format 1 file (x y z intensity classification; return 1 of 1): scale
/// 0.001 m, offset = scan.origin (the coordinates are the local ones, rounded to the mm);
/// intensity rounded and clamped to 0 - 65535; classification from labels as
/// writeLasClassified() (0 when labels is empty). NaN / infinite points are written at the
/// offset. Throws when a coordinate does not fit int32 at 0.001 m. Atomic.
void writeLas(const std::string& path, const Scan& scan, const std::vector<uint32_t>& labels);

/// One field of a LAS file's extra bytes (LAS 1.4 R15 sec. 2.6: the VLR LASF_Spec 4): its name
/// (at most 32 characters), LAS data type (1 uchar, 2 char, 3 ushort, 4 short, 5 ulong, 6 long,
/// 7 ulonglong, 8 longlong, 9 float, 10 double) and description.
struct LasExtraBytesField {
  std::string name;
  uint8_t data_type = 0;
  std::string description;
};
/// Bytes of a LAS extra bytes data type (0 for another).
size_t lasExtraBytesSize(uint8_t data_type);
/// writeLas with extra bytes after each point: `extra` holds, a point after another, each field's
/// value (little-endian) in the order of `fields`, described in an extra bytes VLR. Atomic.
void writeLasWithExtraBytes(const std::string& path, const Scan& scan, const std::vector<uint32_t>& labels,
                            const std::vector<LasExtraBytesField>& fields, const std::vector<uint8_t>& extra);

/// Writes text to a file atomically (temporary name in the same folder, then rename).
void writeTextFile(const std::string& path, const std::string& text);

/// Reads a whole text file; throws FileError when unreadable.
std::string readTextFile(const std::string& path);

/// A temporary file beside `path` that becomes `path` on commit(); removed if never committed.
/// The temporary name is short (".terramap-PID-XXXXXXXX.tmp" in the target's folder), so it
/// stays within NAME_MAX whatever the target's name.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const std::string& tmpPath() const { return tmp_; }
  const std::string& path() const { return path_; }
  /// Renames the temporary file onto `path`. Throws FileError on failure.
  void commit();

 private:
  std::string path_, tmp_;
  bool committed_ = false;
  int slot_ = -1;
};

/// A command's outputs, changed together or not at all (the design rule: no partial output):
///   io::OutputSet out;
///   out.protect(input);                        // no output may be this input (links resolved)
///   const std::string m = out.stage("d/mask.png");  // temporary beside the target, same extension
///   io::writeImage(m, mask);                   // any writer, writing the temporary
///   out.commit();                              // every target replaced, in one go
/// Without commit() (an exception, a signal) every temporary is removed, folders that stage()
/// created are removed again, and no target is touched. commit() first moves the old targets
/// aside and puts them back if a rename fails. Stage every output before writing any: stage()
/// checks the name (a folder, too long for the file system, an input, given twice) and throws
/// FileError naming it. stage() also sweeps the target's folder of temporaries left by terramap
/// processes that no longer run (".terramap-PID-...").
class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// An input of the command: stage() refuses any target that is the same file. An input that
  /// is a folder (a sequence, a folder of frames or crops) is protected whole: stage() and
  /// stageFolder() refuse any target inside it, and stageFolder() one that holds it (links
  /// resolved).
  void protect(const std::string& input_path);
  /// The command's output folder `dir` (its --output-dir): throws FileError naming it when it is
  /// a protected input folder, lies inside one or holds one, before anything is written there.
  void outputFolder(const std::string& dir) const;
  /// Stages the output file `path`; returns the temporary path to write.
  std::string stage(const std::string& path);
  /// Stages a whole output folder (replaced on commit: the new folder is renamed into place,
  /// then the old one is removed). Refuses the current folder, one of its parents and "/".
  /// Returns the (created, empty) temporary folder to fill.
  std::string stageFolder(const std::string& path);
  /// Runs write(tmp) on the temporary of the staged target `path`; a FileError that names the
  /// temporary is re-thrown naming `path`. Throws Error when `path` was not staged.
  void write(const std::string& path, const std::function<void(const std::string&)>& write);
  /// The temporary of the staged target `path`.
  const std::string& tmpOf(const std::string& path) const;
  /// Renames every staged output onto its target. Throws FileError (targets then unchanged) or
  /// terramap::Interrupted when a signal arrived.
  void commit();
  bool committed() const { return committed_; }

 private:
  struct Entry {
    std::string target, tmp, backup;
    bool folder = false;
    int slot = -1;
  };
  void prepareFolderOf(const std::string& target);
  std::vector<Entry> entries_;
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, std::filesystem::path>> input_dirs_;  ///< as given, resolved
  std::vector<std::string> created_dirs_;  ///< folders stage() created, outermost first
  bool committed_ = false;
};

/// Removes temporaries of terramap's naming (".terramap-PID-...") in `folder` whose process is
/// gone. Returns how many were removed. Errors are ignored (best effort).
size_t sweepStaleTemporaries(const std::string& folder);

/// Normalised absolute form of a folder argument: "out/" and "out" are the same folder, "." is
/// the current folder. Throws Error on an empty path.
std::string normalizeFolder(const std::string& path);

/// Natural order of file names: digit runs compare as numbers ("2.png" before "10.png", leading
/// zeros ignored), then plain order.
bool naturalLess(const std::string& a, const std::string& b);

/// Absolute, normal form of `path` with every symbolic link of its existing part resolved and no
/// trailing '/': two spellings of one file or folder ("out/", "./out", a link to it) compare equal.
std::string resolvedPath(const std::string& path);

/// What `path` names, links followed: "a file" (regular), "a folder", "a FIFO (named pipe)", "a
/// socket", "a device", "" when nothing is there (or it cannot be looked at), else "not a
/// regular file".
std::string pathKind(const std::string& path);

/// Why `path` cannot be read as a file, "" when it is a regular file (links followed). Nothing
/// is opened, so a FIFO never blocks. The words every reader uses: "cannot open: no such file",
/// "is a folder, not a file", "is a FIFO (named pipe), not a regular file", "is a socket, not a
/// regular file", "is a device, not a regular file", "cannot open: <system message>" (a link
/// loop: "Too many levels of symbolic links").
std::string notRegularFileReason(const std::string& path);

/// Throws FileError("<path>: <notRegularFileReason>") unless `path` is a regular file.
void requireRegularFile(const std::string& path);

/// The one folder lister of terramap (sequence folders, batches, pipeline items): the names of
/// the regular files in `folder` (not below it) whose extension is one of `exts` (lower case with
/// the dot, matched case-insensitively; empty: every file, sub-folders left out), hidden files
/// skipped, in natural order (naturalLess: "2.png" before "10.png").
/// FileError(folder, ...) when the folder cannot be listed. An entry with one of the extensions
/// that is not a regular file (a FIFO, a folder, a device or a link to one, a broken link, a link
/// loop) is not left out silently: FileError("<folder>/<name>: <notRegularFileReason>").
std::vector<std::string> listFiles(const std::string& folder, const std::vector<std::string>& exts);

}  // namespace terramap::io
