// Google Benchmark of the scanCONTROL emulator's ray casting (docs/sensing_chain.md).
// Target: 640 points x 2 kHz under one core, i.e. one profile in < 500 us.
//   devel/lib/laam_correction/bench_scanner --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include "laam_correction/sensing/scanner_model.hpp"
#include "laam_correction/twin/deposition_twin.hpp"

using namespace laam;

namespace {

// The twin's surface after the paper's 32-layer open-loop build (16 mm block on a substrate).
const HeightGrid& builtPart() {
  static HeightGrid g = [] {
    OpenLoopBuild b;
    return simulateOpenLoopBuild(b, DepositionParams(), MotionProfile()).map;
  }();
  return g;
}

Eigen::Isometry3d sensorAbove(double y, double h) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.0, y, h);
  return T;
}

// One profile across the built part (line covers the block and the substrate beside it), with
// noise, spatter and drop-outs on, as the emulator runs it.
void BM_ProfileOverBuiltPart(benchmark::State& state) {
  ScannerParams p;
  p.resolution = int(state.range(0));
  p.spatter_probability = 0.002;
  p.dropout_probability = 0.01;
  ScannerModel m(p);
  GridHeightField field(builtPart());
  Profile prof;
  double y = -0.015;
  for (auto _ : state) {
    m.scan(field, sensorAbove(y, 0.016 + 0.095), prof);
    y = y > 0.015 ? -0.015 : y + 1e-5;
    benchmark::DoNotOptimize(prof.z.data());
  }
  state.counters["profiles/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProfileOverBuiltPart)->Arg(640)->Arg(1280)->Unit(benchmark::kMicrosecond);

void BM_ProfileFlatSubstrate(benchmark::State& state) {
  ScannerModel m{ScannerParams()};
  const HeightGrid g = makeHeightGrid(-0.05, 0.05, -0.05, 0.05, 1e-4);
  GridHeightField field(g);
  Profile prof;
  for (auto _ : state) {
    m.scan(field, sensorAbove(0.0, 0.095), prof);
    benchmark::DoNotOptimize(prof.z.data());
  }
  state.counters["profiles/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProfileFlatSubstrate)->Unit(benchmark::kMicrosecond);

// The emulator makes a GridHeightField (z bounds and the max-height pyramid) for every height
// map the twin publishes (5 Hz): the default 60 x 60 mm map at 0.1 mm, 601 x 601 cells.
void BM_GridFieldFromTwinMap(benchmark::State& state) {
  const HeightGrid g = makeHeightGrid(-0.03, 0.03, -0.03, 0.03, 1e-4);
  for (auto _ : state) {
    GridHeightField field(g);
    benchmark::DoNotOptimize(field.maxZ());
  }
}
BENCHMARK(BM_GridFieldFromTwinMap)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
