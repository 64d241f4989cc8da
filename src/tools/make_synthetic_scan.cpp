// make_synthetic_scan: writes a synthetic scanned part top (XYZ text, metres) with a saddle,
// bulges and dents; used for the bundled example, for trying the planner without a cell and for
// the large-format benchmark (--section, .pcd output).
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>

#include <pcl/io/pcd_io.h>

#include "laam_correction/io/cloud_io.hpp"
#include "laam_correction/io/polygon_io.hpp"
#include "laam_correction/twin/synthetic_surface.hpp"

namespace po = boost::program_options;

int main(int argc, char** argv) {
  laam::SyntheticSurfaceParams p;
  p.saddle = 0.0012;
  p.bumps = {{0.008, 0.006, 0.0009, 0.0025}, {-0.007, -0.008, 0.0007, 0.002}, {-0.006, 0.009, -0.0008, 0.003}};
  p.noise_sigma = 0.00002;
  p.points_x = p.points_y = 120;
  std::string out, section_file;
  bool scale_features = false;
  po::options_description opts("make_synthetic_scan: synthetic part-top scan (XYZ text, metres)\n\nOptions");
  opts.add_options()("help", "show this help")("out", po::value(&out),
                                               "file to write (required): .pcd binary PCD, anything else XYZ text")(
      "size", po::value(&p.size_x)->default_value(p.size_x), "part edge (m), square top")(
      "saddle", po::value(&p.saddle)->default_value(p.saddle), "corner rise of the saddle (m)")(
      "noise", po::value(&p.noise_sigma)->default_value(p.noise_sigma), "measurement noise sigma (m)")(
      "points", po::value(&p.points_x)->default_value(p.points_x), "samples per side")(
      "seed", po::value(&p.seed)->default_value(p.seed), "random seed")(
      "section", po::value(&section_file),
      "keep only the points inside this cross-section (polygon JSON, docs/file_formats.md)")(
      "scale-features", po::bool_switch(&scale_features),
      "scale the bulges' and dent's positions and radii with --size (they are placed for 0.03 m)");
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
    if (vm.count("help") || out.empty()) {
      std::cout << opts;
      return vm.count("help") ? 0 : 1;
    }
    p.size_y = p.size_x;
    p.points_y = p.points_x;
    if (scale_features)
      for (auto& b : p.bumps) {
        const double k = p.size_x / 0.030;
        b.x *= k;
        b.y *= k;
        b.sigma *= k;
      }
    auto cloud = section_file.empty() ? laam::syntheticSurface(p)
                                      : laam::syntheticSurface(p, laam::loadPolygonFile(section_file));
    // Binary PCD for large clouds (tens of millions of points read in well under a second).
    if (out.size() > 4 && out.compare(out.size() - 4, 4, ".pcd") == 0) {
      if (pcl::io::savePCDFileBinary(out, *cloud) != 0) throw std::runtime_error("cannot write " + out);
    } else {
      laam::saveXyz(out, *cloud, "laam_correction synthetic scan: x y z in metres, workpiece frame");
    }
    std::printf("wrote %zu points to %s\n", cloud->size(), out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_synthetic_scan: error: %s\n", e.what());
    return 2;
  }
}
