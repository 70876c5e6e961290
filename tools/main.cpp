/// onlinesurg: the command-line tool. Exit codes: 0 ok, 1 failed, 2 bad usage or bad input.
#include <exception>
#include <iostream>

#include "cli.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/version.hpp"
#include "shard.hpp"

int main(int argc, char** argv) {
  using namespace onlinesurg;
  CLI::App app{
      "onlinesurg: vision-guided fine manipulation for robotic surgery, measured in situ.\n"
      "Exit codes: 0 ok; 1 failed (also an output folder that cannot be written); 2 bad usage or "
      "bad input (the message names the file). Inputs are never overwritten; results of several "
      "files are committed as a set (README, Command line)."};
  app.set_version_flag("--version", std::string("onlinesurg ") + ONLINESURG_VERSION_STRING);
  app.require_subcommand(1);
  app.fallthrough();
  // Every option shows its default in --help, captured once from the field it is bound to (the
  // library's Options defaults, so --help cannot drift from them). Subcommands inherit this.
  app.option_defaults()->always_capture_default();
  cli::Context context;
  app.add_flag("--json", context.json, "Print a machine-readable JSON result on stdout");
  app.add_flag("-q,--quiet", context.quiet, "No progress output on stderr");
  cli::add_limit_options(app);

  cli::add_demo_command(app, context);
  cli::add_run_command(app, context);
  cli::add_camera_commands(app, context);
  cli::add_pattern_commands(app, context);
  cli::add_sim_commands(app, context);
  cli::add_stereo_commands(app, context);
  cli::add_gesture_commands(app, context);
  cli::add_tracking_commands(app, context);
  cli::add_control_commands(app, context);
  cli::add_experiment_commands(app, context);
  cli::add_merge_command(app, context);
#ifdef ONLINESURG_CLI_WITH_DDS
  cli::add_node_commands(app, context);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const InvalidArgument& e) {
    std::cerr << "onlinesurg: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "onlinesurg: failed: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
