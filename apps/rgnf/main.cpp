// rgnf: command-line front end. Each subcommand lives in its own cmd_*.cpp and registers itself.

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <cstdio>
#include <exception>
#include <new>

#include "cli_common.h"
#include "rgnf/errors.h"
#include "rgnf/linalg/spd_solver.h"

namespace {

// Both tweaks below are read at start-up only (glibc's tunables, and OpenBLAS's core type when the
// library is loaded), so they are set and the program re-executes itself once.
// * On the virtual machines this runs on, first touching a 4 KiB page costs ~10-20 us; a filter
//   run touches a few hundred MB, so page faults would cost as much as the arithmetic. glibc's
//   malloc backs its big blocks with transparent huge pages when the tunable is set
//   (RGNF_NO_HUGEPAGES=1 opts out).
// * An OPENBLAS_CORETYPE naming an older core than the CPU (e.g. Haswell on an AVX-512 machine)
//   halves dgemm's speed, which is most of the factorisation; it is dropped so that OpenBLAS picks
//   its kernels itself (RGNF_KEEP_OPENBLAS_CORETYPE=1 opts out). RGNF_DROPPED_OPENBLAS_CORETYPE
//   records what was dropped.
void reexec_for_speed(char** argv) {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string current = tunables ? tunables : "";
  bool again = false;
  if (std::getenv("RGNF_NO_HUGEPAGES") == nullptr && current.find("glibc.malloc.hugetlb") == std::string::npos) {
    const std::string value = current.empty() ? "glibc.malloc.hugetlb=1" : current + ":glibc.malloc.hugetlb=1";
    again = ::setenv("GLIBC_TUNABLES", value.c_str(), 1) == 0;
  }
  std::string dropped;
  if (std::getenv("RGNF_KEEP_OPENBLAS_CORETYPE") == nullptr) {
    dropped = rgnf::outdated_openblas_coretype();
    if (!dropped.empty() && ::setenv("RGNF_DROPPED_OPENBLAS_CORETYPE", dropped.c_str(), 1) == 0) {
      ::unsetenv("OPENBLAS_CORETYPE");
      again = true;
    }
  }
  if (!again) return;
  ::execv("/proc/self/exe", argv);
  // exec failed: carry on with the environment as it was
  if (tunables) ::setenv("GLIBC_TUNABLES", tunables, 1);
  else ::unsetenv("GLIBC_TUNABLES");
  if (!dropped.empty()) {
    ::setenv("OPENBLAS_CORETYPE", dropped.c_str(), 1);
    ::unsetenv("RGNF_DROPPED_OPENBLAS_CORETYPE");
  }
}

int report_error(const char* kind, const std::string& message, int code) {
  std::fprintf(stderr, "rgnf: %s%s\n", kind, message.c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  reexec_for_speed(argv);
  using namespace rgnf::cli;
  CLI::App app{"rgnf: rolling guidance normal filter for scale-aware geometry processing"};
  app.set_version_flag("--version", std::string("rgnf ") + RGNF_VERSION);
  app.require_subcommand(1);
  // Argument errors on one line, like every other error (the default adds a "--help" line).
  app.failure_message([](const CLI::App*, const CLI::Error& e) { return std::string("rgnf: ") + e.what() + "\n"; });
  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, CommandRunner>> runners;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    runners.emplace_back(sub, command.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  try {
    for (auto& [sub, run] : runners) {
      if (sub->parsed()) return run();
    }
    return kExitBadInput;
  } catch (const rgnf::CancelledError& e) {
    return report_error("", e.what(), kExitCancelled);
  } catch (const rgnf::InvalidInputError& e) {
    return report_error("", e.what(), kExitBadInput);
  } catch (const rgnf::IoError& e) {
    return report_error("", e.what(), kExitIo);
  } catch (const rgnf::SolverError& e) {
    return report_error("solver failed: ", e.what(), kExitSolver);
  } catch (const std::bad_alloc&) {
    return report_error("", "out of memory", kExitOutOfMemory);
  } catch (const std::exception& e) {
    return report_error("internal error: ", e.what(), kExitInternal);
  }
}
