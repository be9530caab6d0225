// SPDX-License-Identifier: BSD-3-Clause
// Every field of GridPlaneParams described once (name, option, unit, range, help); validate(), the JSON form,
// the tool's options and the docs table are derived from this table, the defaults from the struct itself.
#pragma once

#include <roomscan/segmentation/grid_plane_core.h>

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace roomscan {

/** \brief The valid values of a numeric parameter: finite, and within an interval whose ends may each be open,
  * closed or absent (infinite). */
struct ParamRange
{
  double lower = -std::numeric_limits<double>::infinity();
  bool lower_open = false;
  double upper = std::numeric_limits<double>::infinity();
  bool upper_open = false;

  /** \brief True for a finite value inside the interval (NaN and infinities are never inside). */
  bool contains(double value) const;
  /** \brief True when every finite value is inside (no end given). */
  bool unbounded() const;
  /** \brief The interval as text: "> 0", ">= 3", "(0, 90)", "[1, 8]"; "any" when unbounded. */
  std::string text() const;
};

/** \brief One field of GridPlaneParams: what it is called, what it means and where it lives. The default is not
  * stored here: it is GridPlaneParams{}.*member, the struct's default member initializer. */
struct GridPlaneParamInfo
{
  using P = GridPlaneParams;
  using Member =
    std::variant<float P::*, double P::*, int P::*, std::uint64_t P::*, bool P::*, RansacScore P::*, OutlineType P::*>;

  const char* name;   ///< the field's name: its JSON key and what validate() calls it
  const char* option; ///< long command-line option without "--"; a bool gets --option and --no-option
  const char* unit;   ///< "m" or "deg"; "" for counts, ratios and factors
  ParamRange range;   ///< numeric fields: the valid values (a bool, the seed and the enums take any value)
  const char* note;   ///< what a special value means ("0 = off"), or ""
  const char* help;   ///< one line for --help and the docs
  Member member;      ///< the field itself, for code that reads or writes any field
  std::vector<std::string> choices; ///< enum fields: the valid names (as toString() gives them), in enum order

  /** \brief "must be > 0 m", "must lie in (0, 90) deg", "must be one of bbox, cells, hull", with the note. */
  std::string validText() const;
};

/** \brief Every field of GridPlaneParams, once, in the struct's order. */
const std::vector<GridPlaneParamInfo>& gridPlaneParamTable();

/** \brief The entry of field name (as in JSON), or null. */
const GridPlaneParamInfo* findGridPlaneParam(const std::string& name);

/** \brief The value of field info in params as text: "0.2", "10", "true", "msac" (as --help shows defaults). */
std::string valueText(const GridPlaneParams& params, const GridPlaneParamInfo& info);

/** \brief Sets field info of params from text in valueText()'s form (numbers, true/false, enum names).
  * Does not validate the range. \throws std::invalid_argument for text that is no value of the field's type */
void setFromText(GridPlaneParams& params, const GridPlaneParamInfo& info, const std::string& text);

/** \brief Every field under its name: numbers, bools, enums by name (the "parameters" of a planes document). */
nlohmann::json toJson(const GridPlaneParams& params);

/** \brief base with the fields that j holds replaced, then validated. Fields j lacks keep base's value.
  * \throws std::invalid_argument for an unknown key, a value of the wrong type or an invalid value */
GridPlaneParams gridPlaneParamsFromJson(const nlohmann::json& j, const GridPlaneParams& base = GridPlaneParams{});

/** \brief The table as Markdown (parameter, option, default, unit, valid values, meaning), one row per field, for
  * the docs: `roomscan extract --params-doc` prints it. */
std::string gridPlaneParamsMarkdown();

} // namespace roomscan
