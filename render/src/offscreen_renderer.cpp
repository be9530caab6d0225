// SPDX-License-Identifier: BSD-3-Clause
// OffscreenRenderer: VTK pipeline (points, plane polygons, boxes), camera fitting, PNG I/O, image comparison.
#include <roomscan/render/offscreen_renderer.h>

#include <Eigen/Geometry>

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>

#include <pcl/console/print.h>

#include <vtkActor.h>
#include <vtkAutoInit.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <map>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

VTK_MODULE_INIT(vtkRenderingOpenGL2)

namespace roomscan {

namespace {

// X connection helpers, defined at the end of the file (Xlib's macros clash with VTK and Eigen).
void* openDisplay(); // throws DeviceError
void closeDisplay(void* display);

/// The X connection VTK renders through. Handing VTK our own connection keeps one client connected from the
/// check to the end of rendering: Xvfb resets itself whenever its last client leaves, and a connection attempt
/// during that reset fails (VTK would abort()).
class DisplayConnection
{
public:
  DisplayConnection() : display_(openDisplay()) {}
  ~DisplayConnection() { closeDisplay(display_); }
  DisplayConnection(const DisplayConnection&) = delete;
  DisplayConnection& operator=(const DisplayConnection&) = delete;
  void* get() const { return display_; }

private:
  void* display_;
};

constexpr double kBackground[3] = {1.0, 1.0, 1.0}; // white, as in print
constexpr double kViewAngle = 30.0;                // vertical field of view [deg]

// Five stops of a viridis-like map, from low to high.
constexpr float kHeightMap[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};

std::array<std::uint8_t, 3>
heightColor(float t)
{
  t = std::clamp(t, 0.0f, 1.0f) * 4.0f;
  const int i = std::min(static_cast<int>(t), 3);
  const float f = t - static_cast<float>(i);
  std::array<std::uint8_t, 3> c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<std::uint8_t>(std::lround(kHeightMap[i][k] + f * (kHeightMap[i + 1][k] - kHeightMap[i][k])));
  return c;
}

std::array<std::uint8_t, 3>
greyColor(float t)
{
  const auto g = static_cast<std::uint8_t>(std::lround(20.0f + 180.0f * std::clamp(t, 0.0f, 1.0f)));
  return {g, g, g};
}

/// Range of values after dropping (1 - fraction) / 2 of them at each end; (0, 0) for none.
std::pair<float, float>
trimmedRange(std::vector<float> values, float fraction)
{
  if (values.empty())
    return {0.0f, 0.0f};
  const std::size_t n = values.size();
  const auto k = static_cast<std::size_t>(std::floor(0.5 * (1.0 - fraction) * static_cast<double>(n)));
  const std::size_t lo_i = std::min(k, n - 1), hi_i = std::max(n - 1 - std::min(k, n - 1), lo_i);
  std::nth_element(values.begin(), values.begin() + lo_i, values.end());
  const float lo = values[lo_i];
  std::nth_element(values.begin(), values.begin() + hi_i, values.end());
  return {lo, values[hi_i]};
}

float
normalised(float value, const std::pair<float, float>& range)
{
  const float span = range.second - range.first;
  return span > 1e-9f ? (value - range.first) / span : 0.5f;
}

struct Box
{
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
  bool valid() const { return (lo.array() <= hi.array()).all(); }
  void extend(const Eigen::Vector3f& p)
  {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

/// Collects VTK's error and warning events instead of letting VTK print them to stderr.
class VtkErrorObserver : public vtkCommand
{
public:
  static VtkErrorObserver* New() { return new VtkErrorObserver; }
  void Execute(vtkObject* caller, unsigned long event, void* data) override
  {
    const std::string text = data ? static_cast<const char*>(data) : "(no message)";
    if (event == vtkCommand::ErrorEvent)
      errors += (errors.empty() ? "" : "; ") + text;
    else
      PCL_WARN("[roomscan::OffscreenRenderer] VTK: %s\n", text.c_str());
  }
  void watch(vtkObject* object)
  {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }
  std::string errors;
};

vtkSmartPointer<vtkActor>
makeActor(vtkPolyData* data, VtkErrorObserver* observer)
{
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(data);
  observer->watch(mapper);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff(); // flat colours: no dependence on normals or light placement
  return actor;
}

/// The planes' polygons in one polydata and their edges and boxes in another, each cell in its plane's colour.
/// Two actors for all planes instead of two or three per plane: with thousands of planes VTK's cost per actor
/// dominated the render. Cells keep the order in which the planes' actors were added (edge, then box, plane by
/// plane), which decides between coincident lines; translucent polygons VTK 9 blends independently of order
/// (vtkRenderer::UseOIT), so they look as before up to a rounding step.
class PlaneGeometry
{
public:
  PlaneGeometry()
  {
    for (vtkUnsignedCharArray* colors : {fill_colors_.Get(), line_colors_.Get()}) {
      colors->SetNumberOfComponents(3);
      colors->SetName("colors");
    }
  }

  /// A filled polygon and its closed edge.
  void addPolygon(const std::vector<Eigen::Vector3f>& vertices, const std::array<std::uint8_t, 3>& color)
  {
    addFill(vertices, color);
    addLoop(vertices, color);
  }

  /// A filled polygon without its edge.
  void addFill(const std::vector<Eigen::Vector3f>& vertices, const std::array<std::uint8_t, 3>& color)
  {
    const vtkIdType first = appendPoints(fill_points_, vertices);
    const auto n = static_cast<vtkIdType>(vertices.size());
    polys_->InsertNextCell(n);
    for (vtkIdType i = 0; i < n; ++i)
      polys_->InsertCellPoint(first + i);
    fill_colors_->InsertNextTypedTuple(color.data());
  }

  /// A closed line through the vertices.
  void addLoop(const std::vector<Eigen::Vector3f>& vertices, const std::array<std::uint8_t, 3>& color)
  {
    const vtkIdType first = appendPoints(line_points_, vertices);
    const auto n = static_cast<vtkIdType>(vertices.size());
    lines_->InsertNextCell(n + 1);
    for (vtkIdType i = 0; i <= n; ++i)
      lines_->InsertCellPoint(first + i % n);
    line_colors_->InsertNextTypedTuple(color.data());
  }

  /// The 12 edges of an axis-aligned box.
  void addBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, const std::array<std::uint8_t, 3>& color)
  {
    const vtkIdType first = line_points_->GetNumberOfPoints();
    for (int i = 0; i < 8; ++i)
      line_points_->InsertNextPoint((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    for (int i = 0; i < 8; ++i)
      for (int bit = 1; bit < 8; bit <<= 1)
        if (!(i & bit)) {
          const vtkIdType edge[2] = {first + i, first + (i | bit)};
          lines_->InsertNextCell(2, edge);
          line_colors_->InsertNextTypedTuple(color.data());
        }
  }

  bool hasFills() const { return polys_->GetNumberOfCells() > 0; }
  bool hasLines() const { return lines_->GetNumberOfCells() > 0; }

  /// The polygons as triangles (outlines may be concave), each with its polygon's colour.
  vtkSmartPointer<vtkPolyData> fills(VtkErrorObserver* observer) const
  {
    vtkNew<vtkPolyData> polygons;
    polygons->SetPoints(fill_points_);
    polygons->SetPolys(polys_);
    polygons->GetCellData()->SetScalars(fill_colors_);
    vtkNew<vtkTriangleFilter> triangulate;
    triangulate->SetInputData(polygons);
    observer->watch(triangulate);
    triangulate->Update();
    return triangulate->GetOutput();
  }

  vtkSmartPointer<vtkPolyData> lines() const
  {
    auto data = vtkSmartPointer<vtkPolyData>::New();
    data->SetPoints(line_points_);
    data->SetLines(lines_);
    data->GetCellData()->SetScalars(line_colors_);
    return data;
  }

private:
  static vtkIdType appendPoints(vtkPoints* points, const std::vector<Eigen::Vector3f>& vertices)
  {
    const vtkIdType first = points->GetNumberOfPoints();
    for (const auto& v : vertices)
      points->InsertNextPoint(v.x(), v.y(), v.z());
    return first;
  }

  vtkNew<vtkPoints> fill_points_, line_points_;
  vtkNew<vtkCellArray> polys_, lines_;
  vtkNew<vtkUnsignedCharArray> fill_colors_, line_colors_;
};

/// An actor drawing data in its cells' colours.
vtkSmartPointer<vtkActor>
makeCellColoredActor(vtkPolyData* data, VtkErrorObserver* observer)
{
  auto actor = makeActor(data, observer);
  auto* mapper = static_cast<vtkPolyDataMapper*>(actor->GetMapper());
  mapper->ScalarVisibilityOn();
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  return actor;
}

/// Points the camera along the preset and backs it off until every corner of the box is in view.
void
fitCamera(vtkCamera* camera, const RenderOptions& o, const Box& box)
{
  Eigen::Vector3d to_eye, up;
  switch (o.view) {
    case RenderView::top:
      to_eye = Eigen::Vector3d::UnitZ();
      up = Eigen::Vector3d::UnitY();
      break;
    case RenderView::front:
      to_eye = -Eigen::Vector3d::UnitY();
      up = Eigen::Vector3d::UnitZ();
      break;
    case RenderView::side:
      to_eye = Eigen::Vector3d::UnitX();
      up = Eigen::Vector3d::UnitZ();
      break;
    case RenderView::iso:
    default: {
      const double el = 35.0 * M_PI / 180.0, az = -45.0 * M_PI / 180.0;
      to_eye = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      up = Eigen::Vector3d::UnitZ();
    }
  }
  // The presets are defined for z up; a cloud with another up sees them turned with it.
  const Eigen::Matrix3d turn =
    Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), o.up.cast<double>().normalized()).toRotationMatrix();
  to_eye = turn * to_eye;
  up = turn * up;
  const Eigen::Vector3d right = (-to_eye).cross(up).normalized();
  const Eigen::Vector3d true_up = right.cross(-to_eye);
  const Eigen::Vector3d centre = 0.5 * (box.lo + box.hi).cast<double>();
  const double tan_v = std::tan(0.5 * kViewAngle * M_PI / 180.0);
  const double tan_h = tan_v * static_cast<double>(o.width) / static_cast<double>(o.height);
  double distance = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? box.hi.x() : box.lo.x(), (i & 2) ? box.hi.y() : box.lo.y(),
                                 (i & 4) ? box.hi.z() : box.lo.z());
    const Eigen::Vector3d rel = corner - centre;
    const double need = std::max(std::abs(rel.dot(right)) / tan_h, std::abs(rel.dot(true_up)) / tan_v);
    distance = std::max(distance, rel.dot(to_eye) + o.margin * need);
  }
  const Eigen::Vector3d eye = centre + distance * to_eye;
  camera->SetViewAngle(kViewAngle);
  camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
  camera->SetPosition(eye.x(), eye.y(), eye.z());
  camera->SetViewUp(true_up.x(), true_up.y(), true_up.z());
}

bool
finite(const pcl::PointXYZ& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool
allFinite(const std::vector<Eigen::Vector3f>& vertices)
{
  return std::all_of(vertices.begin(), vertices.end(), [](const Eigen::Vector3f& v) { return v.allFinite(); });
}

std::string
rangeError(const char* field, double value, const char* range)
{
  std::ostringstream s;
  s << "roomscan::RenderOptions::" << field << " = " << value << " is out of range; valid: " << range;
  return s.str();
}

} // namespace

// --- names ---------------------------------------------------------------------------------

std::string
toString(RenderView view)
{
  switch (view) {
    case RenderView::iso:
      return "iso";
    case RenderView::top:
      return "top";
    case RenderView::front:
      return "front";
    case RenderView::side:
      return "side";
  }
  return "?";
}

std::string
toString(RenderColoring coloring)
{
  switch (coloring) {
    case RenderColoring::label:
      return "label";
    case RenderColoring::height:
      return "height";
    case RenderColoring::intensity:
      return "intensity";
    case RenderColoring::plane_class:
      return "class";
  }
  return "?";
}

std::string
toString(PlaneShape shape)
{
  return shape == PlaneShape::outline ? "outline" : "rectangle";
}

RenderView
renderViewFromString(const std::string& name)
{
  for (RenderView v : {RenderView::iso, RenderView::top, RenderView::front, RenderView::side})
    if (toString(v) == name)
      return v;
  throw std::invalid_argument("roomscan::renderViewFromString: unknown view '" + name +
                              "'; valid: iso, top, front, side");
}

RenderColoring
renderColoringFromString(const std::string& name)
{
  for (RenderColoring c :
       {RenderColoring::label, RenderColoring::height, RenderColoring::intensity, RenderColoring::plane_class})
    if (toString(c) == name)
      return c;
  throw std::invalid_argument("roomscan::renderColoringFromString: unknown colouring '" + name +
                              "'; valid: label, height, intensity, class");
}

PlaneShape
planeShapeFromString(const std::string& name)
{
  for (PlaneShape s : {PlaneShape::rectangle, PlaneShape::outline})
    if (toString(s) == name)
      return s;
  throw std::invalid_argument("roomscan::planeShapeFromString: unknown plane shape '" + name +
                              "'; valid: rectangle, outline");
}

// --- options -------------------------------------------------------------------------------

void
RenderOptions::validate() const
{
  if (width < 16 || width > 8192)
    throw std::invalid_argument(rangeError("width", width, "[16, 8192] px"));
  if (!up.allFinite() || up.norm() < 1e-6f)
    throw std::invalid_argument("roomscan::RenderOptions::up must be a finite non-zero vector");
  if (height < 16 || height > 8192)
    throw std::invalid_argument(rangeError("height", height, "[16, 8192] px"));
  if (!(point_size >= 1.0f && point_size <= 20.0f))
    throw std::invalid_argument(rangeError("point_size", point_size, "[1, 20] px"));
  if (!(line_width >= 1.0f && line_width <= 20.0f))
    throw std::invalid_argument(rangeError("line_width", line_width, "[1, 20] px"));
  if (!(plane_opacity >= 0.0f && plane_opacity <= 1.0f))
    throw std::invalid_argument(rangeError("plane_opacity", plane_opacity, "[0, 1]"));
  if (!(fit_fraction > 0.0f && fit_fraction <= 1.0f))
    throw std::invalid_argument(rangeError("fit_fraction", fit_fraction, "(0, 1]"));
  if (!(margin >= 1.0f && margin <= 10.0f))
    throw std::invalid_argument(rangeError("margin", margin, "[1, 10]"));
}

// --- colours -------------------------------------------------------------------------------

namespace {

std::array<std::uint8_t, 3>
rgbOf(std::uint32_t c)
{
  return {static_cast<std::uint8_t>((c >> 16) & 0xFF), static_cast<std::uint8_t>((c >> 8) & 0xFF),
          static_cast<std::uint8_t>(c & 0xFF)};
}

} // namespace

std::array<std::uint8_t, 3>
labelRgb(int label)
{
  return rgbOf(labelColor(label));
}

// --- images --------------------------------------------------------------------------------

void
savePNG(const std::string& path, const RgbImage& image)
{
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3)
    throw std::invalid_argument("roomscan::savePNG: image of " + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + " px has " + std::to_string(image.pixels.size()) +
                                " bytes; expected width * height * 3 > 0");
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<std::uint8_t*>(data->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y) // VTK's rows run bottom to top
    std::memcpy(dst + static_cast<std::size_t>(image.height - 1 - y) * row, image.pixels.data() + y * row, row);
  vtkNew<VtkErrorObserver> observer;
  vtkNew<vtkPNGWriter> writer;
  observer->watch(writer);
  writer->SetInputData(data);
  writer->SetCompressionLevel(6);
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* bytes = writer->GetResult();
  if (!observer->errors.empty() || !bytes)
    throw IOError("cannot encode PNG for '" + path + "': " + observer->errors);
  writeFileAtomic(path, std::string(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                                    static_cast<std::size_t>(bytes->GetNumberOfValues())));
}

