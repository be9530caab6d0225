// SPDX-License-Identifier: BSD-3-Clause
// GridPlaneParams described once: the table of its fields, and validation, text, JSON and Markdown derived from it.
#include <roomscan/segmentation/grid_plane_params.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace roomscan {

namespace {

using P = GridPlaneParams;

// --- enum names: one list per enum, from which toString, *FromString and the choices come -----------------

template<typename E>
using EnumNames = std::vector<std::pair<E, const char*>>;

const EnumNames<RansacScore>&
enumNames(RansacScore)
{
  static const EnumNames<RansacScore> names = {{RansacScore::distance_sum, "distance_sum"},
                                               {RansacScore::msac, "msac"}};
  return names;
}

const EnumNames<OutlineType>&
enumNames(OutlineType)
{
  static const EnumNames<OutlineType> names = {
    {OutlineType::bbox, "bbox"}, {OutlineType::cells, "cells"}, {OutlineType::hull, "hull"}};
  return names;
}

/** The name of e, or null when e is none of the enum's values. */
template<typename E>
const char*
nameOf(E e)
{
  for (const auto& [value, name] : enumNames(e))
    if (value == e)
      return name;
  return nullptr;
}

template<typename E>
std::vector<std::string>
choicesOf()
{
  std::vector<std::string> out;
  for (const auto& entry : enumNames(E{}))
    out.emplace_back(entry.second);
  return out;
}

std::string
joined(const std::vector<std::string>& words, const char* separator = ", ")
{
  std::string out;
  for (const auto& w : words)
    out += (out.empty() ? "" : separator) + w;
  return out;
}

template<typename E>
E
enumFromString(const std::string& s, const char* function, const char* what)
{
  for (const auto& [value, name] : enumNames(E{}))
    if (s == name)
      return value;
  throw std::invalid_argument(std::string("roomscan::") + function + ": " + what + " '" + s +
                              "' is unknown (valid: " + joined(choicesOf<E>()) + ")");
}

// --- the table ---------------------------------------------------------------------------------------------

constexpr double kInf = std::numeric_limits<double>::infinity();

ParamRange
greater(double v)
{
  return {v, true, kInf, false};
}

ParamRange
atLeast(double v)
{
  return {v, false, kInf, false};
}

ParamRange
within(char open, double lower, double upper, char close)
{
  return {lower, open == '(', upper, close == ')'};
}

template<typename T>
GridPlaneParamInfo
field(T P::*member, const char* name, const char* option, const char* unit, ParamRange range, const char* note,
      const char* help)
{
  GridPlaneParamInfo f{name, option, unit, range, note, help, member, {}};
  if constexpr (std::is_enum_v<T>)
    f.choices = choicesOf<T>();
  return f;
}

std::vector<GridPlaneParamInfo>
makeTable()
{
  const ParamRange any;
  // clang-format off
  return {
    field(&P::cell_size, "cell_size", "cell-size", "m", greater(0), "",
          "Edge of the cubic grid cells"),
    field(&P::min_points_per_cell, "min_points_per_cell", "min-points", "", atLeast(3), "",
          "Points a cell needs for a plane"),
    field(&P::ransac_iterations, "ransac_iterations", "iterations", "", atLeast(1), "",
          "RANSAC hypotheses per cell (at most)"),
    field(&P::inlier_distance, "inlier_distance", "inlier-distance", "m", greater(0), "",
          "RANSAC inlier band and refinement distance"),
    field(&P::merge_angle_deg, "merge_angle_deg", "merge-angle", "deg", within('(', 0, 90, ')'), "",
          "Region growing: max angle between normals"),
    field(&P::merge_distance, "merge_distance", "merge-distance", "m", greater(0), "",
          "Region growing: max distance of a neighbour's centroid to the plane"),
    field(&P::min_cells, "min_cells", "min-cells", "", atLeast(1), "",
          "Regions supported by fewer cells are removed"),
    field(&P::score, "score", "score", "", any, "",
          "How RANSAC scores a hypothesis: msac truncates the squared distances, distance_sum is the paper's"),
    field(&P::ransac_confidence, "ransac_confidence", "confidence", "", within('[', 0, 1, ')'),
          "0 = run all iterations",
          "Adaptive termination: stop a cell's RANSAC once a better plane is this unlikely"),
    field(&P::refine, "refine", "refine", "", any, "",
          "Re-assign the points of region and bordering cells to the nearest plane"),
    field(&P::refine_passes, "refine_passes", "refine-passes", "", within('[', 1, 8, ']'), "",
          "Refinement passes (region planes refitted from their unambiguous points in between)"),
    field(&P::visibility_merge, "visibility_merge", "visibility-merge", "", any, "",
          "Merge coplanar regions whose gap is hidden from the sensor"),
    field(&P::max_merge_gap, "max_merge_gap", "max-merge-gap", "m", atLeast(0), "",
          "Coplanar regions farther apart than this are never merged"),
    field(&P::see_through_ratio, "see_through_ratio", "see-through-ratio", "", within('(', 0, 1, ']'), "",
          "Keep coplanar regions apart when at least this share of the rays crossing their gap ended behind the "
          "plane"),
    field(&P::recess_depth, "recess_depth", "recess-depth", "m", atLeast(0), "",
          "Visibility merge: a gap seen into less deep than this is a recess of the surface"),
    field(&P::bent_merge_angle_deg, "bent_merge_angle_deg", "bent-merge-angle", "deg", within('[', 0, 15, ']'),
          "0 = off",
          "Coplanar also: large regions less than this apart whose planes meet within the merge distance"),
    field(&P::adaptive_noise_factor, "adaptive_noise_factor", "adaptive-noise", "", atLeast(0), "0 = off",
          "Widen the inlier distance to this many times the measured range noise sigma"),
    field(&P::fit_noise_factor, "fit_noise_factor", "fit-noise", "", atLeast(0), "0 = off",
          "Refit cell planes from the points within this many measured noise sigmas of them"),
    field(&P::min_plane_gain, "min_plane_gain", "min-plane-gain", "", atLeast(0), "0 = off",
          "Remove regions whose plane brings its points less than this many noise variances closer"),
    field(&P::fit_narrow_cells, "fit_narrow_cells", "narrow-fit", "", any, "",
          "Fit too narrow cells with the plane of their 26 neighbours' points"),
    field(&P::ray_noise_factor, "ray_noise_factor", "ray-noise", "", atLeast(0), "0 = off",
          "A plane keeps only points within this many noise sigmas along the ray, projected on its normal, "
          "plus ray_noise_floor"),
    field(&P::ray_noise_floor, "ray_noise_floor", "ray-noise-floor", "m", atLeast(0), "",
          "Incidence-independent part of the ray-noise bound"),
    field(&P::depth_quantization, "depth_quantization", "depth-quantization", "", any, "",
          "Detect a depth camera's depth levels (spaced as depth^2) and join the slabs they cut a surface into"),
    field(&P::outline, "outline", "outline", "", any, "",
          "Outline polygon stored with each plane"),
    field(&P::seed, "seed", "seed", "", any, "",
          "Seed of the per-cell random streams"),
    field(&P::threads, "threads", "threads", "", atLeast(0), "0 = all cores",
          "Worker threads; the result does not depend on their number"),
  };
  // clang-format on
}

// --- helpers over the field types ----------------------------------------------------------------------------

template<typename T>
constexpr bool kIsNumber = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

std::string
number(double v)
{
  std::ostringstream s;
  s << v;
  return s.str();
}

/** Shortest text that reads back as the same value. */
template<typename T>
std::string
shortest(T v)
{
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

template<typename T>
T
parseNumber(const std::string& text, const GridPlaneParamInfo& f)
{
  const char* end = text.data() + text.size();
  T v{};
  bool ok = !text.empty();
  if constexpr (std::is_floating_point_v<T>) { // strtod's forms (inf, 1e-3, leading +), as the command line's
    char* stop = nullptr;
    errno = 0;
    v = std::is_same_v<T, float> ? std::strtof(text.c_str(), &stop) : std::strtod(text.c_str(), &stop);
    ok = ok && stop == end && errno != ERANGE;
  } else {
    const auto r = std::from_chars(text.data(), end, v);
    ok = ok && r.ptr == end && r.ec == std::errc{};
  }
  if (!ok)
    throw std::invalid_argument(std::string("roomscan::setFromText: '") + text + "' is no value of " + f.name +
                                (std::is_floating_point_v<T> ? " (a number)" : " (an integer in range)"));
  return v;
}

[[noreturn]] void
invalid(const GridPlaneParamInfo& f, const std::string& value)
{
  throw std::invalid_argument("roomscan::GridPlaneSegmentation::Params::" + std::string(f.name) + " = " + value +
                              " is invalid: " + f.validText());
}

[[noreturn]] void
badJson(const GridPlaneParamInfo& f, const nlohmann::json& v, const char* expected)
{
  throw std::invalid_argument(std::string("roomscan::gridPlaneParamsFromJson: \"") + f.name + "\" must be " + expected +
                              ", got " + v.dump());
}

} // namespace

// --- ParamRange ----------------------------------------------------------------------------------------------

bool
ParamRange::contains(double v) const
{
  if (!std::isfinite(v))
    return false;
  const bool above = lower_open ? v > lower : v >= lower;
  const bool below = upper_open ? v < upper : v <= upper;
  return above && below;
}

bool
ParamRange::unbounded() const
{
  return std::isinf(lower) && std::isinf(upper);
}

std::string
ParamRange::text() const
{
  const bool has_lower = std::isfinite(lower), has_upper = std::isfinite(upper);
  if (has_lower && has_upper)
    return (lower_open ? "(" : "[") + number(lower) + ", " + number(upper) + (upper_open ? ")" : "]");
  if (has_lower)
    return (lower_open ? "> " : ">= ") + number(lower);
  if (has_upper)
    return (upper_open ? "< " : "<= ") + number(upper);
  return "any";
}

// --- GridPlaneParamInfo --------------------------------------------------------------------------------------

std::string
GridPlaneParamInfo::validText() const
{
  std::string out;
  if (!choices.empty())
    out = "must be one of " + joined(choices);
  else if (std::holds_alternative<bool P::*>(member))
    out = "must be true or false";
  else if (range.unbounded())
    out = "may be any finite value";
  else
    out = std::string(std::isfinite(range.lower) && std::isfinite(range.upper) ? "must lie in " : "must be ") +
          range.text() + (*unit ? std::string(" ") + unit : "");
  return *note ? out + " (" + note + ")" : out;
}

const std::vector<GridPlaneParamInfo>&
gridPlaneParamTable()
{
  static const std::vector<GridPlaneParamInfo> table = makeTable();
  return table;
}

const GridPlaneParamInfo*
findGridPlaneParam(const std::string& name)
{
  for (const auto& f : gridPlaneParamTable())
    if (name == f.name)
      return &f;
  return nullptr;
}

// --- validation ----------------------------------------------------------------------------------------------

void
GridPlaneParams::validate() const
{
  for (const auto& f : gridPlaneParamTable())
    std::visit(
      [&](auto member) {
        const auto value = this->*member;
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_enum_v<T>) {
          if (!nameOf(value))
            invalid(f, std::to_string(static_cast<int>(value)));
        } else if constexpr (kIsNumber<T>) {
          if (!f.range.contains(static_cast<double>(value)))
            invalid(f, number(static_cast<double>(value)));
        }
      },
      f.member);
}

