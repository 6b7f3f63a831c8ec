// Per-face normals text format of the CLI: one line `nx ny nz` per face.

#include <cmath>

#include "io/detail/faces.h"
#include "io/detail/io_common.h"
#include "rgnf/io/atomic_file.h"

namespace rgnf {

RowMatrixX3d parse_normals(std::string_view text, const std::string& name, Index expected_faces) {
  constexpr std::string_view kFn = "read_normals";
  detail::TextCursor cur(text);
  auto fail = [&](const std::string& what) { detail::throw_format(kFn, name, cur.line, what); };
  std::vector<double> xyz;
  // Each line holds at least "0 0 0\n": reserve only what the text can hold.
  if (expected_faces > 0 && static_cast<std::uint64_t>(expected_faces) <= text.size() / 6 + 1) {
    xyz.reserve(static_cast<size_t>(expected_faces) * 3);
  }
  while (!cur.done()) {
    cur.skip_blanks();
    if (cur.done()) break;
    if (*cur.p == '\n' || *cur.p == '#') {
      cur.skip_line();
      continue;
    }
    const Index row = static_cast<Index>(xyz.size() / 3);
    if (expected_faces >= 0 && row >= expected_faces) {
      fail("more than the " + std::to_string(expected_faces) + " normals expected (one per face)");
    }
    double c[3];
    for (int k = 0; k < 3; ++k) {
      cur.skip_blanks();
      if (cur.at_eol()) fail("normal " + std::to_string(row) + " has " + std::to_string(k) + " values, expected 3");
      const char* e = detail::parse_double(cur.p, cur.end, c[k]);
      if (!e || (e < cur.end && !detail::is_space(*e))) {
        fail("normal " + std::to_string(row) + ": bad number " + detail::quoted(cur.peek_token()));
      }
      if (!std::isfinite(c[k])) {
        fail("normal " + std::to_string(row) + " has a non-finite value " + detail::quoted(cur.peek_token()));
      }
      cur.p = e;
    }
    cur.skip_blanks();
    if (!cur.at_eol()) fail("normal " + std::to_string(row) + ": more than 3 values on the line");
    xyz.insert(xyz.end(), c, c + 3);
    cur.skip_line();
  }
  const Index n = static_cast<Index>(xyz.size() / 3);
  if (expected_faces >= 0 && n != expected_faces) {
    detail::throw_format(kFn, name, 0,
                         "file has " + std::to_string(n) + " normals, expected " + std::to_string(expected_faces) +
                             " (one per face)");
  }
  return detail::to_vertices(xyz);
}

RowMatrixX3d read_normals(const std::string& path, Index expected_faces) {
  const detail::FileBytes bytes = detail::read_file_bytes(path, "read_normals");
  return parse_normals(bytes.view(), path, expected_faces);
}

namespace {

void check_finite(const RowMatrixX3d& N, const std::string& path) {
  for (Index f = 0; f < N.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(N(f, k))) {
        throw InvalidInputError("write_normals: " + path + ": normal " + std::to_string(f) + " has a non-finite value");
      }
    }
  }
}

void format_normals_into(const RowMatrixX3d& N, detail::OutBuffer& out) {
  for (Index f = 0; f < N.rows(); ++f) {
    out.put_double(N(f, 0));
    out.put(' ');
    out.put_double(N(f, 1));
    out.put(' ');
    out.put_double(N(f, 2));
    out.put('\n');
    out.maybe_flush();
  }
}

}  // namespace

std::string format_normals(const RowMatrixX3d& N) {
  check_finite(N, "(memory)");
  detail::OutBuffer out(nullptr, "write_normals", "(memory)");
  format_normals_into(N, out);
  return out.take();
}

void write_normals(const std::string& path, const RowMatrixX3d& N) {
  check_finite(N, path);  // before the file is created: a refused write leaves nothing behind
  AtomicOutputFile file(path);
  detail::OutBuffer out(file.stream(), "write_normals", path);
  format_normals_into(N, out);
  out.flush();
  file.commit();
}

}  // namespace rgnf
