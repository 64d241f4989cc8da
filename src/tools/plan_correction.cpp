// plan_correction: the offline correction planner. Reads a scanned surface and a theoretical
// cross-section, runs the pipeline of the paper's Fig. 7 and writes a JSON plan (and optionally
// a PNG drawing). Runs without ROS: `rosrun laam_correction plan_correction --help`.
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "laam_correction/io/cloud_io.hpp"
#include "laam_correction/io/plan_json.hpp"
#include "laam_correction/io/polygon_io.hpp"
#include "laam_correction/planner/correction_planner.hpp"
#include "laam_correction/planner/deposition_region.hpp"
#include "laam_correction/report/plan_image.hpp"
#include "laam_correction/report/plan_summary.hpp"

namespace po = boost::program_options;

namespace {

std::vector<double> parseNumbers(const std::string& s, std::size_t n, const std::string& flag) {
  std::vector<double> v;
  std::string item;
  std::stringstream ss(s);
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw laam::IoError("--" + flag + " expects " + std::to_string(n) + " comma-separated numbers");
    }
  }
  if (v.size() != n) throw laam::IoError("--" + flag + " expects " + std::to_string(n) + " comma-separated numbers");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  laam::PlannerParams p;
  std::string scan, format = "auto", unit = "m", rect_size, rect_centre = "0,0", polygon_file, out, image;
  bool level = false, quiet = false;

  po::options_description opts(
      "plan_correction: plan correction layers straight from a scanned point cloud\n"
      "(Xu et al., in-process adaptive dimension correction for LAAM). All lengths are metres.\n\n"
      "Options");
  // clang-format off
  opts.add_options()
    ("help", "show this help")
    ("scan", po::value(&scan), "scanned surface: .pcd, .ply or .xyz text (x y z per line)")
    ("format", po::value(&format)->default_value(format), "auto | pcd | ply | xyz")
    ("unit", po::value(&unit)->default_value(unit), "length unit of the scan file: m | mm")
    ("level", po::bool_switch(&level), "level a scan taken in another frame (plane fit, edges to x/y, centre, lowest point to z=0)")
    ("rect-size", po::value(&rect_size), "theoretical cross-section as a rectangle: sx,sy (m), e.g. 0.03,0.03")
    ("rect-centre", po::value(&rect_centre)->default_value(rect_centre), "rectangle centre cx,cy (m)")
    ("polygon", po::value(&polygon_file), "theoretical cross-section as a JSON polygon with holes (see docs/file_formats.md)")
    ("layer-height", po::value(&p.layer_height)->default_value(p.layer_height), "h (m); Table 1: 0.0005")
    ("voxel-size", po::value(&p.filter.voxel_size)->default_value(p.filter.voxel_size), "voxel edge (m), 0 disables; authors: 0.0003")
    ("outlier-k", po::value(&p.filter.outlier_mean_k)->default_value(p.filter.outlier_mean_k), "statistical outlier removal neighbours, 0 disables")
    ("outlier-stddev", po::value(&p.filter.outlier_stddev)->default_value(p.filter.outlier_stddev), "outlier threshold in standard deviations")
    ("eps", po::value(&p.dbscan.eps)->default_value(p.dbscan.eps), "DBSCAN radius (m); authors: 0.0008")
    ("min-pts", po::value(&p.dbscan.min_pts)->default_value(p.dbscan.min_pts), "DBSCAN min points (itself included); authors: 10")
    ("delta", po::value(&p.hull_delta)->default_value(p.hull_delta), "concave hull tolerance (m); paper: 0.004")
    ("hull-core-only", po::bool_switch(&p.hull_core_only), "hull from DBSCAN core points only (authors' notebook)")
    ("dx", po::value(&p.zigzag.dx)->default_value(p.zigzag.dx), "zigzag line interval along X (m); authors: 0.001")
    ("dy", po::value(&p.zigzag.dy)->default_value(p.zigzag.dy), "zigzag slope partner (m): lines along (dx, dy); authors: 1.0")
    ("nl", po::value(&p.zigzag.nl)->default_value(p.zigzag.nl), "zigzag grid extent: lines -nl..nl; authors: 150")
    ("print-speed", po::value(&p.print_speed)->default_value(p.print_speed), "laser-on speed (m/s); Table 1: 0.02")
    ("travel-speed", po::value(&p.travel_speed)->default_value(p.travel_speed), "laser-off speed (m/s)")
    ("min-on-length", po::value(&p.min_on_length)->default_value(p.min_on_length), "shorter laser-on pieces become travel (m)")
    ("boundary-snap", po::value(&p.boundary_snap)->default_value(p.boundary_snap), "bulge points this close to the cross-section edge extend onto it (m), 0 disables")
    ("edge-margin", po::value(&p.edge_margin)->default_value(p.edge_margin), "rim band (m): points this close to any boundary of the section (walls, holes) are left out of delta h and the decision, reported as rim deviation; 0: the paper's statistics")
    ("top-fraction", po::value(&p.top_fraction)->default_value(p.top_fraction), "the highest this fraction of the points does not set the fill top (spatter); 0: the highest point (paper)")
    ("unmeasured-distance", po::value(&p.unmeasured_distance)->default_value(p.unmeasured_distance), "a place with no scan point this close (m, xy) is unmeasured: the laser stays off there")
    ("allow-unmeasured", po::bool_switch(&p.allow_unmeasured), "deposit over unmeasured places too (reported and warned)")
    ("max-layers", po::value(&p.max_layers)->default_value(p.max_layers), "refuse plans with more correction layers")
    ("out", po::value(&out), "JSON plan to write (required)")
    ("image", po::value(&image), "PNG drawing of every correction layer (like the paper's Figs. 10, 13, 14)")
    ("quiet", po::bool_switch(&quiet), "print nothing on success");
  // clang-format on

  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, opts), vm);
    if (vm.count("help") || argc == 1) {
      std::cout
          << opts
          << "\nExample:\n  plan_correction --scan part.xyz --rect-size 0.03,0.03 --out plan.json --image plan.png\n";
      return argc == 1 ? 1 : 0;
    }
    po::notify(vm);
    if (scan.empty()) throw laam::IoError("--scan is required");
    if (out.empty()) throw laam::IoError("--out is required");
    if (rect_size.empty() == polygon_file.empty())
      throw laam::IoError("give exactly one cross-section: --rect-size or --polygon");
    double unit_scale = 1.0;
    if (unit == "mm")
      unit_scale = 1e-3;
    else if (unit != "m")
      throw laam::IoError("--unit must be m or mm");

    laam::PolygonWithHoles section;
    if (!polygon_file.empty()) {
      section = laam::loadPolygonFile(polygon_file);
    } else {
      const auto s = parseNumbers(rect_size, 2, "rect-size");
      const auto c = parseNumbers(rect_centre, 2, "rect-centre");
      if (!(s[0] > 0 && s[1] > 0)) throw laam::IoError("--rect-size must be positive");
      section = laam::makeRectangle(c[0], c[1], s[0], s[1]);
    }

    laam::Cloud::Ptr cloud = laam::loadCloud(scan, laam::parseCloudFormat(format), unit_scale);
    if (cloud->empty()) throw laam::IoError("the scan " + scan + " holds no point");
    laam::LevelingResult lev;
    if (level) cloud = laam::levelCloud(*cloud, &lev);

    const laam::CorrectionPlan plan = laam::planCorrection(*cloud, section, p);
    nlohmann::json j = laam::planToJson(plan, p, section);
    j["input"] = {{"scan", scan}, {"unit", unit}, {"levelled", level}};
    if (level) j["input"]["leveling"] = {{"tilt_deg", lev.tilt_deg}, {"yaw_deg", lev.yaw_deg}};

    // Both outputs are rendered in memory first so a failure leaves no partial file behind.
    std::vector<uchar> png;
    if (!image.empty()) {
      if (!cv::imencode(".png", laam::drawPlan(plan, section), png)) throw laam::IoError("cannot encode the PNG");
    }
    laam::writeFileAtomically(out, j.dump(1));
    if (!image.empty()) {
      try {
        laam::writeFileAtomically(image, std::string(png.begin(), png.end()));
      } catch (...) {
        std::remove(out.c_str());
        throw;
      }
    }
    if (!quiet) {
      std::fputs(laam::formatPlanSummary(plan).c_str(), stdout);
      std::printf("wrote %s%s%s\n", out.c_str(), image.empty() ? "" : " and ", image.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_correction: error: %s\n", e.what());
    return 2;
  }
}