// --- text ----------------------------------------------------------------------------------------------------

std::string
valueText(const GridPlaneParams& params, const GridPlaneParamInfo& f)
{
  return std::visit(
    [&](auto member) -> std::string {
      const auto value = params.*member;
      using T = std::decay_t<decltype(value)>;
      if constexpr (std::is_enum_v<T>)
        return toString(value);
      else if constexpr (std::is_same_v<T, bool>)
        return value ? "true" : "false";
      else
        return shortest(value);
    },
    f.member);
}

void
setFromText(GridPlaneParams& params, const GridPlaneParamInfo& f, const std::string& text)
{
  std::visit(
    [&](auto member) {
      using T = std::remove_reference_t<decltype(params.*member)>;
      if constexpr (std::is_same_v<T, RansacScore>)
        params.*member = ransacScoreFromString(text);
      else if constexpr (std::is_same_v<T, OutlineType>)
        params.*member = outlineTypeFromString(text);
      else if constexpr (std::is_same_v<T, bool>) {
        if (text != "true" && text != "false")
          throw std::invalid_argument(std::string("roomscan::setFromText: '") + text + "' is no value of " + f.name +
                                      " (true or false)");
        params.*member = text == "true";
      } else
        params.*member = parseNumber<T>(text, f);
    },
    f.member);
}

