// The LeakSanitizer setup's self-test (issue 17): a leak of ours, made while
// the driver and the validation layer are loaded, must still be reported
// under tests/engine/lsan.supp. run.sh's ASan stage runs this test on its own
// with RTMESH_LSAN_SELF_TEST=1 and requires the report; everywhere else it is
// skipped.
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "engine/gpu/context.h"

namespace rtm::engine {
namespace {

// Not inlined, so the report names it.
[[gnu::noinline]] std::vector<int>* rtmesh_planted_leak() { return new std::vector<int>(4096, 7); }

TEST(LeakCheck, PlantedLeakIsReported) {
  if (!std::getenv("RTMESH_LSAN_SELF_TEST")) GTEST_SKIP() << "run by run.sh's ASan stage with RTMESH_LSAN_SELF_TEST=1";
  ContextOptions opt;
  opt.validation = true;
  auto ctx = Context::create(opt);
  ASSERT_TRUE(ctx.ok()) << ctx.error().message;
  const std::vector<int>* leaked = rtmesh_planted_leak();
  EXPECT_EQ(leaked->size(), 4096u);  // the only pointer goes out of scope: a definite leak at exit
}

}  // namespace
}  // namespace rtm::engine
