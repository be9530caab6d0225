// SPDX-License-Identifier: BSD-3-Clause
// OffscreenRenderer: screenshot regression against references, the comparison's own sensitivity, robustness.
#include <roomscan/render/offscreen_renderer.h>

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>

#include <gtest/gtest.h>
#include <pcl/common/io.h>
#include <pcl/conversions.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace {

using roomscan::OffscreenRenderer;
using roomscan::Plane;
using roomscan::PlaneClass;
using roomscan::RenderColoring;
using roomscan::RenderOptions;
using roomscan::RenderView;
using roomscan::RgbImage;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr int kChannelTolerance = 24;        // per channel, of 255: absorbs rasteriser rounding
constexpr double kMaxDifferingShare = 0.002; // of all pixels: a few edge pixels may flip between drivers
const std::array<std::uint8_t, 3> kWhite = {255, 255, 255};

std::string
outputPath(const std::string& name)
{
  std::filesystem::create_directories(ROOMSCAN_TEST_OUTPUT_DIR);
  return std::string(ROOMSCAN_TEST_OUTPUT_DIR) + "/" + name;
}

std::string
referencePath(const std::string& name)
{
  return std::string(ROOMSCAN_SOURCE_DIR) + "/tests/render/references/" + name + ".png";
}

bool
updatingReferences()
{
  const char* v = std::getenv("ROOMSCAN_UPDATE_REFERENCES");
  return v && std::string(v) == "1";
}

/// Sets (or with nullptr unsets) an environment variable for one scope.
class ScopedEnv
{
public:
  ScopedEnv(const char* name, const char* value) : name_(name)
  {
    if (const char* old = std::getenv(name))
      old_ = std::string(old);
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv()
  {
    if (old_)
      setenv(name_.c_str(), old_->c_str(), 1);
    else
      unsetenv(name_.c_str());
  }

private:
  std::string name_;
  std::optional<std::string> old_;
};

Plane
makePlane(int id, const Eigen::Vector3f& normal, const Eigen::Vector3f& centroid, const Eigen::Vector3f& u,
          const Eigen::Vector2f& half, PlaneClass label)
{
  Plane p;
  p.id = id;
  p.normal = normal;
  p.centroid = centroid;
  p.d = normal.dot(centroid);
  p.setInPlaneAxes(u);
  p.rect_min = -half;
  p.rect_max = half;
  p.label = label;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (const auto& c : p.rectangleCorners()) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  p.box_min = lo - Eigen::Vector3f::Constant(0.02f); // a scan's floor has some thickness
  p.box_max = hi + Eigen::Vector3f::Constant(0.02f);
  return p;
}

/// A 3 x 2 x 2.4 m corner of a room: floor (label 0), ceiling (1), wall x = 0 (2) on 0.25 m grids, an
/// unlabelled crate, one NaN point; planes with an L-shaped (concave) wall outline.
struct Scene
{
  Cloud::Ptr cloud = std::make_shared<Cloud>();
  std::vector<int> labels;
  std::vector<float> intensities;
  std::vector<Plane> planes;
};

Scene
tinyRoom()
{
  Scene s;
  auto add = [&s](float x, float y, float z, int label) {
    s.cloud->push_back(pcl::PointXYZ(x, y, z));
    s.labels.push_back(label);
    s.intensities.push_back(static_cast<float>((s.labels.size() * 37) % 100));
  };
  for (int i = 0; i <= 12; ++i)
    for (int j = 0; j <= 8; ++j) {
      add(0.25f * i, 0.25f * j, 0.0f, 0);
      add(0.25f * i, 0.25f * j, 2.4f, 1);
    }
  for (int j = 0; j <= 8; ++j)
    for (int k = 1; k <= 8; ++k)
      add(0.0f, 0.25f * j, 0.25f * k, 2);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k)
      add(2.0f + 0.1f * i, 0.6f, 0.1f + 0.15f * k, -1);
  add(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f, -1);
  s.cloud->is_dense = false;

  s.planes.push_back(makePlane(0, Eigen::Vector3f::UnitZ(), {1.5f, 1.0f, 0.0f}, Eigen::Vector3f::UnitX(), {1.5f, 1.0f},
                               PlaneClass::floor));
  s.planes.push_back(makePlane(1, -Eigen::Vector3f::UnitZ(), {1.5f, 1.0f, 2.4f}, Eigen::Vector3f::UnitX(), {1.5f, 1.0f},
                               PlaneClass::ceiling));
  Plane wall = makePlane(2, Eigen::Vector3f::UnitX(), {0.0f, 1.0f, 1.2f}, Eigen::Vector3f::UnitY(), {1.0f, 1.2f},
                         PlaneClass::wall);
  wall.outline = {{0.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f}, {0.0f, 2.0f, 1.2f},
                  {0.0f, 1.0f, 1.2f}, {0.0f, 1.0f, 2.4f}, {0.0f, 0.0f, 2.4f}};
  s.planes.push_back(wall);
  return s;
}

