// Test main: seeds nothing globally (every test owns its RNG), one intra-op thread.
#include <cstdlib>

#include <gtest/gtest.h>

int main(int argc, char** argv) {
  setenv("OMP_NUM_THREADS", "1", 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
