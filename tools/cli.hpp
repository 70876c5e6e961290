#pragma once
/// Shared plumbing of the onlinesurg CLI: options every command has, output, progress, data files.
/// No algorithm lives here (STYLE.md): commands parse, call the library, print.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::cli {

/// Options shared by all commands (set by the top-level parser).
struct Context {
  bool json = false;   ///< --json: one JSON document on stdout, nothing else there
  bool quiet = false;  ///< --quiet: no progress on stderr
};

/// Adds --json to a subcommand (so it is accepted after the subcommand name too).
void add_json_flag(CLI::App& command, Context& context);

/// Adds the global --max-file-mb, --max-image-pixels, --max-image-side and --max-items options,
/// which set onlinesurg::input_limits() before the command runs (for inputs larger than the
/// defaults of core/limits.hpp, e.g. a 100-megapixel image or a CSV of 20 million rows).
void add_limit_options(CLI::App& app);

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

/// Every input a command reads, so that no output overwrites one (README, "Inputs are never
/// overwritten"). The rule: an output may not be a file the command reads (compared after
/// resolving `.`, `..`, symbolic and hard links), and may not lie inside a folder the command
/// reads as a whole (`read_tree`: every file below it is an input, or would be on the next run).
/// Folders the command only picks named files from (stereo --pairs, track DIR) register those
/// files with `read`, so an output folder beside the inputs stays possible.
class OutputGuard {
 public:
  /// Registers an input file (an empty path is ignored).
  void read(const std::filesystem::path& file);
  /// Registers a folder whose whole content is input.
  void read_tree(const std::filesystem::path& folder);
  /// Throws InvalidArgument naming `output` and the input it would overwrite.
  void check(const std::filesystem::path& output) const;
  /// True when `path` is a registered input file or lies in an input folder.
  [[nodiscard]] bool is_input(const std::filesystem::path& path) const;

 private:
  /// The input `output` would overwrite (empty when none); `*tree` says it is an input folder.
  [[nodiscard]] std::string clash(const std::filesystem::path& output, bool* tree) const;
  std::map<std::filesystem::path, std::string> files_;  ///< weakly canonical -> as given
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::string> inodes_;  ///< hard links
  std::vector<std::filesystem::path> trees_;                               ///< weakly canonical
};

/// Creates an output folder (and its parents); throws IoError naming it when that fails.
void create_output_folder(const std::filesystem::path& folder);

/// A result of several files committed into `folder` as a set (issue 14): files are written into a
/// hidden staging folder `folder/.onlinesurg-staging-<pid>-<random>` and moved into place only by
/// `commit`, after every destination passed the OutputGuard; the `last` file (the summary, e.g.
/// simulation.json) is removed first and moved in last, so its presence says the set beside it is
/// complete. With an `owner` name, the files committed are listed in `folder/.onlinesurg-<owner>
/// .files`, and a rerun removes the files of that list it did not write again (stale results of
/// the previous run); nothing else in `folder` is ever deleted, so a user's own files there are
/// safe. Staging folders of killed runs (pid gone) are removed when the next set starts.
class OutputSet {
 public:
  OutputSet(std::filesystem::path folder, std::string owner, std::string last);
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  ///< removes the staging folder unless committed

  /// Where to write the file `relative` (a path inside the staging folder).
  [[nodiscard]] std::filesystem::path stage(const std::filesystem::path& relative) const;
  [[nodiscard]] const std::filesystem::path& staging_folder() const { return staging_; }
  /// The final path of `relative`.
  [[nodiscard]] std::filesystem::path final_path(const std::filesystem::path& relative) const;
  /// Checks and moves the staged files into place; returns their final paths.
  std::vector<std::filesystem::path> commit(const OutputGuard& guard);

 private:
  std::filesystem::path folder_, staging_;
  std::string owner_, last_;
  bool committed_ = false;
};

// Command groups, one file each.
void add_camera_commands(CLI::App& app, Context& context);
void add_stereo_commands(CLI::App& app, Context& context);
void add_demo_command(CLI::App& app, Context& context);
/// `run PROGRAM.json` (tools/run_command.cpp).
void add_run_command(CLI::App& app, Context& context);
void add_pattern_commands(CLI::App& app, Context& context);
void add_sim_commands(CLI::App& app, Context& context);
void add_gesture_commands(CLI::App& app, Context& context);
void add_tracking_commands(CLI::App& app, Context& context);
void add_control_commands(CLI::App& app, Context& context);
void add_experiment_commands(CLI::App& app, Context& context);
/// `node robot` (tools/node_commands.cpp, built with onlinesurg::adapters_dds).
void add_node_commands(CLI::App& app, Context& context);
/// `experiment gcp` and `experiment optimizers`, added to the `experiment` group.
void add_stereo_experiments(CLI::App& group, Context& context);

}  // namespace onlinesurg::cli
