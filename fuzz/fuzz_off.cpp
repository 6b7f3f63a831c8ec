// libFuzzer harness of the OFF reader (see fuzz_common.h for the oracle).
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  rgnf::fuzz::run(data, size, rgnf::MeshFormat::kOff);
  return 0;
}
