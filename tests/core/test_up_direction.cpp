// SPDX-License-Identifier: BSD-3-Clause
// Up settings ("auto" or "x,y,z") and up from a VIEWPOINT orientation: values and the messages of bad text.
#include <roomscan/up_direction.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace {

/** The message parse(text) throws, "" when it throws nothing. */
template<typename Parse>
std::string
messageOf(Parse parse)
{
  try {
    parse();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(UpDirection, ParsesThreeCommaSeparatedNumbers)
{
  const Eigen::Vector3f v = roomscan::parseXyz("1.5,-2,3e-1", "usage");
  EXPECT_EQ(v, Eigen::Vector3f(1.5f, -2.0f, 0.3f));
  EXPECT_EQ(roomscan::parseXyz(" 0 , 0 ,1", "usage"), Eigen::Vector3f(0.0f, 0.0f, 1.0f));
}

TEST(UpDirection, RefusesTextThatIsNotThreeFiniteNumbers)
{
  for (const std::string text : {"", "1,2", "1,2,3,4", "1;2;3", "a,b,c", "1,2,3x", "1,,3"})
    EXPECT_EQ(messageOf([&] { roomscan::parseXyz(text, "--thing must be x,y,z"); }),
              "--thing must be x,y,z, got '" + text + "'")
      << text;
  // Infinities and numbers beyond float's range never get through (the stream refuses them).
  for (const std::string text : {"inf,0,1", "0,nan,1", "1e39,0,1"})
    EXPECT_NE(messageOf([&] { roomscan::parseXyz(text, "--thing must be x,y,z"); }).find("got '" + text + "'"),
              std::string::npos)
      << text;
}

TEST(UpDirection, UpVectorIsNormalizedAndNeverZero)
{
  const Eigen::Vector3f up = roomscan::parseUpVector("0,3,4", "usage");
  EXPECT_NEAR(up.y(), 0.6f, 1e-6f);
  EXPECT_NEAR(up.z(), 0.8f, 1e-6f);
  EXPECT_EQ(messageOf([] { roomscan::parseUpVector("0,0,0", "usage"); }),
            "--up must be a non-zero vector, got '0,0,0'");
}

TEST(UpDirection, UpOptionIsAutoOrAGivenDirection)
{
  EXPECT_TRUE(roomscan::parseUpOption("auto").automatic);
  EXPECT_TRUE(roomscan::parseUpOption("").automatic);
  const roomscan::UpOption given = roomscan::parseUpOption("0,0,-2");
  EXPECT_FALSE(given.automatic);
  EXPECT_EQ(given.up, Eigen::Vector3f(0.0f, 0.0f, -1.0f));
  EXPECT_EQ(messageOf([] { roomscan::parseUpOption("up"); }), "--up must be auto or x,y,z, got 'up'");
}

TEST(UpDirection, UpFromViewpointTurnsZIntoTheCloudFrame)
{
  // A sensor rolled by 90 deg about x: its up (z) is -y in the cloud's frame.
  const Eigen::Quaternionf rolled(Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitX()));
  const auto up = roomscan::upFromViewpoint(rolled);
  ASSERT_TRUE(up);
  EXPECT_LT((*up - Eigen::Vector3f(0.0f, -1.0f, 0.0f)).norm(), 1e-6f) << up->transpose();
}

TEST(UpDirection, IdentityOrNonUnitOrientationSaysNothing)
{
  EXPECT_FALSE(roomscan::upFromViewpoint(Eigen::Quaternionf::Identity()));
  EXPECT_FALSE(roomscan::upFromViewpoint(Eigen::Quaternionf(2.0f, 0.0f, 0.0f, 0.0f)));
  EXPECT_FALSE(roomscan::upFromViewpoint(Eigen::Quaternionf(std::nanf(""), 0.0f, 0.0f, 0.0f)));
}
