// Each subcommand of the rotrax CLI registers itself on the app; its callback sets exit_code.
// Exit status: 0 success, 1 a run ended in a fault, 2 bad input (config, arguments, data).
#pragma once

#include <CLI/CLI.hpp>

namespace rotrax::app {

void add_convert_command(CLI::App& app, int& exit_code);
void add_plan_command(CLI::App& app, int& exit_code);
void add_check_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);
void add_plot_command(CLI::App& app, int& exit_code);

}  // namespace rotrax::app
