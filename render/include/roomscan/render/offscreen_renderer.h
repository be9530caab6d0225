// SPDX-License-Identifier: BSD-3-Clause
// Headless VTK pictures of a cloud and its planes, written as PNG (target roomscan::render).
#pragma once

#include <roomscan/cloud_io.h> // CylinderShape, CuboidShape
#include <roomscan/plane.h>
#include <roomscan/plane_labels.h> // planeColorLabel(), labelByNearestPlane()

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace roomscan {

/** \brief An 8-bit RGB picture, row-major, top row first. */
struct RgbImage
{
  int width = 0;                    ///< [px]
  int height = 0;                   ///< [px]
  std::vector<std::uint8_t> pixels; ///< width * height * 3 bytes, R G B per pixel

  /** \brief Colour of pixel (x, y), (0, 0) = top left. No bounds check. */
  std::array<std::uint8_t, 3> at(int x, int y) const
  {
    const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x) * 3;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
};

/** \brief Writes an RGB PNG atomically (temporary file + rename). \throws IOError */
void savePNG(const std::string& path, const RgbImage& image);

/** \brief Reads a PNG; grey and alpha channels are converted to RGB (alpha dropped).
  * \throws IOError when the file cannot be read, DataError when it is not a PNG.
  */
RgbImage loadPNG(const std::string& path);

/** \brief Result of compareImages(). */
struct ImageDifference
{
  std::size_t differing_pixels = 0; ///< pixels where some channel differs by more than the tolerance
  int max_channel_difference = 0;   ///< largest per-channel difference seen, in [0, 255]
  RgbImage image;                   ///< for viewing: differing pixels red, others a faded copy of the first image
};

/** \brief Per-pixel comparison of two pictures (the screenshot-test oracle).
  * \param[in] channel_tolerance a pixel counts as differing when one of its channels differs by more than this,
  *            in [0, 255]
  * \return when the sizes differ every pixel of the larger picture counts as differing and image is empty
  * \throws std::invalid_argument for a tolerance outside [0, 255]
  */
ImageDifference compareImages(const RgbImage& a, const RgbImage& b, int channel_tolerance = 16);

/** \brief Colour of label l as R, G, B bytes: roomscan::labelColor() (cloud_io.h), the palette every roomscan
  * output shares; grey for l < 0 (unlabelled).
  */
std::array<std::uint8_t, 3> labelRgb(int label);

/** \brief Camera presets, all fitted to the bounds of the cloud (z up). */
enum class RenderView
{
  iso,   ///< from (+x, -y, +z) looking at the centre, 35 degrees from above
  top,   ///< from +z looking down, +y up in the picture
  front, ///< from -y looking along +y, z up
  side   ///< from +x looking along -x, z up
};

/** \brief How points are coloured. */
enum class RenderColoring
{
  label,      ///< by label (labelRgb()), grey when unlabelled or when no labels are set
  height,     ///< by z through a fixed viridis-like colour map over the cloud's trimmed z range
  intensity,  ///< by the given intensities through a grey ramp over their trimmed range
  plane_class ///< points and planes by the class of their plane (classColor(): floor brown, ceiling light blue,
              ///< walls beige, ...), grey when unlabelled
};

/** \brief What is drawn of each plane. */
enum class PlaneShape
{
  rectangle, ///< its in-plane bounding rectangle (Plane::rectangleCorners())
  outline    ///< its outline polygon (Plane::outline); the rectangle when the outline has fewer than 3 vertices
};

/** \brief Name of a view ("iso", "top", "front", "side"). */
std::string toString(RenderView view);
/** \brief Name of a colouring ("label", "height", "intensity", "class"). */
std::string toString(RenderColoring coloring);
/** \brief Name of a plane shape ("rectangle", "outline"). */
std::string toString(PlaneShape shape);
/** \brief View of a name written by toString(). \throws std::invalid_argument naming the valid names */
RenderView renderViewFromString(const std::string& name);
/** \brief Colouring of a name written by toString(). \throws std::invalid_argument naming the valid names */
RenderColoring renderColoringFromString(const std::string& name);
/** \brief Shape of a name written by toString(). \throws std::invalid_argument naming the valid names */
PlaneShape planeShapeFromString(const std::string& name);

/** \brief Everything that decides the picture besides the data. Background (white), palette and colour maps
  * are fixed, and there is no text, so the same data and options give the same picture.
  */
struct RenderOptions
{
  int width = 1280;                                 ///< image width [px], in [16, 8192]
  int height = 960;                                 ///< image height [px], in [16, 8192]
  RenderView view = RenderView::iso;                ///< camera preset
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();    ///< the cloud's up (any length > 0): the presets and the
                                                    ///< height colours are taken along it
  RenderColoring coloring = RenderColoring::height; ///< point colours
  PlaneShape plane_shape = PlaneShape::rectangle;   ///< what is drawn of each plane
  bool draw_points = true;                          ///< draw the cloud
  bool draw_planes = true;                          ///< draw each plane as a translucent polygon with an opaque edge
  bool draw_boxes = true;                           ///< draw floor and ceiling planes' 3D bounding boxes as wireframes
  float point_size = 2.0f;                          ///< [px], in [1, 20]
  float line_width = 2.0f;                          ///< plane edges and boxes [px], in [1, 20]
  float plane_opacity = 0.35f;                      ///< of the plane polygons, in [0, 1]
  float fit_fraction = 0.98f;                       ///< fraction of finite points the camera and colour ranges are
                                                    ///< fitted to, trimmed equally at both ends of each axis so stray
                                                    ///< returns through windows do not shrink the room; in (0, 1]
  float margin = 1.05f;                             ///< free border around the fitted bounds, 1 = tight; in [1, 10]

  /** \brief \throws std::invalid_argument naming roomscan::RenderOptions::<field>, its value and the valid range */
  void validate() const;
};

/** \brief Renders a cloud and its planes off screen with VTK and returns or writes the picture.
  *
  * The cloud may be organized and may hold NaN points (skipped). Planes are drawn as translucent polygons in
  * their palette colour (labelRgb(planeColorLabel())), floor and ceiling planes (Plane::label) also as the
  * wireframe of their box_min/box_max box, like the figures of the seed paper.
  *
  * Debian's VTK 9.1 renders through X only: without a reachable X display render() throws DeviceError
  * saying to run under `xvfb-run -a`, before any window is created (VTK itself would abort).
  *
  * Threading: render() opens and closes its own X connection and window; call it from one thread at a time.
  */
class OffscreenRenderer
{
public:
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  using CloudConstPtr = Cloud::ConstPtr;

  OffscreenRenderer() = default;
  explicit OffscreenRenderer(const RenderOptions& options) { setOptions(options); }

  /** \brief \throws std::invalid_argument from RenderOptions::validate() */
  void setOptions(const RenderOptions& options);
  const RenderOptions& getOptions() const { return options_; }

  void setInputCloud(const CloudConstPtr& cloud) { cloud_ = cloud; }
  const CloudConstPtr& getInputCloud() const { return cloud_; }

  /** \brief One label per point (-1 = unlabelled), used by RenderColoring::label; empty = none. */
  void setLabels(const std::vector<int>& labels) { labels_ = labels; }
  const std::vector<int>& getLabels() const { return labels_; }

  /** \brief One intensity per point (any unit), used by RenderColoring::intensity; empty = none. */
  void setIntensities(const std::vector<float>& intensities) { intensities_ = intensities; }
  const std::vector<float>& getIntensities() const { return intensities_; }

  void setPlanes(const std::vector<Plane>& planes) { planes_ = planes; }
  const std::vector<Plane>& getPlanes() const { return planes_; }

  /** \brief Cylinders and cuboids (`extract --shapes`), drawn like the planes: translucent surfaces (opacity
    * plane_opacity) with opaque edges (the cylinders' end circles, the cuboids' 12 edges), a cylinder in the colour of
    * label 1000 + id (as `--shape-labels` labels its points), a cuboid in its class colour. */
  void setShapes(const std::vector<CylinderShape>& cylinders, const std::vector<CuboidShape>& cuboids)
  {
    cylinders_ = cylinders;
    cuboids_ = cuboids;
  }

  /** \brief Renders the picture. A missing or empty cloud gives the planes alone (or the background) and a
    * PCL_WARN.
    * \throws std::invalid_argument when labels or intensities do not match the cloud's size, or intensity
    *         colouring is asked for without intensities
    * \throws DeviceError when no X display can be opened or VTK fails to render
    */
  void render(RgbImage& image) const;

  /** \brief render() and savePNG(). \throws as render(), IOError when the file cannot be written */
  void renderToPNG(const std::string& path) const;

  /** \brief Throws DeviceError, telling the user to run under `xvfb-run -a`, when $DISPLAY is unset or cannot
    * be opened.
    */
  static void checkDisplay();

private:
  RenderOptions options_;
  CloudConstPtr cloud_;
  std::vector<int> labels_;
  std::vector<float> intensities_;
  std::vector<Plane> planes_;
  std::vector<CylinderShape> cylinders_;
  std::vector<CuboidShape> cuboids_;
};

} // namespace roomscan
