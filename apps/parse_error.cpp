// CLI11's own parse errors in the program's style (apps/cli_support.hpp: report_parse_error).
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "apps/cli_support.hpp"
#include "common/did_you_mean.hpp"
#include "common/printable.hpp"

namespace etdmpc::apps {

namespace {

/// The command whose arguments were being read when parsing stopped: the last subcommand named
/// on the command line (the program itself when none was).
const CLI::App* active_command(const CLI::App& app) {
  const CLI::App* current = &app;
  for (std::vector<CLI::App*> parsed = current->get_subcommands(); !parsed.empty();
       parsed = current->get_subcommands()) {
    current = parsed.back();
  }
  return current;
}

/// "etdmpc sweep": how the user calls `command`.
std::string command_words(const CLI::App* command) {
  std::string words = command->get_name();
  for (const CLI::App* p = command->get_parent(); p != nullptr; p = p->get_parent()) {
    words = p->get_name() + " " + words;
  }
  return words;
}

/// Every spelling of every option of `command` ("--threads", "-o", ...), for suggestions; not
/// --help, which is no one's misspelling of a setting.
std::vector<std::string> option_names(const CLI::App* command) {
  std::vector<std::string> names;
  for (const CLI::Option* option : command->get_options()) {
    if (option == command->get_help_ptr() || option == command->get_help_all_ptr()) continue;
    for (const std::string& l : option->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : option->get_snames()) names.push_back("-" + s);
  }
  return names;
}

std::vector<std::string> subcommand_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  return names;
}

/// "; did you mean X?" without the quotes did_you_mean() puts around names in files: options
/// and commands are typed as they are.
std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string nearest = nearest_name(name, candidates);
  return nearest.empty() ? std::string() : "; did you mean " + nearest + "?";
}

/// The first word the parser could not place: the first unknown option (what follows it is
/// usually its value), or else the first stray word.
std::string first_unexpected(const std::vector<std::string>& words) {
  for (const std::string& w : words) {
    if (w.size() > 1 && w.front() == '-') return w.substr(0, w.find('='));
  }
  return words.empty() ? std::string() : words.front();
}

/// The message of a CLI11 error on one line, its first letter lowered after any "NAME: " part
/// so that it reads like the program's own ("SPEC: file does not exist: x.json").
std::string one_line(std::string text) {
  for (char& ch : text) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  const std::size_t colon = text.find(": ");
  const std::size_t first = colon == std::string::npos ? 0 : colon + 2;
  if (first < text.size() && text[first] >= 'A' && text[first] <= 'Z' &&
      (first + 1 >= text.size() || !(text[first + 1] >= 'A' && text[first + 1] <= 'Z'))) {
    text[first] = static_cast<char>(text[first] - 'A' + 'a');
  }
  return text;
}

/// What an option's value must be, in words: CLI11 calls the types INT, FLOAT, TEXT, ...
std::string expected_value(const CLI::App* command, const std::string& name) {
  const CLI::Option* option = command->get_option_no_throw(name);
  const std::string type = option == nullptr ? std::string() : option->get_type_name();
  if (type == "INT" || type == "UINT") return "a whole number";
  if (type == "FLOAT") return "a number";
  return "a value";
}

}  // namespace

int report_parse_error(const CLI::App& app, const CLI::ParseError& e) {
  const CLI::App* command = active_command(app);
  const std::string words = command_words(command);
  const std::string help = " (see " + words + " --help)";
  std::string message;
  if (command == &app && dynamic_cast<const CLI::RequiredError*>(&e) != nullptr &&
      !app.remaining().empty()) {
    // No command was recognised: the first word is a misspelt one.
    const std::string word = first_unexpected(app.remaining());
    const std::vector<std::string> known = subcommand_names(app);
    const bool is_option = word.front() == '-';
    message = word + (is_option ? ": not an option of " + words : ": unknown command") +
              suggestion(word, is_option ? option_names(command) : known) +
              " (commands: " + name_list(known) + ")";
  } else if (command == &app && dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    message = "a command is required: " + name_list(subcommand_names(app)) + help;
  } else if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    // The words left over sit with the command that could not place them (the program itself
    // for an unknown option written before the command's name).
    const std::vector<std::string> left =
        command->remaining().empty() ? app.remaining(true) : command->remaining();
    const std::string word = first_unexpected(left);
    if (!word.empty() && word.front() == '-') {
      const std::string hint = suggestion(word, option_names(command));
      message = word + ": not an option of " + words + (hint.empty() ? help : hint);
    } else if (command == &app) {
      const std::vector<std::string> known = subcommand_names(app);
      message = word + ": unknown command" + suggestion(word, known) +
                " (commands: " + name_list(known) + ")";
    } else {
      message = word + ": unexpected argument of " + words + help;
    }
  } else if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr &&
             std::string(e.what()).rfind("Could not convert: ", 0) == 0) {
    // "Could not convert: --threads = abc"
    const std::string what = std::string(e.what()).substr(std::strlen("Could not convert: "));
    const std::size_t equals = what.find(" = ");
    const std::string name = what.substr(0, equals);
    const std::string value = equals == std::string::npos ? "" : what.substr(equals + 3);
    message = name + ": \"" + value + "\" is not " + expected_value(command, name) + help;
  } else if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr &&
             std::string(e.what()).find(" missing") != std::string::npos) {
    // "--threads: 1 required INT missing": the option ended the command line.
    const std::string what = e.what();
    const std::string name = what.substr(0, what.find(':'));
    message = name + ": expected " + expected_value(command, name) + " after it" + help;
  } else {
    message = one_line(e.what()) + help;
  }
  std::cerr << "error: " << printable(message) << '\n';
  return 2;
}

}  // namespace etdmpc::apps
