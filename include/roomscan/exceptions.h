// SPDX-License-Identifier: BSD-3-Clause
// roomscan's exception types. Caller errors (bad parameters) throw std::invalid_argument.
#pragma once

#include <pcl/exceptions.h>

#include <exception>
#include <string>

namespace roomscan {

/** \brief Input data is malformed: a truncated PCD, a scene file with a bad primitive, a corrupt recording.
  * Tools map it to exit code 1.
  */
class DataError : public pcl::PCLException
{
public:
  explicit DataError(const std::string& message) : pcl::PCLException(message) {}
};

/** \brief A file or device could not be opened, read or written. */
class IOError : public pcl::IOException
{
public:
  explicit IOError(const std::string& message) : pcl::IOException(message) {}
};

/** \brief A device is there but does not answer, or refuses a command (e.g. no ACK from the LMS). */
class DeviceError : public IOError
{
public:
  explicit DeviceError(const std::string& message) : IOError(message) {}
};

/** \brief The message of any exception, without the ": " prefix PCL puts before messages that carry
  * no file or function name.
  */
std::string describe(const std::exception& e);

/** \brief text with control bytes and bytes that are no valid UTF-8 written as \xNN, so that a message quoting a
  * binary file never sends raw bytes to a terminal.
  */
std::string printable(const std::string& text);

/** \brief Unless ok, throws std::invalid_argument "<where>: <field> = <value> is invalid: must be <valid>", the
  * message of the validate() of every parameter struct (where names it, e.g. "roomscan::PlaneMapParams::validate").
  */
void requireValid(bool ok, const char* where, const char* field, double value, const char* valid);

} // namespace roomscan
