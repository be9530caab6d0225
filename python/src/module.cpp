// SPDX-License-Identifier: BSD-3-Clause
// The extension module roomscan._roomscan: the topics' bindings and the mapping of C++ exceptions to Python's.
#include "bindings.h"

#include <roomscan/exceptions.h>

#include <pcl/console/print.h>

#include <stdexcept>

PYBIND11_MODULE(_roomscan, m)
{
  namespace py = pybind11;
  using namespace roomscan::python;
  m.doc() = "roomscan's C++ core; use the package roomscan, which documents every function.";
  // PCL's warnings ("no plane found") go to stderr unless asked for; the results say the same.
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  // Files and devices -> OSError, malformed data and bad arguments -> ValueError, with the messages the tool prints
  // (describe() drops PCL's empty "': " prefix).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const roomscan::IOError& e) {
      PyErr_SetString(PyExc_OSError, roomscan::describe(e).c_str());
    } catch (const pcl::IOException& e) {
      PyErr_SetString(PyExc_OSError, roomscan::describe(e).c_str());
    } catch (const roomscan::DataError& e) {
      PyErr_SetString(PyExc_ValueError, roomscan::describe(e).c_str());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const pcl::PCLException& e) {
      PyErr_SetString(PyExc_RuntimeError, roomscan::describe(e).c_str());
    }
  });
  bindCloudIo(m);
  bindExtraction(m);
  bindSmoothing(m);
  bindSimulation(m);
  bindSegcomp(m);
  bindRegistration(m);
  bindMapping(m);
}
