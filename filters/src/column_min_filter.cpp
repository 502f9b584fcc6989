// Explicit instantiation of ColumnMinFilter for the point types terramap uses.
#include "terramap/filters/column_min_filter.hpp"

#include <pcl/filters/impl/filter_indices.hpp>

#include <algorithm>

namespace terramap {

template <typename PointT>
void ColumnMinFilter<PointT>::applyFilter(pcl::Indices& indices) {
  const PointCloud& cloud = *this->input_;
  const pcl::Indices& sel = *this->indices_;
  subset_ = sel;
  std::vector<Point> pts(sel.size());
  for (size_t k = 0; k < sel.size(); ++k) {
    const PointT& p = cloud[size_t(sel[k])];
    pts[k] = Point{p.x, p.y, p.z, 0.f};
  }
  grid_.build(pts.data(), pts.size(), params_);  // throws terramap::Error on bad params
  std::vector<char> is_min(sel.size(), 0);
  for (int32_t m : grid_.minima()) is_min[size_t(m)] = 1;
  indices.clear();
  if (this->extract_removed_indices_) this->removed_indices_->clear();
  for (size_t k = 0; k < sel.size(); ++k) {
    const bool keep = bool(is_min[k]) != this->negative_;
    if (keep) indices.push_back(sel[k]);
    else if (this->extract_removed_indices_) this->removed_indices_->push_back(sel[k]);
  }
}

template class ColumnMinFilter<pcl::PointXYZI>;

}  // namespace terramap
