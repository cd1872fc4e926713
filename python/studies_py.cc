// The studies' bindings: each study without files, its result as Python
// objects built from the typed result through its report module.
#include "accuracy.h"
#include "accuracy_report.h"
#include "bindings.h"
#include "idloop.h"
#include "mobman/model/input_limits.h"
#include "navigate.h"
#include "navigate_report.h"
#include "navigation.h"
#include "plan.h"
#include "plant_demo.h"
#include "scenario.h"
#include "uub.h"
#include "uub_report.h"

namespace mobman::python {

namespace {

// The navigation study without files: `mobman navigate`'s summary (with the
// paper's checks), events and trajectory.
py::dict RunNavigationPy(const NavigateArgs& args) {
  PreparedNavigation p = PrepareNavigation(args);
  NavigateResult r;
  {
    ReleasedGil release;
    LearnSummary learn;
    Roadmap map = Roadmap::Learn(p.scenario.scene, p.footprint, p.scenario.roadmap,
                                 p.scenario.labels, &learn);
    CheckGoalReachable(p.scenario, &map);
    NavigateRunOptions o;
    o.negative_controls = args.negative_controls;
    o.jobs = std::max(1, args.jobs);
    o.learn = learn;
    r = RunNavigate(p, &map, o);
  }
  py::array_t<double> trajectory(
      {static_cast<py::ssize_t>(r.samples.size()), static_cast<py::ssize_t>(r.columns.size())});
  auto t = trajectory.mutable_unchecked<2>();
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const std::vector<double> row = TrajectoryRow(r.samples[i]);
    for (size_t c = 0; c < row.size() && c < r.columns.size(); ++c) t(i, c) = row[c];
  }
  py::dict out;
  out["summary"] = ToPython(NavigateSummaryJson(r));
  out["columns"] = r.columns;
  out["trajectory"] = trajectory;
  out["events"] = EventList(r.run.events);
  out["warnings"] = r.warnings;
  out["scenario"] = ToPython(ScenarioJson(p.scenario));
  return out;
}

}  // namespace

