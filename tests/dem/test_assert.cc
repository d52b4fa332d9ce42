// SANDBRIDGE_ASSERT: compiled in here (SANDBRIDGE_ASSERTS defined before the header, as the
// release-with-asserts preset defines it for every file), it throws an InternalError that names
// the condition, the file and the line, and does not evaluate anything when the condition holds.
#define SANDBRIDGE_ASSERTS 1
#include "dem/core/assert.h"

#include <gtest/gtest.h>

#include <string>

namespace {

int checked_index(int i, int size) {
  SANDBRIDGE_ASSERT(i >= 0 && i < size, "index inside its array");
  return i;
}

}  // namespace

TEST(Assert, AFailedConditionThrowsNamingItTheFileAndTheLine) {
  EXPECT_EQ(checked_index(2, 3), 2);
  try {
    checked_index(3, 3);
    FAIL() << "no InternalError";
  } catch (const sandbridge::dem::InternalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("index inside its array"), std::string::npos) << what;
    EXPECT_NE(what.find("i >= 0 && i < size"), std::string::npos) << what;
    EXPECT_NE(what.find("test_assert.cc:"), std::string::npos) << what;
  }
}
