#pragma once

#include <CLI/CLI.hpp>

namespace objrec::cli {

// Adds `--config FILE` to `app`: options read from a TOML/INI file, with the
// keys of the command-line options (without "--"), a command's options in
// its [command] section ([eval.views] for a subcommand's). Options given on
// the command line win over the file. Call it before the subcommands are
// added, and only once per app.
//
// Unlike CLI11's own reader, nothing in the file is ignored or taken
// silently: parsing throws objrec::Error naming the file when it is missing,
// not a regular file, larger than limits::kMaxTextFileBytes or not UTF-8
// text (ReadTextFile), and naming the file and the key for an unknown
// section or key (listing the valid ones), a key that a file cannot set
// (config, help, version), a key given twice, an array for an option that
// takes one value, or a value that the option refuses (wrong type, out of
// range; the option's own message follows).
void AddConfigOption(CLI::App& app);

}  // namespace objrec::cli
