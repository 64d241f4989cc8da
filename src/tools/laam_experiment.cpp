// laam_experiment: the paper's experiment (Sec. 4.1) on the deposition twin, without ROS.
// Builds the 30 x 30 x 16 mm block twice with the same seed - open loop and with the in-process
// correction (32 layers of 0.5 mm, scans every 8 layers, Table 1 parameters) - through the same
// build-cycle code the CellSupervisor nodelet runs, and prints a table beside the paper's.
// Figures (PNG) go to --out-dir: the measured surface per cycle (like Fig. 15) and XZ profiles
// per cycle (like Fig. 17).
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cmath>
#include <random>
#include <sys/stat.h>

#include "laam_correction/cell/build_runner.hpp"
#include "laam_correction/twin/deposition_twin.hpp"
#include "laam_correction/io/plan_json.hpp"
#include "laam_correction/abb/rapid/rapid_print_config.hpp"
#include "laam_correction/twin/rapid_twin.hpp"
#include "laam_correction/io/yaml_param_source.hpp"

namespace po = boost::program_options;
using namespace laam;

namespace {

struct Snapshot {
  int cycle;
  std::string when;
  HeightGrid map;
};

// The twin behind the build cycle: tool paths deposit with the robot's motion profile, a scan
// samples the height map on the sensor's grid with its noise.
class TwinCell : public CellBackend {
 public:
  // rapid == nullptr: the MotionProfile model; else the emulated controller (RAPID writer +
  // interpreter), as the simulated cell moves.
  TwinCell(DepositionTwin& twin, const MotionProfile& motion, const RapidMotion* rapid, double scan_pitch, double noise,
           std::uint32_t seed)
      : twin_(twin), motion_(motion), pitch_(scan_pitch), noise_(noise), rng_(seed) {
    if (rapid) {
      rapid_ = *rapid;
      task_ = makeRapidTask(rapid_);
    }
  }
  void execute(const ToolPath& path, const std::string&) override {
    time_ = task_ ? executeToolPathThroughRapid(twin_, *task_, path, rapid_, time_) : executeToolPath(twin_, path, motion_, time_);
    // The robot returns to the start between layers: the laser is off for a while and heat
    // decays (the twin's calibration assumes the same pause, OpenLoopBuild::inter_layer_time).
    time_ += inter_layer_time;
    twin_.idleUntil(time_);
  }
  double inter_layer_time = OpenLoopBuild{}.inter_layer_time;  // s
  Cloud::Ptr scan(int cycle, const std::string& what) override {
    snapshots.push_back({cycle, what, twin_.map()});
    const HeightGrid& m = twin_.map();
    std::normal_distribution<double> n(0.0, noise_);
    Cloud::Ptr c(new Cloud);
    const double x0 = m.cellX(0), x1 = m.cellX(m.width - 1), y0 = m.cellY(0), y1 = m.cellY(m.height - 1);
    for (double y = y0; y <= y1; y += pitch_)
      for (double x = x0; x <= x1; x += pitch_) c->push_back(pcl::PointXYZ(x, y, m.sample(x, y) + n(rng_)));
    return c;
  }
  std::vector<Snapshot> snapshots;

 private:
  DepositionTwin& twin_;
  MotionProfile motion_;
  RapidMotion rapid_;
  std::unique_ptr<rapid::RapidTask> task_;
  double pitch_, noise_;
  std::mt19937 rng_;
  double time_ = 0.0;
};

struct Run {
  BuildOutcome outcome;
  std::vector<Snapshot> snapshots;
  HeightGrid final_map;
  double volume_error = 0.0;  // m^3
  double seconds = 0.0;       // wall time
};

cv::Vec3b colour(double t) {  // t in [0, 1] -> blue..red (jet), from a table made once
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1), rgb;
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
    cv::applyColorMap(ramp, rgb, cv::COLORMAP_JET);
    return rgb;
  }();
  return lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(std::clamp(t, 0.0, 1.0) * 255)));
}

// Where the volume error of a map lies: outside the nominal footprint (material beside the
// walls), and inside it by distance to the wall, above and below the nominal top (m^3).
struct ErrorBreakdown {
  double outside = 0;                       // beside the walls (nominal height 0 there)
  double rim_above = 0, rim_below = 0;      // inside, within 1 mm of the wall
  double band_above = 0, band_below = 0;    // inside, 1..3 mm from the wall
  double core_above = 0, core_below = 0;    // inside, more than 3 mm from the wall
  double total() const { return outside + rim_above + rim_below + band_above + band_below + core_above + core_below; }
};

