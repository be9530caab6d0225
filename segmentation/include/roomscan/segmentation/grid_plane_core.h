// SPDX-License-Identifier: BSD-3-Clause
// The core of grid-based plane extraction (Weingarten et al. 2003, as in Wettach & Berns): plain functions over
// Eigen arrays. Of PCL it uses only types (Plane's pcl::Indices) and the console (PCL_DEBUG); no PCL algorithm.
#pragma once

#include <roomscan/plane.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace roomscan {

/** \brief How a RANSAC hypothesis is scored against the points of its cell. */
enum class RansacScore
{
  distance_sum, ///< the seed paper's: sum of point-to-plane distances of all points (lower is better)
  msac          ///< truncated quadratic: sum of min(dist^2, inlier_distance^2) (Torr & Zisserman's MSAC)
};

/** \brief Which outline polygon a plane carries. */
enum class OutlineType
{
  bbox,  ///< the in-plane bounding rectangle of the inliers (the paper's clipping)
  cells, ///< the boundary of the inliers' occupied in-plane grid cells (largest component)
  hull   ///< the 2D convex hull of the inliers in the plane
};

/** \brief Parameters of grid-based plane extraction. Defaults are the seed paper's Table 1.
  *
  * Every field is described once more, by name, option, unit, range and help, in the table of
  * roomscan/segmentation/grid_plane_params.h, from which validate(), the JSON form, the tool's options and the
  * docs are derived: a new field needs a row there (a test checks that every field has one). */
struct GridPlaneParams
{
  float cell_size = 0.2f;                  ///< edge of the cubic grid cells [m]
  int min_points_per_cell = 10;            ///< cells with fewer points get no plane
  int ransac_iterations = 50;              ///< RANSAC hypotheses per cell (at most)
  float inlier_distance = 0.05f;           ///< RANSAC inlier band and refinement distance [m]
  float merge_angle_deg = 15.0f;           ///< region growing: max angle between normals [deg], in (0, 90)
  float merge_distance = 0.05f;            ///< region growing: max distance of a neighbour's centroid to the plane [m]
  int min_cells = 10;                      ///< regions supported by fewer cells are removed
  RansacScore score = RansacScore::msac;   ///< chosen by measurement (see the README)
  double ransac_confidence = 0.99;         ///< stop a cell's RANSAC early once a better plane is this unlikely
                                           ///< (adaptive termination); 0 = always run ransac_iterations
  bool refine = true;                      ///< re-assign points of region and bordering cells to the nearest plane
  int refine_passes = 2;                   ///< refinement passes; between two, every region plane is refitted from
                                           ///< its points that no other region's plane claims too, in [1, 8]
  bool visibility_merge = true;            ///< merge coplanar regions whose gap is hidden from the sensor
  float max_merge_gap = 3.0f;              ///< coplanar regions farther apart than this are never merged [m]
  float see_through_ratio = 0.2f;          ///< keep coplanar regions apart when at least this share of the rays
                                           ///< crossing their gap ended behind the plane
  float recess_depth = 0.3f;               ///< rays ending less than this behind the plane (along its normal, and
                                           ///< less than twice this along the ray) saw a recess of the same
                                           ///< surface (a door in a wall, a niche), not through a gap [m]
  float bent_merge_angle_deg = 4.0f;       ///< coplanar also: two regions of min_cells cells or more whose planes
                                           ///< are less than this apart and meet within merge_distance of each
                                           ///< other halfway between their centroids (one surface that the
                                           ///< scanner's calibration bent: a rotating scanner's ceiling in parts a
                                           ///< few degrees apart) [deg], in [0, 15]; 0 = off
  float adaptive_noise_factor = 3.0f;      ///< widen inlier_distance to this many times the measured range
                                           ///< noise sigma when that is larger (the merge angle by the square root,
                                           ///< up to 30 deg and never below its value; merge_distance, compared with
                                           ///< centroids, stays); 0 = off
  float fit_noise_factor = 2.0f;           ///< cell planes are refitted from the points within this many times the
                                           ///< measured range noise sigma of them (at most inlier_distance), so that
                                           ///< the edges of adjacent surfaces do not tilt them; 0 = off
  float min_plane_gain = 3.0f;             ///< between two refinement passes, a region whose plane brings its points
                                           ///< less than this many measured noise variances closer each (squared
                                           ///< distance, against each point's next plane, truncated at
                                           ///< inlier_distance) is no surface: it joins the coplanar region that
                                           ///< holds its points, or is dropped; 0 = off
  bool fit_narrow_cells = true;            ///< a cell whose points spread too little across their major axis for a
                                           ///< plane (one scan line, or where the scan lines converge) takes the
                                           ///< plane that it and its 26 neighbours define, when that holds most of
                                           ///< its points
  float ray_noise_factor = 3.0f;           ///< a plane keeps a point only if it lies within this many times the
                                           ///< measured range noise sigma, projected on the plane's normal
                                           ///< (|cos| of the angle between ray and normal), plus ray_noise_floor
                                           ///< of it: range noise moves points along their rays, so a plane seen
                                           ///< at grazing incidence is thin and points farther off it lie on
                                           ///< another surface (the front face of a slab); 0 = off
  float ray_noise_floor = 0.002f;          ///< the part of that bound that does not shrink with the incidence
                                           ///< (the plane's own error, surfaces that are not quite flat); the
                                           ///< bound comes down to it over the refit passes, from half the
                                           ///< trimming threshold [m]
  bool depth_quantization = true;          ///< look for a depth camera's quantization (depths on discrete levels
                                           ///< spaced as depth^2: a lattice of 1 / depth) and, where the points
                                           ///< show it, join the slabs, one level each, that it cuts an oblique
                                           ///< surface into; data without it (a laser scanner's) is not touched
  OutlineType outline = OutlineType::bbox; ///< outline polygon stored in Plane::outline
  std::uint64_t seed = 0;                  ///< seed of the per-cell random streams
  int threads = 1;                         ///< worker threads (0 = all cores); the result does not depend on it

