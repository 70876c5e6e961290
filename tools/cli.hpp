#pragma once
/// Shared plumbing of the onlinesurg CLI: options every command has, output, progress, data files.
/// No algorithm lives here (STYLE.md): commands parse, call the library, print.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::cli {

/// Options shared by all commands (set by the top-level parser).
struct Context {
  bool json = false;   ///< --json: one JSON document on stdout, nothing else there
  bool quiet = false;  ///< --quiet: no progress on stderr
};

/// Adds --json to a subcommand (so it is accepted after the subcommand name too).
void add_json_flag(CLI::App& command, Context& context);

/// Prints `result` as JSON (when --json) or calls `print_text` for the human form.
void emit(const Context& context, const nlohmann::json& result,
          const std::function<void()>& print_text);

/// A progress callback drawing a bar on stderr (a terminal) or sparse percentage lines (a pipe),
/// silent with --quiet.
[[nodiscard]] ProgressCallback progress_bar(const Context& context);

/// Finds a file of the embedded default data: $ONLINESURG_DATA_DIR, then <prefix>/share/onlinesurg
/// next to the executable, then the source tree's data/. Throws InputError when absent.
[[nodiscard]] std::filesystem::path data_file(const std::string& relative);

/// Refuses an output that is one of the inputs (inputs are never overwritten).
void check_output_is_not_input(const std::filesystem::path& output,
                               std::initializer_list<std::filesystem::path> inputs);

// Command groups, one file each.
void add_camera_commands(CLI::App& app, Context& context);
void add_stereo_commands(CLI::App& app, Context& context);
void add_demo_command(CLI::App& app, Context& context);
void add_pattern_commands(CLI::App& app, Context& context);
void add_sim_commands(CLI::App& app, Context& context);
void add_gesture_commands(CLI::App& app, Context& context);
void add_tracking_commands(CLI::App& app, Context& context);
void add_control_commands(CLI::App& app, Context& context);
void add_experiment_commands(CLI::App& app, Context& context);
/// `experiment gcp` and `experiment optimizers`, added to the `experiment` group.
void add_stereo_experiments(CLI::App& group, Context& context);

}  // namespace onlinesurg::cli
