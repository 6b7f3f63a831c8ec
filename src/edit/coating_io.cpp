// The coating file: a short text header of "key value" lines, then one line per vertex
// "bx by bz  lx ly lz  dx dy dz" (base position, Laplacian coating, displacement coating, the
// latter two in the base's frames) and one line per face "a b c" (zero-based). Numbers are
// written as the shortest decimals that read back to the same doubles.

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rgnf/edit/coating.h"
#include "rgnf/errors.h"
#include "rgnf/io/atomic_file.h"

namespace rgnf {

namespace {

constexpr std::string_view kMagic = "rgnf-coating 1";

void put(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void put(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

void write_coating(const std::string& path, const Coating& c) {
  const Index nv = c.base.num_vertices(), nf = c.base.num_faces();
  if (c.laplacian.rows() != nv || c.displacement.rows() != nv) {
    throw InvalidInputError("write_coating: " + path + ": the coating has " + std::to_string(c.laplacian.rows()) +
                            " and " + std::to_string(c.displacement.rows()) + " rows for " + std::to_string(nv) +
                            " vertices");
  }
  if (!c.base.V.allFinite() || !c.laplacian.allFinite() || !c.displacement.allFinite()) {
    throw InvalidInputError("write_coating: " + path + ": non-finite values");
  }
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (c.base.F(f, k) < 0 || c.base.F(f, k) >= nv)
        throw InvalidInputError("write_coating: " + path + ": face " + std::to_string(f) + " has an index out of range");
  const PeelParams& p = c.peel;
  std::string out;
  out.reserve(static_cast<size_t>(nv) * 200 + static_cast<size_t>(nf) * 24 + 512);
  out += kMagic;
  out += "\nvertices ";
  put(out, static_cast<std::int64_t>(nv));
  out += "\nfaces ";
  put(out, static_cast<std::int64_t>(nf));
  out += "\npeel ";
  out += to_string(p.method);
  out += "\nsigma_s ";
  put(out, p.filter.sigma_s);
  out += "\nsigma_s_abs ";
  put(out, p.filter.sigma_s_abs);
  out += "\nsigma_r ";
  put(out, p.filter.sigma_r);
  out += "\niterations ";
  put(out, static_cast<std::int64_t>(p.filter.iterations));
  out += "\nbackend ";
  out += to_string(p.filter.backend);
  out += "\nlambda ";
  put(out, p.reconstruct.lambda);
  out += "\ntarget ";
  out += to_string(p.reconstruct.target);
  out += "\nlaplacian_iterations ";
  put(out, static_cast<std::int64_t>(p.laplacian_iterations));
  out += "\nlaplacian_step ";
  put(out, p.laplacian_step);
  out += "\nend_header\n";
  for (Index v = 0; v < nv; ++v) {
    for (const RowMatrixX3d* M : {&c.base.V, &c.laplacian, &c.displacement}) {
      for (int k = 0; k < 3; ++k) {
        put(out, (*M)(v, k));
        out += ' ';
      }
    }
    out.back() = '\n';
  }
  for (Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      put(out, static_cast<std::int64_t>(c.base.F(f, k)));
      out += k < 2 ? ' ' : '\n';
    }
  }
  write_text_file_atomic(path, out);
}

namespace {

class Reader {
 public:
  Reader(std::string text, std::string path) : text_(std::move(text)), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(path_ + ":" + std::to_string(line_) + ": " + what, path_, line_);
  }
  /// The next line without its end; fails at the end of the file.
  std::string_view next_line(const char* expecting) {
    if (pos_ >= text_.size()) fail(std::string("unexpected end of file, expected ") + expecting);
    ++line_;
    const size_t end = text_.find('\n', pos_);
    const size_t stop = end == std::string::npos ? text_.size() : end;
    std::string_view l(text_.data() + pos_, stop - pos_);
    pos_ = end == std::string::npos ? text_.size() : end + 1;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  }
  /// Splits a line into white-space separated tokens.
  static std::vector<std::string_view> tokens(std::string_view l) {
    std::vector<std::string_view> t;
    size_t i = 0;
    while (i < l.size()) {
      while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i;
      size_t j = i;
      while (j < l.size() && l[j] != ' ' && l[j] != '\t') ++j;
      if (j > i) t.push_back(l.substr(i, j - i));
      i = j;
    }
    return t;
  }
  template <class T>
  T number(std::string_view tok, const char* what) const {
    T v{};
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || ptr != tok.data() + tok.size()) {
      fail(std::string("'") + std::string(tok.substr(0, 40)) + "' is not a valid " + what);
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v)) fail(std::string("non-finite ") + what);
    }
    return v;
  }
  size_t remaining() const { return text_.size() - pos_; }
  bool at_end() {
    while (pos_ < text_.size() && (text_[pos_] == '\n' || text_[pos_] == '\r' || text_[pos_] == ' ')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    return pos_ >= text_.size();
  }

 private:
  std::string text_;
  std::string path_;
  size_t pos_ = 0;
  std::int64_t line_ = 0;
};

}  // namespace

