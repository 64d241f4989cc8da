// The offline planner as a user runs it: exit codes, one-line reasons, no partial output.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "laam_correction/twin/synthetic_surface.hpp"

namespace {

const std::string kExe = LAAM_PLAN_CORRECTION_EXE;

std::string dir() {
  static std::string d = [] {
    char tmpl[] = "/tmp/laam_cli_XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  return d;
}

struct CliRun {
  int code;
  std::string err;
};

CliRun runCli(const std::string& args) {
  const std::string errfile = dir() + "/stderr.txt";
  const std::string cmd = kExe + " " + args + " >/dev/null 2>" + errfile;
  const int status = std::system(cmd.c_str());
  std::ifstream in(errfile);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

bool exists(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string saddleScan() {
  const std::string p = dir() + "/saddle.xyz";
  if (exists(p)) return p;
  laam::SyntheticSurfaceParams s;
  s.saddle = 0.0013;
  s.points_x = s.points_y = 120;
  const laam::Cloud::Ptr cloud = laam::syntheticSurface(s);  // keep alive while iterating
  std::ofstream out(p);
  for (const auto& q : cloud->points) out << q.x << ' ' << q.y << ' ' << q.z << '\n';
  return p;
}

}  // namespace

TEST(PlanCorrectionCli, WritesJsonAndPng) {
  const std::string out = dir() + "/plan.json", png = dir() + "/plan.png";
  const CliRun r = runCli("--scan " + saddleScan() + " --rect-size 0.03,0.03 --out " + out + " --image " + png);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["units"]["length"], "m");
  EXPECT_EQ(j["decision"], "correct");
  EXPECT_EQ(j["layers"].size(), 2u);
  EXPECT_GT(j["layers"][0]["segments"].size(), 10u);
  EXPECT_FALSE(cv::imread(png).empty());
}

TEST(PlanCorrectionCli, MillimetreScanAndPolygonFile) {
  const std::string mm = dir() + "/saddle_mm.xyz";
  {
    std::ifstream in(saddleScan());
    std::ofstream out(mm);
    double x, y, z;
    while (in >> x >> y >> z) out << x * 1e3 << ' ' << y * 1e3 << ' ' << z * 1e3 << '\n';
  }
  const std::string poly = dir() + "/section.json";
  write(poly,
        R"({"unit": "mm", "outer": [[-15,-15],[15,-15],[15,15],[-15,15]], "holes": [[[-3,-3],[3,-3],[3,3],[-3,3]]]})");
  const std::string out = dir() + "/plan_mm.json";
  // The paper's statistics (no rim band, the highest point as the top): the saddle's full 1.25 mm.
  const CliRun r =
      runCli("--scan " + mm + " --unit mm --polygon " + poly + " --edge-margin 0 --top-fraction 0 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["cross_section"]["holes"].size(), 1u);
  EXPECT_NEAR(j["delta_h"].get<double>(), 0.00125, 0.0001);
}

TEST(PlanCorrectionCli, BadInputExitsNonZeroWithOneLineAndWritesNothing) {
  const std::string out = dir() + "/never.json";
  const std::string empty = dir() + "/empty.xyz", nan = dir() + "/nan.xyz", weird = dir() + "/scan.las";
  const std::string bowtie = dir() + "/bowtie.json";
  write(empty, "# nothing\n");
  write(nan, "nan nan nan\nnan 1 2\ninf 0 0\n");
  write(weird, "1 2 3\n");
  write(bowtie, R"({"unit": "m", "outer": [[0,0],[0.01,0.01],[0.01,0],[0,0.01]]})");
  const std::string scan = saddleScan();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--scan /nonexistent.xyz --rect-size 0.03,0.03", "no such file"},
      {"--scan " + empty + " --rect-size 0.03,0.03", "no point"},
      {"--scan " + weird + " --rect-size 0.03,0.03", "unknown cloud format"},
      {"--scan " + nan + " --rect-size 0.03,0.03", "no finite point"},
      {"--scan " + scan + " --polygon " + bowtie, "not simple"},
      {"--scan " + scan + " --rect-size 0.03", "comma-separated"},
      {"--scan " + scan + " --rect-size 0.03,0.03 --polygon " + bowtie, "exactly one cross-section"},
      {"--scan " + scan + " --rect-size 0.03,0.03 --unit inch", "--unit"},
      {"--scan " + scan + " --rect-size 0.03,0.03 --eps 0", "eps"},
      {"--scan " + scan + " --rect-size 0.03,0.03 --rect-centre 1,1", "inside the theoretical cross-section"},
      {"--scan " + scan + " --rect-size 0.03,0.03 --no-such-flag 1", "unrecognised"},
  };
  for (const auto& [args, reason] : cases) {
    const CliRun r = runCli(args + " --out " + out);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.err.find(reason), std::string::npos) << args << " -> " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_FALSE(exists(out)) << args;
  }
  // An image that cannot be written removes the JSON again: nothing partial.
  const CliRun r = runCli("--scan " + scan + " --rect-size 0.03,0.03 --out " + out + " --image /nonexistent-dir/x.png");
  EXPECT_NE(r.code, 0);
  EXPECT_FALSE(exists(out));
}
