#include "formsim/geom/nearest.hpp"

#include <limits>

namespace formsim::geom {
namespace {
// Cell coordinates are clamped to this magnitude (a query kilometres away still gets a finite ring).
constexpr double kMaxCells = 1e12;
}  // namespace

long long GridIndex::CellX(double x) const {
  return static_cast<long long>(std::floor(std::clamp((x - x0_) / h_, -kMaxCells, kMaxCells)));
}
long long GridIndex::CellY(double y) const {
  return static_cast<long long>(std::floor(std::clamp((y - y0_) / h_, -kMaxCells, kMaxCells)));
}

void GridIndex::Build(std::span<const Aabb2> boxes, double min_cell) {
  n_ = boxes.size();
  boxes_.assign(boxes.begin(), boxes.end());
  if (n_ == 0) {
    nx_ = ny_ = 0;
    return;
  }
  double xmin = boxes[0].min_x, ymin = boxes[0].min_y, xmax = boxes[0].max_x, ymax = boxes[0].max_y, size = 0.0;
  for (const Aabb2& b : boxes) {
    xmin = std::min(xmin, b.min_x);
    ymin = std::min(ymin, b.min_y);
    xmax = std::max(xmax, b.max_x);
    ymax = std::max(ymax, b.max_y);
    size = std::max(size, std::min(b.max_x - b.min_x, b.max_y - b.min_y));
  }
  const double w = std::max(xmax - xmin, 1e-9), hgt = std::max(ymax - ymin, 1e-9);
  const double n = static_cast<double>(n_);
  h_ = std::max({std::sqrt(w * hgt / n), min_cell, size});
  const double max_cells = 4.0 * n + 64.0;
  while ((std::floor(w / h_) + 1.0) * (std::floor(hgt / h_) + 1.0) > max_cells) h_ *= 1.5;
  x0_ = xmin;
  y0_ = ymin;
  nx_ = static_cast<long long>(std::floor(w / h_)) + 1;
  ny_ = static_cast<long long>(std::floor(hgt / h_)) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_ * ny_);
  start_.assign(cells + 1, 0);
  auto range = [&](const Aabb2& b, long long& ax, long long& bx, long long& ay, long long& by) {
    ax = std::clamp(CellX(b.min_x), 0LL, nx_ - 1);
    bx = std::clamp(CellX(b.max_x), 0LL, nx_ - 1);
    ay = std::clamp(CellY(b.min_y), 0LL, ny_ - 1);
    by = std::clamp(CellY(b.max_y), 0LL, ny_ - 1);
  };
  for (const Aabb2& b : boxes) {
    long long ax, bx, ay, by;
    range(b, ax, bx, ay, by);
    for (long long iy = ay; iy <= by; ++iy)
      for (long long ix = ax; ix <= bx; ++ix) ++start_[static_cast<std::size_t>(iy * nx_ + ix) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  ids_.resize(start_[cells]);
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n_; ++i) {
    long long ax, bx, ay, by;
    range(boxes[i], ax, bx, ay, by);
    for (long long iy = ay; iy <= by; ++iy)
      for (long long ix = ax; ix <= bx; ++ix) ids_[fill_[static_cast<std::size_t>(iy * nx_ + ix)]++] = static_cast<std::uint32_t>(i);
  }
}

}  // namespace formsim::geom
