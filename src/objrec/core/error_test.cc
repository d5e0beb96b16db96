#include "objrec/core/error.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace objrec {
namespace {

TEST(RequireInRangeTest, NamesTheOptionTheRangeAndTheValue) {
  EXPECT_NO_THROW(RequireInRange("x: bins", 1, 1, 16));
  EXPECT_NO_THROW(RequireInRange("x: bins", 16, 1, 16));
  for (int bad : {0, 17, -5}) {
    try {
      RequireInRange("x: bins", bad, 1, 16);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InternalError&) {
      ADD_FAILURE() << "a user's value is no internal error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()),
                "x: bins must be in [1, 16], got " + std::to_string(bad));
    }
  }
}

TEST(RequireInRangeTest, RealIntervalsHonourTheirEnds) {
  EXPECT_NO_THROW(RequireInRange("x: r", 0.0, 0.0, 1.0));
  EXPECT_NO_THROW(RequireInRange("x: r", 1.0, 0.0, 1.0));
  EXPECT_NO_THROW(RequireInRange("x: r", 1.0, 0.0, 1.0, Ends::kOpenLow));
  EXPECT_NO_THROW(RequireInRange("x: r", 0.0, 0.0, 1.0, Ends::kOpenHigh));
  EXPECT_NO_THROW(RequireInRange("x: r", 0.5, 0.0, 1.0, Ends::kOpen));
  EXPECT_THROW(RequireInRange("x: r", 0.0, 0.0, 1.0, Ends::kOpenLow), Error);
  EXPECT_THROW(RequireInRange("x: r", 1.0, 0.0, 1.0, Ends::kOpenHigh), Error);
  EXPECT_THROW(RequireInRange("x: r", 1.0, 0.0, 1.0, Ends::kOpen), Error);
  EXPECT_THROW(RequireInRange("x: r", -1e-9, 0.0, 1.0), Error);
}

TEST(RequireInRangeTest, RealMessagesShowTheIntervalAsWrittenAndRefuseNaN) {
  const struct {
    double value;
    Ends ends;
    const char* message;
  } cases[] = {
      {0.0, Ends::kOpenLow, "x: gamma must be in (0, 10000], got 0"},
      {2e6, Ends::kOpen, "x: gamma must be in (0, 10000), got 2e+06"},
      {-0.5, Ends::kOpenHigh, "x: gamma must be in [0, 10000), got -0.5"},
      {std::numeric_limits<double>::quiet_NaN(), Ends::kClosed,
       "x: gamma must be in [0, 10000], got nan"},
      {std::numeric_limits<double>::infinity(), Ends::kClosed,
       "x: gamma must be in [0, 10000], got inf"},
  };
  for (const auto& c : cases) {
    try {
      RequireInRange("x: gamma", c.value, 0.0, 1e4, c.ends);
      ADD_FAILURE() << c.value << " was accepted";
    } catch (const InternalError&) {
      ADD_FAILURE() << "a user's value is no internal error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), c.message);
    }
  }
}

}  // namespace
}  // namespace objrec
