// SPDX-License-Identifier: BSD-3-Clause
// GridPlaneParams described once: the table covers every field once, in order, and validate(), text, JSON,
// Markdown and the setters of GridPlaneSegmentation agree with it.
#include <roomscan/segmentation/grid_plane_params.h>
#include <roomscan/segmentation/grid_plane_segmentation.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <pcl/point_types.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace {

using roomscan::GridPlaneParamInfo;
using roomscan::GridPlaneParams;
using roomscan::gridPlaneParamTable;

/** Address of field f in p. */
const void*
addressOf(const GridPlaneParams& p, const GridPlaneParamInfo& f)
{
  return std::visit([&](auto member) -> const void* { return &(p.*member); }, f.member);
}

/** The invalid values of a field: NaN and infinity for floating fields, and just beyond each finite end of its
  * range. */
std::vector<std::string>
invalidTexts(const GridPlaneParamInfo& f)
{
  std::vector<std::string> out;
  const bool floating = std::holds_alternative<float GridPlaneParams::*>(f.member) ||
                        std::holds_alternative<double GridPlaneParams::*>(f.member);
  const auto text = [&](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (floating) { // no field takes NaN or an infinity
    out.push_back("nan");
    out.push_back("inf");
  }
  if (std::isfinite(f.range.lower))
    out.push_back(text(f.range.lower_open ? f.range.lower : (floating ? f.range.lower - 1e-3 : f.range.lower - 1)));
  if (std::isfinite(f.range.upper))
    out.push_back(text(f.range.upper_open ? f.range.upper : (floating ? f.range.upper + 1e-3 : f.range.upper + 1)));
  return out;
}

/** A valid value of field f other than its default, as text. */
std::string
otherValidText(const GridPlaneParamInfo& f)
{
  const GridPlaneParams defaults;
  const std::string d = roomscan::valueText(defaults, f);
  if (!f.choices.empty())
    return f.choices[0] == d ? f.choices[1] : f.choices[0];
  if (std::holds_alternative<bool GridPlaneParams::*>(f.member))
    return d == "true" ? "false" : "true";
  // Inside the range, away from the default: the middle of a bounded range, else above the default.
  const bool integer = std::holds_alternative<int GridPlaneParams::*>(f.member) ||
                       std::holds_alternative<std::uint64_t GridPlaneParams::*>(f.member);
  const double def = std::stod(d);
  double v = def + 2;
  if (std::isfinite(f.range.lower) && std::isfinite(f.range.upper)) {
    v = 0.5 * (f.range.lower + f.range.upper);
    if (integer)
      v = std::floor(v);
  }
  std::ostringstream s;
  s << v;
  return s.str();
}

} // namespace

TEST(GridPlaneParams, TableHoldsEveryFieldOnceInTheStructsOrder)
{
  GridPlaneParams p;
  // A structured binding of exactly 26 names compiles only while the struct has 26 fields: a new field breaks
  // this test until it has a row in the table (and a name here).
  auto& [cell_size, min_points_per_cell, ransac_iterations, inlier_distance, merge_angle_deg, merge_distance, min_cells,
         score, ransac_confidence, refine, refine_passes, visibility_merge, max_merge_gap, see_through_ratio,
         recess_depth, bent_merge_angle_deg, adaptive_noise_factor, fit_noise_factor, min_plane_gain, fit_narrow_cells,
         ray_noise_factor, ray_noise_floor, depth_quantization, outline, seed, threads] = p;
  const std::vector<const void*> fields = {&cell_size,
                                           &min_points_per_cell,
                                           &ransac_iterations,
                                           &inlier_distance,
                                           &merge_angle_deg,
                                           &merge_distance,
                                           &min_cells,
                                           &score,
                                           &ransac_confidence,
                                           &refine,
                                           &refine_passes,
                                           &visibility_merge,
                                           &max_merge_gap,
                                           &see_through_ratio,
                                           &recess_depth,
                                           &bent_merge_angle_deg,
                                           &adaptive_noise_factor,
                                           &fit_noise_factor,
                                           &min_plane_gain,
                                           &fit_narrow_cells,
                                           &ray_noise_factor,
                                           &ray_noise_floor,
                                           &depth_quantization,
                                           &outline,
                                           &seed,
                                           &threads};
  const auto& table = gridPlaneParamTable();
  ASSERT_EQ(table.size(), fields.size());
  std::set<std::string> names, options;
  for (std::size_t i = 0; i < table.size(); ++i) {
    SCOPED_TRACE(table[i].name);
    EXPECT_EQ(addressOf(p, table[i]), fields[i]); // row i is field i
    EXPECT_TRUE(names.insert(table[i].name).second) << "name twice";
    EXPECT_TRUE(options.insert(table[i].option).second) << "option twice";
    EXPECT_NE(std::string(table[i].help), "");
    EXPECT_EQ(roomscan::findGridPlaneParam(table[i].name), &table[i]);
  }
  EXPECT_EQ(roomscan::findGridPlaneParam("no_such_field"), nullptr);
  // Names are those of the struct (as in JSON); a few spot checks of the binding above.
  EXPECT_EQ(table[3].name, std::string("inlier_distance"));
  EXPECT_EQ(table[25].name, std::string("threads"));
}

