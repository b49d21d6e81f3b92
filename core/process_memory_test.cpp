// KeepFrameBuffersAllocated (core/process_memory.h) on the supported platform (Debian, glibc).
#include "core/process_memory.h"

#include <cstdlib>

#include <gtest/gtest.h>

namespace sagitta {
namespace {

TEST(ProcessMemory, TheAllocatorSettingsAreAppliedOnGlibc) {
#if defined(SAGITTA_SANITIZE_BUILD) || defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer replaces malloc with its own allocator; its mallopt changes nothing and says so.
  EXPECT_FALSE(KeepFrameBuffersAllocated());
#elif defined(__GLIBC__)
  // Both mallopt calls must succeed (a value above glibc's maximum would be refused, and an
  // implementation that compiled the calls out would return false).
  EXPECT_TRUE(KeepFrameBuffersAllocated());
#else
  EXPECT_FALSE(KeepFrameBuffersAllocated());
#endif
}

}  // namespace
}  // namespace sagitta
