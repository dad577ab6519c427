#include "problems/nearest_in_half_planes.hpp"

#include <cmath>

namespace etdmpc::problems {
namespace {

bool inside_all(const std::vector<HalfPlane>& planes, const Eigen::Vector2d& d) {
  for (const HalfPlane& h : planes) {
    if (h.normal.dot(d) < h.offset - 1e-9 * (1.0 + std::abs(h.offset))) return false;
  }
  return true;
}

}  // namespace

std::optional<Eigen::Vector2d> nearest_in_half_planes(const std::vector<HalfPlane>& planes) {
  std::optional<Eigen::Vector2d> best;
  const auto consider = [&](const Eigen::Vector2d& d) {
    if ((!best || d.squaredNorm() < best->squaredNorm()) && inside_all(planes, d)) best = d;
  };
  consider(Eigen::Vector2d::Zero());
  if (best) return best;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const HalfPlane& a = planes[i];
    const double aa = a.normal.squaredNorm();
    if (aa == 0.0) continue;
    consider(a.normal * (a.offset / aa));  // the origin projected onto a's boundary
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const HalfPlane& b = planes[j];
      const double det = a.normal.x() * b.normal.y() - a.normal.y() * b.normal.x();
      // Nearly parallel boundaries meet far away or nowhere; their projections cover them.
      if (std::abs(det) <= 1e-12 * std::sqrt(aa * b.normal.squaredNorm())) continue;
      consider({(a.offset * b.normal.y() - b.offset * a.normal.y()) / det,
                (a.normal.x() * b.offset - b.normal.x() * a.offset) / det});
    }
  }
  return best;
}

}  // namespace etdmpc::problems