RgbImage
loadPNG(const std::string& path)
{
  const std::string bytes = readFile(path);
  static const char kSignature[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0)
    throw DataError("'" + path + "' is not a PNG file");
  vtkNew<VtkErrorObserver> observer;
  vtkNew<vtkPNGReader> reader;
  observer->watch(reader);
  reader->SetMemoryBuffer(bytes.data());
  reader->SetMemoryBufferLength(static_cast<vtkIdType>(bytes.size()));
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  int dims[3] = {0, 0, 0};
  if (data)
    data->GetDimensions(dims);
  if (!observer->errors.empty() || !data || dims[0] <= 0 || dims[1] <= 0)
    throw DataError("'" + path + "' is not a readable PNG: " + observer->errors);
  const int comps = data->GetNumberOfScalarComponents();
  const bool wide = data->GetScalarType() == VTK_UNSIGNED_SHORT;
  if (!wide && data->GetScalarType() != VTK_UNSIGNED_CHAR)
    throw DataError("'" + path + "': unsupported PNG sample type");
  RgbImage image;
  image.width = dims[0];
  image.height = dims[1];
  image.pixels.resize(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) * 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      std::uint8_t* out = &image.pixels[(static_cast<std::size_t>(y) * image.width + x) * 3];
      const int vy = image.height - 1 - y;
      for (int k = 0; k < 3; ++k) {
        const int src = comps >= 3 ? k : 0; // grey (+ alpha) repeats its one channel
        const double value = data->GetScalarComponentAsDouble(x, vy, 0, src);
        out[k] = static_cast<std::uint8_t>(wide ? static_cast<int>(value) >> 8 : static_cast<int>(value));
      }
    }
  return image;
}

