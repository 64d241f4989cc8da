// The part suite (issue 17.4): the seven parts are valid solids, their committed STL files are the
// generator's, and the suite's table reports what was built.
#include <gtest/gtest.h>

#include <cmath>

#include "laam_correction/cad/part_nominal.hpp"
#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/cell/part_suite.hpp"

using namespace laam;

TEST(PartSuite, SevenValidPartsOnTheSubstrate) {
  const auto parts = suiteParts();
  ASSERT_EQ(parts.size(), 7u);
  const std::vector<std::string> names = {"block", "square_hole", "round_hole", "l_shape",
                                          "taper", "thin_wall",   "cylinder"};
  const double expected_volume[] = {
      0.030 * 0.030 * 0.006,
      (0.030 * 0.030 - 0.010 * 0.010) * 0.006,
      (0.030 * 0.030 - 64 * 0.5 * 0.005 * 0.005 * std::sin(2 * M_PI / 64)) * 0.006,
      (0.030 * 0.030 - 0.015 * 0.015) * 0.006,
      0.006 / 3 * (0.030 * 0.030 + 0.018 * 0.018 + 0.030 * 0.018),  // frustum
      0.030 * 0.002 * 0.006,
      64 * 0.5 * 0.012 * 0.012 * std::sin(2 * M_PI / 64) * 0.006,
  };
  for (std::size_t i = 0; i < parts.size(); ++i) {
    SCOPED_TRACE(parts[i].name);
    EXPECT_EQ(parts[i].name, names[i]);
    EXPECT_FALSE(parts[i].description.empty());
    const PartMesh mesh(parts[i].soup);
    EXPECT_NEAR(mesh.min().z(), 0.0, 1e-12);
    EXPECT_NEAR(mesh.max().z(), 0.006, 1e-12);
    EXPECT_NEAR(mesh.volume(), expected_volume[i], 1e-12);
    // One polygon per height: the planner takes one cross-section (with holes).
    for (double z : {0.00025, 0.003, 0.00575}) EXPECT_EQ(mesh.slice(z).size(), 1u) << z;
  }
  EXPECT_EQ(PartMesh(parts[1].soup).slice(0.003).front().holes.size(), 1u);
  EXPECT_EQ(PartMesh(parts[2].soup).slice(0.003).front().holes.size(), 1u);
  EXPECT_THROW(suiteParts(0.0), std::invalid_argument);
}

TEST(PartSuite, CommittedStlFilesAreTheGeneratorsParts) {
  // test/fixtures/parts/*.stl (millimetres, for laam_build --part) = laam_experiment --write-parts.
  for (const SuitePart& p : suiteParts()) {
    SCOPED_TRACE(p.name);
    const PartMesh file = PartMesh::fromFile(std::string(LAAM_TEST_FIXTURES_DIR) + "/parts/" + p.name + ".stl", 0.001);
    const PartMesh gen(p.soup);
    EXPECT_EQ(file.faceCount(), gen.faceCount());
    EXPECT_NEAR(file.volume(), gen.volume(), 1e-3 * gen.volume());  // float32 in the file
    EXPECT_LT((file.min() - gen.min()).norm(), 1e-8);
    EXPECT_LT((file.max() - gen.max()).norm(), 1e-8);
  }
}

TEST(PartSuite, TableHasARowPerPartAndTheSuiteMean) {
  SuitePartResult a, b;
  a.name = "a";
  a.seeds = {{1, 400e-9, 100e-9}, {2, 600e-9, 300e-9}};
  b.name = "b";
  b.seeds = {{1, 200e-9, 150e-9}};
  EXPECT_NEAR(a.meanOpenLoop(), 500e-9, 1e-18);
  EXPECT_NEAR(a.meanCorrected(), 200e-9, 1e-18);
  const std::string t = formatSuiteTable({a, b});
  EXPECT_NE(t.find("| a | 2 | 500.0 | 200.0 | 0.40 | 400.0 / 100.0, 600.0 / 300.0 |"), std::string::npos) << t;
  EXPECT_NE(t.find("| b | 1 | 200.0 | 150.0 | 0.75 |"), std::string::npos) << t;
  // suite mean: open (500 + 200) / 2, corrected (200 + 150) / 2, ratio (0.40 + 0.75) / 2
  EXPECT_NE(t.find("| **mean over the suite** | | 350.0 | 175.0 | 0.57 |"), std::string::npos) << t;
}

TEST(PartSuite, RefusesBadConfigs) {
  SuiteConfig c;
  c.seeds.clear();
  EXPECT_THROW(runSuitePart(c, suiteParts().front()), std::invalid_argument);
  c = SuiteConfig();
  c.corrected = ExperimentBuild::OpenLoop;
  EXPECT_THROW(runSuitePart(c, suiteParts().front()), std::invalid_argument);
}