RenderOptions
smallOptions(RenderView view, RenderColoring coloring)
{
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.view = view;
  o.coloring = coloring;
  o.point_size = 3.0f;
  o.fit_fraction = 1.0f;
  return o;
}

RgbImage
renderScene(const Scene& s, const RenderOptions& o, bool with_planes = true)
{
  OffscreenRenderer r(o);
  r.setInputCloud(s.cloud);
  r.setLabels(s.labels);
  r.setIntensities(s.intensities);
  if (with_planes)
    r.setPlanes(s.planes);
  RgbImage image;
  r.render(image);
  return image;
}

std::size_t
nonBackground(const RgbImage& image)
{
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      n += image.at(x, y) != kWhite;
  return n;
}

/// The screenshot oracle: few enough differing pixels. On failure writes <name>_actual.png and <name>_diff.png.
testing::AssertionResult
matches(const RgbImage& actual, const RgbImage& expected, const std::string& name)
{
  const roomscan::ImageDifference diff = roomscan::compareImages(actual, expected, kChannelTolerance);
  const auto allowed = static_cast<std::size_t>(kMaxDifferingShare * actual.width * actual.height);
  if (diff.differing_pixels <= allowed)
    return testing::AssertionSuccess() << diff.differing_pixels << " differing pixels";
  roomscan::savePNG(outputPath(name + "_actual.png"), actual);
  if (!diff.image.pixels.empty())
    roomscan::savePNG(outputPath(name + "_diff.png"), diff.image);
  return testing::AssertionFailure() << diff.differing_pixels << " pixels differ by more than " << kChannelTolerance
                                     << " (allowed " << allowed << ", largest difference "
                                     << diff.max_channel_difference << "); see " << outputPath(name + "_*.png");
}

/// Differing pixels as a multiple of what matches() allows: a real change must be far beyond the tolerance.
double
changeFactor(const RgbImage& actual, const RgbImage& expected)
{
  const double allowed = kMaxDifferingShare * actual.width * actual.height;
  return roomscan::compareImages(actual, expected, kChannelTolerance).differing_pixels / allowed;
}

/// Compares with tests/render/references/<name>.png; ROOMSCAN_UPDATE_REFERENCES=1 rewrites the reference.
void
expectMatchesReference(const RgbImage& actual, const std::string& name)
{
  const std::string ref = referencePath(name);
  if (updatingReferences()) {
    roomscan::savePNG(ref, actual);
    std::printf("updated reference %s\n", ref.c_str());
  }
  ASSERT_TRUE(std::filesystem::exists(ref)) << ref << " is missing; create it with ROOMSCAN_UPDATE_REFERENCES=1";
  EXPECT_TRUE(matches(actual, roomscan::loadPNG(ref), name));
}

/// The w x h pixels of image from (x0, y0) on.
RgbImage
cropOf(const RgbImage& image, int x0, int y0, int w, int h)
{
  RgbImage out;
  out.width = w;
  out.height = h;
  out.pixels.reserve(static_cast<std::size_t>(w) * h * 3);
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      for (const std::uint8_t v : image.at(x, y))
        out.pixels.push_back(v);
  return out;
}

/// Copies tile into image with its top left corner at (x0, y0).
void
pasteInto(RgbImage& image, const RgbImage& tile, int x0, int y0)
{
  for (int y = 0; y < tile.height; ++y)
    for (int x = 0; x < tile.width; ++x)
      for (int ch = 0; ch < 3; ++ch)
        image.pixels[((static_cast<std::size_t>(y0 + y) * image.width) + x0 + x) * 3 + ch] =
          tile.pixels[((static_cast<std::size_t>(y) * tile.width) + x) * 3 + ch];
}

} // namespace

// --- screenshot regression -----------------------------------------------------------------

TEST(OffscreenRendererScreenshot, IsoByLabelWithRectanglesAndFloorCeilingBoxes)
{
  expectMatchesReference(renderScene(tinyRoom(), smallOptions(RenderView::iso, RenderColoring::label)), "iso_label");
}

