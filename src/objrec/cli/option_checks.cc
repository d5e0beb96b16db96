#include "objrec/cli/option_checks.h"

#include <charconv>

namespace objrec::cli {

CLI::Validator IntegerInRange(int64_t min, int64_t max,
                              const std::string& meaning) {
  const std::string range = "[" + std::to_string(min) + ", " +
                            std::to_string(max) + "]" +
                            (meaning.empty() ? "" : " (" + meaning + ")");
  return CLI::Validator(
      [min, max, range](const std::string& text) {
        int64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (text.empty() || ptr != end ||
            (ec != std::errc() && ec != std::errc::result_out_of_range))
          return "expects a whole number in " + range + ", got '" + text + "'";
        if (ec == std::errc::result_out_of_range || value < min || value > max)
          return "must be in " + range + ", got " + text;
        return std::string();
      },
      "INT in " + range);
}

}  // namespace objrec::cli