ImageDifference
compareImages(const RgbImage& a, const RgbImage& b, int channel_tolerance)
{
  if (channel_tolerance < 0 || channel_tolerance > 255)
    throw std::invalid_argument("roomscan::compareImages: channel_tolerance = " + std::to_string(channel_tolerance) +
                                "; valid: [0, 255]");
  ImageDifference diff;
  if (a.width != b.width || a.height != b.height || a.pixels.size() != b.pixels.size()) {
    diff.differing_pixels = std::max(a.pixels.size(), b.pixels.size()) / 3;
    diff.max_channel_difference = 255;
    return diff;
  }
  diff.image.width = a.width;
  diff.image.height = a.height;
  diff.image.pixels.resize(a.pixels.size());
  for (std::size_t i = 0; i + 2 < a.pixels.size(); i += 3) {
    int worst = 0;
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(static_cast<int>(a.pixels[i + k]) - static_cast<int>(b.pixels[i + k])));
    diff.max_channel_difference = std::max(diff.max_channel_difference, worst);
    if (worst > channel_tolerance) {
      ++diff.differing_pixels;
      diff.image.pixels[i] = 255;
      diff.image.pixels[i + 1] = 0;
      diff.image.pixels[i + 2] = 0;
    } else {
      for (int k = 0; k < 3; ++k) // faded copy: the picture stays recognisable under the red marks
        diff.image.pixels[i + k] = static_cast<std::uint8_t>(191 + a.pixels[i + k] / 4);
    }
  }
  return diff;
}