TEST(OffscreenRendererScreenshot, SideByHeightWithConcaveOutline)
{
  RenderOptions o = smallOptions(RenderView::side, RenderColoring::height);
  o.plane_shape = roomscan::PlaneShape::outline;
  expectMatchesReference(renderScene(tinyRoom(), o), "side_height_outline");
}

TEST(OffscreenRendererScreenshot, FrontByIntensityWithoutPlanes)
{
  expectMatchesReference(renderScene(tinyRoom(), smallOptions(RenderView::front, RenderColoring::intensity), false),
                         "front_intensity");
}

TEST(OffscreenRendererScreenshot, TopByHeight)
{
  expectMatchesReference(renderScene(tinyRoom(), smallOptions(RenderView::top, RenderColoring::height)), "top_height");
}

// --- the comparison itself -----------------------------------------------------------------

TEST(OffscreenRendererScreenshot, SameInputGivesTheSamePixels)
{
  const RenderOptions o = smallOptions(RenderView::iso, RenderColoring::label);
  const RgbImage a = renderScene(tinyRoom(), o), b = renderScene(tinyRoom(), o);
  const auto diff = roomscan::compareImages(a, b, 0);
  EXPECT_EQ(diff.differing_pixels, 0u);
  EXPECT_GT(nonBackground(a), 1000u);
}

TEST(OffscreenRendererScreenshot, ComparisonFailsWhenAPlaneColourChanges)
{
  const RenderOptions o = smallOptions(RenderView::iso, RenderColoring::label);
  const RgbImage baseline = renderScene(tinyRoom(), o);
  Scene changed = tinyRoom();
  changed.planes[0].id = 4; // floor polygon and box change colour; its points keep theirs
  const std::string name = "changed_colour";
  std::filesystem::remove(outputPath(name + "_actual.png"));
  std::filesystem::remove(outputPath(name + "_diff.png"));
  const RgbImage actual = renderScene(changed, o);
  EXPECT_FALSE(matches(actual, baseline, name));
  EXPECT_GT(changeFactor(actual, baseline), 5.0);
  // The failure leaves the rendered and the difference pictures next to the test output.
  EXPECT_TRUE(std::filesystem::exists(outputPath(name + "_actual.png")));
  EXPECT_TRUE(std::filesystem::exists(outputPath(name + "_diff.png")));
}

TEST(OffscreenRendererScreenshot, ComparisonFailsWhenTheCameraMovesSlightly)
{
  RenderOptions o = smallOptions(RenderView::iso, RenderColoring::label);
  const RgbImage baseline = renderScene(tinyRoom(), o);
  o.margin = 1.10f; // 5 % further away
  const RgbImage further = renderScene(tinyRoom(), o);
  EXPECT_FALSE(matches(further, baseline, "changed_camera"));
  EXPECT_GT(changeFactor(further, baseline), 5.0);
  o.margin = 1.05f;
  o.view = RenderView::front;
  EXPECT_FALSE(matches(renderScene(tinyRoom(), o), baseline, "changed_view"));
}

TEST(OffscreenRendererScreenshot, ComparisonFailsWhenPointColoursChange)
{
  const RgbImage baseline = renderScene(tinyRoom(), smallOptions(RenderView::iso, RenderColoring::label));
  Scene changed = tinyRoom();
  for (int& l : changed.labels)
    l = l == 2 ? 5 : l; // wall points change colour
  const RgbImage actual = renderScene(changed, smallOptions(RenderView::iso, RenderColoring::label));
  EXPECT_FALSE(matches(actual, baseline, "changed_points"));
  EXPECT_GT(changeFactor(actual, baseline), 2.0); // 72 points of 3 x 3 px, partly behind other geometry
}

// --- known answers -------------------------------------------------------------------------

TEST(OffscreenRenderer, TopViewFitsASquareToTheImageHeightAndCentresIt)
{
  // An opaque 2 x 2 m square seen from above spans height / margin pixels, centred.
  Scene s;
  for (float x : {-1.0f, 1.0f})
    for (float y : {-1.0f, 1.0f})
      s.cloud->push_back(pcl::PointXYZ(x + 5.0f, y - 3.0f, 0.5f));
  s.planes.push_back(makePlane(3, Eigen::Vector3f::UnitZ(), {5.0f, -3.0f, 0.5f}, Eigen::Vector3f::UnitX(), {1.0f, 1.0f},
                               PlaneClass::table));
  RenderOptions o = smallOptions(RenderView::top, RenderColoring::label);
  o.draw_points = false;
  o.plane_opacity = 1.0f;
  const RgbImage image = renderScene(s, o);
  const auto red = roomscan::labelRgb(3);
  int x0 = image.width, x1 = -1, y0 = image.height, y1 = -1;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.at(x, y) == red) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  ASSERT_GE(x1, 0) << "the plane's colour is not in the picture";
  const double expected = image.height / o.margin;
  EXPECT_NEAR(y1 - y0 + 1, expected, 3.0);
  EXPECT_NEAR(x1 - x0 + 1, expected, 3.0); // square stays square
  EXPECT_NEAR(0.5 * (x0 + x1), 0.5 * (image.width - 1), 1.5);
  EXPECT_NEAR(0.5 * (y0 + y1), 0.5 * (image.height - 1), 1.5);
}

