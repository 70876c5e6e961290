#include "cli.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <set>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::cli {
namespace fs = std::filesystem;

void add_json_flag(CLI::App& command, Context& context) {
  command.add_flag("--json", context.json, "Print a machine-readable JSON result on stdout");
}

void add_limit_options(CLI::App& app) {
  InputLimits& limits = input_limits();
  // Option callbacks of the top-level app run before any subcommand's callback (CLI11), so the
  // limits hold for the whole command.
  app.add_option_function<std::uint64_t>(
         "--max-file-mb", [&limits](std::uint64_t mib) { limits.max_file_bytes = mib << 20; },
         detail::concat("Largest input file read whole, MiB (default ", limits.max_file_bytes >> 20,
                        ")"))
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40));
  app.add_option_function<std::uint64_t>(
         "--max-image-pixels", [&limits](std::uint64_t n) { limits.max_image_pixels = n; },
         detail::concat("Largest image or camera resolution, pixels (default ",
                        limits.max_image_pixels, ")"))
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40));
  app.add_option_function<int>(
         "--max-image-side", [&limits](int n) { limits.max_image_side = n; },
         detail::concat("Largest image width or height, px (default ", limits.max_image_side, ")"))
      ->check(CLI::Range(1, 1 << 20));
  app.add_option_function<std::uint64_t>(
         "--max-items", [&limits](std::uint64_t n) { limits.max_items = n; },
         detail::concat("Most items of one collection (CSV rows, points, GCPs, stations, "
                        "demonstrations, HMM states) read or requested (default ",
                        limits.max_items, ")"))
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40));
}

void emit(const Context& context, const nlohmann::json& result,
          const std::function<void()>& print_text) {
  if (context.json) {
    std::cout << result.dump(2) << std::endl;
  } else {
    print_text();
  }
}

ProgressCallback progress_bar(const Context& context) {
  if (context.quiet) return {};
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  auto last_percent = std::make_shared<int>(-1);
  return [terminal, last_percent](std::size_t done, std::size_t total, std::string_view stage) {
    const int percent =
        total == 0
            ? 100
            : static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total));
    if (terminal) {
      if (percent == *last_percent) return;
      const int filled = percent * 30 / 100;
      std::fprintf(stderr, "\r%-20.*s [%.*s%*s] %3d%%", static_cast<int>(stage.size()),
                   stage.data(), filled, "##############################", 30 - filled, "",
                   percent);
      if (done >= total) std::fputc('\n', stderr);
    } else {
      if (percent / 25 == *last_percent / 25 && done < total) return;  // a line every 25 %
      std::fprintf(stderr, "%.*s: %d%%\n", static_cast<int>(stage.size()), stage.data(), percent);
    }
    *last_percent = percent;
    std::fflush(stderr);
  };
}

fs::path data_file(const std::string& relative) {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("ONLINESURG_DATA_DIR")) roots.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) roots.push_back(exe.parent_path().parent_path() / "share" / "onlinesurg");
  roots.emplace_back(ONLINESURG_SOURCE_DATA_DIR);
  for (const auto& root : roots) {
    if (fs::exists(root / relative, ec)) return root / relative;
  }
  throw InputError(relative,
                   "embedded default data not found (set ONLINESURG_DATA_DIR to the data/ folder)");
}

void check_output_is_not_input(const fs::path& output, std::initializer_list<fs::path> inputs) {
  OutputGuard guard;
  for (const auto& input : inputs) guard.read(input);
  guard.check(output);
}

namespace {

/// The absolute path with `.`, `..` and symbolic links of its existing part resolved.
fs::path canonical_or_lexical(const fs::path& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  fs::path c = fs::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal() : c.lexically_normal();
}

/// True when `path` is `folder` or lies below it (both canonical).
bool is_within(const fs::path& path, const fs::path& folder) {
  auto p = path.begin();
  for (auto f = folder.begin(); f != folder.end(); ++f, ++p) {
    if (f->empty() && std::next(f) == folder.end()) break;  // trailing separator
    if (p == path.end() || *p != *f) return false;
  }
  return true;
}

/// Device and inode of an existing file: two names of one file (a hard link) compare equal.
std::optional<std::pair<std::uint64_t, std::uint64_t>> inode(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return std::pair<std::uint64_t, std::uint64_t>{st.st_dev, st.st_ino};
}

}  // namespace

void OutputGuard::read(const fs::path& file) {
  if (file.empty()) return;
  files_.emplace(canonical_or_lexical(file), file.string());
  if (const auto id = inode(file)) inodes_.emplace(*id, file.string());
}

void OutputGuard::read_tree(const fs::path& folder) {
  if (!folder.empty()) trees_.push_back(canonical_or_lexical(folder));
}

std::string OutputGuard::clash(const fs::path& output, bool* tree) const {
  const fs::path target = canonical_or_lexical(output);
  *tree = true;
  for (const auto& folder : trees_) {
    if (is_within(target, folder)) return folder.string();
  }
  *tree = false;
  if (const auto it = files_.find(target); it != files_.end()) return it->second;
  if (const auto id = inode(output)) {
    if (const auto it = inodes_.find(*id); it != inodes_.end()) return it->second;
  }
  return {};
}

bool OutputGuard::is_input(const fs::path& path) const {
  bool tree = false;
  return !clash(path, &tree).empty();
}

