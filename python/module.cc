// The Python module `mobman` (pybind11): the plant built from URDF and
// actuation files with its state and queries as numpy arrays, the
// integrators, the arm controllers in closed loop, `mobman model inspect`,
// identification (a log in, a model out), roadmap queries and the studies.
// Each library's bindings are in its own file (bindings.h); this one makes
// the module. docs/python.md.
#include "bindings.h"
#include "mobman/model/errors.h"
#include "provenance.h"

PYBIND11_MODULE(mobman, m) {
  using namespace mobman;
  namespace mp = mobman::python;
  m.doc() =
      "mobman: high-fidelity simulation studies of a mobile manipulator (Mbede et al.): the "
      "Simbody plant with its motors' electrics, CVODE, the controllers, identification, the "
      "roadmap and the navigation study. Units SI.";
  m.attr("__version__") = MobmanVersion();
  m.attr("commit") = MobmanCommit();
  // The program's error taxonomy (its exit statuses 2, 4 and 1): bad input,
  // a result that could not be written, a numerical failure.
  pybind11::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  pybind11::register_exception<OutputError>(m, "OutputError", PyExc_OSError);
  pybind11::register_exception<NumericalError>(m, "NumericalError", PyExc_ArithmeticError);
  // Ctrl-C during a long call (docs/reliability.md): the integrators and the
  // roadmap's learning call this check every 0.1 s; Python's handler runs in
  // the main thread (KeyboardInterrupt), and the other threads of a parallel
  // study stop with Interrupted, which is KeyboardInterrupt too.
  SetInterruptCheck([] {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
  });
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
  mp::DefineModel(m);
  mp::DefineIntegrators(m);
  mp::DefineControl(m);
  mp::DefinePlanning(m);
  mp::DefineIdentification(m);
  mp::DefineStudies(m);
}
