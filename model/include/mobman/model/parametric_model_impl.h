// Template definitions of parametric_model.h. Include this header only where
// a new scalar type is instantiated (e.g. ceres::Jet in identification/);
// double is instantiated in parametric_model.cc.
#ifndef MOBMAN_MODEL_PARAMETRIC_MODEL_IMPL_H_
#define MOBMAN_MODEL_PARAMETRIC_MODEL_IMPL_H_

#include <cmath>

#include "mobman/model/parametric_model.h"

namespace mobman {
namespace parametric_internal {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <typename T>
Mat3<T> Skew(const Vec3<T>& v) {
  Mat3<T> S;
  S << T(0), -v.z(), v.y(), v.z(), T(0), -v.x(), -v.y(), v.x(), T(0);
  return S;
}

// Rotation by angle q about the unit axis a (Rodrigues).
template <typename T>
Mat3<T> AxisAngle(const Eigen::Vector3d& a, const T& q) {
  using std::cos;
  using std::sin;
  const Mat3<T> K = Skew<T>(a.cast<T>());
  return Mat3<T>::Identity() + sin(q) * K + (T(1) - cos(q)) * (K * K);
}

// I v for the six inertia parameters (xx, xy, xz, yy, yz, zz) as L(v) iota.
template <typename T>
Eigen::Matrix<T, 3, 6> InertiaTimes(const Vec3<T>& v) {
  Eigen::Matrix<T, 3, 6> L = Eigen::Matrix<T, 3, 6>::Zero();
  L(0, 0) = v.x();
  L(0, 1) = v.y();
  L(0, 2) = v.z();
  L(1, 1) = v.x();
  L(1, 3) = v.y();
  L(1, 4) = v.z();
  L(2, 2) = v.x();
  L(2, 4) = v.y();
  L(2, 5) = v.z();
  return L;
}

/// Forward pass: velocities and accelerations of every link (link frames)
/// and rotor (joint frames).
template <typename T>
struct Kinematics {
  std::vector<Mat3<T>> R;         ///< R_parent_link
  std::vector<Vec3<T>> p;         ///< joint origin in parent frame
  std::vector<Mat3<T>> R0;        ///< R_parent_joint
  std::vector<Vec3<T>> w, dw, a;  ///< link angular velocity, acceleration, origin acceleration
  std::vector<Vec3<T>> wr, dwr;   ///< rotor angular velocity and acceleration (joint frame)
};

template <typename T>
Kinematics<T> ForwardPass(const ArmStructure& arm, const VectorX<T>& q, const VectorX<T>& qd,
                          const VectorX<T>& qdd, bool velocity, bool gravity) {
  const int n = arm.n();
  Kinematics<T> k;
  k.R.resize(n);
  k.p.resize(n);
  k.R0.resize(n);
  k.w.resize(n);
  k.dw.resize(n);
  k.a.resize(n);
  k.wr.resize(n);
  k.dwr.resize(n);
  Vec3<T> w = Vec3<T>::Zero(), dw = Vec3<T>::Zero();
  // Gravity as an upward acceleration of the base.
  Vec3<T> a = gravity ? Vec3<T>(-arm.gravity_base.cast<T>()) : Vec3<T>::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3<T> ax = arm.axis[i].cast<T>();
    const T qdi = velocity ? qd[i] : T(0);
    k.R0[i] = arm.X_parent_joint[i].linear().cast<T>();
    k.p[i] = arm.X_parent_joint[i].translation().cast<T>();
    k.R[i] = k.R0[i] * AxisAngle<T>(arm.axis[i], q[i]);
    const Mat3<T> Rt = k.R[i].transpose();
    const Vec3<T> a_i = Rt * (a + dw.cross(k.p[i]) + w.cross(w.cross(k.p[i])));
    const Vec3<T> wp = Rt * w;
    k.w[i] = wp + ax * qdi;
    k.dw[i] = Rt * dw + ax * qdd[i] + wp.cross(ax * qdi);
    k.a[i] = a_i;
    const Mat3<T> R0t = k.R0[i].transpose();
    const Vec3<T> wpj = R0t * w;
    const T N(arm.gear_ratio[i]);
    k.wr[i] = wpj + ax * (N * qdi);
    k.dwr[i] = R0t * dw + ax * (N * qdd[i]) + wpj.cross(ax * (N * qdi));
    w = k.w[i];
    dw = k.dw[i];
    a = k.a[i];
  }
  return k;
}

// Rotor moment per unit rotor inertia: Itilde dwr + wr x Itilde wr with
// Itilde = (1 + a a^T) / 2 (thin disc: axial J, transverse J / 2).
template <typename T>
Vec3<T> RotorMomentPerInertia(const Eigen::Vector3d& axis, const Vec3<T>& wr, const Vec3<T>& dwr) {
  const Vec3<T> ax = axis.cast<T>();
  const Mat3<T> It = T(0.5) * (Mat3<T>::Identity() + ax * ax.transpose());
  return It * dwr + wr.cross(It * wr);
}

}  // namespace parametric_internal

