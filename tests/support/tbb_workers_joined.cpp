// Every unit-test program joins oneTBB's worker threads before it exits. Why: LeakSanitizer's check at exit stops
// every thread of the process, and TBB workers still winding down then made it crash ("Tracer caught signal 11",
// "LeakSanitizer has encountered a fatal error"): 3 of 75 runs of a feature test under load, none with this.
#include <gtest/gtest.h>

#include <new>
#include <tbb/global_control.h>

namespace {

class TbbWorkersJoined : public testing::Environment {
 public:
  void SetUp() override { workers_ = tbb::task_scheduler_handle(tbb::attach{}); }
  void TearDown() override {
    if (workers_) tbb::finalize(workers_, std::nothrow);  // false (nothing to wait for, or still busy): exit as before
  }

 private:
  tbb::task_scheduler_handle workers_;
};

// Registered before main (gtest_main) runs the tests; gtest owns and deletes the environment.
[[maybe_unused]] testing::Environment* const kTbbWorkersJoined = testing::AddGlobalTestEnvironment(new TbbWorkersJoined);

}  // namespace
