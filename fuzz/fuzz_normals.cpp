// libFuzzer harness of the per-face normals text reader: accepted input must be finite, and must
// write and read back bit-identically, also with the exact expected count.
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  using namespace rgnf;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // The first byte picks an expected count (or none) so that the count check is exercised too.
  const Index expected = size > 0 && data[0] < 0x20 ? static_cast<Index>(data[0] % 8) : -1;
  RowMatrixX3d N;
  try {
    N = parse_normals(bytes, "fuzz-input", expected);
  } catch (const Error&) {
    return 0;
  }
  if (expected >= 0 && N.rows() != expected) fuzz::finding("accepted a wrong normal count");
  for (Index i = 0; i < N.size(); ++i)
    if (!std::isfinite(N.data()[i])) fuzz::finding("accepted a non-finite normal");
  const RowMatrixX3d back = parse_normals(format_normals(N), "roundtrip", N.rows());
  if (back.rows() != N.rows() ||
      (N.size() && std::memcmp(back.data(), N.data(), sizeof(double) * static_cast<size_t>(N.size())) != 0)) {
    fuzz::finding("normals round trip differs");
  }
  return 0;
}