void OutputGuard::check(const fs::path& output) const {
  bool tree = false;
  const std::string input = clash(output, &tree);
  if (input.empty()) return;
  throw InvalidArgument(detail::concat("output '", output.string(), "' ",
                                       tree ? "lies in the input folder '" : "is the input '",
                                       input, "': inputs are never overwritten"));
}

namespace {

constexpr std::string_view kStagingPrefix = ".onlinesurg-staging-";

/// Removes staging folders of runs whose process is gone (killed); live ones stay.
void remove_dead_staging_folders(const fs::path& folder) {
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(kStagingPrefix)) continue;
    const long pid = std::atol(name.c_str() + kStagingPrefix.size());
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

/// A file name the owner record may list: relative, inside the folder, not our own bookkeeping.
bool is_owned_name(const fs::path& relative) {
  if (relative.empty() || relative.is_absolute()) return false;
  for (const auto& part : relative) {
    if (part == ".." || part == "." || part.string().starts_with(".onlinesurg-")) return false;
  }
  return true;
}

std::set<fs::path> read_owner_record(const fs::path& record) {
  std::set<fs::path> names;
  std::ifstream in(record);
  for (std::string line; std::getline(in, line);) {
    if (is_owned_name(line)) names.insert(fs::path(line));
  }
  return names;
}

void write_owner_record(const fs::path& record, const std::set<fs::path>& names) {
  std::string text;
  for (const auto& n : names) text += n.generic_string() + "\n";
  io::write_file_atomic(record, text);
}

std::set<fs::path> staged_files(const fs::path& staging) {
  std::set<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(staging)) {
    if (entry.is_regular_file()) files.insert(entry.path().lexically_relative(staging));
  }
  return files;
}

void move_into_place(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path(), ec);
  fs::rename(from, to, ec);
  if (ec) throw IoError("cannot write '" + to.string() + "': " + ec.message());
}

/// Removes a stale file of the previous run and the folders it leaves empty (up to `folder`).
void remove_stale(const fs::path& folder, const fs::path& relative) {
  std::error_code ec;
  fs::path path = folder / relative;
  if (!fs::is_regular_file(fs::symlink_status(path, ec))) return;  // only files we wrote
  fs::remove(path, ec);
  for (path = path.parent_path(); path != folder && is_within(path, folder);
       path = path.parent_path()) {
    if (!fs::is_empty(path, ec) || ec) break;
    fs::remove(path, ec);
  }
}

}  // namespace

void create_output_folder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder, ec)) {
    throw IoError("cannot create the output folder '" + folder.string() +
                  "': " + (ec ? ec.message() : "a file of that name exists"));
  }
}

OutputSet::OutputSet(fs::path folder, std::string owner, std::string last)
    : folder_(fs::absolute(folder.empty() ? fs::path(".") : folder).lexically_normal()),
      owner_(std::move(owner)),
      last_(std::move(last)) {
  if (folder_.filename().empty()) folder_ = folder_.parent_path();
  create_output_folder(folder_);
  remove_dead_staging_folders(folder_);
  io::remove_leftover_temp_files(folder_);
  std::random_device entropy;
  char name[64];
  std::snprintf(name, sizeof name, "%.*s%ld-%08x", static_cast<int>(kStagingPrefix.size()),
                kStagingPrefix.data(), static_cast<long>(::getpid()),
                static_cast<unsigned>(entropy()));
  staging_ = folder_ / name;
  std::error_code ec;
  if (!fs::create_directory(staging_, ec) || ec) {
    throw IoError("cannot write into the output folder '" + folder_.string() +
                  "': " + (ec ? ec.message() : "staging folder exists"));
  }
}

OutputSet::~OutputSet() {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
}

fs::path OutputSet::stage(const fs::path& relative) const {
  const fs::path path = staging_ / relative;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  return path;
}

fs::path OutputSet::final_path(const fs::path& relative) const { return folder_ / relative; }

std::vector<fs::path> OutputSet::commit(const OutputGuard& guard) {
  const std::set<fs::path> files = staged_files(staging_);
  std::error_code ec;
  for (const auto& f : files) {  // nothing is moved before every destination passed
    guard.check(final_path(f));
    if (fs::is_directory(final_path(f), ec))
      throw IoError("cannot write '" + final_path(f).string() + "': it is a directory");
  }
  const fs::path record = folder_ / (".onlinesurg-" + owner_ + ".files");
  std::set<fs::path> previous;
  if (!owner_.empty()) {
    previous = read_owner_record(record);
    std::set<fs::path> both = previous;
    both.insert(files.begin(), files.end());
    write_owner_record(record, both);  // a kill below leaves every file owned, none forgotten
  }
  const bool has_last = !last_.empty() && files.contains(last_);
  if (has_last) fs::remove(final_path(last_), ec);
  std::vector<fs::path> written;
  for (const auto& f : files) {
    if (has_last && f == last_) continue;
    move_into_place(staging_ / f, final_path(f));
    written.push_back(final_path(f));
  }
  if (has_last) {
    move_into_place(staging_ / last_, final_path(last_));
    written.push_back(final_path(last_));
  }
  if (!owner_.empty()) {
    for (const auto& old : previous) {
      if (!files.contains(old) && !guard.is_input(final_path(old))) remove_stale(folder_, old);
    }
    write_owner_record(record, files);
  }
  committed_ = true;
  return written;
}

}  // namespace onlinesurg::cli
