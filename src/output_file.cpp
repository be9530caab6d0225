// SPDX-License-Identifier: BSD-3-Clause
// writeOutput: temporary file + rename onto regular files only; links followed, devices written in place.
#include <roomscan/exceptions.h>
#include <roomscan/output_file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sys/stat.h>
#include <unistd.h>

namespace roomscan {

namespace {

namespace fs = std::filesystem;

/** The file a path names once its symbolic links are followed, also when the last one dangles (then the file it
  * would create); the path itself when it is no link or the links loop.
  */
std::string
resolvedTarget(const std::string& path)
{
  constexpr int kMaxHops = 40; // as the kernel's ELOOP limit
  std::error_code ec;
  fs::path p(path);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path target = fs::read_symlink(p, ec);
    if (ec || hops == kMaxHops)
      return path;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  return p.lexically_normal().string();
}

void
writeInPlace(const std::string& path, const std::function<void(std::ostream&)>& write)
{
  std::ofstream out(path, std::ios::binary | std::ios::out);
  if (!out)
    throw IOError("cannot write '" + path + "': " + std::strerror(errno));
  write(out);
  out.flush();
  if (!out)
    throw IOError("cannot write '" + path + "' (the device refused the data or is full)");
}

void
writeByRename(const std::string& path, const std::function<void(std::ostream&)>& write)
{
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  bool ok = false;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw IOError("cannot write '" + path + "': " + std::strerror(errno));
    write(out);
    out.flush();
    ok = static_cast<bool>(out);
  }
  if (!ok) {
    std::remove(tmp.c_str());
    throw IOError("cannot write '" + path + "' (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw IOError("cannot write '" + path + "': " + std::strerror(err));
  }
}

} // namespace

std::string
outputProblem(const std::string& path)
{
  if (path == "-")
    return "";
  if (path.empty())
    return "an empty output path";
  const std::string target = resolvedTarget(path);
  struct stat st
  {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode))
      return "'" + path + "' is a directory";
    if (!S_ISREG(st.st_mode))
      return ::access(target.c_str(), W_OK) == 0 ? "" : "'" + path + "' is not writable";
  }
  fs::path dir = fs::path(target).parent_path();
  if (dir.empty())
    dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return "the directory of '" + path + "' (" + dir.string() + ") does not exist";
  if (::access(dir.c_str(), W_OK) != 0)
    return "cannot write '" + path + "': its directory " + dir.string() + " is not writable";
  return "";
}

void
writeOutput(const std::string& path, const std::function<void(std::ostream&)>& write)
{
  if (path == "-") {
    write(std::cout);
    std::cout.flush();
    if (!std::cout)
      throw IOError("cannot write to standard output");
    return;
  }
  if (const std::string problem = outputProblem(path); !problem.empty())
    throw IOError(problem);
  const std::string target = resolvedTarget(path);
  struct stat st
  {};
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return writeInPlace(target, write);
  writeByRename(target, write);
}

bool
sameFile(const std::string& a, const std::string& b)
{
  struct stat sa
  {
  }, sb{};
  return a != "-" && b != "-" && ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

} // namespace roomscan
