// STL, ascii and binary. STL stores every facet's three corners separately; the reader welds
// corners with bitwise-identical positions (+0 == -0) into one vertex, numbered in order of first
// appearance, so that the mesh has connectivity. Facet normals are ignored (recomputed on write).

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "io/detail/faces.h"
#include "io/detail/io_common.h"

namespace rgnf::detail {
namespace {

constexpr std::string_view kFn = "read_stl";
constexpr size_t kBinaryHeader = 84;
constexpr size_t kBinaryFacet = 50;

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (x != b[i]) return false;
  }
  return true;
}

// Corner positions -> welded vertices (open addressing on the bit patterns, grown at half load).
struct Welder {
  std::vector<std::int32_t> table;
  size_t mask = 0;
  std::vector<double> xyz;

  // Sized for the unique positions, not the corners: a closed mesh has about one vertex per six
  // corners, and a smaller table stays in cache (the table grows when more come).
  explicit Welder(size_t corners) {
    size_t cap = 16;
    while (cap < corners / 2) cap <<= 1;
    table.assign(cap, -1);
    mask = cap - 1;
    xyz.reserve(corners / 2 * 3);
    advise_huge_pages(xyz.data(), xyz.capacity() * sizeof(double));
  }
  static std::uint64_t bits(double d) {
    d += 0.0;  // -0 -> +0
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    return u;
  }
  static std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
    x ^= x >> 30;
    x *= 0xBF58476D1CE4E5B9ull;
    x ^= x >> 27;
    x *= 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  }
  // Floats widened to double have 29 zero low bits: mix every bit into the slot index. The seed
  // differs per process so that a crafted file cannot flood one slot chain (vertex numbering does
  // not depend on it).
  static size_t hash(const double* c) {
    static const std::uint64_t seed = mix(reinterpret_cast<std::uintptr_t>(&seed) ^ std::random_device{}());
    return static_cast<size_t>(mix(bits(c[0]) ^ mix(bits(c[1]) ^ mix(bits(c[2]) ^ seed))));
  }
  void grow() {
    table.assign(table.size() * 2, -1);
    mask = table.size() - 1;
    const size_t n = xyz.size() / 3;
    for (size_t v = 0; v < n; ++v) {
      size_t slot = hash(xyz.data() + 3 * v) & mask;
      while (table[slot] >= 0) slot = (slot + 1) & mask;
      table[slot] = static_cast<std::int32_t>(v);
    }
  }
  std::int32_t add(const double c[3]) {
    if ((xyz.size() / 3 + 1) * 2 > table.size()) grow();
    size_t slot = hash(c) & mask;
    for (;;) {
      const std::int32_t v = table[slot];
      if (v < 0) break;
      const double* q = xyz.data() + 3 * static_cast<size_t>(v);
      if (q[0] == c[0] && q[1] == c[1] && q[2] == c[2]) return v;
      slot = (slot + 1) & mask;
    }
    const auto v = static_cast<std::int32_t>(xyz.size() / 3);
    table[slot] = v;
    xyz.push_back(c[0] + 0.0);
    xyz.push_back(c[1] + 0.0);
    xyz.push_back(c[2] + 0.0);
    return v;
  }
};

// Collects facets, welded or not.
struct FacetSink {
  bool weld;
  Welder welder;
  std::vector<std::int32_t> tris;
  explicit FacetSink(bool w, size_t facets) : weld(w), welder(w ? facets * 3 : 0) {
    tris.reserve(facets * 3);
    advise_huge_pages(tris.data(), tris.capacity() * sizeof(std::int32_t));
    if (!weld) {
      welder.xyz.reserve(facets * 9);
      advise_huge_pages(welder.xyz.data(), welder.xyz.capacity() * sizeof(double));
    }
  }
  void add(const double c[9]) {
    for (int k = 0; k < 3; ++k) {
      if (weld) {
        tris.push_back(welder.add(c + 3 * k));
      } else {
        tris.push_back(static_cast<std::int32_t>(welder.xyz.size() / 3));
        welder.xyz.insert(welder.xyz.end(), c + 3 * k, c + 3 * k + 3);
      }
    }
  }
  TriMesh finish() {
    TriMesh m;
    m.V = to_vertices(welder.xyz);
    m.F.resize(static_cast<Index>(tris.size() / 3), 3);
    if (!tris.empty()) std::memcpy(m.F.data(), tris.data(), tris.size() * sizeof(std::int32_t));
    return m;
  }
};

