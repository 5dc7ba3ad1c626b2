// The morph bake's correspondence choice on two threads (MorphOptions::executor,
// what `rtmesh morph-bake` runs): the plain and the guided bake run at once,
// and the result must be the one the serial order gives, whichever bake
// finishes first. No CGAL here, so the ThreadSanitizer stage builds and runs
// it beside the engine's tests (run.sh).
#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "rt_mesh/bake/morph/morph_bake.h"
#include "rt_mesh/runtime/executor.h"
#include "morph_checks.h"

namespace {

using namespace morph_checks;

// blub -> Fox: the guided one is kept (measured 6.0 % plain, 4.0 % guided);
// bunny -> spot: the plain one (0.7 % against 2.6 %).
TEST(MorphThreads, TwoThreadsGiveTheSerialChoice) {
  rtm::ThreadPool pool(2);
  for (const auto& [a, b] : {std::pair{"blub_lowres.obj", "Fox.glb"}, std::pair{"bunny.obj", "spot.obj"}}) {
    const rtm::Mesh src = closed_input(a), dst = closed_input(b);
    rtm::AutoPairsReport serial_used, threads_used;
    auto serial = rtm::morph_bake_auto(src, dst, 6, {}, nullptr, &serial_used);
    ASSERT_TRUE(serial) << a << " -> " << b << ": " << serial.error().message;
    rtm::MorphOptions on_pool;
    on_pool.executor = &pool;
    auto threads = rtm::morph_bake_auto(src, dst, 6, on_pool, nullptr, &threads_used);
    ASSERT_TRUE(threads) << a << " -> " << b << ": " << threads.error().message;
    EXPECT_EQ(threads_used.guided, serial_used.guided) << a << " -> " << b;
    EXPECT_EQ(threads_used.crumpling_plain, serial_used.crumpling_plain) << a << " -> " << b;
    EXPECT_EQ(threads_used.crumpling_guided, serial_used.crumpling_guided) << a << " -> " << b;
    EXPECT_EQ(threads_used.attempts, serial_used.attempts) << a << " -> " << b;
    EXPECT_EQ(threads->position0, serial->position0) << a << " -> " << b;
    EXPECT_EQ(threads->position1, serial->position1) << a << " -> " << b;
    EXPECT_EQ(threads->path_offsets, serial->path_offsets) << a << " -> " << b << ": the path's keys solve in parallel";
    EXPECT_EQ(threads_used.guided, std::string(a) == "blub_lowres.obj") << a << " -> " << b << ": measured choice";
  }
}

}  // namespace
