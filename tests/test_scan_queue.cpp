// The node's queue between subscriber and worker (ros/scan_queue.hpp, no ROS in it): bounded,
// never blocking the producer, dropping the oldest and counting it, drained on close.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "../ros/scan_queue.hpp"

using ndtslam::ros_node::ScanQueue;

TEST(ScanQueue, AFullQueueDropsTheOldestAndCountsIt) {
    ScanQueue<int> q(3);
    for (int i = 0; i < 5; ++i) q.push(i);
    EXPECT_EQ(q.size(), 3u);
    EXPECT_EQ(q.dropped(), 2u);
    q.close();
    std::vector<int> got;
    while (auto v = q.pop()) got.push_back(*v);
    EXPECT_EQ(got, (std::vector<int>{2, 3, 4}));  // the freshest, in order
    EXPECT_FALSE(q.pop());                          // closed and empty: the worker ends
    EXPECT_EQ(ScanQueue<int>(0).capacity(), 1u);
}

TEST(ScanQueue, AWorkerGetsEveryItemOnceAndEndsOnClose) {
    ScanQueue<int> q(1000000);
    long sum = 0;
    std::size_t count = 0;
    std::thread worker([&] {
        while (auto v = q.pop()) sum += *v, ++count;
    });
    for (int i = 1; i <= 10000; ++i) q.push(i);
    q.close();
    worker.join();
    EXPECT_EQ(count, 10000u);
    EXPECT_EQ(sum, 10000L * 10001L / 2);
    EXPECT_EQ(q.dropped(), 0u);
}
