#pragma once
/// \file mesh_io.h
/// Reading and writing triangle meshes: OBJ, PLY (ascii, binary little- and big-endian), OFF, STL
/// (ascii and binary), and the per-face normals text format of the CLI. docs/formats.md describes
/// every format, what is read, how polygons are triangulated, the STL welding rule and the limits.
///
/// Every reader loads the whole file into memory once and parses it in one pass; header counts are
/// never trusted beyond what the file size can hold, so a hostile file cannot cause a huge
/// allocation. Vertices keep their file order and faces keep their file order (a polygon's
/// triangles stay consecutive). Every writer goes through AtomicOutputFile: a failed write leaves
/// no file behind and never a half-written one.
///
/// Errors name the function, the file, the place and the problem:
/// `read_ply: a.ply: line 12: face 3 references vertex 9001, file has 9000 vertices`
/// (text formats give the 1-based line, binary formats the byte offset).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rgnf/types.h"

namespace rgnf {

/// Mesh file formats.
enum class MeshFormat { kObj, kPly, kOff, kStl };
/// PLY data encodings (CLI spelling: ascii, binary_le, binary_be).
enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
/// STL encodings (CLI spelling: ascii, binary).
enum class StlEncoding { kAscii, kBinary };

/// "obj", "ply", "off", "stl".
std::string_view to_string(MeshFormat format);
/// "ascii", "binary_le", "binary_be".
std::string_view to_string(PlyEncoding encoding);
/// "ascii", "binary".
std::string_view to_string(StlEncoding encoding);
/// Parses the CLI spelling ("ascii", "binary_le", "binary_be"). \throw InvalidInputError
PlyEncoding parse_ply_encoding(std::string_view text);
/// Parses the CLI spelling ("ascii", "binary"). \throw InvalidInputError
StlEncoding parse_stl_encoding(std::string_view text);

/// The format named by the extension of `path` (.obj .ply .off .stl, case-insensitive), or nullopt.
std::optional<MeshFormat> format_from_extension(std::string_view path);
/// The format that the first bytes of a file announce ("ply", "OFF", "solid", "v "/"f "/"#" lines,
/// binary STL size), or nullopt. Used by read_mesh only when the extension is unknown.
std::optional<MeshFormat> sniff_format(std::string_view bytes);

/// Polygons (faces with more than 3 corners) are triangulated on reading: convex ones as the fan
/// from their first corner, non-convex ones with at most this many corners by ear clipping in the
/// plane of their Newell normal, larger non-convex ones as the fan (ear clipping costs O(n^2) per
/// polygon, which a hostile file could exploit). docs/formats.md has the details.
inline constexpr int kMaxEarClipCorners = 64;

/// Options of every mesh reader.
struct ReadOptions {
  /// Format to parse; unset: from the extension, else sniffed from the content.
  std::optional<MeshFormat> format;
  /// Accept a file with no faces (returns F with 0 rows) instead of throwing "no faces".
  bool allow_empty = false;
  /// STL only: merge facet corners whose positions are bitwise identical (+0 and -0 equal) into one
  /// vertex, numbered in order of first appearance. Off: 3 vertices per facet.
  bool weld_stl = true;
  void validate() const {}
};

/// Options of every mesh writer. Coordinates are written so that they read back bit-identical
/// (shortest round-trip decimal, or binary doubles), except binary STL, which stores float32.
struct WriteOptions {
  /// Format to write; unset: from the extension of the path.
  std::optional<MeshFormat> format;
  PlyEncoding ply_encoding = PlyEncoding::kBinaryLittleEndian;
  StlEncoding stl_encoding = StlEncoding::kBinary;
  void validate() const {}
};

/// What a reader found in a file beyond V and F: for `rgnf info` and for logs.
struct MeshFileInfo {
  MeshFormat format = MeshFormat::kObj;
  std::string encoding;             ///< "ascii", "binary_le", "binary_be" or "binary"
  std::int64_t file_bytes = 0;
  Index file_vertices = 0;          ///< vertex records in the file (STL: 3 per facet, before welding)
  Index file_faces = 0;             ///< face records in the file (polygons, strips, facets)
  Index polygons_triangulated = 0;  ///< faces with more than 3 corners, split into triangles
  Index polygons_ear_clipped = 0;   ///< of those: non-convex ones split by ear clipping
  Index polygons_fan_fallback = 0;  ///< of those: degenerate, self-overlapping or huge ones split as a fan
  Index strip_triangles = 0;        ///< triangles taken from PLY triangle strips
  Index strip_degenerates_dropped = 0;  ///< strip triangles with a repeated corner (stitches), dropped
  Index welded_vertices = 0;        ///< STL: corners merged into an earlier vertex by welding
  /// What was read but not used, one short line each: "vertex property 'nx' (float)",
  /// "element 'edge' (12 records)", "6475 'vn' lines".
  std::vector<std::string> skipped;
};

// --- Reading ----------------------------------------------------------------------------------

/// Reads a triangle mesh; the format comes from options.format, else the extension
/// (case-insensitive), else the content. Polygons are triangulated (docs/formats.md).
/// \param info when not null, receives what the reader found (counts, triangulation, skipped data).
/// \return V #V by 3 in file order, F #F by 3 zero-based, in file order.
/// \throw IoError the file cannot be opened or read (missing, a directory, not a regular file).
/// \throw FormatError malformed content: bad syntax, bad counts, out-of-range indices, NaN/Inf
///        coordinates, truncated data, no faces (unless allow_empty).
/// \throw InvalidInputError unknown format.
TriMesh read_mesh(const std::string& path, const ReadOptions& options = {}, MeshFileInfo* info = nullptr);

/// Per-format readers (same contract as read_mesh, format fixed).
TriMesh read_obj(const std::string& path, const ReadOptions& options = {}, MeshFileInfo* info = nullptr);
TriMesh read_ply(const std::string& path, const ReadOptions& options = {}, MeshFileInfo* info = nullptr);
TriMesh read_off(const std::string& path, const ReadOptions& options = {}, MeshFileInfo* info = nullptr);
TriMesh read_stl(const std::string& path, const ReadOptions& options = {}, MeshFileInfo* info = nullptr);

/// Parses a mesh from bytes already in memory (`name` is used in error messages only). The format
/// is options.format, else the extension of `name`, else sniffed. Same errors as read_mesh, no IoError.
TriMesh parse_mesh(std::string_view bytes, const std::string& name, const ReadOptions& options = {},
                   MeshFileInfo* info = nullptr);

// --- Writing ----------------------------------------------------------------------------------

/// Writes `mesh` atomically; the format comes from options.format, else the extension.
/// \throw InvalidInputError unknown format, an index out of range or a non-finite coordinate
///        (nothing is written then).
/// \throw IoError the file cannot be created, written or renamed (no file is left behind).
void write_mesh(const std::string& path, const TriMesh& mesh, const WriteOptions& options = {});

void write_obj(const std::string& path, const TriMesh& mesh);
void write_ply(const std::string& path, const TriMesh& mesh, PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);
void write_off(const std::string& path, const TriMesh& mesh);
void write_stl(const std::string& path, const TriMesh& mesh, StlEncoding encoding = StlEncoding::kBinary);

/// The bytes write_mesh would write (for tests, fuzzers and in-memory pipelines); `format` is required
/// here (options.format is ignored). \throw InvalidInputError as write_mesh.
std::string format_mesh(const TriMesh& mesh, MeshFormat format, const WriteOptions& options = {});

// --- Per-face normals text format ---------------------------------------------------------------

/// Writes #F by 3 normals, one face per line `nx ny nz` (shortest round-trip decimals), atomically.
/// \throw InvalidInputError a non-finite value. \throw IoError
void write_normals(const std::string& path, const RowMatrixX3d& N);

/// The text write_normals writes. \throw InvalidInputError a non-finite value.
std::string format_normals(const RowMatrixX3d& N);

/// Reads a normals file: one line `nx ny nz` per face; blank lines and lines starting with '#'
/// are skipped. \param expected_faces the number of lines required, or -1 for any number.
/// \return #lines by 3.
/// \throw FormatError bad token, wrong number of values on a line, NaN/Inf, wrong line count
///        (the message gives the line number). \throw IoError
RowMatrixX3d read_normals(const std::string& path, Index expected_faces = -1);

/// read_normals over text in memory (`name` is used in messages).
RowMatrixX3d parse_normals(std::string_view text, const std::string& name, Index expected_faces = -1);

}  // namespace rgnf
