#include "io/detail/io_common.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace rgnf::detail {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Big buffers get their own mapping with transparent huge pages requested: a fresh buffer is
// written once by read(2), and faulting it in 4 KiB pages costs more than the read itself on some
// machines (measured: 0.27 s against 0.015 s for 49 MB on a virtual machine).
std::unique_ptr<char, FileBufferFree> allocate_file_buffer(size_t n) {
  constexpr size_t kMapAbove = size_t{4} << 20;
  if (n >= kMapAbove) {
    void* p = ::mmap(nullptr, n, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p != MAP_FAILED) {
#ifdef MADV_HUGEPAGE
      ::madvise(p, n, MADV_HUGEPAGE);  // a hint: failure is harmless
#endif
      return std::unique_ptr<char, FileBufferFree>(static_cast<char*>(p), FileBufferFree{n});
    }
  }
  return std::unique_ptr<char, FileBufferFree>(new char[n], FileBufferFree{0});
}

struct FdCloser {
  int fd;
  ~FdCloser() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

void FileBufferFree::operator()(char* p) const {
  if (!p) return;
  if (mapped) ::munmap(p, mapped);
  else delete[] p;
}

FileBytes read_file_bytes(const std::string& path, std::string_view fn) {
  const std::string where = std::string(fn) + ": " + path + ": ";
  if (path.empty()) throw IoError(std::string(fn) + ": empty file name", path);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw IoError(where + "cannot open: " + errno_text(err), path);
  }
  FdCloser closer{fd};
  struct stat st{};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    throw IoError(where + "cannot stat: " + errno_text(err), path);
  }
  if (S_ISDIR(st.st_mode)) throw IoError(where + "is a directory", path);
  // Devices and pipes have no size to bound the read (think /dev/zero): regular files only.
  if (!S_ISREG(st.st_mode)) throw IoError(where + "not a regular file", path);
  const auto size = static_cast<size_t>(st.st_size);
  FileBytes out;
  out.data = allocate_file_buffer(size + 1);
  size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, out.data.get() + got, size - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      throw IoError(where + "read failed: " + errno_text(err), path);
    }
    if (n == 0) break;  // shrank while we read: parse what is there
    got += static_cast<size_t>(n);
  }
  out.size = got;
  out.data.get()[got] = '\0';
  return out;
}

std::string quoted(std::string_view token) {
  constexpr size_t kMax = 40;
  std::string s = "'";
  for (size_t i = 0; i < token.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f && c != '\'') {
      s.push_back(static_cast<char>(c));
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      s += hex;
    }
  }
  if (token.size() > kMax) s += "...";
  s += "'";
  return s;
}

void throw_format(std::string_view fn, const std::string& path, std::int64_t line, const std::string& what) {
  std::string msg = std::string(fn) + ": " + path + ": ";
  if (line > 0) msg += "line " + std::to_string(line) + ": ";
  msg += what;
  throw FormatError(msg, path, line, -1);
}

void throw_format_at(std::string_view fn, const std::string& path, std::int64_t offset, const std::string& what) {
  throw FormatError(std::string(fn) + ": " + path + ": byte " + std::to_string(offset) + ": " + what, path, 0,
                    offset);
}

const char* parse_double_slow(const char* p, const char* end, double& out) {
  // from_chars said "out of range" and matched [p, stop); strtod gives the IEEE answer (inf or a
  // rounded tiny value) on a bounded NUL-terminated copy.
  const char* stop = p;
  while (stop < end && !is_space(*stop)) ++stop;
  const size_t n = static_cast<size_t>(stop - p);
  if (n > 4096) return nullptr;
  std::string copy(p, n);
  char* tail = nullptr;
  out = std::strtod(copy.c_str(), &tail);
  if (tail == copy.c_str()) return nullptr;
  return p + (tail - copy.c_str());
}

OutBuffer::OutBuffer(std::FILE* file, std::string_view fn, std::string path)
    : file_(file), fn_(fn), path_(std::move(path)) {
  buf_.reserve(file_ ? kChunk + 4096 : 4096);
}

void OutBuffer::flush() {
  if (!file_ || buf_.empty()) return;
  if (std::fwrite(buf_.data(), 1, buf_.size(), file_) != buf_.size()) {
    const int err = errno;
    throw IoError(std::string(fn_) + ": cannot write " + path_ + ": " + errno_text(err), path_);
  }
  buf_.clear();
}

std::string lower_extension(std::string_view path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return {};
  std::string ext(path.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
  return ext;
}

void put_vertex_lines(OutBuffer& out, const TriMeshView& mesh, std::string_view prefix) {
  for (Index v = 0; v < mesh.V.rows(); ++v) {
    out.put(prefix);
    out.put_double(mesh.V(v, 0));
    out.put(' ');
    out.put_double(mesh.V(v, 1));
    out.put(' ');
    out.put_double(mesh.V(v, 2));
    out.put('\n');
    out.maybe_flush();
  }
}

void put_face_lines(OutBuffer& out, const TriMeshView& mesh, std::string_view prefix, int base) {
  for (Index f = 0; f < mesh.F.rows(); ++f) {
    out.put(prefix);
    out.put_int(std::int64_t{mesh.F(f, 0)} + base);
    out.put(' ');
    out.put_int(std::int64_t{mesh.F(f, 1)} + base);
    out.put(' ');
    out.put_int(std::int64_t{mesh.F(f, 2)} + base);
    out.put('\n');
    out.maybe_flush();
  }
}

void check_writable(const TriMeshView& mesh, std::string_view fn, const std::string& path) {
  const Index nv = mesh.V.rows();
  for (Index v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(mesh.V(v, k))) {
        throw InvalidInputError(std::string(fn) + ": " + path + ": vertex " + std::to_string(v) +
                                " has a non-finite coordinate");
      }
    }
  }
  for (Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t i = mesh.F(f, k);
      if (i < 0 || i >= nv) {
        throw InvalidInputError(std::string(fn) + ": " + path + ": face " + std::to_string(f) +
                                " references vertex " + std::to_string(i) + ", mesh has " + std::to_string(nv) +
                                " vertices");
      }
    }
  }
}

}  // namespace rgnf::detail