TEST(OffscreenRenderer, TranslucentPlanesBlendIndependentlyOfTheirOrder)
{
  // Two overlapping 2 x 2 m planes seen from above at opacity 0.5. VTK 9 draws translucent geometry with weighted
  // blended order-independent transparency (vtkRenderer::UseOIT, on by default): where they overlap, 1/4 of the
  // background shows and 3/4 is the mean of the two colours, in either order. So putting all planes into one
  // actor, whose cells are drawn in one go, cannot change the picture.
  Scene s;
  s.planes.push_back(makePlane(0, Eigen::Vector3f::UnitZ(), {0.0f, 0.0f, 0.5f}, Eigen::Vector3f::UnitX(), {1.0f, 1.0f},
                               PlaneClass::table));
  s.planes.push_back(makePlane(4, Eigen::Vector3f::UnitZ(), {1.0f, 0.0f, 0.6f}, Eigen::Vector3f::UnitX(), {1.0f, 1.0f},
                               PlaneClass::table));
  RenderOptions o = smallOptions(RenderView::top, RenderColoring::label);
  o.draw_points = false;
  o.plane_opacity = 0.5f;
  const auto a = roomscan::labelRgb(0), b = roomscan::labelRgb(4);
  std::vector<RgbImage> images;
  for (const bool swapped : {false, true}) {
    SCOPED_TRACE(swapped ? "id 4 first" : "id 0 first");
    if (swapped)
      std::swap(s.planes[0], s.planes[1]);
    images.push_back(renderScene(s, o)); // the overlap, x in [0, 1], is the middle of the picture
    const auto centre = images.back().at(images.back().width / 2, images.back().height / 2);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(centre[k], 0.25 * 255.0 + 0.75 * 0.5 * (a[k] + b[k]), 3.0) << "channel " << k;
  }
  EXPECT_TRUE(matches(images[1], images[0], "swapped_planes"));
}

TEST(OffscreenRenderer, ThousandPlanesEachInItsOwnColour)
{
  // A 40 x 25 grid of opaque 0.16 m squares seen from above, plane k with label k: each square's middle has its
  // plane's colour (planes and their edges go into shared actors, coloured per cell).
  constexpr int kColumns = 40, kRows = 25;
  constexpr float kPitch = 0.2f, kHalf = 0.08f;
  Scene s;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kColumns; ++c)
      s.planes.push_back(makePlane(r * kColumns + c, Eigen::Vector3f::UnitZ(), {kPitch * c, kPitch * r, 0.0f},
                                   Eigen::Vector3f::UnitX(), {kHalf, kHalf}, PlaneClass::table));
  RenderOptions o = smallOptions(RenderView::top, RenderColoring::label);
  o.width = 640;
  o.height = 480;
  o.draw_points = false;
  o.plane_opacity = 1.0f;
  const RgbImage image = renderScene(s, o); // no points: the camera is fitted to the planes
  int x0 = image.width, x1 = -1, y0 = image.height, y1 = -1;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.at(x, y) != kWhite) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  ASSERT_GE(x1, 0) << "no plane in the picture";
  // Pixels per metre from the grid's drawn extent; image rows run against y.
  const double scale_x = (x1 - x0 + 1) / (kPitch * (kColumns - 1) + 2 * kHalf);
  const double scale_y = (y1 - y0 + 1) / (kPitch * (kRows - 1) + 2 * kHalf);
  ASSERT_GT(scale_x, 50.0); // a square is at least 8 px wide
  int wrong = 0;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kColumns; ++c) {
      const int x = x0 + static_cast<int>((kHalf + kPitch * c) * scale_x);
      const int y = y1 - static_cast<int>((kHalf + kPitch * r) * scale_y);
      wrong += image.at(x, y) != roomscan::labelRgb(r * kColumns + c);
    }
  EXPECT_EQ(wrong, 0);
}

