// SPDX-License-Identifier: BSD-3-Clause
// Writing an output file so that a failure leaves no partial file and nothing but the file is replaced.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace roomscan {

/** \brief Writes the bytes `write` puts into the stream to path:
  * - "-": standard output;
  * - a regular file, or a path that does not exist yet: a temporary file in the same directory, renamed over the
  *   path once complete (a failure leaves the old file, or none);
  * - a symbolic link: the same at the file it points to (the link stays a link);
  * - a device, FIFO or socket: written directly (a rename would replace the node with a regular file).
  * \throws IOError naming the path when it is a directory, its directory does not exist, or a write fails.
  */
void writeOutput(const std::string& path, const std::function<void(std::ostream&)>& write);

/** \brief Why path cannot be written, or "" when it can (its directory exists and is writable, it is no directory;
  * "-" can always be written). Nothing is created.
  */
std::string outputProblem(const std::string& path);

/** \brief Whether a and b name the same existing file (same device and inode, links followed). */
bool sameFile(const std::string& a, const std::string& b);

} // namespace roomscan
