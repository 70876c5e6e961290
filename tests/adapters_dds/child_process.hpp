#pragma once
/// Test helpers of the multi-process DDS tests: a spawned child process (the `onlinesurg` CLI
/// running a node) and the path of the CLI under test.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "adapters_dds/dds_test_env.hpp"

extern char** environ;

namespace onlinesurg::adapters_dds::testing {

/// A child process, killed (SIGKILL) and reaped by the destructor if still running.
class Child {
 public:
  /// Runs `args` (args[0] the program) with stdout to `stdout_path` (empty: inherited).
  Child(const std::vector<std::string>& args, const std::string& stdout_path) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!stdout_path.empty())
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ > 0 && !exit_status_) {
      ::kill(pid_, SIGKILL);
      (void)wait(std::chrono::seconds(10));
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int s) const { ::kill(pid_, s); }
  /// The raw wait status once the child ended within `timeout`, else nullopt.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!exit_status_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_status_ = status;
      } else if (std::chrono::steady_clock::now() > end) {
        return std::nullopt;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    return exit_status_;
  }

  /// The exit code once the child ended within `timeout`; −1 when it did not end or was killed.
  int exit_code(std::chrono::milliseconds timeout) {
    const auto status = wait(timeout);
    return status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_status_;
};

/// The CLI built with the tests (ONLINESURG_TEST_CLI), or empty when the tools are not built.
inline std::string cli_path() {
#ifdef ONLINESURG_TEST_CLI
  return ONLINESURG_TEST_CLI;
#else
  return "";
#endif
}

/// `onlinesurg -q node NODE <extra> --domain D` to its end, stdout to `stdout_path` (empty:
/// inherited); the exit code (−1: it did not end within 60 s or was killed).
inline int run_node(const std::string& node, const std::vector<std::string>& extra,
                    const std::string& stdout_path = "") {
  std::vector<std::string> args = {cli_path(), "-q",       "node",
                                   node,       "--domain", std::to_string(test_domain())};
  args.insert(args.end(), extra.begin(), extra.end());
  Child child(args, stdout_path);
  return child.exit_code(std::chrono::seconds(60));
}

}  // namespace onlinesurg::adapters_dds::testing
