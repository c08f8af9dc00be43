#include "navgw/tools/batch_worker.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace navgw::gw {
namespace {

TEST(BatchWorker, ConsumesEveryItemInOrderAcrossPartialBatches) {
  // GIVEN a worker with batches of 64 that records what it consumes
  std::vector<int> consumed;
  BatchWorker<int> worker([&consumed](const int& i) { consumed.push_back(i); }, 64);
  // WHEN 10,007 items are pushed (the last batch partial) and the worker is finished
  for (int i = 0; i < 10007; ++i)
    worker.push(i);
  worker.finish();
  // THEN every item arrived once, in order; finish() again does nothing
  ASSERT_EQ(consumed.size(), 10007U);
  for (int i = 0; i < 10007; ++i)
    ASSERT_EQ(consumed[static_cast<std::size_t>(i)], i) << i;
  worker.finish();
  EXPECT_EQ(consumed.size(), 10007U);
}

TEST(BatchWorker, RethrowsTheConsumersErrorOnTheProducersThread) {
  // GIVEN a consumer that fails at item 100 (a full disk)
  std::atomic<int> consumed{0};
  BatchWorker<int> worker(
      [&consumed](const int& i) {
        if (i == 100) throw std::runtime_error("nav.log: write error");
        ++consumed;
      },
      16);
  // WHEN the producer keeps pushing
  bool thrown = false;
  try {
    for (int i = 0; i < 100000; ++i)
      worker.push(i);
    worker.finish();
  } catch (const std::runtime_error& e) {
    thrown = true;
    EXPECT_STREQ(e.what(), "nav.log: write error");
  }
  // THEN the error reaches the producer, and nothing after the failing item was consumed
  EXPECT_TRUE(thrown);
  EXPECT_EQ(consumed.load(), 100);
}

TEST(BatchWorker, DestructionWithoutFinishStopsTheThread) {
  // GIVEN a worker with pushed but unfinished work (a producer unwinding on an exception)
  std::atomic<int> consumed{0};
  {
    BatchWorker<int> worker([&consumed](const int&) { ++consumed; }, 8);
    for (int i = 0; i < 20; ++i)
      worker.push(i);
  }
  // THEN the destructor joined the thread (this line runs) having consumed at most the handed batches
  EXPECT_LE(consumed.load(), 16);
}

}  // namespace
}  // namespace navgw::gw
