/// breaksim: particle breakage simulator (Tavares model, Voronoi fragments, Bullet dynamics).
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/cli_common.hpp"
#include "cli/cmd_drop.hpp"
#include "cli/cmd_model.hpp"
#include "cli/cmd_fragment.hpp"
#include "cli/cmd_study.hpp"
#include "cli/cmd_validate.hpp"
#include "cli/cmd_render_demo.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "parallel/ranks.hpp"

#include <new>

namespace {

int run_command(int argc, char** argv) {
  CLI::App app{"breaksim: particle breakage simulation with the Tavares model"};
  app.require_subcommand(1);
  int exit_code = 0;
  breaksim::cli::add_model_command(app, exit_code);
  breaksim::cli::add_drop_command(app, exit_code);
  breaksim::cli::add_fragment_command(app, exit_code);
  breaksim::cli::add_fragment_study_command(app, exit_code);
  breaksim::cli::add_validate_command(app, exit_code);
  breaksim::cli::add_study_command(app, exit_code);
  breaksim::cli::add_render_demo_command(app, exit_code);
  // An unknown command word: say so (CLI11 would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "breaksim: unknown command '" << argv[1] << "' (commands: " << names << ")\n";
      return breaksim::cli::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);              // --help
    std::cerr << "breaksim: " << e.what() << " (see --help)\n";  // one line
    return breaksim::cli::kExitBadInput;
  } catch (const breaksim::InputError& e) {
    std::cerr << "breaksim: " << e.what() << "\n";
    return breaksim::cli::kExitBadInput;
  } catch (const breaksim::EnvironmentError& e) {
    std::cerr << "breaksim: " << e.what() << "\n";
    return breaksim::cli::kExitEnvironment;
  } catch (const std::bad_alloc&) {
    std::cerr << "breaksim: out of memory\n";
    return breaksim::cli::kExitEnvironment;
  } catch (const std::exception& e) {
    std::cerr << "breaksim: internal error: " << e.what() << "\n";
    return breaksim::cli::kExitInternal;
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread starts: SIGINT/SIGTERM/SIGHUP remove the staging folders of this run.
  breaksim::install_signal_cleanup();
  // Under mpirun: rank 0 runs the command and the other ranks run its lanes (src/parallel);
  // they never parse the options, print or write. Without mpirun: nothing changes.
  breaksim::parallel::Session ranks(argc, argv);
  if (!ranks.startup_error().empty()) {
    if (ranks.rank() == 0) std::cerr << "breaksim: " << ranks.startup_error() << "\n";
    return breaksim::cli::kExitEnvironment;
  }
  if (ranks.worker()) return ranks.serve();
  const int code = run_command(argc, argv);
  ranks.finish();
  return code;
}
