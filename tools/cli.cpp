#include "cli.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::cli {
namespace fs = std::filesystem;

void add_json_flag(CLI::App& command, Context& context) {
  command.add_flag("--json", context.json, "Print a machine-readable JSON result on stdout");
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
  for (const auto& input : inputs) io::check_not_same_file(input, output);
}

}  // namespace onlinesurg::cli
