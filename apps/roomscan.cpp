// SPDX-License-Identifier: BSD-3-Clause
// roomscan: the command-line tool. Exit codes: 0 ok, 1 data or file error, 2 usage error.
#include "command.h"
#include "progress.h"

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
  {"register", "Find the pose of one sweep in the frame of another from their planes (exit 3: cannot)", addRegister},
  {"map", "Register sweeps on their planes and fuse them into one map of plane landmarks", addMap},
  {"simulate", "Simulate sweeps of the tilting scanner in a 3D scene, with ground truth and device streams",
   addSimulate},
  {"replay", "Assemble sweeps from a recording (LMS serial capture + CAN log) and write them as PCD", addReplay},
  {"record", "Record the LMS serial stream and the tilt unit's CAN frames (for replay)", addRecord},
  {"grab", "Acquire sweeps live from the LMS and the tilt unit (or a recording), smooth, extract, write", addGrab},
  {"smooth", "Smooth the ranges along each scan line of an organized scan (edge-aware window average)", addSmooth},
};
const std::size_t kNumCommands = std::size(kCommands);

} // namespace roomscan::apps

namespace {

using namespace roomscan::apps;

std::string
commandList()
{
  std::string list;
  for (std::size_t i = 0; i < kNumCommands; ++i)
    list += (i ? ", " : "") + std::string(kCommands[i].name);
  return list;
}

/** The first argument that is no option, when it names no command (CLI11 would only say it was not expected). */
std::string
unknownCommand(int argc, char** argv)
{
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] == '-')
      continue;
    for (std::size_t k = 0; k < kNumCommands; ++k)
      if (a == kCommands[k].name)
        return "";
    return a;
  }
  return "";
}

/** Where to read more about a usage error: the help of the command that was being parsed. */
std::string
helpPointer(const CLI::App& app)
{
  for (const CLI::App* sub : app.get_subcommands())
    return "see roomscan " + sub->get_name() + " --help";
  return "see roomscan --help";
}

} // namespace

int
main(int argc, char** argv)
{
  using roomscan::printable;
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  CLI::App app{"roomscan: room primitives (floor, ceiling, walls, doors, desks, cupboards) from tilting-laser scans"};
  app.name("roomscan");
  app.set_version_flag("--version", std::string("roomscan ") + ROOMSCAN_VERSION_STRING);
  app.require_subcommand(1);
  app.fallthrough(); // -v and -q also after the command
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "Print the library's debug messages on stderr");
  app.add_flag("-q,--quiet", quiet, "Print no progress bar and no warnings (commands with results still print them)");
  app.parse_complete_callback([&] {
    if (verbose)
      pcl::console::setVerbosityLevel(pcl::console::L_DEBUG);
    setQuiet(quiet);
  });
  std::map<CLI::App*, Runner> runners;
  for (std::size_t i = 0; i < kNumCommands; ++i) {
    CLI::App* sub = app.add_subcommand(kCommands[i].name, kCommands[i].description);
    runners[sub] = kCommands[i].add(*sub);
  }
  if (const std::string unknown = unknownCommand(argc, argv); !unknown.empty()) {
    std::cerr << "roomscan: error: unknown command '" << printable(unknown) << "' (commands: " << commandList()
              << "; see roomscan --help)\n";
    return 2;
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
    std::cerr << "roomscan: error: " << printable(e.what()) << " (" << helpPointer(app) << ")\n";
    return 2;
  }
  try {
    for (CLI::App* sub : app.get_subcommands())
      return runners.at(sub)();
  } catch (const std::invalid_argument& e) {
    std::cerr << "roomscan: error: " << printable(roomscan::describe(e)) << " (" << helpPointer(app) << ")\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "roomscan: error: " << printable(roomscan::describe(e)) << "\n";
    return 1;
  }
  return 2;
}
