#include "mobman/identification/friction_model.h"

#include <cmath>
#include <sstream>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

std::string JointFriction::name() const {
  std::string s = asymmetric ? "asymmetric" : sigmoid ? "sigmoid" : "coulomb";
  if (offset) s += "+offset";
  return s;
}

int FrictionModel::numConstantColumns() const {
  int k = 0;
  for (const JointFriction& j : joints) k += j.constantColumn();
  return k;
}

bool FrictionModel::anySigmoid() const {
  for (const JointFriction& j : joints)
    if (j.sigmoid) return true;
  return false;
}

FrictionModel ParseFrictionModel(const std::string& spec, const std::vector<std::string>& joints,
                                 const std::string& what) {
  FrictionModel m;
  m.joints.assign(joints.size(), JointFriction{});
  std::vector<bool> named(joints.size(), false);
  auto parse_model = [&](const std::string& item, const std::string& text) {
    JointFriction f;
    std::stringstream ss(text);
    std::string term;
    int base_terms = 0;
    while (std::getline(ss, term, '+')) {
      if (term == "coulomb") {
        ++base_terms;
      } else if (term == "asymmetric") {
        f.asymmetric = true;
        ++base_terms;
      } else if (term == "sigmoid") {
        f.sigmoid = true;
        ++base_terms;
      } else if (term == "offset") {
        f.offset = true;
      } else {
        throw InputError(what + " '" + item + "': unknown friction term '" + term +
                         "' (expected coulomb, asymmetric or sigmoid, each optionally +offset)");
      }
    }
    if (base_terms > 1) {
      throw InputError(what + " '" + item +
                       "': give one of coulomb, asymmetric and sigmoid per joint");
    }
    if (f.asymmetric && f.offset) {
      throw InputError(what + " '" + item +
                       "': an asymmetric Coulomb term and a torque offset enter the torque "
                       "alike (fc+ s+ - fc- s- = fc tanh + (fc+ - fc-) / 2); choose one");
    }
    return f;
  };
  std::stringstream ss(spec);
  std::string item;
  bool any_default = false;
  JointFriction fallback;
  while (std::getline(ss, item, ',')) {
    const size_t b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    item = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    if (item.empty()) throw InputError(what + " '" + spec + "': an empty item");
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      fallback = parse_model(item, item);
      any_default = true;
      continue;
    }
    const std::string joint = item.substr(0, eq);
    size_t k = 0;
    while (k < joints.size() && joints[k] != joint) ++k;
    if (k == joints.size()) {
      std::string list;
      for (const std::string& j : joints) list += (list.empty() ? "" : ", ") + j;
      throw InputError(what + " '" + item + "': the arm has no joint '" + joint +
                       "' (joints: " + list + ")");
    }
    m.joints[k] = parse_model(item, item.substr(eq + 1));
    named[k] = true;
  }
  if (any_default) {
    for (size_t k = 0; k < joints.size(); ++k)
      if (!named[k]) m.joints[k] = fallback;
  }
  return m;
}

double SigmoidFriction(double qd, double f1, double f2, double f3, double* d) {
  const double a = 1.0 / (1.0 + std::exp(-f2 * (qd + f3)));
  const double a0 = 1.0 / (1.0 + std::exp(-f2 * f3));
  if (d != nullptr) {
    d[0] = a - a0;
    d[1] = f1 * (a * (1.0 - a) * (qd + f3) - a0 * (1.0 - a0) * f3);
    d[2] = f1 * (a * (1.0 - a) * f2 - a0 * (1.0 - a0) * f2);
  }
  return f1 * (a - a0);
}

}  // namespace mobman