// --- robustness ----------------------------------------------------------------------------

TEST(OffscreenRenderer, WithoutDisplayThrowsDeviceErrorSayingXvfbRun)
{
  const Scene s = tinyRoom();
  OffscreenRenderer r(smallOptions(RenderView::iso, RenderColoring::label));
  r.setInputCloud(s.cloud);
  RgbImage image;
  {
    ScopedEnv no_display("DISPLAY", nullptr);
    try {
      r.render(image);
      FAIL() << "rendered without a display";
    } catch (const roomscan::DeviceError& e) {
      EXPECT_NE(roomscan::describe(e).find("xvfb-run -a"), std::string::npos) << roomscan::describe(e);
      EXPECT_NE(roomscan::describe(e).find("DISPLAY"), std::string::npos) << roomscan::describe(e);
    }
  }
  {
    ScopedEnv bad_display("DISPLAY", ":4711");
    try {
      r.renderToPNG(outputPath("never.png"));
      FAIL() << "rendered on a display that does not exist";
    } catch (const roomscan::DeviceError& e) {
      EXPECT_NE(roomscan::describe(e).find(":4711"), std::string::npos) << roomscan::describe(e);
      EXPECT_NE(roomscan::describe(e).find("xvfb-run -a"), std::string::npos) << roomscan::describe(e);
    }
  }
  EXPECT_TRUE(image.pixels.empty());
}

TEST(OffscreenRenderer, EmptyOrMissingCloudGivesTheBackground)
{
  OffscreenRenderer r(smallOptions(RenderView::iso, RenderColoring::height));
  RgbImage image;
  r.render(image); // no cloud at all
  ASSERT_EQ(image.width, 320);
  ASSERT_EQ(image.height, 240);
  EXPECT_EQ(nonBackground(image), 0u);
  r.setInputCloud(std::make_shared<Cloud>());
  r.render(image);
  EXPECT_EQ(nonBackground(image), 0u);
}

TEST(OffscreenRenderer, AllNanCloudStillShowsItsPlanes)
{
  Scene s = tinyRoom();
  for (auto& p : *s.cloud)
    p.x = std::numeric_limits<float>::quiet_NaN();
  const RgbImage image = renderScene(s, smallOptions(RenderView::iso, RenderColoring::label));
  EXPECT_GT(nonBackground(image), 1000u);
}

TEST(OffscreenRenderer, OrganizedCloudWithHolesRenders)
{
  Cloud::Ptr cloud = std::make_shared<Cloud>(40, 30);
  for (std::uint32_t r = 0; r < cloud->height; ++r)
    for (std::uint32_t c = 0; c < cloud->width; ++c)
      cloud->at(c, r) = (r + c) % 3 == 0 ? pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0, 0)
                                         : pcl::PointXYZ(0.05f * c, 2.0f, 0.05f * r);
  cloud->is_dense = false;
  OffscreenRenderer r(smallOptions(RenderView::front, RenderColoring::height));
  r.setInputCloud(cloud);
  RgbImage image;
  r.render(image);
  EXPECT_GT(nonBackground(image), 2000u);
}

TEST(OffscreenRenderer, MismatchedLabelsOrIntensitiesAreRejected)
{
  const Scene s = tinyRoom();
  OffscreenRenderer r(smallOptions(RenderView::iso, RenderColoring::label));
  r.setInputCloud(s.cloud);
  r.setLabels({1, 2, 3});
  RgbImage image;
  EXPECT_THROW(r.render(image), std::invalid_argument);
  r.setLabels({});
  r.setIntensities({1.0f});
  EXPECT_THROW(r.render(image), std::invalid_argument);
  r.setIntensities({});
  RenderOptions o = r.getOptions();
  o.coloring = RenderColoring::intensity;
  r.setOptions(o);
  EXPECT_THROW(r.render(image), std::invalid_argument); // intensity colouring without intensities
}

