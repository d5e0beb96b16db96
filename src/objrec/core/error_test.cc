#include "objrec/core/error.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace objrec