template <typename T>
VectorX<T> InverseDynamics(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q,
                           const VectorX<T>& qd, const VectorX<T>& qdd,
                           const DynamicsTerms& terms) {
  using namespace parametric_internal;
  using std::tanh;
  const int n = arm.n();
  const VectorX<T> acc = terms.inertia ? qdd : VectorX<T>(VectorX<T>::Zero(n));
  const Kinematics<T> k = ForwardPass<T>(arm, q, qd, acc, terms.velocity, terms.gravity);
  VectorX<T> tau(n);
  Vec3<T> f_next = Vec3<T>::Zero(), n_next = Vec3<T>::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const T m = pi[10 * i];
    const Vec3<T> h(pi[10 * i + 1], pi[10 * i + 2], pi[10 * i + 3]);
    Mat3<T> Io;
    Io << pi[10 * i + 4], pi[10 * i + 5], pi[10 * i + 6], pi[10 * i + 5], pi[10 * i + 7],
        pi[10 * i + 8], pi[10 * i + 6], pi[10 * i + 8], pi[10 * i + 9];
    Vec3<T> f = m * k.a[i] + k.dw[i].cross(h) + k.w[i].cross(k.w[i].cross(h));
    Vec3<T> nn = Io * k.dw[i] + k.w[i].cross(Io * k.w[i]) + h.cross(k.a[i]);
    if (i + 1 < n) {
      const Vec3<T> Rf = k.R[i + 1] * f_next;
      f += Rf;
      nn += k.R[i + 1] * n_next + k.p[i + 1].cross(Rf);
      // The rotor of joint i + 1 is carried by link i.
      const T J = pi[10 * n + i + 1];
      nn +=
          k.R0[i + 1] * (J * RotorMomentPerInertia<T>(arm.axis[i + 1], k.wr[i + 1], k.dwr[i + 1]));
    }
    const Vec3<T> ax = arm.axis[i].cast<T>();
    const T J = pi[10 * n + i];
    const Vec3<T> nr = J * RotorMomentPerInertia<T>(arm.axis[i], k.wr[i], k.dwr[i]);
    tau[i] = ax.dot(nn) + T(arm.gear_ratio[i]) * ax.dot(nr);
    if (terms.friction) {
      tau[i] +=
          pi[11 * n + i] * qd[i] + pi[12 * n + i] * tanh(qd[i] / T(arm.coulomb_smoothing_speed));
    }
    f_next = f;
    n_next = nn;
  }
  return tau;
}

template <typename T>
MatrixX<T> Regressor(const ArmStructure& arm, const VectorX<T>& q, const VectorX<T>& qd,
                     const VectorX<T>& qdd) {
  using namespace parametric_internal;
  using std::tanh;
  const int n = arm.n();
  const int P = arm.numParameters();
  const Kinematics<T> k = ForwardPass<T>(arm, q, qd, qdd, true, true);
  MatrixX<T> Y = MatrixX<T>::Zero(n, P);
  // W: wrench at the current link's origin (rows: force 0-2, moment 3-5), as
  // a linear function of pi.
  MatrixX<T> W = MatrixX<T>::Zero(6, P);
  for (int i = n - 1; i >= 0; --i) {
    if (i + 1 < n) {
      const Mat3<T>& R = k.R[i + 1];
      const Mat3<T> PR = Skew<T>(k.p[i + 1]) * R;
      MatrixX<T> Wn(6, P);
      Wn.topRows(3) = R * W.topRows(3);
      Wn.bottomRows(3) = R * W.bottomRows(3) + PR * W.topRows(3);
      W = Wn;
      W.block(3, 10 * n + i + 1, 3, 1) +=
          k.R0[i + 1] * RotorMomentPerInertia<T>(arm.axis[i + 1], k.wr[i + 1], k.dwr[i + 1]);
    }
    // Own link: f = m a + (dw x + w x w x) h; n = L(dw) iota + w x L(w) iota - a x h.
    const Mat3<T> Sw = Skew<T>(k.w[i]);
    W.block(0, 10 * i, 3, 1) += k.a[i];
    W.block(0, 10 * i + 1, 3, 3) += Skew<T>(k.dw[i]) + Sw * Sw;
    W.block(3, 10 * i + 1, 3, 3) += -Skew<T>(k.a[i]);
    W.block(3, 10 * i + 4, 3, 6) += InertiaTimes<T>(k.dw[i]) + Sw * InertiaTimes<T>(k.w[i]);
    const Vec3<T> ax = arm.axis[i].cast<T>();
    Y.row(i) = ax.transpose() * W.bottomRows(3);
    Y(i, 10 * n + i) +=
        T(arm.gear_ratio[i]) * ax.dot(RotorMomentPerInertia<T>(arm.axis[i], k.wr[i], k.dwr[i]));
    Y(i, 11 * n + i) = qd[i];
    Y(i, 12 * n + i) = tanh(qd[i] / T(arm.coulomb_smoothing_speed));
  }
  return Y;
}

template <typename T>
MatrixX<T> MassMatrix(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q) {
  const int n = arm.n();
  MatrixX<T> M(n, n);
  const VectorX<T> zero = VectorX<T>::Zero(n);
  DynamicsTerms terms;
  terms.velocity = false;
  terms.gravity = false;
  terms.friction = false;
  for (int j = 0; j < n; ++j) {
    VectorX<T> e = VectorX<T>::Zero(n);
    e[j] = T(1);
    M.col(j) = InverseDynamics<T>(arm, pi, q, zero, e, terms);
  }
  return T(0.5) * (M + M.transpose());
}

template <typename T>
VectorX<T> BiasForces(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q,
                      const VectorX<T>& qd) {
  DynamicsTerms terms;
  terms.inertia = false;
  terms.friction = false;
  return InverseDynamics<T>(arm, pi, q, qd, VectorX<T>(VectorX<T>::Zero(arm.n())), terms);
}

template <typename T>
VectorX<T> GravityForces(const ArmStructure& arm, const VectorX<T>& pi, const VectorX<T>& q) {
  DynamicsTerms terms;
  terms.inertia = false;
  terms.velocity = false;
  terms.friction = false;
  const VectorX<T> zero = VectorX<T>::Zero(arm.n());
  return InverseDynamics<T>(arm, pi, q, zero, zero, terms);
}

}  // namespace mobman

#endif  // MOBMAN_MODEL_PARAMETRIC_MODEL_IMPL_H_