// --- renderer ------------------------------------------------------------------------------

void
OffscreenRenderer::setOptions(const RenderOptions& options)
{
  options.validate();
  options_ = options;
}

namespace {

/// What the camera is fitted to and what the colours are scaled to.
struct Framing
{
  Box fit;                                             ///< trimmed bounds of the finite points (or the planes)
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();       ///< unit
  std::pair<float, float> height_range{0.0f, 0.0f};    ///< of <up, p>
  std::pair<float, float> intensity_range{0.0f, 0.0f}; ///< of the finite intensities
};

/// The trimmed bounds and colour ranges of the finite points (valid); without any, the planes' corners.
Framing
frame(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<std::size_t>& valid,
      const std::vector<float>& intensities, const std::vector<Plane>& planes, const RenderOptions& o)
{
  Framing f;
  f.up = o.up.normalized();
  Box& fit = f.fit;
  if (!valid.empty()) {
    std::vector<float> values(valid.size());
    for (int axis = 0; axis < 3; ++axis) {
      for (std::size_t j = 0; j < valid.size(); ++j)
        values[j] = cloud[valid[j]].data[axis];
      const auto range = trimmedRange(values, o.fit_fraction);
      fit.lo[axis] = range.first;
      fit.hi[axis] = range.second;
    }
    for (std::size_t j = 0; j < valid.size(); ++j)
      values[j] = f.up.dot(cloud[valid[j]].getVector3fMap());
    f.height_range = trimmedRange(values, o.fit_fraction);
    if (o.coloring == RenderColoring::intensity) {
      std::vector<float> finite_values;
      for (std::size_t i : valid)
        if (std::isfinite(intensities[i]))
          finite_values.push_back(intensities[i]);
      f.intensity_range = trimmedRange(finite_values, o.fit_fraction);
    }
  } else {
    PCL_WARN("[roomscan::OffscreenRenderer::render] the cloud has no finite point; drawing the planes only\n");
    for (const Plane& plane : planes) {
      for (const auto& c : plane.rectangleCorners())
        if (c.allFinite())
          fit.extend(c);
    }
  }
  if (!fit.valid()) {
    fit.lo = Eigen::Vector3f::Constant(-1.0f);
    fit.hi = Eigen::Vector3f::Constant(1.0f);
  }
  const Eigen::Vector3f pad =
    ((fit.hi - fit.lo).maxCoeff() < 1e-3f) ? Eigen::Vector3f::Constant(0.5f) : Eigen::Vector3f::Zero();
  fit.lo -= pad;
  fit.hi += pad;
  return f;
}

/// One actor for the finite points, each coloured by label, intensity or height.
vtkSmartPointer<vtkActor>
pointsActor(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<std::size_t>& valid,
            const std::vector<int>& labels, const std::vector<float>& intensities, const Framing& f,
            const std::map<int, std::uint32_t>& class_colors, const RenderOptions& o, VtkErrorObserver* observer)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(valid.size()));
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(static_cast<vtkIdType>(valid.size()));
  colors->SetName("colors");
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  for (std::size_t j = 0; j < valid.size(); ++j) {
    const std::size_t i = valid[j];
    const auto& p = cloud[i];
    const auto id = static_cast<vtkIdType>(j);
    points->SetPoint(id, p.x, p.y, p.z);
    std::array<std::uint8_t, 3> c;
    switch (o.coloring) {
      case RenderColoring::label:
        c = labelRgb(labels.empty() ? -1 : labels[i]);
        break;
      case RenderColoring::plane_class: {
        const auto it = labels.empty() ? class_colors.end() : class_colors.find(labels[i]);
        c = it == class_colors.end() ? labelRgb(-1) : rgbOf(it->second);
        break;
      }
      case RenderColoring::intensity:
        c = std::isfinite(intensities[i]) ? greyColor(normalised(intensities[i], f.intensity_range)) : labelRgb(-1);
        break;
      case RenderColoring::height:
      default:
        c = heightColor(normalised(f.up.dot(p.getVector3fMap()), f.height_range));
    }
    colors->SetTypedTuple(id, c.data());
    verts->InsertNextCell(1, &id);
  }
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(points);
  data->SetVerts(verts);
  data->GetPointData()->SetScalars(colors);
  auto actor = makeActor(data, observer);
  auto* mapper = static_cast<vtkPolyDataMapper*>(actor->GetMapper());
  mapper->ScalarVisibilityOn();
  mapper->SetScalarModeToUsePointData();
  mapper->SetColorModeToDirectScalars();
  actor->GetProperty()->SetPointSize(o.point_size);
  return actor;
}

