// The command lines' common parser: CLI11's errors in the readers' one-line format.
#include "io/cli.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <vector>

namespace ars::io {
namespace {

// The subcommand the command line reached: the last one parsed.
const CLI::App& reached(const CLI::App& app) {
  const CLI::App* at = &app;
  for (auto subs = at->get_subcommands(); !subs.empty(); subs = at->get_subcommands())
    at = subs.back();
  return *at;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// What the command accepts, for "expected one of ...": its options and subcommands.
std::vector<std::string> accepted(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  for (const CLI::Option* opt : app.get_options())
    if (opt->nonpositional() && opt != app.get_help_ptr()) names.push_back(opt->get_name());
  return names;
}

std::string message(const CLI::App& at, const CLI::ParseError& e) {
  // An argument the command does not know.
  if (const std::vector<std::string> extra = at.remaining(); !extra.empty()) {
    const std::string& arg = extra.front();
    if (!arg.empty() && arg[0] == '-')
      return usage_error(
          at, "",
          fmt::format("expected one of {}, found unknown option '{}'", join(accepted(at)), arg));
    if (!at.get_subcommands({}).empty() && at.get_subcommands().empty())
      return usage_error(
          at, "",
          fmt::format("expected one of {}, found unknown command '{}'", join(accepted(at)), arg));
    return usage_error(at, "", fmt::format("expected no more arguments, found '{}'", arg));
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    for (const CLI::Option* opt : at.get_options())
      if (opt->get_required() && opt->count() == 0)
        return usage_error(at, opt->get_name(),
                           fmt::format("expected {} (required), found none", opt->get_type_name()));
    if (!at.get_subcommands({}).empty() && at.get_subcommands().empty())
      return usage_error(
          at, "", fmt::format("expected a command (one of {}), found none", join(accepted(at))));
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    // "--out: 1 required DIR missing": an option given without its value.
    const std::string text = e.what();
    const std::string name = text.substr(0, text.find(':'));
    if (const CLI::Option* opt = at.get_option_no_throw(name))
      return usage_error(at, opt->get_name(),
                         fmt::format("expected {}, found none", opt->get_type_name()));
  }
  // The validators' messages are "OPTION: expected ..., found ...".
  return usage_error(at, "", e.what());
}

}  // namespace

CLI::Validator positive_integer(int max) {
  return CLI::Validator(
      [max](std::string& text) -> std::string {
        long value = 0;
        size_t used = 0;
        try {
          value = std::stol(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || value < 1 || value > max)
          return fmt::format("expected a positive integer (at most {}), found '{}'", max, text);
        return "";
      },
      "", "positive integer");
}

std::string command_name(const CLI::App& app) {
  std::string name = app.get_name();
  for (const CLI::App* p = app.get_parent(); p; p = p->get_parent())
    name = p->get_name() + " " + name;
  return name;
}

std::string usage_error(const CLI::App& app, const std::string& key, const std::string& what) {
  const std::string cmd = command_name(app);
  return fmt::format("{}: {}{}; see {} --help", cmd, key.empty() ? "" : key + ": ", what, cmd);
}

int parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, std::cout, std::cerr);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, std::cout, std::cerr);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e, std::cout, std::cerr);
  } catch (const CLI::ParseError& e) {
    std::cerr << message(reached(app), e) << '\n';
    return 2;
  }
}

}  // namespace ars::io
