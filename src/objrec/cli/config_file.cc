#include "objrec/cli/config_file.h"

#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/text_file.h"

namespace objrec::cli {
namespace {

// The key of `item` as written in the file: "segment.voxel_size_m".
std::string KeyName(const CLI::ConfigItem& item) {
  std::string key;
  for (const std::string& parent : item.parents) key += parent + ".";
  return key + item.name;
}

std::string ValidKeys(const CLI::App& app) {
  std::string keys;
  for (const CLI::Option* option : app.get_options()) {
    if (!option->get_configurable() || option->get_lnames().empty()) continue;
    keys += (keys.empty() ? "" : ", ") + option->get_lnames().front();
  }
  return keys.empty() ? "none" : keys;
}

std::string SubcommandNames(const CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands({}))
    names += (names.empty() ? "" : ", ") + sub->get_name();
  return names.empty() ? "none" : names;
}

// CLI11's TOML reader behind objrec's checks (see AddConfigOption). The
// file's content comes from ReadTextFile, called by the --config option's
// check before CLI11 opens the file; the stream CLI11 hands over is not read.
class CheckedConfig : public CLI::ConfigTOML {
 public:
  explicit CheckedConfig(CLI::App& app) : app_(app) {}

  // Reads and checks the file; called for each --config value.
  void Load(const std::string& path) {
    path_ = path;
    text_ = ReadTextFile(path);
  }

  std::vector<CLI::ConfigItem> from_config(std::istream&) const override {
    std::istringstream text(text_);
    CheckNoKeyTwice();
    std::vector<CLI::ConfigItem> items = CLI::ConfigTOML::from_config(text);
    for (const CLI::ConfigItem& item : items) Check(item);
    return items;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(path_ + ": " + problem);
  }

  // The command of `item`'s section; fails for an unknown one.
  CLI::App* Command(const CLI::ConfigItem& item) const {
    CLI::App* command = &app_;
    std::string section;
    for (const std::string& parent : item.parents) {
      section += (section.empty() ? "" : ".") + parent;
      try {
        command = command->get_subcommand(parent);
      } catch (const CLI::OptionNotFound&) {
        Fail("unknown section or key prefix '" + section +
             "' (valid: " + SubcommandNames(*command) + ")");
      }
    }
    return command;
  }

  // CLI11 merges a repeated key into an array; find it in the text first.
  void CheckNoKeyTwice() const {
    std::set<std::string> seen;
    std::istringstream lines(text_);
    std::string line, section;
    while (std::getline(lines, line)) {
      line = CLI::detail::trim_copy(line);
      if (line.empty() || line[0] == '#' || line[0] == ';') continue;
      if (line.front() == '[' && line.back() == ']') {
        section = CLI::detail::trim_copy(line, "[]");
        if (CLI::detail::to_lower(section) == "default") section.clear();
        continue;
      }
      const size_t equals = line.find('=');
      if (equals == std::string::npos) continue;
      std::string key = CLI::detail::trim_copy(line.substr(0, equals));
      CLI::detail::remove_quotes(key);
      const std::string full = section.empty() ? key : section + "." + key;
      if (!seen.insert(full).second) Fail("key '" + full + "' is given twice");
    }
  }

  void Check(const CLI::ConfigItem& item) const {
    CLI::App* command = Command(item);
    // "++" and "--" open and close a [section].
    if (item.name == "++" || item.name == "--") return;
    const std::string key = KeyName(item);
    CLI::Option* option = command->get_option_no_throw("--" + item.name);
    if (option == nullptr && item.name.size() == 1)
      option = command->get_option_no_throw("-" + item.name);
    if (option == nullptr) option = command->get_option_no_throw(item.name);
    std::string section;
    for (const std::string& parent : item.parents)
      section += (section.empty() ? "" : ".") + parent;
    const std::string where =
        section.empty() ? "the top level" : "[" + section + "]";
    if (option == nullptr)
      Fail("unknown key '" + key + "' (valid keys at " + where + ": " +
           ValidKeys(*command) + ")");
    if (!option->get_configurable())
      Fail("key '" + key + "' cannot be set in a config file");
    // CLI11 keeps a value given on the command line and ignores the file's.
    if (!option->empty()) return;
    try {
      if (option->get_expected_min() == 0) {  // A flag.
        if (item.inputs.size() != 1)
          Fail("key '" + key + "' takes true or false, not an array");
        option->get_flag_value(item.name, item.inputs.front());
        return;
      }
      if (item.inputs.size() > 1 && option->get_items_expected_max() <= 1)
        Fail("key '" + key + "' takes one value, not an array");
      // Convert (and check) the value now to name the file and the key if
      // the option refuses it, then leave the option as it was: CLI11 sets
      // it again from these items.
      option->add_result(item.inputs);
      option->run_callback();
      option->clear();
    } catch (const CLI::ParseError& e) {
      option->clear();
      Fail("key '" + key + "': " + e.what());
    }
  }

  CLI::App& app_;
  std::string path_;
  std::string text_;
};

}  // namespace

void AddConfigOption(CLI::App& app) {
  auto config = std::make_shared<CheckedConfig>(app);
  app.config_formatter(config);
  app.allow_config_extras(CLI::config_extras_mode::error);
  app.set_config("--config", "",
                 "read options from a TOML/INI file (same keys as the "
                 "options, a command's in its [command] section)")
      ->check(
          [config](const std::string& path) {
            config->Load(path);
            return std::string();
          },
          "FILE");
}

}  // namespace objrec::cli
