#include "objrec/core/error.h"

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
