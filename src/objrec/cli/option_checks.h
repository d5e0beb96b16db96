#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace objrec::cli {

// A CLI11 check that the value is a whole number in [min, max]; its message
// names the range and `meaning` ("0 = one per core"), and, unlike CLI11's
// own range checks, holds no 309-digit bound and refuses huge values with
// the same message instead of a conversion error.
CLI::Validator IntegerInRange(int64_t min, int64_t max,
                              const std::string& meaning = "");

}  // namespace objrec::cli
