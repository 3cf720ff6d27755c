// services::BoundedQueue: the one thread hand-over of `srq process --workers 2` and the perception
// service. Order kept, nothing dropped, bounded, and the three ways out (drained, closed, idle).
#include "srq/services/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace srq::services {
namespace {

TEST(BoundedQueue, DeliversEveryItemInOrderThroughACapacityOfOne) {
  BoundedQueue<int> q(1);
  constexpr int kItems = 1000;
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < kItems; ++i) {
      ASSERT_TRUE(q.push(i));
      pushed.store(i + 1);
    }
    q.producerDone();
  });
  std::vector<int> got;
  while (auto v = q.pop()) {
    // Capacity 1: the producer is at most one item (the queued one) plus the one it is pushing
    // ahead of what the consumer has taken.
    EXPECT_LE(pushed.load(), static_cast<int>(got.size()) + 2);
    got.push_back(*v);
    q.taskDone();
  }
  producer.join();
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kItems));
  for (int i = 0; i < kItems; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)], i);
  }
}

TEST(BoundedQueue, ProducerDoneDrainsWhatIsQueuedFirst) {
  BoundedQueue<int> q(3);
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  q.producerDone();
  EXPECT_EQ(q.pop(), 1);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), std::nullopt);
}

TEST(BoundedQueue, CloseReleasesAProducerWaitingOnAFullQueue) {
  BoundedQueue<int> q(1);
  ASSERT_TRUE(q.push(1));
  std::atomic<int> result{-1};
  std::thread producer([&] { result.store(q.push(2) ? 1 : 0); });  // blocks: full
  q.close();
  producer.join();
  EXPECT_EQ(result.load(), 0);
  EXPECT_FALSE(q.push(3));
}

TEST(BoundedQueue, WaitIdleWaitsForTheItemInFlight) {
  BoundedQueue<int> q(2);
  ASSERT_TRUE(q.push(7));
  std::atomic<bool> finished{false};
  std::thread consumer([&] {
    const auto v = q.pop();
    EXPECT_EQ(v, 7);
    finished.store(true);  // before taskDone: waitIdle() must not return earlier
    q.taskDone();
  });
  q.waitIdle();
  EXPECT_TRUE(finished.load());
  consumer.join();
}

}  // namespace
}  // namespace srq::services
