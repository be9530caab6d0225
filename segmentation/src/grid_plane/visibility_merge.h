// SPDX-License-Identifier: BSD-3-Clause
// Step 5 of the extraction: the visibility merge. Coplanar regions are merged when the gap between them is hidden
// from the sensor (a wall seen in pieces around a cupboard), and kept apart when the sensor saw through it (rays
// crossing the gap ended behind the plane: two desks with the floor between them).
#pragma once

#include "grid.h"
#include "refinement.h"
#include "region_growing.h"

#include <cstddef>
#include <vector>

namespace roomscan {
namespace grid_plane {

/** The regions' groups after the merge. */
struct MergedRegions
{
  std::vector<int> root;      ///< the region that stands for the group of every region
  std::size_t merges = 0;     ///< coplanar region pairs merged because their gap was hidden
  std::size_t kept_apart = 0; ///< coplanar region pairs kept apart because the sensor saw through the gap
};

/** Step 5 (every region its own group when params.visibility_merge is off). */
MergedRegions mergeHiddenGaps(const CellGrid& grid, const Regions& regions, const RefinedRegions& refined,
                              const GridPlaneParams& params);

} // namespace grid_plane
} // namespace roomscan