ErrorBreakdown breakdown(const HeightGrid& m, double half_x, double half_y, double top) {
  ErrorBreakdown b;
  const double a = m.resolution * m.resolution;
  for (int iy = 0; iy < m.height; ++iy)
    for (int ix = 0; ix < m.width; ++ix) {
      const double x = m.cellX(ix), y = m.cellY(iy), z = m.at(ix, iy);
      const double d = std::min(half_x - std::abs(x), half_y - std::abs(y));  // > 0 inside
      if (d < 0) {
        b.outside += std::abs(z) * a;
        continue;
      }
      const double e = (z - top) * a;
      double& above = d < 0.001 ? b.rim_above : d < 0.003 ? b.band_above : b.core_above;
      double& below = d < 0.001 ? b.rim_below : d < 0.003 ? b.band_below : b.core_below;
      (e > 0 ? above : below) += std::abs(e);
    }
  return b;
}

// Fig. 15 / Fig. 17 style figures.
void drawSurfaces(const std::string& path, const std::vector<std::pair<std::string, const Run*>>& runs, double half) {
  const int cell = 260, pad = 30;
  int cols = 0;
  for (const auto& r : runs) cols = std::max<int>(cols, r.second->snapshots.size());
  cv::Mat img((cell + pad) * runs.size() + pad, cell * cols + pad, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t row = 0; row < runs.size(); ++row) {
    const auto& snaps = runs[row].second->snapshots;
    for (std::size_t c = 0; c < snaps.size(); ++c) {
      const HeightGrid& m = snaps[c].map;
      const double top = (snaps[c].cycle) * 0.004;
      for (int py = 0; py < cell - 10; ++py)
        for (int px = 0; px < cell - 10; ++px) {
          const double x = -half + 2 * half * px / (cell - 10.0), y = half - 2 * half * py / (cell - 10.0);
          const double z = m.sample(x, y);
          // colour: +-1.5 mm around the cycle's nominal top
          img.at<cv::Vec3b>(pad + row * (cell + pad) + py, pad / 2 + c * cell + px) = colour((z - top + 0.0015) / 0.003);
        }
      char t[128];
      std::snprintf(t, sizeof t, "%s c%d %s", runs[row].first.c_str(), snaps[c].cycle, snaps[c].when.c_str());
      cv::putText(img, t, {static_cast<int>(pad / 2 + c * cell), static_cast<int>(row * (cell + pad) + pad - 8)},
                  cv::FONT_HERSHEY_SIMPLEX, 0.38, {0, 0, 0}, 1, cv::LINE_AA);
    }
  }
  cv::putText(img, "colour: height - nominal top of the cycle, -1.5 mm (blue) .. +1.5 mm (red)", {pad / 2, img.rows - 8},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  writeFileAtomically(path, [&] {
    std::vector<uchar> png;
    cv::imencode(".png", img, png);
    return std::string(png.begin(), png.end());
  }());
}

void drawProfiles(const std::string& path, const std::vector<std::pair<std::string, const Run*>>& runs, double half) {
  const int w = 620, hgt = 420, m = 50;
  cv::Mat img(hgt, w * runs.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  const double zmax = 0.0185;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const int x0 = r * w;
    auto px = [&](double x, double z) {
      return cv::Point(x0 + m + static_cast<int>((x + half) / (2 * half) * (w - 2 * m)),
                       hgt - m - static_cast<int>(z / zmax * (hgt - 2 * m)));
    };
    cv::rectangle(img, px(-half, 0), px(half, zmax), {0, 0, 0}, 1);
    for (double z = 0; z <= zmax + 1e-9; z += 0.004) {
      cv::line(img, px(-half, z), px(half, z), {220, 220, 220}, 1);
      cv::putText(img, std::to_string(static_cast<int>(std::lround(z * 1e3))) + " mm", px(-half, z) + cv::Point(-45, 4),
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
    }
    cv::rectangle(img, px(-0.015, 0), px(0.015, 0.016), {120, 120, 120}, 1);  // nominal block
    const auto& snaps = runs[r].second->snapshots;
    for (std::size_t c = 0; c < snaps.size(); ++c) {
      const auto col = colour(snaps.size() > 1 ? double(c) / (snaps.size() - 1) : 0.0);
      std::vector<cv::Point> line;
      for (double x = -half; x <= half; x += 0.0002) line.push_back(px(x, snaps[c].map.sample(x, 0.0)));
      cv::polylines(img, line, false, cv::Scalar(col[0], col[1], col[2]), 1, cv::LINE_AA);
    }
    cv::putText(img, runs[r].first + ": XZ profile at y = 0 after each scan", {x0 + m, 25}, cv::FONT_HERSHEY_SIMPLEX,
                0.5, {0, 0, 0}, 1, cv::LINE_AA);
  }
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace

// The build strategy of the "strategy" build: what a real cell can change besides the paper's
// planner (docs/experiment.md). Defaults = the tuned set.
struct Strategy {
  double nominal_inset = 0.00085;  // m, nominal hatch on the section shrunk by this
  bool nominal_cross = true;      // nominal layers alternate 0 / 90 deg
  int nominal_stride = 3;         // nominal tracks in 3 interleaved passes
  int stride = 3;                 // correction tracks in 3 interleaved passes
  bool alternate_hatch = true;    // odd correction layers on the perpendicular hatch
  double end_trim = 0.0005;       // m, correction tracks pulled back at both ends
  double region_inset = 0.0;      // m
  double min_on = PlannerParams{}.min_on_length;  // m
  int rounds = 1;
  bool fill_to_top = true;        // last cycle filled to the final height (nearest layer)
  bool peaks_below = true;        // last cycle's nominal layers keep the peaks below the top
};

int main(int argc, char** argv) {
  std::string out_dir = "out/experiment";
  std::uint32_t seed = 1;
  double resolution = 1e-4, scan_pitch = 2e-4, noise = 4e-6, fine_dwell = -1.0;
  int layers = 32, per_cycle = 8;
  double edge_margin = 0.001;
  bool quick = false, open_only = false;
  std::string motion_model = "profile", laser_switching, bridge_config;
  RapidMotion rapid_motion;  // the simulated cell's values (config/bridge.yaml, cell.launch)
  DepositionParams dep;
  Strategy st;
  po::options_description opts(
      "laam_experiment: the paper's block on the twin - open loop, corrected with the paper's planner, and\n"
      "corrected with the build strategy below (docs/experiment.md)\n\nOptions");
  opts.add_options()("help", "show this help")("out-dir", po::value(&out_dir)->default_value(out_dir), "figures and reports")(
      "seed", po::value(&seed)->default_value(seed), "powder-flow seed (same for every build)")(
      "layers", po::value(&layers)->default_value(layers), "nominal layers (paper: 32)")(
      "per-cycle", po::value(&per_cycle)->default_value(per_cycle), "layers per cycle, H_n / h (paper: 8)")(
      "resolution", po::value(&resolution)->default_value(resolution), "twin height-map cell (m)")(
      "scan-pitch", po::value(&scan_pitch)->default_value(scan_pitch), "scan point spacing (m)")(
      "scan-noise", po::value(&noise)->default_value(noise), "scan noise sigma (m); sensor: 4e-6")(
      "edge-margin", po::value(&edge_margin)->default_value(edge_margin), "planner edge margin for delta h (m), both corrected builds")(
      "fine-dwell", po::value(&fine_dwell)->default_value(fine_dwell), "dwell at fine points (s); <0: twin default")(
      "strategy-only", po::bool_switch(&quick), "build only the strategy part (quick trials)")(
      "open-loop-only", po::bool_switch(&open_only), "build only the open-loop part (calibration)")(
      "motion", po::value(&motion_model)->default_value(motion_model),
      "robot motion: profile (MotionProfile: fine points, dwell) or rapid (the cell's RAPID program on the emulated controller)")(
      "laser-switching", po::value(&laser_switching),
      "--motion rapid: fine_points (SetDO at fine points, the cell's config/bridge.yaml) or trigger (TriggL, flying track ends); overrides --bridge-config")(
      "bridge-config", po::value(&bridge_config),
      "--motion rapid: the RapidBridge parameter file (config/bridge.yaml) to take tool, work object and laser switching from; default: the simulated cell's values")(
      "controller-acceleration", po::value(&rapid_motion.controller.tcp_acceleration)->default_value(rapid_motion.controller.tcp_acceleration),
      "--motion rapid: the emulated controller's TCP acceleration (m/s^2; cell.launch passes it to abb_controller_emulator)")(
      "controller-settle-time", po::value(&rapid_motion.controller.settle_time)->default_value(rapid_motion.controller.settle_time),
      "--motion rapid: the emulated controller's settle time at fine points (s; cell.launch)")(
      "heat-gain", po::value(&dep.heat_gain)->default_value(dep.heat_gain), "twin heat_gain (1/s)")(
      "heat-time-constant", po::value(&dep.heat_time_constant)->default_value(dep.heat_time_constant), "twin heat_time_constant (s)")(
      "catchment", po::value(&dep.catchment_efficiency)->default_value(dep.catchment_efficiency), "twin catchment_efficiency")(
      "capture-depth", po::value(&dep.capture_depth)->default_value(dep.capture_depth),
      "twin capture_depth (m): footprint cells this far below the surface under the TCP get nothing; 0 = off")(
      "pool-levelling-time", po::value(&dep.pool_levelling_time)->default_value(dep.pool_levelling_time),
      "twin pool_levelling_time (s): melt-pool flattening time constant; 0 = off");
  po::options_description sopts("Build strategy of the third build (m, s)");
  sopts.add_options()(
      "nominal-inset", po::value(&st.nominal_inset)->default_value(st.nominal_inset), "nominal hatch on the section shrunk by this (m)")(
      "nominal-cross-hatch", po::value(&st.nominal_cross)->default_value(st.nominal_cross), "nominal layers alternate 0 / 90 deg")(
      "nominal-stride", po::value(&st.nominal_stride)->default_value(st.nominal_stride), "nominal tracks in this many interleaved passes")(
      "stride", po::value(&st.stride)->default_value(st.stride), "correction tracks in this many interleaved passes")(
      "alternate-hatch", po::value(&st.alternate_hatch)->default_value(st.alternate_hatch), "odd correction layers on the perpendicular hatch")(
      "end-trim", po::value(&st.end_trim)->default_value(st.end_trim), "correction tracks pulled back this far at both ends (m)")(
      "region-inset", po::value(&st.region_inset)->default_value(st.region_inset), "correction region kept this far from the walls (m)")(
      "min-on-length", po::value(&st.min_on)->default_value(st.min_on), "shortest laser-on correction piece (m)")(
      "rounds", po::value(&st.rounds)->default_value(st.rounds), "correction rounds per cycle (scan and correct again)")(
      "final-fill-to-top", po::value(&st.fill_to_top)->default_value(st.fill_to_top), "last cycle: fill to the final height, nearest layer")(
      "final-peaks-below-top", po::value(&st.peaks_below)->default_value(st.peaks_below), "last cycle: nominal layers keep the peaks below the top");
  opts.add(sopts);
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << opts;
      return 0;
    }
    ::mkdir(out_dir.c_str(), 0755);
    const double h = 0.0005, half = 0.020;
    const PolygonWithHoles section = makeRectangle(0, 0, 0.030, 0.030);
    dep.seed = seed;
    if (motion_model != "profile" && motion_model != "rapid") throw std::invalid_argument("--motion must be profile or rapid");
    if (!bridge_config.empty()) {
      YamlParamSource file(bridge_config);
      readRapidPrintOptions(file, rapid_motion.program, bridge_config);
    }
    if (laser_switching == "trigger") rapid_motion.program.laser_switching = RapidPrintOptions::LaserSwitching::Trigger;
    else if (laser_switching == "fine_points") rapid_motion.program.laser_switching = RapidPrintOptions::LaserSwitching::FinePoints;
    else if (!laser_switching.empty()) throw std::invalid_argument("--laser-switching must be fine_points or trigger");
    MotionProfile motion;
    if (fine_dwell >= 0) motion.fine_point_dwell = fine_dwell;

    std::vector<std::pair<std::string, Run>> runs = {{"open loop", {}}, {"paper corr.", {}}, {"strategy", {}}};
    for (auto& [name, run] : runs) {
      if (quick && name != "strategy") continue;
      if (open_only && name != "open loop") continue;
      const auto t0 = std::chrono::steady_clock::now();
      DepositionTwin twin(makeHeightGrid(-half, half, -half, half, resolution, 0.0), dep);
      TwinCell cell(twin, motion, motion_model == "rapid" ? &rapid_motion : nullptr, scan_pitch, noise, seed + 1000);
      BuildSpec spec;
      spec.section_at = [&](double) { return std::vector<PolygonWithHoles>{section}; };
      spec.layer_height = h;
      spec.cycle_height = per_cycle * h;
      spec.total_height = layers * h;
      spec.correction = name != "open loop";
      spec.planner.edge_margin = edge_margin;
      // One hatch direction, as the twin was calibrated against the paper's open-loop block.
      spec.nominal.hatch_angles_rad = {0.0};
      if (name == "strategy") {
        spec.nominal.edge_inset = st.nominal_inset;
        if (st.nominal_cross) spec.nominal.hatch_angles_rad = {0.0, 1.5707963267948966};
        spec.nominal.track_stride = st.nominal_stride;
        spec.planner.track_stride = st.stride;
        spec.planner.alternate_hatch = st.alternate_hatch;
        spec.planner.end_trim = st.end_trim;
        spec.planner.region_inset = st.region_inset;
        spec.planner.min_on_length = st.min_on;
        spec.correction_rounds = st.rounds;
        spec.final_fill_to_top = st.fill_to_top;
        spec.final_peaks_below_top = st.peaks_below;
      }
      BuildObserver obs;
      obs.on_step = [&](BuildStep s, int c, int j, int n) {
        if (s == BuildStep::Deposit) std::printf("\r%-12s cycle %d  layer %2d/%-2d ", name.c_str(), c, j, n);
        else std::printf("\r%-12s cycle %d  %-8s      ", name.c_str(), c, buildStepName(s));
        std::fflush(stdout);
      };
      run.outcome = runBuild(spec, cell, obs);
      std::printf("\r%-44s\r", "");
      run.snapshots = cell.snapshots;
      run.final_map = twin.map();
      run.volume_error = absoluteVolumeError(twin.map(), nominalPrism(section, 0.0, layers * h));
      run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const Run& open = runs[0].second;
    const Run& paper = runs[1].second;
    const Run& strat = runs[2].second;
    const std::vector<const Run*> built = quick       ? std::vector<const Run*>{&strat}
                                          : open_only ? std::vector<const Run*>{&open}
                                                      : std::vector<const Run*>{&open, &paper, &strat};
    auto label = [&](const Run* r) { return r == &open ? "open loop" : r == &paper ? "paper corr." : "strategy"; };

    std::printf("\nThe paper's block (30 x 30 x %.0f mm, %d layers of %.1f mm, scans every %d layers), twin seed %u\n\n",
                layers * h * 1e3, layers, h * 1e3, per_cycle, seed);
    std::printf("%-42s %11s %11s %11s %11s %11s\n", "", "paper open", "twin open", "paper corr.", "twin paper", "twin strat.");
    auto vol = [](const Run& r) -> double { return r.final_map.empty() ? NAN : r.volume_error * 1e9; };
    std::printf("%-42s %11.1f %11.1f %11.1f %11.1f %11.1f\n", "integrated absolute volume error (mm^3)", 1767.6, vol(open),
                334.1, vol(paper), vol(strat));
    auto top = [](const Run& r) -> double {
      return r.final_map.empty() ? NAN : r.volume_error * 1e9 - breakdown(r.final_map, 0.015, 0.015, 0.016).outside * 1e9;
    };
    std::printf("%-42s %11s %11.1f %11s %11.1f %11.1f\n", "  of it inside the 30 x 30 mm footprint", "-", top(open), "-",
                top(paper), top(strat));
    auto fh = [&](const Run& r) -> double { return r.final_map.empty() ? NAN : (r.outcome.final_height - layers * h) * 1e3; };
    std::printf("%-42s %11s %11.3f %11s %11.3f %11.3f\n", "final mean height - 16 mm (mm)", "-", fh(open), "-", fh(paper),
                fh(strat));
    auto dh = [&](const Run& r) -> double {
      if (r.outcome.cycles.empty()) return NAN;
      const auto& c = r.outcome.cycles.back();
      return (c.corrected ? c.delta_h_after : c.delta_h) * 1e3;
    };
    std::printf("%-42s %11s %11.2f %11s %11.2f %11.2f\n", "final dh, 1 mm in from the walls (mm)", "-", dh(open), "-",
                dh(paper), dh(strat));
    std::printf("%-42s %11s %11d %11s %11d %11d\n", "correction layers added", "0", 0, "-", paper.outcome.correction_layers,
                strat.outcome.correction_layers);
    auto tpl = [](const Run& r) {
      double t = 0;
      int n = 0;
      for (const auto& c : r.outcome.cycles)
        if (c.correction_layers > 0) {
          t += c.plan_time_per_layer * c.correction_layers;
          n += c.correction_layers;
        }
      return n ? t / n : 0.0;
    };
    std::printf("%-42s %11s %11s %11.2f %11.4f %11.4f\n", "planning time per correction layer (s)", "-", "-", 3.06, tpl(paper),
                tpl(strat));
    std::printf("%-42s %11s %11.1f %11s %11.1f %11.1f\n", "simulation wall time (s)", "-", open.seconds, "-", paper.seconds,
                strat.seconds);
    for (const Run* r : built) {
      std::printf("\n%s: cycle | n_i | dh before -> after (mm) | peak before -> after (mm) | K | H_a (mm) | dH_i (mm) | n_i+1\n",
                  label(r));
      for (const auto& c : r->outcome.cycles)
        std::printf("  %d | %2d | %5.2f -> %5.2f | %6.2f -> %6.2f | %2d | %6.2f | %+6.2f | %d\n", c.cycle, c.nominal_layers,
                    c.delta_h * 1e3, (c.corrected ? c.delta_h_after : c.delta_h) * 1e3, c.peak_before * 1e3,
                    (c.corrected ? c.peak_after : c.peak_before) * 1e3, c.correction_layers,
                    (c.corrected ? c.height_after : c.height_before) * 1e3, c.height_error * 1e3, c.next_layers);
    }
    std::printf("\nwhere the final volume error lies (mm^3): beside the walls | inside, above / below the nominal top:\n"
                "%-12s %8s | %-17s %-17s %-17s\n", "", "outside", "rim < 1 mm", "band 1-3 mm", "core > 3 mm");
    for (const Run* r : built) {
      const ErrorBreakdown b = breakdown(r->final_map, 0.015, 0.015, layers * h);
      std::printf("%-12s %8.1f | %7.1f / %-7.1f %7.1f / %-7.1f %7.1f / %-7.1f (sum %.1f)\n", label(r), b.outside * 1e9,
                  b.rim_above * 1e9, b.rim_below * 1e9, b.band_above * 1e9, b.band_below * 1e9, b.core_above * 1e9,
                  b.core_below * 1e9, b.total() * 1e9);
    }
    std::vector<std::pair<std::string, const Run*>> figs;
    for (const Run* r : built) figs.push_back({label(r), r});
    drawSurfaces(out_dir + "/surfaces_per_cycle.png", figs, 0.017);
    drawProfiles(out_dir + "/xz_profiles_per_cycle.png", figs, 0.018);
    auto record = [&](const Run& r) {
      nlohmann::json j = {{"volume_error", r.volume_error}, {"final_height", r.outcome.final_height},
                          {"correction_layers", r.outcome.correction_layers}};
      if (!r.final_map.empty()) {
        const ErrorBreakdown b = breakdown(r.final_map, 0.015, 0.015, layers * h);
        j["volume_error_outside_footprint"] = b.outside;
      }
      nlohmann::json cycles = nlohmann::json::array();
      for (const auto& c : r.outcome.cycles)
        cycles.push_back({{"cycle", c.cycle}, {"nominal_layers", c.nominal_layers}, {"delta_h", c.delta_h},
                          {"delta_h_after", c.delta_h_after}, {"correction_layers", c.correction_layers},
                          {"height_after", c.height_after}, {"height_error", c.height_error}, {"next_layers", c.next_layers}});
      j["cycles"] = cycles;
      return j;
    };
    nlohmann::json summary = {
        {"units", {{"length", "m"}, {"volume", "m^3"}, {"time", "s"}}},
        {"seed", seed},
        {"paper", {{"open_loop_volume_error", 1767.6e-9}, {"corrected_volume_error", 334.1e-9}, {"plan_time_per_layer", 3.06}}}};
    if (!quick) {
      summary["open_loop"] = record(open);
      summary["corrected_paper_planner"] = record(paper);
    }
    summary["corrected_strategy"] = record(strat);
    writeFileAtomically(out_dir + "/summary.json", summary.dump(1));
    std::printf("\nwrote %s/surfaces_per_cycle.png, xz_profiles_per_cycle.png, summary.json\n", out_dir.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laam_experiment: error: %s\n", e.what());
    return 2;
  }
}
