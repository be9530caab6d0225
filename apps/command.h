// SPDX-License-Identifier: BSD-3-Clause
// How the roomscan tool's subcommands plug into main(): each file adds one subcommand.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace roomscan::apps {

/** \brief Runs a parsed subcommand and returns the process exit code. Throws std::invalid_argument for
  * bad parameter values (exit 2), roomscan::DataError / IOError for bad data or files (exit 1).
  */
using Runner = std::function<int()>;

/** \brief Registers subcommand `name`; add() fills in its options and returns its runner. */
struct Command
{
  const char* name;
  const char* description;
  Runner (*add)(CLI::App& sub);
};

Runner addInfo(CLI::App& sub);
Runner addExtract(CLI::App& sub);
Runner addRender(CLI::App& sub);
Runner addEval(CLI::App& sub);
Runner addSimulate(CLI::App& sub);
Runner addSmooth(CLI::App& sub);
Runner addReplay(CLI::App& sub);
Runner addRecord(CLI::App& sub);
Runner addGrab(CLI::App& sub);
Runner addRegister(CLI::App& sub);
Runner addMap(CLI::App& sub);

/** \brief Every subcommand, in the order --help lists them (defined in roomscan.cpp). */
extern const Command kCommands[];
extern const std::size_t kNumCommands;

} // namespace roomscan::apps
