#pragma once
// Simple Morphological Filter, the raster stage (Pingel, Clarke & McBride 2013, "An improved
// simple morphological filter for the terrain classification of airborne LIDAR data", ISPRS J.
// Photogramm. Remote Sens. 77: 21-30, §2.1-2.3): a minimum surface on a raster, its empty cells
// (and the low outliers the caller leaves out) inpainted, then openings with a disk whose radius grows one cell at a time; a cell
// whose surface drops under an opening by more than slope x radius is an object cell.
// PCL-free; used by the ground pipeline to vet ground seeds of airborne scans.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"

namespace terramap {

struct SmrfParams {
  /// Raster cell edge (m); Pingel's single setting 1 m. Valid [0.05, 100].
  double cell = 1.0;
  /// Largest opening radius (m); Pingel's single setting 18 m. Valid [cell, 500].
  double window = 18.0;
  /// Slope threshold, rise over run: a drop of more than slope * radius under the opening of
  /// that radius marks an object; Pingel 0.15. Valid [0.01, 10].
  double slope = 0.15;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<SmrfParams>& settings();
  void validate() const;
};

struct SmrfResult {
  Status status = Status::kNotRun;
  int nx = 0, ny = 0;
  size_t occupied = 0, objects = 0, ground = 0;
  double ms = 0;
};

/// The filter over a raster of cell minima (row-major, nx x ny, cell edge params.cell; NaN =
/// empty cell: no point, or a low outlier the caller leaves out). ground[c] is 1 for every
/// non-empty cell kept as ground. Throws terramap::Error on invalid params, a size mismatch or
/// a padded raster of more than 2^28 cells.
SmrfResult smrfRaster(const std::vector<float>& surface, int nx, int ny, const SmrfParams& params,
                      std::vector<uint8_t>& ground);

/// Grey-scale erosion (min) or dilation (max) of an nx x ny raster with a disk of `radius`
/// cells (offsets dx^2 + dy^2 <= radius^2), outside the raster ignored. Exposed for tests.
void morphDisk(const std::vector<float>& in, int nx, int ny, int radius, bool dilate,
               std::vector<float>& out);

}  // namespace terramap