TriMesh parse_binary(std::string_view bytes, const std::string& name, const ReadOptions& options, MeshFileInfo* info,
                     std::uint32_t n) {
  const bool swap = std::endian::native == std::endian::big;
  if (static_cast<std::uint64_t>(n) * 3 > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
    throw_format_at(kFn, name, 80, "binary STL: " + std::to_string(n) + " facets are more than 2^31-1 corners");
  }
  FacetSink sink(options.weld_stl, n);
  const char* base = bytes.data() + kBinaryHeader;
  for (std::uint32_t f = 0; f < n; ++f) {
    const char* r = base + static_cast<size_t>(f) * kBinaryFacet + 12;  // skip the normal
    double c[9];
    for (int k = 0; k < 9; ++k) {
      std::uint32_t u;
      std::memcpy(&u, r + 4 * k, 4);
      if (swap) u = __builtin_bswap32(u);
      float x;
      std::memcpy(&x, &u, 4);
      if (!std::isfinite(x)) {
        throw_format_at(kFn, name, r + 4 * k - bytes.data(),
                        "facet " + std::to_string(f) + " vertex " + std::to_string(k / 3) + " has a non-finite coordinate");
      }
      c[k] = x;
    }
    sink.add(c);
  }
  TriMesh m = sink.finish();
  if (m.F.rows() == 0 && !options.allow_empty) throw_format(kFn, name, 0, "no faces (binary STL with 0 facets)");
  if (info) {
    info->encoding = "binary";
    info->file_vertices = static_cast<Index>(n) * 3;
    info->file_faces = n;
    info->welded_vertices = info->file_vertices - m.V.rows();
    if (kBinaryHeader + static_cast<size_t>(n) * kBinaryFacet < bytes.size()) {
      info->skipped.push_back(std::to_string(bytes.size() - kBinaryHeader - static_cast<size_t>(n) * kBinaryFacet) +
                              " bytes after the last facet");
    }
  }
  return m;
}

TriMesh parse_ascii(std::string_view bytes, const std::string& name, const ReadOptions& options, MeshFileInfo* info) {
  TextCursor cur(bytes);
  auto fail = [&](const std::string& what) { throw_format(kFn, name, cur.line, what); };
  auto expect = [&](std::string_view word) {
    cur.skip_space();
    const std::string_view t = cur.token();
    if (!iequals(t, word)) {
      fail("expected '" + std::string(word) + "', got " + (t.empty() ? std::string("end of file") : quoted(t)));
    }
  };
  auto number = [&](const char* what, Index facet) {
    cur.skip_space();
    double x = 0;
    const char* e = cur.done() ? nullptr : parse_double(cur.p, cur.end, x);
    if (!e || (e < cur.end && !is_space(*e))) {
      fail("facet " + std::to_string(facet) + ": bad " + what + " " +
           (cur.done() ? std::string("(end of file)") : quoted(cur.peek_token())));
    }
    if (!std::isfinite(x) && std::string_view(what) != "normal") {
      fail("facet " + std::to_string(facet) + " has a non-finite " + what + " " + quoted(cur.peek_token()));
    }
    cur.p = e;
    return x;
  };
  // No reservation from the file size: the arrays grow with the facets actually read.
  FacetSink sink(options.weld_stl, 0);
  Index facets = 0, solids = 0;
  for (;;) {
    cur.skip_space();
    if (cur.done()) break;
    expect("solid");
    ++solids;
    cur.skip_line();  // the solid's name
    for (;;) {
      cur.skip_space();
      const std::string_view t = cur.token();
      if (iequals(t, "endsolid")) {
        cur.skip_line();
        break;
      }
      if (!iequals(t, "facet")) {
        fail("expected 'facet' or 'endsolid', got " + (t.empty() ? std::string("end of file") : quoted(t)));
      }
      expect("normal");
      for (int k = 0; k < 3; ++k) number("normal", facets);
      expect("outer");
      expect("loop");
      double c[9];
      for (int v = 0; v < 3; ++v) {
        cur.skip_space();
        const std::string_view w = cur.token();
        if (iequals(w, "endloop")) {
          fail("facet " + std::to_string(facets) + " has " + std::to_string(v) + " vertices, expected 3");
        }
        if (!iequals(w, "vertex")) fail("expected 'vertex', got " + (w.empty() ? std::string("end of file") : quoted(w)));
        for (int k = 0; k < 3; ++k) c[3 * v + k] = number("vertex coordinate", facets);
      }
      cur.skip_space();
      const std::string_view w = cur.token();
      if (iequals(w, "vertex")) fail("facet " + std::to_string(facets) + " has more than 3 vertices");
      if (!iequals(w, "endloop")) fail("expected 'endloop', got " + (w.empty() ? std::string("end of file") : quoted(w)));
      expect("endfacet");
      if (facets >= std::numeric_limits<std::int32_t>::max() / 3) fail("more than 2^31-1 corners");
      sink.add(c);
      ++facets;
    }
  }
  if (solids == 0) fail("empty file");
  TriMesh m = sink.finish();
  if (m.F.rows() == 0 && !options.allow_empty) throw_format(kFn, name, 0, "no faces (no facets)");
  if (info) {
    info->encoding = "ascii";
    info->file_vertices = facets * 3;
    info->file_faces = facets;
    info->welded_vertices = info->file_vertices - m.V.rows();
  }
  return m;
}

}  // namespace

