#include "runtime/gains.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ars::runtime {
namespace {

std::string check_scalar(const char* name, double value, bool strictly_positive) {
  if (!std::isfinite(value) || (strictly_positive ? value <= 0 : value < 0))
    return fmt::format("{}: expected a finite gain {} 0, found {}", name,
                       strictly_positive ? ">" : ">=", value);
  return {};
}

std::string check_diagonal(const char* name, const Eigen::VectorXd& d, int size, int joints,
                           bool strictly_positive) {
  if (d.size() != size)
    return fmt::format("{}: expected {} entries (3 + {} joints), found {}", name, size, joints,
                       d.size());
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (!std::isfinite(d(i)) || (strictly_positive ? d(i) <= 0 : d(i) < 0))
      return fmt::format("{}[{}]: expected a finite gain {} 0, found {}", name, i,
                         strictly_positive ? ">" : ">=", d(i));
  return {};
}

}  // namespace

std::string Gains::check(int num_joints) const {
  const int size = 3 + num_joints;
  for (std::string m :
       {check_scalar("outer.k1", outer.k1, true), check_scalar("outer.alpha1", outer.alpha1, false),
        check_scalar("outer.k2", outer.k2, true), check_scalar("outer.alpha2", outer.alpha2, false),
        check_diagonal("inner.K_r", inner.K_r, size, num_joints, true),
        check_diagonal("inner.alpha_r", inner.alpha_r, size, num_joints, false)})
    if (!m.empty()) return m;
  return {};
}

void Gains::validate(int num_joints) const {
  if (std::string m = check(num_joints); !m.empty()) throw std::invalid_argument(m);
}

Gains Gains::without_integral() const {
  Gains g = *this;
  g.outer.alpha1 = 0;
  g.outer.alpha2 = 0;
  g.inner.alpha_r.setZero();
  return g;
}

Gains Gains::paper_velocity_control() {
  Gains g;
  g.outer = {3.0, 5.0, 10.0, 5.0};
  g.inner.K_r.resize(8);
  g.inner.K_r << 10, 10, 10, 1000, 1000, 1000, 1000, 1000;
  g.inner.alpha_r.resize(8);
  g.inner.alpha_r << 5, 5, 5, 2500, 2500, 12500, 12500, 2500;
  return g;
}

Gains Gains::paper_visual_servo() {
  Gains g;
  g.outer = {1.0, 1.0, 10.0, 3.0};
  g.inner.K_r.resize(8);
  g.inner.K_r << 10, 10, 10, 100, 200, 100, 100, 100;
  g.inner.alpha_r.resize(8);
  g.inner.alpha_r << 1, 1, 1, 10, 10, 10, 10, 10;
  return g;
}

}  // namespace ars::runtime