TEST(GridPlaneParams, DefaultsAreTheStructsInitializers)
{
  // The table holds no defaults of its own: what it shows is GridPlaneParams{}, and reads back bit for bit.
  const GridPlaneParams d;
  for (const auto& f : gridPlaneParamTable()) {
    SCOPED_TRACE(f.name);
    GridPlaneParams q;
    std::visit([&](auto member) { q.*member = {}; }, f.member); // zero, so that reading the text must set it
    roomscan::setFromText(q, f, roomscan::valueText(d, f));
    std::visit([&](auto member) { EXPECT_TRUE(q.*member == d.*member); }, f.member);
  }
  // Shortest text that reads back: floats as written in the struct, not as their double expansion.
  const auto shown = [&](const char* name) { return roomscan::valueText(d, *roomscan::findGridPlaneParam(name)); };
  EXPECT_EQ(shown("cell_size"), "0.2");
  EXPECT_EQ(shown("ray_noise_floor"), "0.002");
  EXPECT_EQ(shown("ransac_confidence"), "0.99");
  EXPECT_EQ(shown("min_cells"), "10");
  EXPECT_EQ(shown("score"), "msac");
  EXPECT_EQ(shown("refine"), "true");
  EXPECT_EQ(shown("seed"), "0");
  EXPECT_NO_THROW(d.validate());
}

TEST(GridPlaneParams, EveryOutOfRangeValueIsRejectedNamingTheField)
{
  std::size_t checked = 0;
  for (const auto& f : gridPlaneParamTable()) {
    for (const std::string& text : invalidTexts(f)) {
      SCOPED_TRACE(std::string(f.name) + " = " + text);
      GridPlaneParams p;
      roomscan::setFromText(p, f, text);
      try {
        p.validate();
        ADD_FAILURE() << "accepted";
      } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.find("roomscan::GridPlaneSegmentation::Params::" + std::string(f.name) + " = "), 0u) << what;
        EXPECT_NE(what.find(" is invalid: " + f.validText()), std::string::npos) << what;
      }
      ++checked;
    }
    // A valid value other than the default passes.
    GridPlaneParams p;
    roomscan::setFromText(p, f, otherValidText(f));
    EXPECT_NO_THROW(p.validate()) << f.name << " = " << otherValidText(f);
  }
  EXPECT_EQ(checked, 52u); // 24 ends of 19 bounded ranges, NaN and infinity for each of 14 floating fields
  // Enums out of their range, and the messages as they read.
  GridPlaneParams p;
  p.score = static_cast<roomscan::RansacScore>(7);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.outline = static_cast<roomscan::OutlineType>(-1);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.merge_angle_deg = 90;
  try {
    p.validate();
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "roomscan::GridPlaneSegmentation::Params::merge_angle_deg = 90 is invalid: must lie in (0, 90) deg");
  }
  p = {};
  p.threads = -2;
  try {
    p.validate();
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "roomscan::GridPlaneSegmentation::Params::threads = -2 is invalid: must be >= 0 (0 = all cores)");
  }
}