TEST(OffscreenRenderer, OptionsValidateNamesTheFieldAndTheRange)
{
  auto message = [](const RenderOptions& o) {
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RenderOptions o;
  EXPECT_EQ(message(o), "");
  o.width = 8;
  EXPECT_NE(message(o).find("roomscan::RenderOptions::width"), std::string::npos);
  EXPECT_NE(message(o).find("[16, 8192]"), std::string::npos);
  o = RenderOptions();
  o.plane_opacity = 1.5f;
  EXPECT_NE(message(o).find("roomscan::RenderOptions::plane_opacity"), std::string::npos);
  o = RenderOptions();
  o.fit_fraction = 0.0f;
  EXPECT_NE(message(o).find("fit_fraction"), std::string::npos);
  o = RenderOptions();
  o.margin = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(message(o).find("margin"), std::string::npos);
  o = RenderOptions();
  o.point_size = 0.0f;
  EXPECT_THROW(OffscreenRenderer{o}, std::invalid_argument);
}

TEST(OffscreenRenderer, NamesRoundTripAndUnknownNamesAreRejected)
{
  for (RenderView v : {RenderView::iso, RenderView::top, RenderView::front, RenderView::side})
    EXPECT_EQ(roomscan::renderViewFromString(roomscan::toString(v)), v);
  for (RenderColoring c : {RenderColoring::label, RenderColoring::height, RenderColoring::intensity})
    EXPECT_EQ(roomscan::renderColoringFromString(roomscan::toString(c)), c);
  EXPECT_EQ(roomscan::planeShapeFromString("outline"), roomscan::PlaneShape::outline);
  EXPECT_THROW(roomscan::renderViewFromString("diagonal"), std::invalid_argument);
  EXPECT_THROW(roomscan::renderColoringFromString("rgb"), std::invalid_argument);
  EXPECT_THROW(roomscan::planeShapeFromString(""), std::invalid_argument);
}

TEST(OffscreenRenderer, PaletteIsTheCoresAndUnlabelledIsGrey)
{
  // The renderer shares the palette of the core (labelled PCD output): same label, same colour.
  for (int label : {-1, 0, 1, 5, 17, 40}) {
    const std::uint32_t packed = roomscan::labelColor(label);
    EXPECT_EQ(roomscan::labelRgb(label),
              (std::array<std::uint8_t, 3>{static_cast<std::uint8_t>(packed >> 16),
                                           static_cast<std::uint8_t>(packed >> 8), static_cast<std::uint8_t>(packed)}));
  }
  const auto grey = roomscan::labelRgb(-1);
  EXPECT_TRUE(grey[0] == grey[1] && grey[1] == grey[2]);
  EXPECT_NE(roomscan::labelRgb(0), roomscan::labelRgb(1));
}

// --- images --------------------------------------------------------------------------------

TEST(RenderImage, CompareCountsPixelsBeyondTheTolerance)
{
  RgbImage a;
  a.width = 4;
  a.height = 3;
  a.pixels.assign(4 * 3 * 3, 100);
  RgbImage b = a;
  EXPECT_EQ(roomscan::compareImages(a, b).differing_pixels, 0u);
  b.pixels[0] = 110; // within 16
  b.pixels[3 * 5 + 2] = 0;
  const auto diff = roomscan::compareImages(a, b, 16);
  EXPECT_EQ(diff.differing_pixels, 1u);
  EXPECT_EQ(diff.max_channel_difference, 100);
  EXPECT_EQ(diff.image.at(1, 1), (std::array<std::uint8_t, 3>{255, 0, 0}));
  EXPECT_EQ(roomscan::compareImages(a, b, 5).differing_pixels, 2u);
  RgbImage c = a;
  c.width = 3;
  c.height = 4;
  EXPECT_EQ(roomscan::compareImages(a, c).differing_pixels, 12u); // different shape: all differ
  EXPECT_THROW(roomscan::compareImages(a, b, 256), std::invalid_argument);
}

TEST(RenderImage, PngRoundTripIsExactAndBadFilesAreReported)
{
  RgbImage a;
  a.width = 17;
  a.height = 5;
  for (int i = 0; i < a.width * a.height * 3; ++i)
    a.pixels.push_back(static_cast<std::uint8_t>((i * 53) % 256));
  roomscan::savePNG(outputPath("roundtrip.png"), a);
  const RgbImage b = roomscan::loadPNG(outputPath("roundtrip.png"));
  EXPECT_EQ(b.width, a.width);
  EXPECT_EQ(b.height, a.height);
  EXPECT_EQ(b.pixels, a.pixels);
  EXPECT_EQ(b.at(0, 0), (std::array<std::uint8_t, 3>{0, 53, 106})); // top-left stays top-left
  std::ofstream(outputPath("not_a.png")) << "hello\n";
  EXPECT_THROW(roomscan::loadPNG(outputPath("not_a.png")), roomscan::DataError);
  EXPECT_THROW(roomscan::loadPNG("/nonexistent/x.png"), roomscan::IOError);
  EXPECT_THROW(roomscan::savePNG("/nonexistent/dir/x.png", a), roomscan::IOError);
}

// --- real scans ----------------------------------------------------------------------------

TEST(OffscreenRendererRealScans, EveryKindOfScanMatchesItsReference)
{
  const std::string dir = ROOMSCAN_SHARED_DATA_DIR;
  if (!std::filesystem::exists(dir + "/pcl_rooms/room_scan1.pcd"))
    GTEST_SKIP() << "real scans not found in " << dir;
  // unorganized binary_compressed; organized DLUT with (0, 0, 0) holes; organized Kinect with NaN; intensity.
  // Each is drawn at 160 x 120 into one quarter of references/real_scans.png (320 x 240 like the other references;
  // 31 KB against their 3-4 KB, as the height and intensity colours of a real scan compress less well) and compared
  // with its quarter by the same oracle as the other screenshots: at most 0.2 % of the quarter's pixels may differ
  // by more than the channel tolerance.
  const std::string names[] = {"pcl_rooms/room_scan1.pcd", "dlut/A601.pcd", "kinect/office1.pcd",
                               "lms400/table_scene_lms400_downsampled_voxel_ascii.pcd"};
  constexpr int kTileWidth = 160, kTileHeight = 120;
  std::vector<RgbImage> tiles;
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    pcl::PCLPointCloud2 blob;
    roomscan::loadPCD(dir + "/" + name, blob);
    auto cloud = std::make_shared<Cloud>();
    roomscan::blobToXYZ(blob, *cloud);
    RenderOptions o = smallOptions(RenderView::iso, RenderColoring::height);
    o.width = kTileWidth;
    o.height = kTileHeight;
    o.point_size = 1.0f;
    o.fit_fraction = 0.98f;
    OffscreenRenderer r;
    if (pcl::getFieldIndex(blob, "intensity") >= 0) {
      pcl::PointCloud<pcl::PointXYZI> xyzi;
      pcl::fromPCLPointCloud2(blob, xyzi);
      std::vector<float> intensities;
      for (const auto& p : xyzi)
        intensities.push_back(p.intensity);
      r.setIntensities(intensities);
      o.coloring = RenderColoring::intensity;
    }
    r.setOptions(o);
    r.setInputCloud(cloud);
    RgbImage image;
    r.render(image);
    ASSERT_EQ(image.width, kTileWidth);
    ASSERT_EQ(image.height, kTileHeight);
    // Not a picture of nothing (or of everything): flags a reference recorded off a broken render.
    const double share = static_cast<double>(nonBackground(image)) / (image.width * image.height);
    EXPECT_GT(share, 0.05) << "almost only background";
    EXPECT_LT(share, 0.95) << "almost no background";
    roomscan::savePNG(outputPath("real_" + std::filesystem::path(name).stem().string() + ".png"), image);
    tiles.push_back(std::move(image));
  }
  ASSERT_EQ(tiles.size(), 4u);
  const std::string ref = referencePath("real_scans");
  if (updatingReferences()) {
    RgbImage mosaic;
    mosaic.width = 2 * kTileWidth;
    mosaic.height = 2 * kTileHeight;
    mosaic.pixels.assign(static_cast<std::size_t>(mosaic.width) * mosaic.height * 3, 255);
    for (std::size_t k = 0; k < tiles.size(); ++k)
      pasteInto(mosaic, tiles[k], static_cast<int>(k % 2) * kTileWidth, static_cast<int>(k / 2) * kTileHeight);
    roomscan::savePNG(ref, mosaic);
    std::printf("updated reference %s\n", ref.c_str());
  }
  ASSERT_TRUE(std::filesystem::exists(ref)) << ref << " is missing; create it with ROOMSCAN_UPDATE_REFERENCES=1";
  const RgbImage reference = roomscan::loadPNG(ref);
  ASSERT_EQ(reference.width, 2 * kTileWidth);
  ASSERT_EQ(reference.height, 2 * kTileHeight);
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const std::string stem = std::filesystem::path(names[k]).stem().string();
    const RgbImage expected = cropOf(reference, static_cast<int>(k % 2) * kTileWidth,
                                     static_cast<int>(k / 2) * kTileHeight, kTileWidth, kTileHeight);
    EXPECT_TRUE(matches(tiles[k], expected, "real_" + stem)) << names[k];
  }
}

