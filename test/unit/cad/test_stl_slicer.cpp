// STL reading and CAD slicing against sections known in closed form.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <string>

#include "laam_correction/cad/stl_shapes.hpp"
#include "laam_correction/cad/stl_slicer.hpp"
#include "laam_correction/planner/deposition_region.hpp"
#include "test_helpers.hpp"

using laam::PartMesh;
using laam::Point2;
using laam::PolygonWithHoles;
using laam::SliceOptions;
using laam::SliceSide;
using laam::StlError;
using laam::StlFormat;
using laam_test::Side;

namespace {

constexpr double kF = 1e-8;  // m: STL stores float32; a 30 mm coordinate is exact to ~2e-9 m

std::string tmpPath(const std::string& name) { return "/tmp/laam_test_stl_" + std::to_string(::getpid()) + "_" + name; }

struct TmpFile {
  std::string path;
  explicit TmpFile(const std::string& n) : path(tmpPath(n)) {}
  ~TmpFile() { std::remove(path.c_str()); }
};

PartMesh roundTrip(const laam::TriangleSoup& soup, StlFormat f, const std::string& name,
                   const std::string& header = "laam test") {
  TmpFile file(name);
  laam::writeStl(file.path, soup, f, 1.0, header);
  StlFormat detected;
  laam::TriangleSoup back = laam::readStl(file.path, 1.0, &detected);
  EXPECT_EQ(detected, f);
  return PartMesh(back);
}

// tol: coordinate tolerance (m); a plane nudged off a vertex height on a sloped wall moves the
// section by nudge * slope, so those checks pass a looser one.
void expectBox(const std::vector<PolygonWithHoles>& s, double x0, double y0, double x1, double y1, double tol = kF) {
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(s[0].holes.empty());
  ASSERT_EQ(s[0].outer.vertices.size(), 4u);   // collinear points of the side diagonals removed
  EXPECT_GT(laam::signedArea(s[0].outer), 0);  // CCW
  for (const auto& v : s[0].outer.vertices) {
    EXPECT_TRUE(std::abs(v.x() - x0) < tol || std::abs(v.x() - x1) < tol) << v.transpose();
    EXPECT_TRUE(std::abs(v.y() - y0) < tol || std::abs(v.y() - y1) < tol) << v.transpose();
  }
  EXPECT_NEAR(laam::area(s[0]), (x1 - x0) * (y1 - y0), std::max(1e-9, 2 * tol * (x1 - x0 + y1 - y0)));
}

}  // namespace

TEST(StlSlicer, BoxBinaryAndAsciiGiveTheSameSection) {
  const auto soup = laam::boxMesh(0.030, 0.030, 0.016);
  for (StlFormat f : {StlFormat::Binary, StlFormat::Ascii}) {
    PartMesh part = roundTrip(soup, f, f == StlFormat::Binary ? "box.stl" : "box_ascii.stl");
    EXPECT_NEAR(part.volume(), 0.030 * 0.030 * 0.016, 1e-12);
    EXPECT_NEAR(part.max().z(), 0.016, kF);
    expectBox(part.slice(0.0075), -0.015, -0.015, 0.015, 0.015);
  }
}

TEST(StlSlicer, BinaryWithSolidHeaderIsReadAsBinary) {
  // Many CAD exporters start the binary header with "solid": size decides, not the first word.
  const auto soup = laam::boxMesh(0.02, 0.01, 0.005);
  PartMesh part = roundTrip(soup, StlFormat::Binary, "solid_header.stl", "solid exported by some CAD");
  expectBox(part.slice(0.002), -0.01, -0.005, 0.01, 0.005);
}

TEST(StlSlicer, MillimetreFileWithUnitScale) {
  TmpFile file("mm.stl");
  laam::writeStl(file.path, laam::boxMesh(0.030, 0.020, 0.016), StlFormat::Ascii, 1e-3);
  std::ifstream in(file.path);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("vertex 15 "), std::string::npos);  // the file really is in millimetres
  PartMesh part = PartMesh::fromFile(file.path, 1e-3);
  expectBox(part.slice(0.010), -0.015, -0.010, 0.015, 0.010);
}

