// Entry point of rl_slam_core_test, so the test links with or without
// gtest_main (catkin_add_gtest versions differ in what they link).
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