/// Cylinder k takes label 1000 + k in `extract --shape-labels`; its surface takes that label's colour.
constexpr int kCylinderLabelBase = 1000;

/// Segments of a cylinder's side and end circles: smooth at the sizes drawn (5 cm to 1 m radius).
constexpr int kCylinderSegments = 32;

/// A cylinder's side as quads and its two end circles as loops.
void
addCylinder(PlaneGeometry& geometry, const CylinderShape& c, const std::array<std::uint8_t, 3>& color)
{
  const Eigen::Vector3f axis = c.axis.normalized();
  const Eigen::Vector3f a = axis.unitOrthogonal(), b = axis.cross(a);
  std::vector<Eigen::Vector3f> low, high;
  for (int k = 0; k < kCylinderSegments; ++k) {
    const float t = 2.0f * float(M_PI) * float(k) / float(kCylinderSegments);
    const Eigen::Vector3f r = c.radius * (std::cos(t) * a + std::sin(t) * b);
    low.push_back(c.axis_point + c.extent.x() * axis + r);
    high.push_back(c.axis_point + c.extent.y() * axis + r);
  }
  for (int k = 0; k < kCylinderSegments; ++k) {
    const int next = (k + 1) % kCylinderSegments;
    geometry.addFill({low[k], low[next], high[next], high[k]}, color);
  }
  geometry.addLoop(low, color);
  geometry.addLoop(high, color);
}

