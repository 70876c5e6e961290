/// `run PROGRAM.json`: a surgical program described by a file (program::read_program_file), run
/// in closed loop to its end on the devices it names, with its page (report.html) and its
/// result (run.json, the "program" object of demo.json) written as one set. Exit 0 when the
/// program finished (done, or rejected: the operator's manipulation was not the command), 1
/// when it ended in the safe state or ran out of time, 2 for a bad file.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cli.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/program/program_file.hpp"
#include "report.hpp"

namespace onlinesurg::cli {
namespace {

struct RunArgs {
  std::string program;
  std::string output = "onlinesurg-run";
};

void print_run(const nlohmann::json& result, const std::string& output) {
  std::printf("%s: %s after %.1f s simulated (%.2f s wall)\n",
              result["program_file"].get<std::string>().c_str(),
              result["state"].get<std::string>().c_str(), result["simulated_seconds"].get<double>(),
              result["wall_seconds"].get<double>());
  for (const nlohmann::json& step : result["steps"]) {
    std::printf("  %d %-22s %-11s %6.2f s  error %.4g %s\n", step["number"].get<int>(),
                step["name"].get<std::string>().c_str(), step["outcome"].get<std::string>().c_str(),
                step["seconds"].get<double>(), step["error"].get<double>(),
                step["error_unit"].get<std::string>().c_str());
  }
  std::printf("  wrote %s/ (report.html, run.json)\n", output.c_str());
}

void run_program(const Context& context, const RunArgs& args) {
  namespace fs = std::filesystem;
  OutputGuard guard;
  guard.read(args.program);
  const program::ProgramFile file = program::read_program_file(args.program);
  std::shared_ptr<const pattern::Pattern> pattern;
  if (file.pattern != "none") {
    const fs::path path =
        file.pattern.empty() ? data_file("pattern/pattern_125_7_8.png") : fs::path(file.pattern);
    guard.read(path);
    try {
      pattern = std::make_shared<const pattern::Pattern>(pattern::read_pattern(path));
    } catch (const InputError& e) {  // the program file named it: say so
      throw InputError(args.program, std::string("pattern: ") + e.what());
    }
  }
  OutputSet set(args.output, "run", "run.json");
  const program::SimulatedDissectionRun run =
      program::run_simulated_dissection(file.options, pattern, progress_bar(context));
  nlohmann::json result = program::to_json(run);
  result["program_file"] = args.program;
  result["devices"] = file.devices;
  io::write_file_atomic(set.stage("report.html"),
                        dissection_report_html(
                            run, file.options,
                            "onlinesurg run " + args.program + " (devices: " + file.devices + ")"));
  io::write_json(set.stage("run.json"), result);
  set.commit(guard);
  emit(context, result, [&] { print_run(result, args.output); });
  if (run.final_state != "done" && run.final_state != "rejected")
    throw std::runtime_error("the program ended in state '" + run.final_state + "'");
}

}  // namespace

void add_run_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run =
      app.add_subcommand("run",
                         "Run a surgical program described by a file (guided dissection; see "
                         "include/onlinesurg/program/program_file.hpp for its keys)");
  run->add_option("PROGRAM", args->program, "The program description (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("-o,--output", args->output, "Output folder (report.html, run.json)")
      ->capture_default_str();
  add_json_flag(*run, context);
  run->callback([args, &context] { run_program(context, *args); });
}

}  // namespace onlinesurg::cli
