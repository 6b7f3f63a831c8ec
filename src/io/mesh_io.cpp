// Format dispatch for reading and writing, format names, sniffing.

#include "rgnf/io/mesh_io.h"

#include "io/detail/io_common.h"
#include "rgnf/io/atomic_file.h"

namespace rgnf {
namespace {

std::string_view reader_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::kObj: return "read_obj";
    case MeshFormat::kPly: return "read_ply";
    case MeshFormat::kOff: return "read_off";
    case MeshFormat::kStl: return "read_stl";
  }
  return "read_mesh";
}

std::string_view writer_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::kObj: return "write_obj";
    case MeshFormat::kPly: return "write_ply";
    case MeshFormat::kOff: return "write_off";
    case MeshFormat::kStl: return "write_stl";
  }
  return "write_mesh";
}

TriMesh parse_as(MeshFormat format, std::string_view bytes, const std::string& name, const ReadOptions& options,
                 MeshFileInfo* info) {
  options.validate();
  if (info) {
    *info = MeshFileInfo{};
    info->format = format;
    info->file_bytes = static_cast<std::int64_t>(bytes.size());
  }
  if (bytes.empty()) detail::throw_format(reader_name(format), name, 0, "empty file");
  switch (format) {
    case MeshFormat::kObj: return detail::parse_obj(bytes, name, options, info);
    case MeshFormat::kPly: return detail::parse_ply(bytes, name, options, info);
    case MeshFormat::kOff: return detail::parse_off(bytes, name, options, info);
    case MeshFormat::kStl: return detail::parse_stl(bytes, name, options, info);
  }
  throw InvalidInputError("read_mesh: " + name + ": unknown format");
}

[[noreturn]] void unknown_format(std::string_view fn, const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  throw InvalidInputError(std::string(fn) + ": " + path + ": unknown mesh format (" +
                          (ext.empty() ? std::string("no extension") : "extension '." + ext + "'") +
                          "; use .obj, .ply, .off or .stl)");
}

TriMesh read_as(MeshFormat format, const std::string& path, const ReadOptions& options, MeshFileInfo* info) {
  const detail::FileBytes bytes = detail::read_file_bytes(path, reader_name(format));
  return parse_as(format, bytes.view(), path, options, info);
}

void write_as(MeshFormat format, const std::string& path, const TriMesh& mesh, const WriteOptions& options) {
  options.validate();
  const std::string_view fn = writer_name(format);
  detail::check_writable(mesh, fn, path);
  AtomicOutputFile file(path);
  detail::OutBuffer out(file.stream(), fn, path);
  switch (format) {
    case MeshFormat::kObj: detail::format_obj(mesh, out); break;
    case MeshFormat::kPly: detail::format_ply(mesh, options.ply_encoding, out); break;
    case MeshFormat::kOff: detail::format_off(mesh, out); break;
    case MeshFormat::kStl: detail::format_stl(mesh, options.stl_encoding, out); break;
  }
  out.flush();
  file.commit();
}

}  // namespace

std::string_view to_string(MeshFormat format) {
  switch (format) {
    case MeshFormat::kObj: return "obj";
    case MeshFormat::kPly: return "ply";
    case MeshFormat::kOff: return "off";
    case MeshFormat::kStl: return "stl";
  }
  return "?";
}

std::string_view to_string(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::kAscii: return "ascii";
    case PlyEncoding::kBinaryLittleEndian: return "binary_le";
    case PlyEncoding::kBinaryBigEndian: return "binary_be";
  }
  return "?";
}

std::string_view to_string(StlEncoding encoding) { return encoding == StlEncoding::kAscii ? "ascii" : "binary"; }

PlyEncoding parse_ply_encoding(std::string_view text) {
  if (text == "ascii") return PlyEncoding::kAscii;
  if (text == "binary_le" || text == "binary_little_endian") return PlyEncoding::kBinaryLittleEndian;
  if (text == "binary_be" || text == "binary_big_endian") return PlyEncoding::kBinaryBigEndian;
  throw InvalidInputError("unknown PLY encoding " + detail::quoted(text) + " (use ascii, binary_le or binary_be)");
}

StlEncoding parse_stl_encoding(std::string_view text) {
  if (text == "ascii") return StlEncoding::kAscii;
  if (text == "binary") return StlEncoding::kBinary;
  throw InvalidInputError("unknown STL encoding " + detail::quoted(text) + " (use ascii or binary)");
}

std::optional<MeshFormat> format_from_extension(std::string_view path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == "obj") return MeshFormat::kObj;
  if (ext == "ply") return MeshFormat::kPly;
  if (ext == "off") return MeshFormat::kOff;
  if (ext == "stl") return MeshFormat::kStl;
  return std::nullopt;
}

