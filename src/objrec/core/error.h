#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace objrec {

// The one exception type objrec throws. The message is meant for the user: it
// names the input (file, option, object) and says what is wrong with it, on
// one line, so that the CLI can print it as is.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// What OBJREC_CHECK throws: a broken precondition inside objrec, i.e. a bug
// and not a problem with the user's input. An Error, so that callers that
// catch Error still see it; the program reports it apart (exit status 2).
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& message) : Error(message) {}
};

// Throws objrec::Error "<what> must be in [low, high], got <value>" unless
// low <= value <= high: the check of an integer option, `what` naming it
// ("hs_histogram: h_bins").
void RequireInRange(const std::string& what, int value, int low, int high);

// Which ends of a real interval belong to it: kClosed is [low, high],
// kOpenLow (low, high], kOpenHigh [low, high), kOpen (low, high).
enum class Ends { kClosed, kOpenLow, kOpenHigh, kOpen };

// The same for a real option: throws objrec::Error "<what> must be in
// (low, high], got <value>" (brackets as `ends` says, numbers as %g prints
// them) unless value lies in the interval. NaN lies in none. Call it with
// double bounds (0.0, not 0): int bounds with a double value are ambiguous.
void RequireInRange(const std::string& what, double value, double low,
                    double high, Ends ends = Ends::kClosed);

// A number as %g prints it ("0.5", "1e+06", "nan"), for messages.
std::string FormatNumber(double value);

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line,
                                    const char* condition,
                                    const std::string& message);
}  // namespace internal

}  // namespace objrec

// Throws objrec::InternalError with file:line when a precondition does not
// hold. For broken contracts (a caller's bug); user errors get a plain `throw
// objrec::Error("...")` with a message a user can act on.
#define OBJREC_CHECK(condition, message)                                    \
  do {                                                                      \
    if (!(condition)) {                                                     \
      std::ostringstream objrec_check_stream_;                              \
      objrec_check_stream_ << message;                                      \
      ::objrec::internal::ThrowCheckFailure(__FILE__, __LINE__, #condition, \
                                            objrec_check_stream_.str());    \
    }                                                                       \
  } while (false)