TEST(GridPlaneParams, RangesAsText)
{
  EXPECT_EQ(roomscan::findGridPlaneParam("cell_size")->validText(), "must be > 0 m");
  EXPECT_EQ(roomscan::findGridPlaneParam("min_points_per_cell")->validText(), "must be >= 3");
  EXPECT_EQ(roomscan::findGridPlaneParam("refine_passes")->validText(), "must lie in [1, 8]");
  EXPECT_EQ(roomscan::findGridPlaneParam("see_through_ratio")->validText(), "must lie in (0, 1]");
  EXPECT_EQ(roomscan::findGridPlaneParam("fit_noise_factor")->validText(), "must be >= 0 (0 = off)");
  EXPECT_EQ(roomscan::findGridPlaneParam("outline")->validText(), "must be one of bbox, cells, hull");
  EXPECT_TRUE(roomscan::findGridPlaneParam("seed")->range.unbounded());
  const roomscan::ParamRange half_open{0, false, 1, true};
  EXPECT_TRUE(half_open.contains(0));
  EXPECT_FALSE(half_open.contains(1));
  EXPECT_FALSE(half_open.contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(roomscan::ParamRange{}.contains(std::numeric_limits<double>::infinity()));
}

TEST(GridPlaneParams, JsonRoundTrip)
{
  GridPlaneParams p;
  const GridPlaneParams d;
  for (const auto& f : gridPlaneParamTable())
    roomscan::setFromText(p, f, otherValidText(f));
  p.seed = 0xFEDCBA9876543210ULL; // beyond 2^63: JSON keeps it unsigned
  p.cell_size = 0.1f + 1e-7f;     // not a short decimal: the float must come back bit for bit
  const nlohmann::json j = roomscan::toJson(p);
  ASSERT_EQ(j.size(), gridPlaneParamTable().size());
  EXPECT_EQ(j.at("score"), roomscan::toString(p.score));
  EXPECT_EQ(j.at("outline"), roomscan::toString(p.outline));
  EXPECT_TRUE(j.at("refine").is_boolean());
  EXPECT_TRUE(j.at("threads").is_number_integer());
  const GridPlaneParams q = roomscan::gridPlaneParamsFromJson(nlohmann::json::parse(j.dump()));
  for (const auto& f : gridPlaneParamTable()) {
    SCOPED_TRACE(f.name);
    std::visit(
      [&](auto member) {
        EXPECT_TRUE(q.*member == p.*member);
        EXPECT_FALSE(p.*member == d.*member) << "the round trip must not be of defaults";
      },
      f.member);
  }
  // Missing keys keep the base's values; bad documents are refused with the key in the message.
  const GridPlaneParams partial = roomscan::gridPlaneParamsFromJson({{"min_cells", 4}}, p);
  EXPECT_EQ(partial.min_cells, 4);
  EXPECT_EQ(partial.seed, p.seed);
  const auto expectRefused = [](const nlohmann::json& doc, const std::string& word) {
    try {
      roomscan::gridPlaneParamsFromJson(doc);
      ADD_FAILURE() << doc.dump();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  expectRefused({{"cell_sise", 0.2}}, "cell_sise");
  expectRefused({{"cell_size", "0.2"}}, "cell_size");
  expectRefused({{"min_cells", 2.5}}, "min_cells");
  expectRefused({{"threads", std::int64_t{10000000000}}}, "threads");
  expectRefused({{"seed", -1}}, "seed");
  expectRefused({{"refine", 1}}, "refine");
  expectRefused({{"score", "ransac"}}, "distance_sum, msac");
  expectRefused({{"merge_angle_deg", 95}}, "merge_angle_deg = 95 is invalid");
  expectRefused(nlohmann::json::array(), "object");
}

TEST(GridPlaneParams, EnumsFromTheirNames)
{
  EXPECT_EQ(roomscan::ransacScoreFromString("msac"), roomscan::RansacScore::msac);
  EXPECT_EQ(roomscan::ransacScoreFromString("distance_sum"), roomscan::RansacScore::distance_sum);
  EXPECT_EQ(roomscan::outlineTypeFromString("bbox"), roomscan::OutlineType::bbox);
  EXPECT_EQ(roomscan::outlineTypeFromString("cells"), roomscan::OutlineType::cells);
  EXPECT_EQ(roomscan::outlineTypeFromString("hull"), roomscan::OutlineType::hull);
  for (const auto s : {roomscan::RansacScore::msac, roomscan::RansacScore::distance_sum})
    EXPECT_EQ(roomscan::ransacScoreFromString(roomscan::toString(s)), s);
  try {
    roomscan::ransacScoreFromString("MSAC");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "roomscan::ransacScoreFromString: score 'MSAC' is unknown (valid: distance_sum, msac)");
  }
  try {
    roomscan::outlineTypeFromString("polygon");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "roomscan::outlineTypeFromString: outline 'polygon' is unknown (valid: bbox, cells, hull)");
  }
  EXPECT_EQ(roomscan::findGridPlaneParam("score")->choices, (std::vector<std::string>{"distance_sum", "msac"}));
  // Text that is no value of the field's type is refused, not read in part.
  GridPlaneParams p;
  EXPECT_THROW(roomscan::setFromText(p, *roomscan::findGridPlaneParam("score"), ""), std::invalid_argument);
  EXPECT_THROW(roomscan::setFromText(p, *roomscan::findGridPlaneParam("cell_size"), "0.2m"), std::invalid_argument);
  EXPECT_THROW(roomscan::setFromText(p, *roomscan::findGridPlaneParam("min_cells"), "3.5"), std::invalid_argument);
  EXPECT_THROW(roomscan::setFromText(p, *roomscan::findGridPlaneParam("refine"), "yes"), std::invalid_argument);
  EXPECT_THROW(roomscan::setFromText(p, *roomscan::findGridPlaneParam("seed"), "-1"), std::invalid_argument);
  EXPECT_EQ(p.cell_size, GridPlaneParams{}.cell_size);
}

TEST(GridPlaneParams, MarkdownHasARowPerField)
{
  const std::string md = roomscan::gridPlaneParamsMarkdown();
  std::vector<std::string> lines;
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  ASSERT_EQ(lines.size(), gridPlaneParamTable().size() + 2); // header, separator, one row each
  EXPECT_EQ(lines[0], "| parameter | option | default | unit | valid | meaning |");
  for (std::size_t i = 0; i < gridPlaneParamTable().size(); ++i) {
    const auto& f = gridPlaneParamTable()[i];
    EXPECT_EQ(lines[i + 2].rfind("| `" + std::string(f.name) + "` | `--" + f.option + "`", 0), 0u) << lines[i + 2];
    EXPECT_NE(lines[i + 2].find("` | " + roomscan::valueText(GridPlaneParams{}, f) + " | " + f.unit + " | "),
              std::string::npos)
      << lines[i + 2];
  }
  EXPECT_NE(md.find("| `cell_size` | `--cell-size` | 0.2 | m | > 0 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| `refine` | `--refine`, `--no-refine` | true |  | true, false | "), std::string::npos) << md;
  EXPECT_NE(md.find("| `threads` | `--threads` | 1 |  | >= 0 (0 = all cores) | "), std::string::npos) << md;
  EXPECT_NE(md.find("| `outline` | `--outline` | bbox |  | bbox, cells, hull | "), std::string::npos) << md;
}

TEST(GridPlaneSegmentation, EverySetterSetsItsField)
{
  using Seg = roomscan::GridPlaneSegmentation<pcl::PointXYZ>;
  using roomscan::OutlineType;
  using roomscan::RansacScore;
  // One setter and getter per field, by name; each sets a valid value other than the default.
  const std::map<std::string, std::function<void(Seg&)>> set = {
    {"cell_size", [](Seg& s) { s.setCellSize(0.25f); }},
    {"min_points_per_cell", [](Seg& s) { s.setMinPointsPerCell(12); }},
    {"ransac_iterations", [](Seg& s) { s.setRansacIterations(70); }},
    {"inlier_distance", [](Seg& s) { s.setInlierDistance(0.03f); }},
    {"merge_angle_deg", [](Seg& s) { s.setMergeAngle(20.0f); }},
    {"merge_distance", [](Seg& s) { s.setMergeDistance(0.07f); }},
    {"min_cells", [](Seg& s) { s.setMinCells(5); }},
    {"score", [](Seg& s) { s.setScore(RansacScore::distance_sum); }},
    {"ransac_confidence", [](Seg& s) { s.setRansacConfidence(0.5); }},
    {"refine", [](Seg& s) { s.setRefine(false); }},
    {"refine_passes", [](Seg& s) { s.setRefinePasses(3); }},
    {"visibility_merge", [](Seg& s) { s.setVisibilityMerge(false); }},
    {"max_merge_gap", [](Seg& s) { s.setMaxMergeGap(1.5f); }},
    {"see_through_ratio", [](Seg& s) { s.setSeeThroughRatio(0.4f); }},
    {"recess_depth", [](Seg& s) { s.setRecessDepth(0.2f); }},
    {"bent_merge_angle_deg", [](Seg& s) { s.setBentMergeAngle(0.0f); }},
    {"adaptive_noise_factor", [](Seg& s) { s.setAdaptiveNoiseFactor(2.5f); }},
    {"fit_noise_factor", [](Seg& s) { s.setFitNoiseFactor(1.5f); }},
    {"min_plane_gain", [](Seg& s) { s.setMinPlaneGain(4.0f); }},
    {"fit_narrow_cells", [](Seg& s) { s.setFitNarrowCells(false); }},
    {"ray_noise_factor", [](Seg& s) { s.setRayNoiseFactor(2.0f); }},
    {"ray_noise_floor", [](Seg& s) { s.setRayNoiseFloor(0.004f); }},
    {"depth_quantization", [](Seg& s) { s.setDepthQuantization(false); }},
    {"outline", [](Seg& s) { s.setOutline(OutlineType::hull); }},
    {"seed", [](Seg& s) { s.setSeed(42); }},
    {"threads", [](Seg& s) { s.setNumberOfThreads(2); }},
  };
  const std::map<std::string, std::function<std::string(const Seg&)>> get = {
    {"cell_size", [](const Seg& s) { return std::to_string(s.getCellSize()); }},
    {"min_points_per_cell", [](const Seg& s) { return std::to_string(s.getMinPointsPerCell()); }},
    {"ransac_iterations", [](const Seg& s) { return std::to_string(s.getRansacIterations()); }},
    {"inlier_distance", [](const Seg& s) { return std::to_string(s.getInlierDistance()); }},
    {"merge_angle_deg", [](const Seg& s) { return std::to_string(s.getMergeAngle()); }},
    {"merge_distance", [](const Seg& s) { return std::to_string(s.getMergeDistance()); }},
    {"min_cells", [](const Seg& s) { return std::to_string(s.getMinCells()); }},
    {"score", [](const Seg& s) { return roomscan::toString(s.getScore()); }},
    {"ransac_confidence", [](const Seg& s) { return std::to_string(s.getRansacConfidence()); }},
    {"refine", [](const Seg& s) { return std::to_string(s.getRefine()); }},
    {"refine_passes", [](const Seg& s) { return std::to_string(s.getRefinePasses()); }},
    {"visibility_merge", [](const Seg& s) { return std::to_string(s.getVisibilityMerge()); }},
    {"max_merge_gap", [](const Seg& s) { return std::to_string(s.getMaxMergeGap()); }},
    {"see_through_ratio", [](const Seg& s) { return std::to_string(s.getSeeThroughRatio()); }},
    {"recess_depth", [](const Seg& s) { return std::to_string(s.getRecessDepth()); }},
    {"bent_merge_angle_deg", [](const Seg& s) { return std::to_string(s.getBentMergeAngle()); }},
    {"adaptive_noise_factor", [](const Seg& s) { return std::to_string(s.getAdaptiveNoiseFactor()); }},
    {"fit_noise_factor", [](const Seg& s) { return std::to_string(s.getFitNoiseFactor()); }},
    {"min_plane_gain", [](const Seg& s) { return std::to_string(s.getMinPlaneGain()); }},
    {"fit_narrow_cells", [](const Seg& s) { return std::to_string(s.getFitNarrowCells()); }},
    {"ray_noise_factor", [](const Seg& s) { return std::to_string(s.getRayNoiseFactor()); }},
    {"ray_noise_floor", [](const Seg& s) { return std::to_string(s.getRayNoiseFloor()); }},
    {"depth_quantization", [](const Seg& s) { return std::to_string(s.getDepthQuantization()); }},
    {"outline", [](const Seg& s) { return roomscan::toString(s.getOutline()); }},
    {"seed", [](const Seg& s) { return std::to_string(s.getSeed()); }},
    {"threads", [](const Seg& s) { return std::to_string(s.getNumberOfThreads()); }},
  };
  ASSERT_EQ(set.size(), gridPlaneParamTable().size());
  ASSERT_EQ(get.size(), gridPlaneParamTable().size());
  const GridPlaneParams defaults;
  for (const auto& f : gridPlaneParamTable()) {
    SCOPED_TRACE(f.name);
    ASSERT_EQ(set.count(f.name), 1u);
    ASSERT_EQ(get.count(f.name), 1u);
    Seg seg;
    const std::string before = get.at(f.name)(seg);
    set.at(f.name)(seg);
    EXPECT_NE(get.at(f.name)(seg), before);
    // The setter changed its field and no other.
    const GridPlaneParams& now = seg.getParams();
    for (const auto& g : gridPlaneParamTable())
      std::visit(
        [&](auto member) {
          EXPECT_EQ(now.*member == defaults.*member, g.name != std::string(f.name)) << "field " << g.name;
        },
        g.member);
  }
  // The new setters validate as the old ones do, and leave the field as it was when they refuse.
  Seg seg;
  EXPECT_THROW(seg.setRansacConfidence(1.0), std::invalid_argument);
  EXPECT_THROW(seg.setSeeThroughRatio(0.0f), std::invalid_argument);
  EXPECT_THROW(seg.setRayNoiseFloor(-0.001f), std::invalid_argument);
  EXPECT_THROW(seg.setMaxMergeGap(std::numeric_limits<float>::infinity()), std::invalid_argument);
  EXPECT_DOUBLE_EQ(seg.getRansacConfidence(), defaults.ransac_confidence);
  EXPECT_FLOAT_EQ(seg.getSeeThroughRatio(), defaults.see_through_ratio);
  EXPECT_FLOAT_EQ(seg.getRayNoiseFloor(), defaults.ray_noise_floor);
}
