// rgnf convert IN OUT: read any supported mesh format, write another (atomically).

#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.h"
#include "rgnf/errors.h"
#include "rgnf/io/mesh_io.h"

namespace rgnf::cli {
namespace {

struct ConvertArgs {
  std::string input;
  std::string output;
  std::string ply_format = "binary_le";
  std::string stl_format = "binary";
  bool quiet = false;
};

CommandRunner setup_convert(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  app.add_option("input", args->input, "Input mesh (.obj, .ply, .off, .stl)")->required();
  app.add_option("output", args->output, "Output mesh; the format comes from the extension")->required();
  app.add_option("--ply-format", args->ply_format, "PLY encoding of the output")
      ->check(CLI::IsMember({"ascii", "binary_le", "binary_be"}))
      ->capture_default_str();
  app.add_option("--stl-format", args->stl_format, "STL encoding of the output")
      ->check(CLI::IsMember({"ascii", "binary"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return [args]() {
    // Refuse bad arguments before reading anything.
    if (!format_from_extension(args->output)) {
      throw InvalidInputError("convert: " + args->output +
                              ": unknown output format (use .obj, .ply, .off or .stl)");
    }
    ensure_not_an_input(args->output, {args->input});
    // A missing output folder is found now, not after a long read.
    const std::filesystem::path folder = std::filesystem::path(args->output).parent_path();
    std::error_code ec;
    if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
      throw IoError("convert: cannot create " + args->output + ": no folder " + folder.string(), args->output);
    }
    WriteOptions options;
    options.ply_encoding = parse_ply_encoding(args->ply_format);
    options.stl_encoding = parse_stl_encoding(args->stl_format);
    // Nothing on stderr before a possible error: a failure is exactly one line.
    Console console(args->quiet);
    Stopwatch watch;
    const TriMesh mesh = read_mesh(args->input);
    write_mesh(args->output, mesh, options);
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.3f", watch.seconds());
    console.info("wrote " + args->output + " (" + std::to_string(mesh.V.rows()) + " vertices, " +
                 std::to_string(mesh.F.rows()) + " faces) in " + seconds + " s");
    return kExitOk;
  };
}

const Registrar kRegisterConvert{"convert", "Convert a mesh between OBJ, PLY, OFF and STL", 11, setup_convert};

}  // namespace
}  // namespace rgnf::cli
