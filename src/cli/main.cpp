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

int main(int argc, char** argv) {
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : breaksim::cli::kExitBadInput;
  } catch (const breaksim::InputError& e) {
    std::cerr << "breaksim: " << e.what() << "\n";
    return breaksim::cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "breaksim: error: " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
