// The part suite's property (issue 17.4) on the deposition twin: every part, every seed, built open
// loop and corrected through runBuild (3 cycles of 4 layers, 6 mm parts): corrected <= open loop
// on every part and seed, and the goal, corrected <= 0.5 x open loop on average over the
// suite (the mean of the parts' ratios). docs/experiment.md, "Part suite", has the table.
#include <gtest/gtest.h>

#include <cstdio>

#include "laam_correction/cell/part_suite.hpp"

using namespace laam;

TEST(PartSuiteProperty, CorrectedIsNoWorseThanOpenLoopOnEveryPartAndSeed) {
  const SuiteConfig config;  // seeds 1, 2, 3; the experiment's twin and tuned strategy
  std::vector<SuitePartResult> results;
  for (const SuitePart& part : suiteParts()) {
    SCOPED_TRACE(part.name);
    results.push_back(runSuitePart(config, part));
    const SuitePartResult& r = results.back();
    ASSERT_EQ(r.seeds.size(), 3u);
    for (const SuiteSeedRun& s : r.seeds) {
      std::printf("%-12s seed %u: open loop %.1f mm^3, corrected %.1f mm^3\n", part.name.c_str(), s.seed,
                  s.open_loop * 1e9, s.corrected * 1e9);
      EXPECT_GT(s.open_loop, 0.0);
      EXPECT_GT(s.corrected, 0.0);
      EXPECT_LE(s.corrected, s.open_loop) << "seed " << s.seed;
    }
  }
  double ratio = 0;
  for (const auto& r : results) ratio += r.meanCorrected() / r.meanOpenLoop() / results.size();
  EXPECT_LE(ratio, 0.5) << "mean corrected / open loop over the suite";
  std::fputs(formatSuiteTable(results).c_str(), stdout);
}
