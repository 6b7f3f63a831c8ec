#include "cli_common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "rgnf/errors.h"
#include "rgnf/io/atomic_file.h"
#include "rgnf/io/mesh_io.h"

namespace rgnf::cli {

std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}

Registrar::Registrar(std::string name, std::string description, int order, CommandSetup setup) {
  command_registry().push_back({std::move(name), std::move(description), order, std::move(setup)});
}

Console::Console(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}

ProgressCallback Console::progress(const std::string& label) {
  if (quiet_ || !tty_) return {};
  return [label, last = -1](double fraction, std::string_view stage) mutable {
    const int percent = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * 100.0));
    if (percent == last) return true;
    last = percent;
    constexpr int kWidth = 30;
    const int filled = percent * kWidth / 100;
    std::fprintf(stderr, "\r  %-10s [%.*s%*s] %3d%% %-24.24s", label.c_str(), filled,
                 "==============================", kWidth - filled, "", percent, std::string(stage).c_str());
    if (percent >= 100) std::fprintf(stderr, "\r%*s\r", 80, "");
    std::fflush(stderr);
    return true;
  };
}

void Console::stage_done(const std::string& label, double seconds) {
  if (quiet_) return;
  std::fprintf(stderr, "  %-12s %8.3f s\n", label.c_str(), seconds);
}

void Console::info(const std::string& line) {
  if (quiet_) return;
  std::fprintf(stderr, "%s\n", line.c_str());
}

void ensure_not_an_input(const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  // Checked before any work, so a long run does not end in "cannot create".
  std::error_code dec;
  const fs::path folder = fs::path(output).parent_path();
  if (!folder.empty() && !fs::is_directory(folder, dec)) {
    throw IoError("cannot create " + output + ": folder " + folder.string() + " does not exist", output);
  }
  if (fs::is_directory(output, dec)) throw IoError("cannot create " + output + ": it is a directory", output);
  for (const auto& input : inputs) {
    std::error_code ec;
    const bool same = fs::exists(output, ec) && fs::equivalent(output, input, ec);
    if (same || fs::weakly_canonical(output, ec) == fs::weakly_canonical(input, ec)) {
      throw InvalidInputError(output + ": refusing to overwrite the input file");
    }
  }
}

void ensure_mesh_output(const std::string& output) {
  if (!format_from_extension(output)) {
    throw InvalidInputError(output + ": unknown mesh format (extension '" +
                            std::filesystem::path(output).extension().string() + "'; use .obj, .ply, .off or .stl)");
  }
}

void write_json_file(const std::string& path, const nlohmann::json& report) {
  write_text_file_atomic(path, report.dump(2) + "\n");
}

std::string with_suffix(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  const std::string stem = path.substr(0, path.size() - ext.size());
  return stem + suffix + ext;
}

std::string value_tag(double value) {
  std::ostringstream s;
  s << std::abs(value);
  return (value < 0 ? "m" : "") + s.str();
}

}  // namespace rgnf::cli