Coating read_coating(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the coating file", path);
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw IoError(path + ": cannot read the coating file", path);
  Reader r(s.str(), path);
  if (r.next_line("the header") != kMagic) r.fail("not an rgnf coating file (expected '" + std::string(kMagic) + "')");
  Coating c;
  std::int64_t nv = -1, nf = -1;
  constexpr std::int64_t kMaxCount = std::int64_t{1} << 31;
  for (;;) {
    const std::string_view l = r.next_line("end_header");
    if (l == "end_header") break;
    const auto t = Reader::tokens(l);
    if (t.empty()) continue;
    if (t.size() != 2) r.fail("expected 'key value'");
    const std::string_view key = t[0], val = t[1];
    try {
      if (key == "vertices") nv = r.number<std::int64_t>(val, "vertex count");
      else if (key == "faces") nf = r.number<std::int64_t>(val, "face count");
      else if (key == "peel") c.peel.method = parse_peel_method(val);
      else if (key == "sigma_s") c.peel.filter.sigma_s = r.number<double>(val, "sigma_s");
      else if (key == "sigma_s_abs") c.peel.filter.sigma_s_abs = r.number<double>(val, "sigma_s_abs");
      else if (key == "sigma_r") c.peel.filter.sigma_r = r.number<double>(val, "sigma_r");
      else if (key == "iterations") c.peel.filter.iterations = r.number<int>(val, "iteration count");
      else if (key == "backend") c.peel.filter.backend = parse_filter_backend(val);
      else if (key == "lambda") c.peel.reconstruct.lambda = r.number<double>(val, "lambda");
      else if (key == "target") c.peel.reconstruct.target = parse_target_mode(val);
      else if (key == "laplacian_iterations") c.peel.laplacian_iterations = r.number<int>(val, "iteration count");
      else if (key == "laplacian_step") c.peel.laplacian_step = r.number<double>(val, "step");
      else r.fail("unknown header key '" + std::string(key.substr(0, 40)) + "'");
    } catch (const FormatError&) {
      throw;
    } catch (const InvalidInputError& e) {
      r.fail(e.what());
    }
  }
  if (nv < 1 || nv >= kMaxCount || nf < 1 || nf >= kMaxCount) r.fail("vertex and face counts must be in [1, 2^31)");
  // Every vertex line has at least 18 bytes ("0 0 0 0 0 0 0 0 0\n"), every face line 6: a hostile
  // header cannot make us allocate more than the file could fill.
  if (static_cast<double>(nv) * 18.0 + static_cast<double>(nf) * 6.0 > static_cast<double>(r.remaining())) {
    r.fail("the header announces " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
           " faces, more than the file holds");
  }
  try {
    c.peel.validate();
  } catch (const InvalidInputError& e) {
    r.fail(std::string("bad peeling parameters: ") + e.what());
  }
  c.base.V.resize(nv, 3);
  c.laplacian.resize(nv, 3);
  c.displacement.resize(nv, 3);
  for (std::int64_t v = 0; v < nv; ++v) {
    const auto t = Reader::tokens(r.next_line("a vertex line"));
    if (t.size() != 9) r.fail("a vertex line needs 9 numbers, got " + std::to_string(t.size()));
    for (int k = 0; k < 3; ++k) {
      c.base.V(v, k) = r.number<double>(t[k], "coordinate");
      c.laplacian(v, k) = r.number<double>(t[3 + k], "coordinate");
      c.displacement(v, k) = r.number<double>(t[6 + k], "coordinate");
    }
  }
  c.base.F.resize(nf, 3);
  for (std::int64_t f = 0; f < nf; ++f) {
    const auto t = Reader::tokens(r.next_line("a face line"));
    if (t.size() != 3) r.fail("a face line needs 3 indices, got " + std::to_string(t.size()));
    for (int k = 0; k < 3; ++k) {
      const std::int64_t i = r.number<std::int64_t>(t[k], "vertex index");
      if (i < 0 || i >= nv) r.fail("vertex index " + std::to_string(i) + " out of range [0, " + std::to_string(nv) + ")");
      c.base.F(f, k) = static_cast<std::int32_t>(i);
    }
  }
  if (!r.at_end()) r.fail("unexpected content after the last face");
  return c;
}

}  // namespace rgnf