TEST(StlSlicer, SliceAtFaceHeightPicksTheRequestedSide) {
  const auto soup = laam::boxMesh(0.030, 0.030, 0.016);
  PartMesh part(soup);
  SliceOptions below;
  below.side = SliceSide::Below;
  expectBox(part.slice(0.0), -0.015, -0.015, 0.015, 0.015);  // layer 0 sits on z = 0
  EXPECT_TRUE(part.slice(0.0, below).empty());
  EXPECT_TRUE(part.slice(0.016).empty());
  expectBox(part.slice(0.016, below), -0.015, -0.015, 0.015, 0.015);
  // float32 rounding of a layer height: still snapped onto the face
  expectBox(part.slice(0.016 + 3e-9, below), -0.015, -0.015, 0.015, 0.015);
  EXPECT_TRUE(part.slice(-0.001).empty());
  EXPECT_TRUE(part.slice(0.02).empty());
}

TEST(StlSlicer, TaperedBlockShrinksLinearly) {
  const double s = 0.030, hgt = 0.020, top = 0.5;
  PartMesh part = roundTrip(laam::taperedBlockMesh(s, s, hgt, top), StlFormat::Binary, "taper.stl");
  const double wall_shift = SliceOptions().nudge * (1.0 - top) * s / 2 / hgt;  // 7.5e-8 m
  for (double z : {0.0, 0.001, 0.0075, 0.0133, 0.0195}) {
    const double side = s * (1.0 - (1.0 - top) * z / hgt);
    SCOPED_TRACE(z);
    expectBox(part.slice(z), -side / 2, -side / 2, side / 2, side / 2, z == 0.0 ? 1.5 * wall_shift : kF);
  }
  SliceOptions below;
  below.side = SliceSide::Below;
  const auto at_top = part.slice(hgt, below);  // top face: the section just below it
  expectBox(at_top, -s * top / 2, -s * top / 2, s * top / 2, s * top / 2, 1.5 * wall_shift);
  EXPECT_TRUE(part.slice(hgt).empty());  // nothing above the top
}

TEST(StlSlicer, HoledBlockHasOneClockwiseHole) {
  PartMesh part = roundTrip(laam::holedBlockMesh(0.030, 0.030, 0.010, 0.010, 0.006), StlFormat::Ascii, "holed.stl");
  const auto s = part.slice(0.004);
  ASSERT_EQ(s.size(), 1u);
  ASSERT_EQ(s[0].holes.size(), 1u);
  EXPECT_LT(laam::signedArea(s[0].holes[0]), 0);
  EXPECT_NEAR(laam::area(s), 0.030 * 0.030 - 0.010 * 0.006, 1e-9);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0, 0)), Side::Outside);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0.0, 0.004)), Side::Inside);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0.006, 0.0)), Side::Inside);
  EXPECT_NO_THROW(laam::validatePolygon(s[0]));
}

TEST(StlSlicer, LShape) {
  PartMesh part = roundTrip(laam::lBlockMesh(0.030, 0.020, 0.008, 0.012, 0.008), StlFormat::Binary, "l.stl");
  const auto s = part.slice(0.005);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].outer.vertices.size(), 6u);
  EXPECT_NEAR(laam::area(s), 0.030 * 0.020 - 0.012 * 0.008, 1e-9);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0.012, 0.008)), Side::Outside);  // in the cut-out
  EXPECT_EQ(laam_test::regionSide(s, Point2(-0.012, 0.008)), Side::Inside);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0.012, -0.008)), Side::Inside);
}

TEST(StlSlicer, SteppedPartChangesSectionAtTheStep) {
  const auto lower = laam::makeRectangle(0, 0, 0.030, 0.030);
  const auto upper = laam::lSection(0.020, 0.020, 0.008, 0.008);
  PartMesh part = roundTrip(laam::steppedMesh(lower, upper, 0.005, 0.010), StlFormat::Binary, "step.stl");
  expectBox(part.slice(0.003), -0.015, -0.015, 0.015, 0.015);
  SliceOptions below;
  below.side = SliceSide::Below;
  expectBox(part.slice(0.005, below), -0.015, -0.015, 0.015, 0.015);
  const auto above = part.slice(0.005);  // the layer deposited on the step
  ASSERT_EQ(above.size(), 1u);
  EXPECT_NEAR(laam::area(above), laam::area(upper), 1e-9);
  EXPECT_NEAR(laam::area(part.slice(0.008)), laam::area(upper), 1e-9);
}