std::optional<MeshFormat> sniff_format(std::string_view bytes) {
  if (bytes.size() >= 4 && bytes.substr(0, 3) == "ply" && (bytes[3] == '\n' || bytes[3] == '\r')) return MeshFormat::kPly;
  if (bytes.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (bytes.size() == 84 + static_cast<std::uint64_t>(n) * 50) return MeshFormat::kStl;
  }
  // First word that is not in a comment.
  detail::TextCursor cur(bytes.substr(0, std::min<size_t>(bytes.size(), 1 << 16)));
  for (;;) {
    cur.skip_space();
    if (cur.done()) return std::nullopt;
    if (*cur.p == '#') {
      cur.skip_line();
      continue;
    }
    break;
  }
  const std::string_view word = cur.peek_token();
  if (word.size() >= 3 && word.substr(word.size() - 3) == "OFF") return MeshFormat::kOff;
  if (word == "solid") return MeshFormat::kStl;
  static constexpr std::string_view kObjWords[] = {"v", "vn", "vt", "f", "o", "g", "s", "mtllib", "usemtl"};
  for (const auto& w : kObjWords)
    if (word == w) return MeshFormat::kObj;
  return std::nullopt;
}

TriMesh read_mesh(const std::string& path, const ReadOptions& options, MeshFileInfo* info) {
  std::optional<MeshFormat> format = options.format ? options.format : format_from_extension(path);
  if (format) return read_as(*format, path, options, info);
  const detail::FileBytes bytes = detail::read_file_bytes(path, "read_mesh");
  format = sniff_format(bytes.view());
  if (!format) unknown_format("read_mesh", path);
  return parse_as(*format, bytes.view(), path, options, info);
}

TriMesh read_obj(const std::string& path, const ReadOptions& options, MeshFileInfo* info) {
  return read_as(MeshFormat::kObj, path, options, info);
}
TriMesh read_ply(const std::string& path, const ReadOptions& options, MeshFileInfo* info) {
  return read_as(MeshFormat::kPly, path, options, info);
}
TriMesh read_off(const std::string& path, const ReadOptions& options, MeshFileInfo* info) {
  return read_as(MeshFormat::kOff, path, options, info);
}
TriMesh read_stl(const std::string& path, const ReadOptions& options, MeshFileInfo* info) {
  return read_as(MeshFormat::kStl, path, options, info);
}

TriMesh parse_mesh(std::string_view bytes, const std::string& name, const ReadOptions& options, MeshFileInfo* info) {
  std::optional<MeshFormat> format = options.format ? options.format : format_from_extension(name);
  if (!format) format = sniff_format(bytes);
  if (!format) unknown_format("parse_mesh", name);
  return parse_as(*format, bytes, name, options, info);
}

void write_mesh(const std::string& path, const TriMesh& mesh, const WriteOptions& options) {
  const std::optional<MeshFormat> format = options.format ? options.format : format_from_extension(path);
  if (!format) unknown_format("write_mesh", path);
  write_as(*format, path, mesh, options);
}

void write_obj(const std::string& path, const TriMesh& mesh) { write_as(MeshFormat::kObj, path, mesh, {}); }
void write_ply(const std::string& path, const TriMesh& mesh, PlyEncoding encoding) {
  WriteOptions o;
  o.ply_encoding = encoding;
  write_as(MeshFormat::kPly, path, mesh, o);
}
void write_off(const std::string& path, const TriMesh& mesh) { write_as(MeshFormat::kOff, path, mesh, {}); }
void write_stl(const std::string& path, const TriMesh& mesh, StlEncoding encoding) {
  WriteOptions o;
  o.stl_encoding = encoding;
  write_as(MeshFormat::kStl, path, mesh, o);
}

std::string format_mesh(const TriMesh& mesh, MeshFormat format, const WriteOptions& options) {
  options.validate();
  const std::string_view fn = writer_name(format);
  detail::check_writable(mesh, fn, "(memory)");
  detail::OutBuffer out(nullptr, fn, "(memory)");
  switch (format) {
    case MeshFormat::kObj: detail::format_obj(mesh, out); break;
    case MeshFormat::kPly: detail::format_ply(mesh, options.ply_encoding, out); break;
    case MeshFormat::kOff: detail::format_off(mesh, out); break;
    case MeshFormat::kStl: detail::format_stl(mesh, options.stl_encoding, out); break;
  }
  return out.take();
}

}  // namespace rgnf