/// A cuboid's six faces and twelve edges.
void
addCuboid(PlaneGeometry& geometry, const CuboidShape& c, const std::array<std::uint8_t, 3>& color)
{
  auto corner = [&](int i) {
    Eigen::Vector3f p = c.center;
    for (int axis = 0; axis < 3; ++axis)
      p += ((i >> axis) & 1 ? 0.5f : -0.5f) * c.size[axis] * c.axes.row(axis).transpose();
    return p;
  };
  // Corner indices of each face: bit `axis` fixed, the other two bits around the face.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = 1 << ((axis + 1) % 3), v = 1 << ((axis + 2) % 3), base = side << axis;
      const std::vector<Eigen::Vector3f> face = {corner(base), corner(base | u), corner(base | u | v),
                                                 corner(base | v)};
      geometry.addFill(face, color);
      geometry.addLoop(face, color);
    }
}

/// Two actors for all the planes and shapes (edges, floor/ceiling boxes, end circles; translucent fills).
void
addPlaneActors(vtkRenderer* renderer, const std::vector<Plane>& planes, const std::vector<CylinderShape>& cylinders,
               const std::vector<CuboidShape>& cuboids, const RenderOptions& o, VtkErrorObserver* observer)
{
  std::size_t skipped = 0;
  PlaneGeometry geometry;
  for (const auto& c : cylinders)
    addCylinder(geometry, c, labelRgb(kCylinderLabelBase + c.id));
  for (const auto& c : cuboids)
    addCuboid(geometry, c, rgbOf(classColor(c.label)));
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const Plane& plane = planes[k];
    const auto color =
      o.coloring == RenderColoring::plane_class ? rgbOf(classColor(plane.label)) : labelRgb(planeColorLabel(plane, k));
    if (o.draw_planes) {
      std::vector<Eigen::Vector3f> polygon;
      if (o.plane_shape == PlaneShape::outline && plane.outline.size() >= 3) {
        polygon = plane.outline;
      } else {
        const auto corners = plane.rectangleCorners();
        polygon.assign(corners.begin(), corners.end());
      }
      if (allFinite(polygon) && polygonArea(polygon) > 1e-8f)
        geometry.addPolygon(polygon, color);
      else
        ++skipped;
    }
    const bool boxed = plane.label == PlaneClass::floor || plane.label == PlaneClass::ceiling;
    if (o.draw_boxes && boxed && plane.box_min.allFinite() && plane.box_max.allFinite() &&
        (plane.box_min.array() <= plane.box_max.array()).all())
      geometry.addBox(plane.box_min, plane.box_max, color);
  }
  if (geometry.hasLines()) {
    auto lines = makeCellColoredActor(geometry.lines(), observer);
    lines->GetProperty()->SetLineWidth(o.line_width);
    renderer->AddActor(lines);
  }
  if (geometry.hasFills() && o.plane_opacity > 0.0f) {
    auto fills = makeCellColoredActor(geometry.fills(observer), observer);
    fills->GetProperty()->SetOpacity(o.plane_opacity);
    renderer->AddActor(fills);
  }
  if (skipped > 0)
    PCL_WARN("[roomscan::OffscreenRenderer::render] %zu plane(s) with a degenerate or non-finite polygon not drawn\n",
             skipped);
}

