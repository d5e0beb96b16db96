#include "objrec/core/error.h"

#include <cstdio>

namespace objrec {

void RequireInRange(const std::string& what, int value, int low, int high) {
  if (value < low || value > high)
    throw Error(what + " must be in [" + std::to_string(low) + ", " +
                std::to_string(high) + "], got " + std::to_string(value));
}

void RequireInRange(const std::string& what, double value, double low,
                    double high, Ends ends) {
  const bool open_low = ends == Ends::kOpenLow || ends == Ends::kOpen;
  const bool open_high = ends == Ends::kOpenHigh || ends == Ends::kOpen;
  const bool above = open_low ? value > low : value >= low;
  const bool below = open_high ? value < high : value <= high;
  if (!(above && below))  // False for NaN too.
    throw Error(what + " must be in " + (open_low ? "(" : "[") +
                FormatNumber(low) + ", " + FormatNumber(high) +
                (open_high ? ")" : "]") + ", got " + FormatNumber(value));
}

std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace objrec

namespace objrec::internal {

void ThrowCheckFailure(const char* file, int line, const char* condition,
                       const std::string& message) {
  std::ostringstream out;
  out << "internal check failed at " << file << ":" << line << " (" << condition
      << ")";
  if (!message.empty()) out << ": " << message;
  throw InternalError(out.str());
}

}  // namespace objrec::internal