TEST(OffscreenRenderer, ClassColouringPaintsPointsAndPlanesByTheirPlanesClass)
{
  // Points only, seen from above: what is not background is a floor or ceiling point (the wall is edge-on), in the
  // class colours of the core instead of the label palette.
  RenderOptions o = smallOptions(RenderView::top, RenderColoring::plane_class);
  o.draw_planes = o.draw_boxes = false;
  const RgbImage image = renderScene(tinyRoom(), o);
  const auto rgb = [](std::uint32_t c) {
    return std::array<std::uint8_t, 3>{static_cast<std::uint8_t>(c >> 16), static_cast<std::uint8_t>(c >> 8),
                                       static_cast<std::uint8_t>(c)};
  };
  std::map<std::array<std::uint8_t, 3>, std::size_t> counts;
  for (std::size_t i = 0; i + 2 < image.pixels.size(); i += 3)
    ++counts[{image.pixels[i], image.pixels[i + 1], image.pixels[i + 2]}];
  const std::size_t ceiling = counts[rgb(roomscan::classColor(PlaneClass::ceiling))];
  EXPECT_GT(ceiling, 100u); // the ceiling is nearest the top camera
  EXPECT_EQ(counts[roomscan::labelRgb(1)], 0u) << "the ceiling's label colour";
  EXPECT_EQ(toString(RenderColoring::plane_class), "class");
  EXPECT_EQ(roomscan::renderColoringFromString("class"), RenderColoring::plane_class);
}