/// Renders the scene off screen and copies the picture, top row first. \throws DeviceError
void
readPicture(vtkRenderer* renderer, const DisplayConnection& display, const RenderOptions& o, VtkErrorObserver* observer,
            RgbImage& image)
{
  vtkNew<vtkRenderWindow> window;
  observer->watch(window);
  window->SetDisplayId(display.get());
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0); // no anti-aliasing: pixels depend on the geometry alone
  window->SetSize(o.width, o.height);
  window->AddRenderer(renderer);
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  observer->watch(grab);
  grab->SetInput(window);
  grab->ShouldRerenderOff(); // window->Render() drew it: a second render doubled the rasteriser's work
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* data = grab->GetOutput();
  int dims[3] = {0, 0, 0};
  if (data)
    data->GetDimensions(dims);
  const bool ok = observer->errors.empty() && data && dims[0] == o.width && dims[1] == o.height &&
                  data->GetNumberOfScalarComponents() == 3 && data->GetScalarType() == VTK_UNSIGNED_CHAR;
  const std::string errors = observer->errors;
  window->Finalize();
  if (!ok)
    throw DeviceError("roomscan::OffscreenRenderer::render: VTK could not render a " + std::to_string(o.width) + " x " +
                      std::to_string(o.height) + " picture" + (errors.empty() ? "" : ": " + errors));
  image.width = o.width;
  image.height = o.height;
  image.pixels.resize(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height) * 3);
  const auto* src = static_cast<const std::uint8_t*>(data->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(o.width) * 3;
  for (int y = 0; y < o.height; ++y)
    std::memcpy(image.pixels.data() + y * row, src + static_cast<std::size_t>(o.height - 1 - y) * row, row);
}

} // namespace

