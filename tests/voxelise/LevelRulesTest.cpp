#include "hexflesh/voxel/LevelRules.h"

#include <gtest/gtest.h>

namespace hexflesh {
namespace {

// Volumes: 0 skin (level 0), 1 and 2 muscles (level 1), 3 a tendon inside muscle 1 (level 2).
const LevelRules rules({0, 1, 1, 2});

TEST(LevelRules, OutsideEveryLevelZeroVolumeIsOutsideTheModel) {
  EXPECT_EQ(rules.owners(0b0000), 0u);
  EXPECT_EQ(rules.owners(0b0010), 0u);  // a muscle poking out of the skin is ignored there
  EXPECT_EQ(rules.owners(0b1010), 0u);
}

TEST(LevelRules, LowerLevelsOverwriteAndSameLevelsBlend) {
  EXPECT_EQ(rules.owners(0b0001), 0b0001u);
  EXPECT_EQ(rules.owners(0b0011), 0b0010u);  // muscle overwrites skin
  EXPECT_EQ(rules.owners(0b0111), 0b0110u);  // two muscles share the sample
  EXPECT_EQ(rules.owners(0b1011), 0b1000u);  // tendon inside muscle inside skin
  EXPECT_EQ(rules.owners(0b1001), 0b0001u);  // tendon outside every muscle is ignored
}

}  // namespace
}  // namespace hexflesh
