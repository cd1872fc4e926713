// The integrators library's bindings: an integrator of a plant, by name.
#include "bindings.h"

namespace mobman::python {

namespace {

void RequireInitialized(const PyIntegrator& i, const char* what) {
  if (!i.initialized) {
    throw InputError(std::string("Integrator.") + what +
                     ": the integrator has no state yet; call initialize(state) first");
  }
}

}  // namespace

void DefineIntegrators(py::module_& m) {
  py::class_<PyIntegrator>(m, "Integrator", "An integrator of a plant, picked by name.")
      .def(py::init([](const PyPlant& plant, const std::string& method, double rtol, double atol_q,
                       double atol_u, double atol_z, double step, double max_step) {
             IntegratorOptions o;
             o.method = method;
             o.rtol = rtol;
             o.atol_q = atol_q;
             o.atol_u = atol_u;
             o.atol_z = atol_z;
             o.step = step;
             o.max_step = max_step;
             PyIntegrator i;
             i.system = &plant.plant->system();
             i.integrator = MakeIntegrator(plant.plant->system(), o);
             return i;
           }),
           py::arg("plant"), py::arg("method") = "cvode", py::arg("rtol") = 1e-6,
           py::arg("atol_q") = 1e-8, py::arg("atol_u") = 1e-6, py::arg("atol_z") = 1e-6,
           py::arg("step") = 0.0, py::arg("max_step") = 0.0, py::keep_alive<1, 2>())
      .def_property_readonly("name", [](const PyIntegrator& i) { return i.integrator->name(); })
      .def(
          "initialize",
          [](PyIntegrator& i, const SimTK::State& s) {
            CheckStateOf(*i.system, s, "Integrator.initialize");
            i.integrator->initialize(s);
            i.initialized = true;
          },
          py::arg("state"))
      .def(
          "step_to",
          [](PyIntegrator& i, double t) {
            RequireInitialized(i, "step_to");
            if (!std::isfinite(t)) {
              throw InputError("Integrator.step_to: t = " + FormatNumber(t) +
                               ", must be a finite time [s]");
            }
            if (t < i.integrator->state().getTime()) {
              throw InputError("Integrator.step_to: t = " + FormatNumber(t) +
                               " s is before the integrator's time " +
                               FormatNumber(i.integrator->state().getTime()) + " s");
            }
            StepResult r;
            {
              ReleasedGil release;
              r = i.integrator->stepTo(t);
            }
            if (!r.ok) throw NumericalError(r.message);
            return SimTK::State(i.integrator->state());
          },
          py::arg("t"), "Advances to t [s]; returns a copy of the state there.")
      .def("state",
           [](const PyIntegrator& i) {
             RequireInitialized(i, "state");
             return SimTK::State(i.integrator->state());
           })
      .def("statistics",
           [](const PyIntegrator& i) { return StatisticsDict(i.integrator->statistics()); });
  m.def("integrator_names", &IntegratorNames);
}

}  // namespace mobman::python
