// SPDX-License-Identifier: BSD-3-Clause
// checkOutputs: every output path of a run checked up front.
#include "output_paths.h"

#include <roomscan/exceptions.h>
#include <roomscan/output_file.h>

#include <filesystem>
#include <stdexcept>

namespace roomscan::apps {

namespace {

/** Two paths that will name one file: the same existing file, or the same path once made absolute and normal. */
bool
sameOutput(const std::string& a, const std::string& b)
{
  if (sameFile(a, b))
    return true;
  std::error_code ea, eb;
  const auto ca = std::filesystem::weakly_canonical(a, ea), cb = std::filesystem::weakly_canonical(b, eb);
  return !ea && !eb && ca == cb;
}

} // namespace

void
checkOutputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs, bool force)
{
  int to_stdout = 0;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::string& out = outputs[i];
    if (out.empty())
      continue;
    if (out == "-" && ++to_stdout > 1)
      throw std::invalid_argument("only one output can go to standard output ('-')");
    if (out == "-")
      continue;
    if (const std::string problem = outputProblem(out); !problem.empty())
      throw IOError(problem);
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].empty() && outputs[j] != "-" && sameOutput(out, outputs[j]))
        throw std::invalid_argument("'" + out + "' and '" + outputs[j] +
                                    "' name the same file: two outputs of this "
                                    "run would write it");
    for (const std::string& in : inputs)
      if (!force && sameOutput(out, in))
        throw std::invalid_argument("the output '" + out + "' is the input '" + in +
                                    "': it would be replaced (give --force to replace it)");
  }
}

} // namespace roomscan::apps
