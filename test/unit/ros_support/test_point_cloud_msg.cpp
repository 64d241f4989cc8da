// The PointCloud2 layout check before conversion (src/ros_support/point_cloud_msg.hpp): a
// message whose data does not match width, height, point_step, row_step and its fields is
// refused with the reason, never read out of bounds (pcl::fromROSMsg trusts the layout and
// reads past the data of such a message: pcl/conversions.h, fromPCLPointCloud2).
#include <gtest/gtest.h>

#include "ros_support/point_cloud_msg.hpp"

namespace {

using laam_correction::cloudFromMsg;
using laam_correction::pointCloud2LayoutError;

sensor_msgs::PointField field(const std::string& name, std::uint32_t offset) {
  sensor_msgs::PointField f;
  f.name = name, f.offset = offset, f.datatype = sensor_msgs::PointField::FLOAT32, f.count = 1;
  return f;
}

// n points x = i mm, y = 0, z = 1 mm, float32, 12 bytes a point.
sensor_msgs::PointCloud2 cloud(std::uint32_t n) {
  sensor_msgs::PointCloud2 m;
  m.fields = {field("x", 0), field("y", 4), field("z", 8)};
  m.height = 1, m.width = n, m.point_step = 12, m.row_step = 12 * n;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float v[3] = {0.001f * float(i), 0.0f, 0.001f};
    m.data.insert(m.data.end(), reinterpret_cast<const std::uint8_t*>(v),
                  reinterpret_cast<const std::uint8_t*>(v) + 12);
  }
  return m;
}

TEST(PointCloudMsg, ConvertsAWellFormedCloud) {
  const auto m = cloud(5);
  EXPECT_EQ(pointCloud2LayoutError(m), "");
  const laam::Cloud c = cloudFromMsg(m);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_FLOAT_EQ(c[3].x, 0.003f);
  EXPECT_FLOAT_EQ(c[3].z, 0.001f);
}

TEST(PointCloudMsg, RefusesDataShorterOrLongerThanTheLayout) {
  auto m = cloud(5);
  m.data.resize(40);  // 3 1/3 points: pcl::fromROSMsg read 20 bytes past the end
  EXPECT_NE(pointCloud2LayoutError(m).find("data has 40 bytes"), std::string::npos) << pointCloud2LayoutError(m);
  EXPECT_THROW(cloudFromMsg(m), std::invalid_argument);
  m = cloud(5);
  m.data.resize(80);
  EXPECT_THROW(cloudFromMsg(m), std::invalid_argument);
  m = cloud(5);
  m.width = 0x80000000u, m.height = 2;  // width * height overflows 32 bits
  EXPECT_THROW(cloudFromMsg(m), std::invalid_argument);
}

TEST(PointCloudMsg, RefusesFieldsOutsideAPointAndMissingOrMistypedXyz) {
  auto m = cloud(2);
  m.row_step = 10;  // less than width * point_step
  m.data.resize(20);
  m.height = 2;
  EXPECT_NE(pointCloud2LayoutError(m).find("row_step"), std::string::npos);
  m = cloud(2);
  m.fields[2].offset = 10;  // z would be read 2 bytes into the next point (and past the last)
  EXPECT_NE(pointCloud2LayoutError(m).find("does not fit"), std::string::npos);
  m = cloud(2);
  m.fields.push_back(field("x", 200));  // a second x outside the point
  EXPECT_NE(pointCloud2LayoutError(m).find("does not fit"), std::string::npos);
  m = cloud(2);
  m.fields[1].datatype = sensor_msgs::PointField::FLOAT64;
  m.fields[1].offset = 4;
  m.point_step = 12;
  EXPECT_NE(pointCloud2LayoutError(m).find("no float32 field 'y'"), std::string::npos);  // only the float32 y is read
  m = cloud(2);
  m.fields.pop_back();
  EXPECT_NE(pointCloud2LayoutError(m).find("no float32 field 'z'"), std::string::npos);
  m = cloud(2);
  m.fields[0].datatype = 0;
  EXPECT_NE(pointCloud2LayoutError(m).find("unknown datatype"), std::string::npos);
}

}  // namespace
