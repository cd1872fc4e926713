#include "mobman/planning/reeds_shepp.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <cmath>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

namespace ob = ompl::base;

// Exposes OMPL's protected interpolation along a given path.
class RsSpace : public ob::ReedsSheppStateSpace {
 public:
  using ob::ReedsSheppStateSpace::ReedsSheppStateSpace;
  void along(const ob::State* from, const ReedsSheppPath& path, double t, ob::State* out) const {
    interpolate(from, path, t, out);
  }
};

// A segment shorter than this [units of rho] is rounding, not a piece of the
// path: OMPL returns the straight path between two aligned poses as a left
// turn, a straight and a left turn of +-1e-15, and the sign of such a
// vanishing turn is not a sense of travel (it made a band's bubble a
// reversal inside a straight forward stretch).
constexpr double kNegligible = 1e-9;

static bool Negligible(double length) { return std::abs(length) < kNegligible; }

struct ReedsShepp::Impl {
  explicit Impl(double rho)
      : space(rho), a(space.allocState()), b(space.allocState()), c(space.allocState()) {}
  ~Impl() {
    space.freeState(a);
    space.freeState(b);
    space.freeState(c);
  }
  void set(ob::State* s, const Pose2& p) const {
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(p.x, p.y);
    se2->setYaw(p.theta);
  }
  static Pose2 get(const ob::State* s) {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    return {se2->getX(), se2->getY(), se2->getYaw()};
  }
  RsSpace space;
  ob::State *a, *b, *c;  // scratch: one Impl per ReedsShepp, not shared across threads
};

ReedsShepp::ReedsShepp(double turning_radius) : rho_(turning_radius) {
  if (!(turning_radius >= limits::kMinTurningRadius &&
        turning_radius <= limits::kMaxTurningRadius)) {
    throw InputError("Invalid option: turning_radius = " + FormatNumber(turning_radius) +
                     ", must be " + "in [" + FormatNumber(limits::kMinTurningRadius) + ", " +
                     FormatNumber(limits::kMaxTurningRadius) +
                     "] [m] (docs/reliability.md#input-limits)");
  }
  impl_ = std::make_unique<Impl>(rho_);
}

ReedsShepp::~ReedsShepp() = default;
ReedsShepp::ReedsShepp(const ReedsShepp& other) : ReedsShepp(other.rho_) {}
ReedsShepp& ReedsShepp::operator=(const ReedsShepp& other) {
  if (this != &other) {
    rho_ = other.rho_;
    impl_ = std::make_unique<Impl>(rho_);
  }
  return *this;
}

double ReedsShepp::distance(const Pose2& a, const Pose2& b) const {
  impl_->set(impl_->a, a);
  impl_->set(impl_->b, b);
  return impl_->space.distance(impl_->a, impl_->b);
}

Pose2 ReedsShepp::interpolate(const Pose2& a, const Pose2& b, double t) const {
  impl_->set(impl_->a, a);
  impl_->set(impl_->b, b);
  impl_->space.interpolate(impl_->a, impl_->b, t, impl_->c);
  return Impl::get(impl_->c);
}

PathSegment ReedsShepp::firstSegment(const Pose2& a, const Pose2& b) const {
  impl_->set(impl_->a, a);
  impl_->set(impl_->b, b);
  const auto path = impl_->space.reedsShepp(impl_->a, impl_->b);
  PathSegment seg;
  for (int i = 0; i < 5; ++i) {
    if (Negligible(path.length_[i]) || path.type_[i] == ob::ReedsSheppStateSpace::RS_NOP) continue;
    seg.direction = path.length_[i] < 0 ? -1 : 1;
    seg.length = std::abs(path.length_[i]) * rho_;
    seg.turn = path.type_[i] == ob::ReedsSheppStateSpace::RS_LEFT    ? 1
               : path.type_[i] == ob::ReedsSheppStateSpace::RS_RIGHT ? -1
                                                                     : 0;
    break;
  }
  return seg;
}

int ReedsShepp::cusps(const Pose2& a, const Pose2& b) const {
  impl_->set(impl_->a, a);
  impl_->set(impl_->b, b);
  const auto path = impl_->space.reedsShepp(impl_->a, impl_->b);
  int n = 0, sense = 0;
  for (int i = 0; i < 5; ++i) {
    if (Negligible(path.length_[i]) || path.type_[i] == ob::ReedsSheppStateSpace::RS_NOP) continue;
    const int s = path.length_[i] < 0 ? -1 : 1;
    n += sense != 0 && s != sense;
    sense = s;
  }
  return n;
}

std::vector<PathSample> ReedsShepp::sample(const Pose2& a, const Pose2& b, double step) const {
  impl_->set(impl_->a, a);
  impl_->set(impl_->b, b);
  const auto path = impl_->space.reedsShepp(impl_->a, impl_->b);
  const double length = rho_ * path.length();  // OMPL's segments are in units of rho
  const int n = std::max(1, int(std::ceil(length / step)));
  std::vector<PathSample> out;
  out.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double t = double(k) / n;
    impl_->space.along(impl_->a, path, t, impl_->c);
    PathSample p;
    p.pose = k == n ? b : Impl::get(impl_->c);
    p.s = t * length;
    // The sense of travel: the sign of the segment that contains arc length s.
    double seg_start = 0.0;
    for (int i = 0; i < 5; ++i) {
      if (Negligible(path.length_[i])) continue;
      const double len = std::abs(path.length_[i]) * rho_;
      p.direction = path.length_[i] < 0 ? -1 : 1;
      if (p.s <= seg_start + len) break;
      seg_start += len;
    }
    out.push_back(p);
  }
  out.front().pose = a;
  return out;
}

}  // namespace mobman
