// brickfit._core: the raw binding of the C++ core. Private: use the brickfit package.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void define_types(py::module_& m);
void define_pipeline(py::module_& m);
void define_tracker(py::module_& m);
void define_multi(py::module_& m);
void define_multi_target(py::module_& m);
void define_noise(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "brickfit C++ core (private; import brickfit instead)";
  m.attr("__version__") = BRICKFIT_VERSION;
  define_types(m);
  define_pipeline(m);
  define_tracker(m);
  define_multi(m);
  define_multi_target(m);
  define_noise(m);
}
