#pragma once
// Simple Morphological Filter, the raster stage (Pingel, Clarke & McBride 2013, "An improved
// simple morphological filter for the terrain classification of airborne LIDAR data", ISPRS J.
// Photogramm. Remote Sens. 77: 21-30, §2.1-2.3): a minimum surface on a raster, low outliers and
// empty cells inpainted, then openings with a disk whose radius grows one cell at a time; a cell
// whose surface drops under an opening by more than slope x radius is an object cell.
// PCL-free; used by the ground pipeline to vet ground seeds of airborne scans.
#include <cstddef>
#include <cstdint>
#include <vector>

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
  /// Low outliers: a cell more than low_depth below the median of the occupied cells within
  /// low_radius is left out of the surface (inpainted) and is not ground. low_radius 0 = off.
  double low_radius = 0.0;  ///< m, [0, 50]
  double low_depth = 1.0;   ///< m, > 0
  void validate() const;
};

struct SmrfResult {
  Status status = Status::kNotRun;
  int nx = 0, ny = 0;
  size_t occupied = 0, low_outliers = 0, objects = 0, ground = 0;
  double ms = 0;
};

/// The filter over `points` (local coordinates; NaN / no-return points are ignored). ground[k]
/// is 1 when point k is the minimum of a cell the filter keeps as ground, 0 otherwise. Fed the
/// column minima of a ColumnGrid with the same cell, every point is its cell's minimum.
/// Throws terramap::Error on invalid params or a raster of more than 2^28 cells.
SmrfResult smrfGround(const std::vector<Point>& points, const SmrfParams& params,
                      std::vector<uint8_t>& ground);

/// The filter over a raster of cell minima (row-major, nx x ny, cell edge params.cell; NaN =
/// empty cell). ground[c] is 1 for every non-empty cell kept as ground.
SmrfResult smrfRaster(const std::vector<float>& surface, int nx, int ny, const SmrfParams& params,
                      std::vector<uint8_t>& ground);

/// Grey-scale erosion (min) or dilation (max) of an nx x ny raster with a disk of `radius`
/// cells (offsets dx^2 + dy^2 <= radius^2), outside the raster ignored. Exposed for tests.
void morphDisk(const std::vector<float>& in, int nx, int ny, int radius, bool dilate,
               std::vector<float>& out);

}  // namespace terramap
