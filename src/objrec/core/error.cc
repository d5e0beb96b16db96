#include "objrec/core/error.h"

namespace objrec {

void RequireInRange(const std::string& what, int value, int low, int high) {
  if (value < low || value > high)
    throw Error(what + " must be in [" + std::to_string(low) + ", " +
                std::to_string(high) + "], got " + std::to_string(value));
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