namespace {

// run_accuracy: `mobman accuracy` without files.
void DefineRunAccuracy(py::module_& m) {
  m.def(
      "run_accuracy",
      [](std::optional<std::string> config, int jobs, std::optional<std::string> robot,
         std::optional<std::string> actuation, std::optional<long> scenario_seed) {
        AccuracyConfig c = config ? LoadAccuracyConfig(*config) : AccuracyConfig{};
        const RobotDescription rd = LoadRobot(robot, actuation);
        if (scenario_seed) {
          if (*scenario_seed < 0 || *scenario_seed > 4294967295L)
            throw InputError("scenario_seed = " + std::to_string(*scenario_seed) +
                             ", expected 0 ... 4294967295");
          c = DrawAccuracyScenario(c, unsigned(*scenario_seed), rd);
        }
        AccuracyRunOptions o;
        o.jobs = jobs;
        AccuracyResult r;
        {
          ReleasedGil release;
          r = RunAccuracy(c, rd, o);
        }
        const AccuracyReport report = MakeAccuracyReport(r);
        py::dict d;
        d["complete"] = r.complete;
        d["failure"] = r.failure;
        d["summary"] = ToPython(report.summary);
        d["work_precision"] = TableDict(report.work_precision);
        d["inductance_sweep"] = TableDict(report.inductance_sweep);
        d["error_history"] = TableDict(report.error_history);
        d["scenarios"] = TableDict(report.scenarios);
        d["events"] = TableDict(report.events);
        d["timing"] = ToPython(report.timing);
        d["config"] = ToPython(AccuracyConfigJson(c));
        return d;
      },
      py::arg("config") = py::none(), py::arg("jobs") = 1, py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(), py::arg("scenario_seed") = py::none(),
      "The accuracy study of `mobman accuracy` without files (scenario_seed: "
      "--scenario-seed): complete (the reference reached "
      "the end), summary (summary.json's keys but plots), the tables work_precision, "
      "inductance_sweep, error_history, scenarios and events, timing (what the machine measured: "
      "resources.json's "
      "study part) and "
      "the resolved config.");
}

// run_idloop: `mobman idloop` without files.
void DefineRunIdloop(py::module_& m) {
  m.def(
      "run_idloop",
      [](std::optional<std::string> config, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        const IdloopConfig c = config ? LoadIdloopConfig(*config) : IdloopConfig{};
        const RobotDescription rd = LoadRobot(robot, actuation);
        IdloopResult r;
        {
          ReleasedGil release;
          r = RunIdloop(c, rd);
        }
        py::dict d;
        d["summary"] = ToPython(r.summary);
        d["trials"] = TableDict(r.trials);
        d["identified_model"] = r.identified_model;
        d["truth_model"] = r.truth_model;
        d["identify_report"] = r.identify_report;
        d["log"] = r.log;
        d["config"] = ToPython(IdloopConfigJson(c));
        return d;
      },
      py::arg("config") = py::none(), py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(),
      "The identification loop of `mobman idloop` without files: summary (summary.json), the "
      "tracking table trials, the texts of the identified and the true model files, of the "
      "identification's report and of the excitation log (as excitation_log.csv and "
      "identified_model.yaml name them), and the resolved config.");
}

// run_uub: `mobman uub` without files.
void DefineRunUub(py::module_& m) {
  m.def(
      "run_uub",
      [](std::optional<std::string> config, int trials, int jobs, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        UubConfig c = config ? LoadUubConfig(*config) : UubConfig{};
        if (trials >= 0) c.trials = trials;
        c.Validate();
        const RobotDescription rd = LoadRobot(robot, actuation);
        const NominalArmModel nominal = LoadUubNominalModel(c, rd);
        UubRunOptions o;
        o.jobs = jobs;
        UubResult r;
        {
          ReleasedGil release;
          r = RunUub(c, rd, nominal, o);
        }
        const UubReport report = MakeUubReport(r);
        py::dict d;
        d["verdict"] = ToString(r.theorem.verdict);
        d["failed"] = r.failed();
        d["summary"] = ToPython(report.summary);
        d["bounds"] = ToPython(report.bounds);
        d["trials"] = TableDict(report.trials);
        d["negative_controls"] = TableDict(report.negative_controls);
        d["series"] = TableDict(report.series);
        d["kd_sweep"] = TableDict(report.kd_sweep);
        d["config"] = ToPython(UubConfigJson(c));
        return d;
      },
      py::arg("config") = py::none(), py::arg("trials") = -1, py::arg("jobs") = 1,
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
      "The UUB study of `mobman uub` without files: verdict (the theorem's, from its premises), "
      "failed (the program's exit status 1), summary (summary.json's keys but plots), bounds "
      "(bounds.json), the tables trials, negative_controls, series and kd_sweep (each column "
      "a list of str or a numpy array) and the resolved config.");
}

// run_plan: `mobman plan` without files.
void DefineRunPlan(py::module_& m) {
  m.def(
      "run_plan",
      [](std::optional<std::string> scenario, int nodes, long seed,
         std::optional<std::string> planner, bool simulate, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        PlanArgs a;
        a.files = Files(robot, actuation);
        a.scenario = scenario.value_or("");
        a.nodes = nodes;
        a.seed = seed;
        a.planner = planner.value_or("");
        a.simulate = simulate;
        PreparedPlan p = PreparePlan(a);
        PlanResult r;
        PlanTables t;
        {
          ReleasedGil release;
          LearnSummary learn;
          Roadmap map = Roadmap::Learn(p.scenario.scene, p.footprint, p.scenario.roadmap,
                                       p.scenario.labels, &learn);
          PlanOptions o;
          o.simulate = simulate;
          o.learn = learn;
          r = RunPlan(p.scenario, &map, p.planner.get(), o);
          t = MakePlanTables(r, map);
        }
        py::dict d;
        d["summary"] = ToPython(r.summary);
        d["nodes"] = TableDict(t.nodes);
        d["path"] = TableDict(t.path);
        if (r.run) {
          d["trajectory"] = TableDict(t.trajectory);
          d["events"] = EventList(r.run->events);
        }
        d["scenario"] = ToPython(ScenarioJson(p.scenario));
        return d;
      },
      py::arg("scenario") = py::none(), py::arg("nodes") = -1, py::arg("seed") = -1,
      py::arg("planner") = py::none(), py::arg("simulate") = false, py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(),
      "The roadmap query of `mobman plan` without files (the roadmap learned): summary "
      "(summary.json's keys but plots), the tables nodes and path and, with simulate=True and a "
      "route, trajectory and events of the kinematic run; the resolved scenario.");
}

// run_plant_demo: `mobman plant-demo` without files.
void DefineRunPlantDemo(py::module_& m) {
  m.def(
      "run_plant_demo",
      [](double accuracy, double fall_duration, double step_duration, double step_arm_volts,
         double step_wheel_volts, std::optional<std::string> robot,
         std::optional<std::string> actuation) {
        PlantDemoConfig c;
        c.accuracy = accuracy;
        c.fall_duration = fall_duration;
        c.step_duration = step_duration;
        c.step_arm_volts = step_arm_volts;
        c.step_wheel_volts = step_wheel_volts;
        c.Validate();
        const RobotDescription rd = LoadRobot(robot, actuation);
        PlantDemoResult r;
        {
          ReleasedGil release;
          const Plant plant(rd);
          r = RunPlantDemo(c, plant);
        }
        py::dict d;
        d["summary"] = ToPython(r.summary);
        d["fall"] = TableDict(r.fall.samples);
        d["step"] = TableDict(r.step.samples);
        d["config"] = ToPython(PlantDemoConfigJson(c));
        return d;
      },
      py::arg("accuracy") = 1e-6, py::arg("fall_duration") = 2.0, py::arg("step_duration") = 1.0,
      py::arg("step_arm_volts") = 3.0, py::arg("step_wheel_volts") = 6.0,
      py::arg("robot") = py::none(), py::arg("actuation") = py::none(),
      "The plant demonstration of `mobman plant-demo` without files: summary (summary.json's "
      "keys but plot), the tables fall and step (fall.csv's, step.csv's) and the settings.");
}

// run_navigation: `mobman navigate` without files.
void DefineRunNavigation(py::module_& m) {
  m.def(
      "run_navigation",
      [](std::optional<std::string> scenario, long seed, double t_max,
         std::optional<std::string> planner, std::optional<std::string> robot,
         std::optional<std::string> actuation, bool negative_controls, int jobs) {
        NavigateArgs a;
        a.files = Files(robot, actuation);
        a.scenario = scenario.value_or("");
        a.seed = seed;
        a.t_max = t_max;
        a.planner = planner.value_or("");
        a.negative_controls = negative_controls;
        if (jobs < 1 || jobs > limits::kMaxJobs) {
          throw InputError("jobs = " + std::to_string(jobs) + ", expected 1 to " +
                           std::to_string(limits::kMaxJobs));
        }
        a.jobs = jobs;
        return RunNavigationPy(a);
      },
      py::arg("scenario") = py::none(), py::arg("seed") = -1, py::arg("t_max") = -1.0,
      py::arg("planner") = py::none(), py::arg("robot") = py::none(),
      py::arg("actuation") = py::none(), py::arg("negative_controls") = false, py::arg("jobs") = 1,
      "Runs the navigation study as `mobman navigate` does, without writing files: returns "
      "summary (summary.json's keys but plots: the paper's checks, with negative_controls=True "
      "their negative controls, run on `jobs` threads), columns and trajectory "
      "(trajectory.csv's), events, warnings and the resolved scenario.");
}

}  // namespace

void DefineStudies(py::module_& m) {
  DefineRunAccuracy(m);
  DefineRunIdloop(m);
  DefineRunUub(m);
  DefineRunPlan(m);
  DefineRunPlantDemo(m);
  DefineRunNavigation(m);
}

}  // namespace mobman::python
