#include "envelope_json.h"

#include <cmath>
#include <fstream>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

namespace {

using Json = nlohmann::ordered_json;

Json Vector(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

Json ExtentJson(const EnvelopeExtent& e) {
  return {{"samples", e.samples},
          {"v", e.v},
          {"omega", e.omega},
          {"v_dot", e.v_dot},
          {"omega_dot", e.omega_dot},
          {"arm_speed", Vector(e.arm_speed)},
          {"arm_acceleration", Vector(e.arm_acceleration)},
          {"force", Vector(e.force)},
          {"force_rate", Vector(e.force_rate)}};
}

[[noreturn]] void Refuse(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

double Magnitude(const nlohmann::json& j, const std::string& where) {
  if (!j.is_number()) Refuse(where, "expected a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v) || v < 0) Refuse(where, FormatNumber(v) + ", must be finite and >= 0");
  return v;
}

const nlohmann::json& Member(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object()) Refuse(where, "expected an object");
  const auto it = j.find(key);
  if (it == j.end()) Refuse(where, std::string("missing '") + key + "'");
  return *it;
}

Eigen::VectorXd Magnitudes(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array()) Refuse(where, "expected an array of numbers, got " + j.dump());
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (size_t i = 0; i < j.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = Magnitude(j[i], where + "[" + std::to_string(i) + "]");
  return v;
}

EnvelopeExtent ExtentFromJson(const nlohmann::json& j, const std::string& where) {
  EnvelopeExtent e;
  const nlohmann::json& s = Member(j, "samples", where);
  if (!s.is_number_integer() || s.get<long>() < 0)
    Refuse(where + ".samples", "expected a count >= 0, got " + s.dump());
  e.samples = s.get<long>();
  e.v = Magnitude(Member(j, "v", where), where + ".v");
  e.omega = Magnitude(Member(j, "omega", where), where + ".omega");
  e.v_dot = Magnitude(Member(j, "v_dot", where), where + ".v_dot");
  e.omega_dot = Magnitude(Member(j, "omega_dot", where), where + ".omega_dot");
  e.arm_speed = Magnitudes(Member(j, "arm_speed", where), where + ".arm_speed");
  e.arm_acceleration =
      Magnitudes(Member(j, "arm_acceleration", where), where + ".arm_acceleration");
  e.force = Magnitudes(Member(j, "force", where), where + ".force");
  e.force_rate = Magnitudes(Member(j, "force_rate", where), where + ".force_rate");
  return e;
}

}  // namespace

nlohmann::ordered_json EnvelopeJson(const OperatingEnvelope& e) {
  return {{"turning_rate", OperatingEnvelope::kTurningRate},
          {"all", ExtentJson(e.all)},
          {"turning", ExtentJson(e.turning)}};
}

OperatingEnvelope EnvelopeFromJson(const nlohmann::json& j, const std::string& source) {
  const double rate = Magnitude(Member(j, "turning_rate", source), source + ".turning_rate");
  if (std::abs(rate - OperatingEnvelope::kTurningRate) > 1e-12) {
    Refuse(source + ".turning_rate", FormatNumber(rate) + ", this build counts turning from " +
                                         FormatNumber(OperatingEnvelope::kTurningRate) + " rad/s");
  }
  OperatingEnvelope e;
  e.all = ExtentFromJson(Member(j, "all", source), source + ".all");
  e.turning = ExtentFromJson(Member(j, "turning", source), source + ".turning");
  return e;
}

CertifiedEnvelope ReadCertifiedEnvelope(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("certified envelope '" + path + "': cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("certified envelope '" + path + "': not JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("envelope_covered")) {
    throw InputError("certified envelope '" + path +
                     "': no 'envelope_covered' (a mobman uub summary.json of a study whose "
                     "subsystems include arm_on_platform or platform)");
  }
  const std::string where = "certified envelope '" + path + "'";
  const auto robot = j.find("robot");
  if (robot == j.end() || !robot->is_string()) Refuse(where, "no 'robot' (a string) in it");
  const auto cert = j.find("envelope_certified");
  if (cert == j.end() || !cert->is_boolean()) Refuse(where, "no 'envelope_certified' (true/false)");
  if (!cert->get<bool>()) {
    Refuse(where, "envelope_certified is false: the study's whole-robot verdicts (" +
                      j.value("envelope_verdicts", nlohmann::json::object()).dump() +
                      ") do not all hold, so it certifies nothing");
  }
  CertifiedEnvelope c;
  c.path = path;
  c.robot = robot->get<std::string>();
  c.envelope = EnvelopeFromJson(j["envelope_covered"], where + ": envelope_covered");
  return c;
}

}  // namespace mobman
