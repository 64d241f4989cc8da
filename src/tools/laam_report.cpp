// laam_report: compares builds the CellSupervisor wrote (one folder per build) with the paper.
//   laam_report --build DIR [--build DIR ...] [--label NAME ...] --out DIR
// Prints the comparison table beside the paper's values (Sec. 4.1) and writes into --out:
// surfaces_per_cycle.png (like Fig. 15), xz_profiles.png (like Fig. 17) and comparison.md.
// Bad input: a one-line reason on stderr, exit code 2, nothing written.
#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "laam_correction/report/build_figures.hpp"
#include "laam_correction/report/comparison_table.hpp"

namespace po = boost::program_options;

int main(int argc, char** argv) {
  std::vector<std::string> dirs, labels;
  std::string out;
  po::options_description opts(
      "laam_report: the comparison table and figures of builds (CellSupervisor build folders)\n\n"
      "Usage: laam_report --build DIR [--build DIR ...] [--label NAME ...] --out DIR\n\nOptions");
  opts.add_options()("help", "show this help")("build", po::value(&dirs)->composing(),
                                               "a build folder (repeat for several builds, one column each)")(
      "label", po::value(&labels)->composing(),
      "column name of the build given at the same position (default: build.json's label)")(
      "out", po::value(&out), "folder for surfaces_per_cycle.png, xz_profiles.png, comparison.md (created)");
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << opts;
      return 0;
    }
    if (dirs.empty()) throw std::invalid_argument("give at least one --build DIR (see --help)");
    if (out.empty()) throw std::invalid_argument("give --out DIR (see --help)");
    if (!labels.empty() && labels.size() != dirs.size())
      throw std::invalid_argument(std::to_string(labels.size()) + " --label for " + std::to_string(dirs.size()) +
                                  " --build: give one per build or none");
    std::vector<laam::BuildFolder> builds;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      builds.push_back(laam::loadBuildFolder(dirs[i]));
      if (!labels.empty()) builds.back().label = labels[i];
    }
    const laam::ComparisonTable table = laam::compareBuilds(builds);
    // Everything is made before anything is written.
    const std::string md = "# Builds compared with the paper (Sec. 4.1)\n\n" + laam::formatTableMarkdown(table) +
                           "\n![measured surface per cycle](surfaces_per_cycle.png)\n\n"
                           "![XZ profiles per cycle](xz_profiles.png)\n";
    const std::string surfaces = laam::encodePng(laam::drawSurfacesPerCycle(builds));
    const std::string profiles = laam::encodePng(laam::drawXzProfiles(builds));
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (!std::filesystem::is_directory(out)) throw std::runtime_error("cannot create the output folder " + out);
    laam::writeFilesAtomically({{out + "/surfaces_per_cycle.png", surfaces},
                                {out + "/xz_profiles.png", profiles},
                                {out + "/comparison.md", md}});
    std::printf("%s\nwrote %s/surfaces_per_cycle.png, xz_profiles.png, comparison.md\n",
                laam::formatTableText(table).c_str(), out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laam_report: error: %s\n", e.what());
    return 2;
  }
}
