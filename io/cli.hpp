// The command lines' common parser (CLI11): every command and subcommand answers --help (usage
// on stdout, exit 0), and every bad command line is one line on stderr in the readers' format,
//   ars campaign: --seeds: expected a positive integer, found 'zero' (see ars campaign --help)
// and exit status 2.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace ars::io {

/// Checks an integer option: "expected a positive integer, found 'x'" unless 1 <= x <= max.
CLI::Validator positive_integer(int max = 100000);

/// Parses the command line into `app` and its subcommands. Returns -1 when the command should
/// run, otherwise its exit status: 0 after printing the usage asked for by --help, 2 after
/// printing a one-line error (naming the command, the option or argument, what was expected and
/// what was found).
int parse(CLI::App& app, int argc, const char* const* argv);

/// The one-line error of a command line: "COMMAND: KEY: expected ..., found ..." plus a
/// pointer to COMMAND --help. `key` may be empty.
std::string usage_error(const CLI::App& app, const std::string& key, const std::string& what);

/// The command's name as typed: "ars sim" for the subcommand sim of ars.
std::string command_name(const CLI::App& app);

}  // namespace ars::io