TEST(OffscreenRenderer, DrawsCylindersAndCuboidsWhereTheyStand)
{
  // Seen from the front (+x to the right, z up), opaque: cylinder 3 (radius 0.4 m, upright at x = -1) in the colour of
  // label 1003, the cupboard cuboid (0.8 m at x = +1) in the cupboard's class colour; neither colour without shapes.
  Scene s;
  for (int i = 0; i < 8; ++i) // the corners of a 4 m cube frame the picture
    s.cloud->push_back(pcl::PointXYZ((i & 1) ? 2.0f : -2.0f, (i & 2) ? 2.0f : -2.0f, (i & 4) ? 2.0f : -2.0f));
  roomscan::CylinderShape cylinder;
  cylinder.id = 3;
  cylinder.axis_point = {-1.0f, 0.0f, -1.0f};
  cylinder.radius = 0.4f;
  cylinder.extent = {0.0f, 2.0f};
  roomscan::CuboidShape cuboid;
  cuboid.id = 0;
  cuboid.center = {1.0f, 0.0f, 0.0f};
  cuboid.size = {0.8f, 0.8f, 0.8f};
  cuboid.label = PlaneClass::cupboard;
  RenderOptions o = smallOptions(RenderView::front, RenderColoring::label);
  o.draw_points = false;
  o.plane_opacity = 1.0f;
  const auto cylinder_rgb = roomscan::labelRgb(1003);
  const std::uint32_t c = roomscan::classColor(PlaneClass::cupboard);
  const std::array<std::uint8_t, 3> cuboid_rgb = {std::uint8_t(c >> 16), std::uint8_t(c >> 8), std::uint8_t(c)};
  // Pixels of a colour and the mean column they lie in.
  auto find = [](const RgbImage& image, const std::array<std::uint8_t, 3>& rgb) {
    std::size_t count = 0;
    double columns = 0.0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        if (image.at(x, y) == rgb) {
          ++count;
          columns += x;
        }
    return std::make_pair(count, count ? columns / double(count) : -1.0);
  };
  for (const bool with_shapes : {false, true}) {
    SCOPED_TRACE(with_shapes ? "with shapes" : "without shapes");
    OffscreenRenderer r(o);
    r.setInputCloud(s.cloud);
    if (with_shapes)
      r.setShapes({cylinder}, {cuboid});
    RgbImage image;
    r.render(image);
    const auto [cylinder_pixels, cylinder_column] = find(image, cylinder_rgb);
    const auto [cuboid_pixels, cuboid_column] = find(image, cuboid_rgb);
    if (!with_shapes) {
      EXPECT_EQ(cylinder_pixels, 0u);
      EXPECT_EQ(cuboid_pixels, 0u);
      continue;
    }
    // The cylinder's silhouette is 0.8 x 2 m, the cuboid's 0.8 x 0.8 m: areas about 5 : 2 of the picture's scale.
    EXPECT_GT(cylinder_pixels, 400u);
    EXPECT_GT(cuboid_pixels, 200u);
    EXPECT_GT(double(cylinder_pixels) / double(cuboid_pixels), 1.8);
    EXPECT_LT(cylinder_column, 0.5 * image.width);
    EXPECT_GT(cuboid_column, 0.5 * image.width);
  }
}