std::string
toString(RansacScore s)
{
  const char* name = nameOf(s);
  return name ? name : std::to_string(static_cast<int>(s));
}

std::string
toString(OutlineType o)
{
  const char* name = nameOf(o);
  return name ? name : std::to_string(static_cast<int>(o));
}

RansacScore
ransacScoreFromString(const std::string& s)
{
  return enumFromString<RansacScore>(s, "ransacScoreFromString", "score");
}

OutlineType
outlineTypeFromString(const std::string& s)
{
  return enumFromString<OutlineType>(s, "outlineTypeFromString", "outline");
}

// --- JSON ----------------------------------------------------------------------------------------------------

nlohmann::json
toJson(const GridPlaneParams& params)
{
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : gridPlaneParamTable())
    std::visit(
      [&](auto member) {
        const auto value = params.*member;
        if constexpr (std::is_enum_v<std::decay_t<decltype(value)>>)
          j[f.name] = toString(value);
        else
          j[f.name] = value;
      },
      f.member);
  return j;
}

GridPlaneParams
gridPlaneParamsFromJson(const nlohmann::json& j, const GridPlaneParams& base)
{
  if (!j.is_object())
    throw std::invalid_argument("roomscan::gridPlaneParamsFromJson: the parameters must be an object, got " + j.dump());
  GridPlaneParams params = base;
  for (const auto& [key, v] : j.items()) {
    const GridPlaneParamInfo* f = findGridPlaneParam(key);
    if (!f)
      throw std::invalid_argument("roomscan::gridPlaneParamsFromJson: \"" + key + "\" is no parameter");
    std::visit(
      [&](auto member) {
        using T = std::remove_reference_t<decltype(params.*member)>;
        if constexpr (std::is_enum_v<T>) {
          if (!v.is_string())
            badJson(*f, v, ("one of " + joined(f->choices)).c_str());
          setFromText(params, *f, v.template get<std::string>());
        } else if constexpr (std::is_same_v<T, bool>) {
          if (!v.is_boolean())
            badJson(*f, v, "true or false");
          params.*member = v.template get<bool>();
        } else if constexpr (std::is_floating_point_v<T>) {
          if (!v.is_number())
            badJson(*f, v, "a number");
          params.*member = static_cast<T>(v.template get<double>());
        } else if constexpr (std::is_unsigned_v<T>) {
          if (!v.is_number_unsigned())
            badJson(*f, v, "an integer >= 0");
          params.*member = v.template get<T>();
        } else {
          if (!v.is_number_integer() || v.template get<std::int64_t>() < std::numeric_limits<T>::min() ||
              v.template get<std::int64_t>() > std::numeric_limits<T>::max())
            badJson(*f, v, "an integer");
          params.*member = static_cast<T>(v.template get<std::int64_t>());
        }
      },
      f->member);
  }
  params.validate();
  return params;
}

// --- Markdown ------------------------------------------------------------------------------------------------

std::string
gridPlaneParamsMarkdown()
{
  const GridPlaneParams defaults;
  std::ostringstream s;
  s << "| parameter | option | default | unit | valid | meaning |\n";
  s << "|---|---|---:|---|---|---|\n";
  for (const auto& f : gridPlaneParamTable()) {
    const bool is_bool = std::holds_alternative<bool P::*>(f.member);
    std::string valid = !f.choices.empty() ? joined(f.choices) : is_bool ? "true, false" : f.range.text();
    if (*f.note)
      valid += std::string(" (") + f.note + ")";
    s << "| `" << f.name << "` | `--" << f.option << "`";
    if (is_bool)
      s << ", `--no-" << f.option << "`";
    s << " | " << valueText(defaults, f) << " | " << f.unit << " | " << valid << " | " << f.help << " |\n";
  }
  return s.str();
}

} // namespace roomscan
