#pragma once
// Shared oracle of the libFuzzer harnesses. A reader may accept an input or refuse it with an
// rgnf::Error; anything else (another exception, a sanitizer report, a crash, a huge allocation
// caught by -malloc_limit_mb) is a finding. What it accepts must be a valid mesh (indices in range,
// finite coordinates) that every writer writes and every reader reads back bit-identically.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "rgnf/errors.h"
#include "rgnf/io/mesh_io.h"

namespace rgnf::fuzz {

[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "fuzz oracle: %s\n", what);
  std::abort();
}

inline bool same(const TriMesh& a, const TriMesh& b) {
  return a.V.rows() == b.V.rows() && a.F.rows() == b.F.rows() &&
         (a.V.size() == 0 || std::memcmp(a.V.data(), b.V.data(), sizeof(double) * static_cast<size_t>(a.V.size())) == 0) &&
         (a.F.size() == 0 || std::memcmp(a.F.data(), b.F.data(), sizeof(std::int32_t) * static_cast<size_t>(a.F.size())) == 0);
}

inline void check_valid(const TriMesh& m, const ReadOptions& options) {
  if (m.F.rows() == 0 && !options.allow_empty) finding("accepted a mesh with no faces");
  for (Index i = 0; i < m.V.size(); ++i)
    if (!std::isfinite(m.V.data()[i])) finding("accepted a non-finite coordinate");
  for (Index i = 0; i < m.F.size(); ++i)
    if (m.F.data()[i] < 0 || m.F.data()[i] >= m.V.rows()) finding("accepted an index out of range");
}

inline void round_trip(const TriMesh& m, MeshFormat format, const WriteOptions& w, ReadOptions r, const char* what) {
  const std::string bytes = format_mesh(m, format, w);
  r.format = format;
  const TriMesh back = parse_mesh(bytes, "roundtrip", r);
  if (!same(m, back)) finding(what);
}

// Parses as `format`; on success checks validity and the round trips through the lossless writers.
inline void run(const std::uint8_t* data, size_t size, MeshFormat format) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  ReadOptions options;
  options.format = format;
  options.allow_empty = size > 0 && (data[size - 1] & 1);  // both settings get explored
  TriMesh m;
  try {
    m = parse_mesh(bytes, "fuzz-input", options);
  } catch (const Error&) {
    return;
  }
  check_valid(m, options);
  if (format == MeshFormat::kStl) {
    WriteOptions w;
    w.stl_encoding = StlEncoding::kAscii;
    round_trip(m, MeshFormat::kStl, w, options, "STL ascii round trip differs");
    bool floats = true;
    for (Index i = 0; i < m.V.size(); ++i) floats = floats && static_cast<double>(static_cast<float>(m.V.data()[i])) == m.V.data()[i];
    if (floats) {
      w.stl_encoding = StlEncoding::kBinary;
      round_trip(m, MeshFormat::kStl, w, options, "STL binary round trip differs");
    }
  }
  round_trip(m, MeshFormat::kObj, {}, options, "OBJ round trip differs");
  round_trip(m, MeshFormat::kOff, {}, options, "OFF round trip differs");
  WriteOptions w;
  for (const auto e : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian}) {
    w.ply_encoding = e;
    round_trip(m, MeshFormat::kPly, w, options, "PLY round trip differs");
  }
}

}  // namespace rgnf::fuzz