TEST(StlSlicer, IslandInsideHoleIsItsOwnPolygon) {
  auto soup = laam::holedBlockMesh(0.030, 0.030, 0.010, 0.016, 0.016);
  const auto pin = laam::boxMesh(0.004, 0.004, 0.006);  // separate shell standing in the hole
  const std::size_t off = soup.points.size();
  soup.points.insert(soup.points.end(), pin.points.begin(), pin.points.end());
  for (const auto& t : pin.triangles) soup.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  PartMesh part = roundTrip(soup, StlFormat::Binary, "island.stl");
  const auto s = part.slice(0.003);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].holes.size(), 1u);  // largest first
  EXPECT_TRUE(s[1].holes.empty());
  EXPECT_NEAR(laam::area(s[1]), 0.004 * 0.004, 1e-10);
  EXPECT_GT(laam::signedArea(s[1].outer), 0);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0, 0)), Side::Inside);
  EXPECT_EQ(laam_test::regionSide(s, Point2(0.005, 0)), Side::Outside);
  EXPECT_EQ(part.slice(0.008).size(), 1u);  // above the pin only the holed block remains
}

TEST(StlSlicer, NestRingsAssignsHolesByContainment) {
  const auto big = laam::makeRectangle(0, 0, 10, 10).outer;
  auto hole = laam::makeRectangle(0, 0, 6, 6).outer;  // CCW on input: must come out CW
  const auto island = laam::makeRectangle(0, 0, 2, 2).outer;
  const auto other = laam::makeRectangle(20, 0, 2, 2).outer;
  const auto out = laam::nestRings({island, other, hole, big});
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].holes.size(), 1u);
  EXPECT_LT(laam::signedArea(out[0].holes[0]), 0);
  EXPECT_NEAR(laam::area(out), 100 - 36 + 4 + 4, 1e-12);
}

TEST(StlSlicer, MalformedFilesAreReportedClearly) {
  EXPECT_THROW(laam::readStl("/nonexistent/part.stl"), StlError);
  {
    TmpFile f("empty.stl");
    std::ofstream(f.path).close();
    EXPECT_THROW(laam::readStl(f.path), StlError);
  }
  {
    TmpFile f("truncated.stl");
    laam::writeStl(f.path, laam::boxMesh(0.01, 0.01, 0.01), StlFormat::Binary, 1.0, "solid looks ascii");
    std::ifstream in(f.path, std::ios::binary);
    std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    std::ofstream(f.path, std::ios::binary | std::ios::trunc)
        .write(d.data(), static_cast<std::streamsize>(d.size() - 7));
    try {
      laam::readStl(f.path);
      FAIL() << "truncated binary accepted";
    } catch (const StlError& e) {
      EXPECT_NE(std::string(e.what()).find("binary"), std::string::npos) << e.what();
    }
  }
  {
    TmpFile f("bad_ascii.stl");
    std::ofstream(f.path) << "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 abc\n";
    try {
      laam::readStl(f.path);
      FAIL() << "bad number accepted";
    } catch (const StlError& e) {
      EXPECT_NE(std::string(e.what()).find(":5:"), std::string::npos) << e.what();  // line number
      EXPECT_NE(std::string(e.what()).find("abc"), std::string::npos) << e.what();
    }
  }
  {
    TmpFile f("garbage.stl");
    std::ofstream(f.path) << "this is not an stl file at all";
    EXPECT_THROW(laam::readStl(f.path), StlError);
  }
  {
    TmpFile f("nan.stl");
    std::ofstream(f.path) << "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\n"
                             "endloop\nendfacet\nendsolid\n";
    EXPECT_THROW(laam::readStl(f.path), StlError);
  }
}

TEST(StlSlicer, OpenMeshIsRejected) {
  auto soup = laam::boxMesh(0.01, 0.01, 0.01);
  soup.triangles.pop_back();
  try {
    PartMesh part(soup);
    FAIL() << "open mesh accepted";
  } catch (const StlError& e) {
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PartMesh(laam::TriangleSoup{}), StlError);
}

TEST(StlSlicer, InvertedNormalsAreReoriented) {
  auto soup = laam::boxMesh(0.01, 0.02, 0.01);
  for (auto& t : soup.triangles) std::swap(t[1], t[2]);
  PartMesh part(soup);
  EXPECT_NEAR(part.volume(), 0.01 * 0.02 * 0.01, 1e-12);
  expectBox(part.slice(0.005), -0.005, -0.01, 0.005, 0.01);
}