void
OffscreenRenderer::render(RgbImage& image) const
{
  const RenderOptions& o = options_;
  o.validate();
  const std::size_t n = cloud_ ? cloud_->size() : 0;
  if (!labels_.empty() && labels_.size() != n)
    throw std::invalid_argument("roomscan::OffscreenRenderer::render: " + std::to_string(labels_.size()) +
                                " labels for a cloud of " + std::to_string(n) + " points; give one per point or none");
  if (!intensities_.empty() && intensities_.size() != n)
    throw std::invalid_argument("roomscan::OffscreenRenderer::render: " + std::to_string(intensities_.size()) +
                                " intensities for a cloud of " + std::to_string(n) +
                                " points; give one per point or none");
  if (o.coloring == RenderColoring::intensity && intensities_.empty())
    throw std::invalid_argument("roomscan::OffscreenRenderer::render: coloring = intensity but no intensities "
                                "were set; use setIntensities() or another colouring");
  const DisplayConnection display; // outlives the window below

  // Finite points, their trimmed bounds (camera) and colour ranges.
  std::vector<std::size_t> valid;
  valid.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (finite((*cloud_)[i]))
      valid.push_back(i);
  const pcl::PointCloud<pcl::PointXYZ> empty;
  const pcl::PointCloud<pcl::PointXYZ>& cloud = cloud_ ? *cloud_ : empty;
  const Framing framing = frame(cloud, valid, intensities_, planes_, o);

  vtkNew<VtkErrorObserver> observer;
  vtkNew<vtkRenderer> renderer;
  observer->watch(renderer);
  renderer->SetBackground(kBackground[0], kBackground[1], kBackground[2]);
  std::map<int, std::uint32_t> class_colors; // a point's label is its plane's id (or index)
  for (std::size_t k = 0; k < planes_.size(); ++k)
    class_colors[planeColorLabel(planes_[k], k)] = classColor(planes_[k].label);
  if (o.draw_points && !valid.empty())
    renderer->AddActor(pointsActor(cloud, valid, labels_, intensities_, framing, class_colors, o, observer));
  addPlaneActors(renderer, planes_, cylinders_, cuboids_, o, observer);
  fitCamera(renderer->GetActiveCamera(), o, framing.fit);
  renderer->ResetCameraClippingRange();
  readPicture(renderer, display, o, observer, image);
}

void
OffscreenRenderer::renderToPNG(const std::string& path) const
{
  RgbImage image;
  render(image);
  savePNG(path, image);
}

} // namespace roomscan

// Xlib last: its macros (None, Status, Success, ...) would clash with VTK and Eigen above.
#include <X11/Xlib.h>

#include <chrono>
#include <thread>

namespace roomscan {

namespace {

void*
openDisplay()
{
  const char* name = std::getenv("DISPLAY");
  if (!name || !*name)
    throw DeviceError("roomscan::OffscreenRenderer: no X display (DISPLAY is not set); this VTK renders through X "
                      "only, so run under a virtual one: xvfb-run -a <command>");
  // A server that is resetting (its last client just left) refuses connections for a moment: retry briefly.
  Display* display = nullptr;
  for (int attempt = 0; attempt < 20 && !display; ++attempt) {
    if (attempt > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    display = XOpenDisplay(name);
  }
  if (!display)
    throw DeviceError(std::string("roomscan::OffscreenRenderer: cannot open X display '") + name +
                      "'; start one or run under a virtual one: xvfb-run -a <command>");
  int opcode = 0, event = 0, error = 0;
  if (!XQueryExtension(display, "GLX", &opcode, &event, &error)) { // VTK would abort() creating its window
    XCloseDisplay(display);
    throw DeviceError(std::string("roomscan::OffscreenRenderer: X display '") + name +
                      "' has no GLX (OpenGL) extension; run under xvfb-run -a <command>, whose Xvfb provides it");
  }
  return display;
}

void
closeDisplay(void* display)
{
  XCloseDisplay(static_cast<Display*>(display));
}

} // namespace

void
OffscreenRenderer::checkDisplay()
{
  closeDisplay(openDisplay());
}

} // namespace roomscan
