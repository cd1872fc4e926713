// The integrators library's bindings: an integrator of a plant, by name.
#include "bindings.h"

namespace mobman::python {

void DefineIntegrators(py::module_& m) {
  py::class_<Integrator>(m, "Integrator", "An integrator of a plant, picked by name.")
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
             return MakeIntegrator(plant.plant->system(), o);
           }),
           py::arg("plant"), py::arg("method") = "cvode", py::arg("rtol") = 1e-6,
           py::arg("atol_q") = 1e-8, py::arg("atol_u") = 1e-6, py::arg("atol_z") = 1e-6,
           py::arg("step") = 0.0, py::arg("max_step") = 0.0, py::keep_alive<1, 2>())
      .def_property_readonly("name", &Integrator::name)
      .def("initialize", &Integrator::initialize, py::arg("state"))
      .def(
          "step_to",
          [](Integrator& i, double t) {
            StepResult r;
            {
              py::gil_scoped_release release;
              r = i.stepTo(t);
            }
            if (!r.ok) throw NumericalError(r.message);
            return SimTK::State(i.state());
          },
          py::arg("t"), "Advances to t [s]; returns a copy of the state there.")
      .def("state", [](const Integrator& i) { return SimTK::State(i.state()); })
      .def("statistics", [](const Integrator& i) { return StatisticsDict(i.statistics()); });
  m.def("integrator_names", &IntegratorNames);
}

}  // namespace mobman::python