  /** \brief \throws std::invalid_argument naming the field, the value and the valid range. */
  void validate() const;
};

/** \brief Wall time per stage [ms]. */
struct GridPlaneTiming
{
  double grid = 0, ransac = 0, grow = 0, refine = 0, merge = 0, planes = 0, total = 0;
};

/** \brief Statistics of one extraction. */
struct GridPlaneStats
{
  std::size_t points = 0;              ///< finite input points used (the out_of_range_points are not)
  std::size_t out_of_range_points = 0; ///< finite points ignored: farther than gridReach(cell_size) from the
                                       ///< cloud's robust centre along an axis (absurd coordinates)
  std::size_t cells = 0;               ///< occupied grid cells
  std::size_t planar_cells = 0;        ///< cells that got a plane
  std::size_t regions = 0;             ///< regions after growing (before removal of small ones)
  std::size_t visibility_merges = 0;   ///< coplanar region pairs merged because their gap was hidden
  std::size_t kept_apart = 0;          ///< coplanar region pairs kept apart because the sensor saw through the gap
  std::size_t weak_regions = 0;        ///< regions removed by the refinement (see GridPlaneParams::min_plane_gain)
  float noise_sigma = 0;               ///< measured range noise sigma of the sensor (along the rays) [m]
  float inlier_distance = 0;           ///< inlier distance used (widened to the noise, see adaptive_noise_factor;
                                       ///< the widest used: a depth camera's joined slabs keep theirs within two
                                       ///< depth levels, see depth_quantization) [m]
  float merge_distance = 0;            ///< merge distance used [m]
  float merge_angle_deg = 0;           ///< merge angle used [deg]
  int depth_axis = -1;                 ///< the depth camera's depth axis (0, 1, 2: x, y, z) when its quantization
                                       ///< was found (see GridPlaneParams::depth_quantization), else -1
  float depth_step = 0;                ///< the lattice step of 1 / depth found: levels at depth z lie
                                       ///< depth_step * z^2 apart [1/m]; 0 when none was found
  std::size_t slab_merges = 0;         ///< planes of one depth level each joined to a neighbouring level's
};

/** \brief Buffers of extractGridPlanes that can be kept between calls. Fresh memory costs a page fault per 4 KiB
  * on first touch (on a VM that is most of the time of one sweep); a workspace reused for the next sweep keeps
  * its capacity. Not to be shared by concurrent calls. */
struct GridPlaneWorkspace
{
  std::vector<int> cell_of; ///< cell, then position in cell order, then label of every point
};

/** \brief How far [m] from a cloud's robust centre (the per-axis median of a sample of its finite points) a point
  * may lie along any axis to be keyed by a grid of this cell size: a quarter of the key range of 2^21 cells less a
  * margin (about 5 km at 1 cm, 105 km at the default 20 cm). GridPlaneSegmentation ignores the finite points
  * beyond it (GridPlaneStats::out_of_range_points), so that a few absurd points cannot move the grid's frame
  * away from all others. */
float gridReach(float cell_size);