TriMesh parse_stl(std::string_view bytes, const std::string& name, const ReadOptions& options, MeshFileInfo* info) {
  if (info) info->format = MeshFormat::kStl;
  std::uint32_t n = 0;
  if (bytes.size() >= kBinaryHeader) {
    std::memcpy(&n, bytes.data() + 80, 4);
    if (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
  }
  const bool size_matches =
      bytes.size() >= kBinaryHeader && bytes.size() == kBinaryHeader + static_cast<std::uint64_t>(n) * kBinaryFacet;
  if (size_matches) return parse_binary(bytes, name, options, info, n);
  // "solid" at the start and plain text in the first kilobyte: ascii. (Binary files may start with
  // "solid" too, but then their size matches the facet count, handled above, or they hold NULs.)
  size_t i = 0;
  while (i < bytes.size() && is_space(bytes[i])) ++i;
  const bool solid = bytes.size() - i >= 5 && iequals(bytes.substr(i, 5), "solid");
  bool text = true;
  for (size_t k = 0; k < bytes.size() && k < 1024; ++k) text = text && bytes[k] != '\0';
  if (solid && text) return parse_ascii(bytes, name, options, info);
  if (bytes.empty()) throw_format(kFn, name, 0, "empty file");
  if (bytes.size() < kBinaryHeader) {
    throw_format(kFn, name, 0,
                 "not an STL file: " + std::to_string(bytes.size()) + " bytes, no 'solid' and too short for binary STL");
  }
  throw_format_at(kFn, name, 80,
                  "binary STL header says " + std::to_string(n) + " facets (" +
                      std::to_string(kBinaryHeader + static_cast<std::uint64_t>(n) * kBinaryFacet) +
                      " bytes), but the file has " + std::to_string(bytes.size()) + " bytes");
}

void format_stl(const TriMesh& mesh, StlEncoding encoding, OutBuffer& out) {
  const Index nf = mesh.F.rows();
  auto normal = [&](Index f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    Eigen::RowVector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    return len > 0 && std::isfinite(len) ? Eigen::RowVector3d(n / len) : Eigen::RowVector3d::Zero();
  };
  if (encoding == StlEncoding::kAscii) {
    out.put("solid rgnf\n");
    for (Index f = 0; f < nf; ++f) {
      const Eigen::RowVector3d n = normal(f);
      out.put("facet normal ");
      for (int k = 0; k < 3; ++k) {
        out.put_double(n[k]);
        out.put(k < 2 ? ' ' : '\n');
      }
      out.put(" outer loop\n");
      for (int c = 0; c < 3; ++c) {
        out.put("  vertex ");
        for (int k = 0; k < 3; ++k) {
          out.put_double(mesh.V(mesh.F(f, c), k));
          out.put(k < 2 ? ' ' : '\n');
        }
      }
      out.put(" endloop\nendfacet\n");
      out.maybe_flush();
    }
    out.put("endsolid rgnf\n");
    return;
  }
  if (nf > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidInputError("write_stl: more than 2^32-1 faces do not fit in binary STL");
  }
  for (Index v = 0; v < mesh.V.rows(); ++v) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(mesh.V(v, k)) > std::numeric_limits<float>::max()) {
        throw InvalidInputError("write_stl: vertex " + std::to_string(v) +
                                " has a coordinate beyond the float range of binary STL");
      }
    }
  }
  char header[80] = {};
  const char kTitle[] = "rgnf binary STL";  // must not start with "solid"
  std::memcpy(header, kTitle, sizeof kTitle - 1);
  out.put_raw(header, 80);
  const bool swap = std::endian::native == std::endian::big;
  auto put_float = [&](double d) {
    const float x = static_cast<float>(d);
    std::uint32_t u;
    std::memcpy(&u, &x, 4);
    if (swap) u = __builtin_bswap32(u);
    out.put_raw(&u, 4);
  };
  std::uint32_t count = static_cast<std::uint32_t>(nf);
  if (swap) count = __builtin_bswap32(count);
  out.put_raw(&count, 4);
  for (Index f = 0; f < nf; ++f) {
    const Eigen::RowVector3d n = normal(f);
    for (int k = 0; k < 3; ++k) put_float(n[k]);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) put_float(mesh.V(mesh.F(f, c), k));
    out.put_raw("\0\0", 2);
    out.maybe_flush();
  }
}

}  // namespace rgnf::detail
