// SPDX-License-Identifier: BSD-3-Clause
// roomscan: the command-line tool. Exit codes: 0 ok, 1 data or file error, 2 usage error.
#include "command.h"

#include <roomscan/exceptions.h>
#include <roomscan/version.h>

#include <pcl/console/print.h>

#include <iostream>
#include <map>
#include <stdexcept>

namespace roomscan::apps {

const Command kCommands[] = {
  {"info", "Print point count, fields, bounds, organization and NaN count of cloud files (PCD, PLY, text)", addInfo},
  {"render", "Render clouds and their planes to PNG, off screen (needs X: run under xvfb-run -a)", addRender},
  {"eval", "Score a plane labelling against ground truth (SegComp: correct, over, under, missed, noise, F1)", addEval},
  {"extract", "Extract planes (floor, ceiling, walls, desks, ...) by grid-based segmentation", addExtract},
  {"simulate", "Simulate sweeps of the tilting scanner in a 3D scene, with ground truth and device streams",
   addSimulate},
  {"replay", "Assemble sweeps from a recording (LMS serial capture + CAN log) and write them as PCD", addReplay},
  {"record", "Record the LMS serial stream and the tilt unit's CAN frames (for replay)", addRecord},
  {"grab", "Acquire sweeps live from the LMS and the tilt unit (or a recording), smooth, extract, write", addGrab},
  {"smooth", "Smooth the ranges along each scan line of an organized scan (edge-aware window average)", addSmooth},
};
const std::size_t kNumCommands = std::size(kCommands);

} // namespace roomscan::apps

int
main(int argc, char** argv)
{
  using namespace roomscan::apps;
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  CLI::App app{"roomscan: room primitives (floor, ceiling, walls, doors, desks, cupboards) from tilting-laser scans"};
  app.name("roomscan");
  app.set_version_flag("--version", std::string("roomscan ") + ROOMSCAN_VERSION_STRING);
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Print the library's debug messages on stderr");
  app.parse_complete_callback([&verbose] {
    if (verbose)
      pcl::console::setVerbosityLevel(pcl::console::L_DEBUG);
  });
  std::map<CLI::App*, Runner> runners;
  for (std::size_t i = 0; i < kNumCommands; ++i) {
    CLI::App* sub = app.add_subcommand(kCommands[i].name, kCommands[i].description);
    runners[sub] = kCommands[i].add(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) { // a flag that did its work during the parse (extract --params-doc)
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "roomscan: error: " << e.what() << " (see roomscan --help)\n";
    return 2;
  }
  try {
    for (CLI::App* sub : app.get_subcommands())
      return runners.at(sub)();
  } catch (const std::invalid_argument& e) {
    std::cerr << "roomscan: error: " << roomscan::describe(e) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "roomscan: error: " << roomscan::describe(e) << "\n";
    return 1;
  }
  return 2;
}