namespace detail {
/** \brief The per-axis median of points (of an even count the upper one); zero for none. points is reordered. */
Eigen::Vector3f medianPoint(std::vector<Eigen::Vector3f>& points);

/** \brief The points GridPlaneSegmentation keeps, within gridReach(cell_size) of the robust centre. */
struct CentreReach
{
  Eigen::Vector3f lo, hi;          ///< the box of the points kept (within reach of the centre, inclusive) [m]
  std::vector<int> streams_beyond; ///< the streams whose points leave it, ascending
};

/** \brief The box within reach of the per-axis median of the samples of all streams (see gridReach), and the
  * streams whose bounds [lows[j], highs[j]] leave it. The samples are reordered. */
CentreReach centreReach(std::vector<std::vector<Eigen::Vector3f>>& samples, const std::vector<Eigen::Vector3f>& lows,
                        const std::vector<Eigen::Vector3f>& highs, float cell_size);

/** \brief The k-th smallest of v (0-based: the value std::nth_element would put at v.begin() + k; k < v.size()).
  * v is overwritten; scratch is resized to v's size. */
float kthSmallest(std::vector<float>& v, std::size_t k, std::vector<float>& scratch);

/** \brief Maps the pages of the buffer [data, data + bytes) in one call (Linux' MADV_POPULATE_WRITE; elsewhere
  * nothing). Fresh memory otherwise costs a page fault per 4 KiB when first written, about 4 us each on a VM; one
  * call maps it in about 60 % of that time. Only whole pages inside the buffer are touched; errors are ignored. */
void populatePages(void* data, std::size_t bytes);

/** \brief Gives v room for at least n elements; fresh room is mapped at once (populatePages). The elements v held
  * are dropped when it has to grow. */
template<typename Vector>
void
reserveMapped(Vector& v, std::size_t n)
{
  if (v.capacity() >= n)
    return;
  Vector().swap(v); // (the old buffer goes first: the peak stays one buffer)
  v.reserve(n);
  populatePages(v.data(), n * sizeof(*v.data()));
}
} // namespace detail

/** \brief The occupied cubic cells of a regular grid (edge cell_size, a corner at the origin of the relative frame),
  * numbered in the order in which points first fall into them.
  *
  * The points come in one or more streams (consecutive parts of the cloud, which may be keyed concurrently, one
  * thread per stream): give every point of stream j once, in order and in batches, to assign(j, ...). Then
  * order() turns each point's cell into its position in cell order: the cells one after another, the points of a
  * cell in the order of the streams and within each in the order given, the points outside the key range at the
  * end. The numbering and the positions do not depend on how many streams there are. The caller moves its points
  * there (one scattered write each), and extractGridPlanes takes them in that order. */
class GridCells
{
public:
  /** \param[in] streams how many parts the points come in (>= 1) */
  GridCells(float cell_size, std::size_t expected_points, int streams = 1);
  ~GridCells();
  GridCells(const GridCells&) = delete;
  GridCells& operator=(const GridCells&) = delete;

  /** \brief The cells of the next n points (relative coordinates) of stream j, into cell[0, n) (numbers of that
    * stream's own until order(); -1 for a point farther than 2^20 cells from the origin, or not finite). Streams
    * may be fed concurrently, each by one thread. */
  void assign(int stream, const Eigen::Vector3f* points, int n, int* cell);
  /** \brief Replaces the cell of every point by its position in cell order. cell holds the points of all streams,
    * stream j at [begin[j], begin[j + 1]) (begin has streams + 1 entries); threads work on the streams. */
  void order(int* cell, const std::vector<int>& begin, int threads = 1);

  int size() const { return static_cast<int>(keys_.size()); }
  float cellSize() const { return cell_size_; }
  /** \brief Key of every cell (its integer coordinates, packed). */
  const std::vector<std::uint64_t>& keys() const { return keys_; }
  /** \brief After order(): cell c holds positions [start[c], start[c + 1]); start[size()] is where the points outside
    * the key range begin. */
  const std::vector<int>& start() const { return start_; }

private:
  struct Stream;
  float cell_size_;
  std::vector<std::unique_ptr<Stream>> streams_;
  std::vector<std::uint64_t> keys_;
  std::vector<int> start_;
  bool ordered_ = false;
};

/** \brief Extracts planes from points given relative to a reference point (centre large coordinates first).
  * \param[in] points finite points, relative coordinates [m], in the cell order of grid (see GridCells)
  * \param[in] grid the cells of points, ordered
  * \param[in] viewpoint the sensor origin in the same relative coordinates (normals are oriented towards it)
  * \param[in] params validated parameters (their cell_size is replaced by the grid's)
  * \param[out] planes planes in the relative frame, sorted by inlier count, descending; inliers are positions into
  *   points, in no particular order
  * \param[in,out] workspace buffers reused between calls (null: allocated for this call)
  */
void extractGridPlanes(const std::vector<Eigen::Vector3f>& points, const GridCells& grid,
                       const Eigen::Vector3f& viewpoint, const GridPlaneParams& params, std::vector<Plane>& planes,
                       GridPlaneTiming* timing = nullptr, GridPlaneStats* stats = nullptr,
                       GridPlaneWorkspace* workspace = nullptr);

/** \brief Sets the inliers of every plane l to the indices i in [0, n) with label[i] == l, ascending (label -1: none;
  * every other label must be below planes.size()); in parallel, with the same result at any thread count. */
void collectInliers(const int* label, std::size_t n, std::vector<Plane>& planes, int threads = 1);

/** \brief Names for the enums as used on the command line and in JSON. */
std::string toString(RansacScore s);
std::string toString(OutlineType o);
/** \throws std::invalid_argument */
OutlineType outlineTypeFromString(const std::string& s);
/** \brief distance_sum or msac. \throws std::invalid_argument naming the valid names */
RansacScore ransacScoreFromString(const std::string& s);

} // namespace roomscan
