// The surface of a particle split into cells of equal area, for
// orientation-resolved particles (a contact heats the side it touches): which cell a body-frame
// direction falls in, and the cells' neighbours for tangential conduction.
//
// The partition is zonal, after Leopardi's recursive zonal equal-area
// partition (Electron. Trans. Numer. Anal. 25, 2006): two polar caps of one
// cell each and collars between latitude circles, each collar split into
// equal sectors.  The collar boundaries are placed so that every collar
// holds an integer number of cells of area 4 pi / n exactly; the number of
// collars makes the cells as near square as the count allows.  No LIGGGHTS
// types: fix heat/shells and hearth-replay share it.
#ifndef HEARTH_SPHERE_CELLS_H
#define HEARTH_SPHERE_CELLS_H

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "hearth_heat_kernels.h"

namespace hearth {

// Most cells per shell a particle model takes (fix heat/shells cells,
// hearth-replay --cells): 10,000 cells of 10 shells are 100,000 nodes a particle.
const int kMaxCells = 10000;

// One face between two cells: the other cell, the length of the shared edge
// on the unit sphere [rad] and the distance of the two cells across it
// [rad], normal to the edge (which keeps the two-point flux consistent):
// across a circle of latitude the difference of the zones' area-mean
// colatitudes, across a meridian the arc between the sectors' middles
// along the zone's mean colatitude.
struct CellFace {
  int other;
  double edge;
  double distance;
};

class SphereCells {
 public:
  explicit SphereCells(int n) { build(n); }

  int size() const { return static_cast<int>(cell_zone_.size()); }
  // Solid angle of every cell [sr].
  double solid_angle() const { return 4.0 * kPi / size(); }
  const std::vector<CellFace> &faces(int c) const { return faces_[c]; }
  // Unit centroid direction of cell c (body frame).
  const double *centre(int c) const { return &centre_[3 * c]; }
  // Colatitude limits [rad] of the zones (0 .. pi), zone z from limit[z] to limit[z+1].
  const std::vector<double> &zone_limits() const { return limit_; }
  // Per zone: its number of cells, its first cell, and the azimuth of its
  // first sector's western boundary [rad] (sector s spans offset + s 2 pi / m).
  const std::vector<int> &zone_cells() const { return zone_cells_; }
  const std::vector<int> &zone_first() const { return zone_first_; }
  const std::vector<double> &zone_offsets() const { return offset_; }

  // The cell containing the body-frame direction (x, y, z) (need not be unit).
  int cell_of(double x, double y, double z) const {
    const double r = std::sqrt(x * x + y * y + z * z);
    const double theta = std::acos(std::max(-1.0, std::min(1.0, z / r)));
    int zone = static_cast<int>(std::upper_bound(limit_.begin() + 1, limit_.end() - 1, theta) -
                                limit_.begin()) -
               1;
    const int m = zone_cells_[zone];
    if (m == 1) return zone_first_[zone];
    double phi = std::atan2(y, x) - offset_[zone];
    phi -= 2.0 * kPi * std::floor(phi / (2.0 * kPi));
    int s = static_cast<int>(phi / (2.0 * kPi / m));
    if (s >= m) s = m - 1;
    return zone_first_[zone] + s;
  }

 private:
  std::vector<double> limit_;  // zone colatitude limits, size zones + 1
  std::vector<int> zone_cells_, zone_first_;
  std::vector<double> offset_;  // azimuth of each zone's first sector boundary
  std::vector<int> cell_zone_;
  std::vector<double> colatitude_;  // of each zone's centroids
  std::vector<double> centre_;
  std::vector<std::vector<CellFace>> faces_;

  void build(int n) {
    if (n < 1 || n == 3)
      throw std::invalid_argument(
          "sphere cells: the cell count must be 1, 2 or >= 4 "
          "(3 would leave a ring-shaped cell)");
    std::vector<int> cells;  // per zone, pole to pole
    if (n == 1) {
      cells.push_back(1);
    } else if (n == 2) {
      cells.push_back(1);
      cells.push_back(1);
    } else {
      const double area = 4.0 * kPi / n;
      const double cap = std::acos(1.0 - 2.0 / n);
      const int collars =
          std::max(1, static_cast<int>(std::floor((kPi - 2.0 * cap) / std::sqrt(area) + 0.5)));
      const double fit = (kPi - 2.0 * cap) / collars;
      cells.push_back(1);
      double carry = 0.0;
      for (int i = 0; i < collars; i++) {
        const double a = cap + i * fit, b = a + fit;
        const double ideal = 2.0 * kPi * (std::cos(a) - std::cos(b)) / area;
        int m = static_cast<int>(std::floor(ideal + carry + 0.5));
        carry += ideal - m;
        cells.push_back(m);
      }
      cells.push_back(1);
      int total = 0;
      for (size_t z = 0; z < cells.size(); z++) total += cells[z];
      cells[cells.size() - 2] += n - total;  // rounding leftovers (0 in exact arithmetic)
    }
    const int zones = static_cast<int>(cells.size());
    limit_.assign(zones + 1, 0.0);
    int below = 0;
    for (int z = 0; z < zones; z++) {
      below += cells[z];
      // the cap of all cells up to this zone has area 4 pi below / n
      limit_[z + 1] = z == zones - 1 ? kPi : std::acos(std::max(-1.0, 1.0 - 2.0 * below / n));
    }
    zone_cells_ = cells;
    zone_first_.assign(zones, 0);
    offset_.assign(zones, 0.0);
    for (int z = 1; z < zones; z++) zone_first_[z] = zone_first_[z - 1] + cells[z - 1];
    for (int z = 0; z < zones; z++)
      offset_[z] = (z % 2) * (cells[z] > 1 ? kPi / cells[z] : 0.0);  // staggered sectors
    cell_zone_.clear();
    centre_.clear();
    colatitude_.assign(zones, 0.0);
    for (int z = 0; z < zones; z++) {
      const double a = limit_[z], b = limit_[z + 1];
      for (int s = 0; s < cells[z]; s++) {
        cell_zone_.push_back(z);
        // centroid direction: the integral of the normal over the cell
        const double w = 2.0 * kPi / cells[z];
        const double p0 = offset_[z] + s * w, p1 = p0 + w;
        const double sin2 = 0.5 * (b - a) - 0.25 * (std::sin(2 * b) - std::sin(2 * a));
        const double sincos = 0.25 * (std::cos(2 * a) - std::cos(2 * b));
        double x = cells[z] > 1 ? (std::sin(p1) - std::sin(p0)) * sin2 : 0.0;
        double y = cells[z] > 1 ? (std::cos(p0) - std::cos(p1)) * sin2 : 0.0;
        double zz = w * sincos;
        if (zones == 1) zz = 1.0;  // one cell, the whole sphere: no direction of its own
        const double len = std::sqrt(x * x + y * y + zz * zz);
        centre_.push_back(x / len);
        centre_.push_back(y / len);
        centre_.push_back(zz / len);
      }
      // the zone's area-mean colatitude: where its temperature sits across a circle of
      // latitude (for a cap 2/3 of its radius near the pole, not the pole itself)
      colatitude_[z] = (std::sin(b) - b * std::cos(b) - std::sin(a) + a * std::cos(a)) /
                       (std::cos(a) - std::cos(b));
    }
    faces_.assign(n, std::vector<CellFace>());
    for (int z = 0; z < zones; z++) {
      const int m = cells[z];
      const double w = 2.0 * kPi / m;
      // within the zone: meridian edges of length b - a
      if (m > 1) {
        for (int s = 0; s < m; s++) {
          const int c = zone_first_[z] + s, next = zone_first_[z] + (s + 1) % m;
          add_face(c, next, limit_[z + 1] - limit_[z], std::sin(colatitude_[z]) * w);
        }
      }
      // with the next zone: the overlap of their sectors on the circle between them
      if (z + 1 < zones) {
        const double theta = limit_[z + 1], ring = std::sin(theta);
        const int m2 = cells[z + 1];
        const double w2 = 2.0 * kPi / m2;
        for (int s = 0; s < m; s++) {
          for (int t = 0; t < m2; t++) {
            const double overlap = arc_overlap(offset_[z] + s * w, w, offset_[z + 1] + t * w2, w2);
            if (overlap > 1e-12)
              add_face(zone_first_[z] + s, zone_first_[z + 1] + t, overlap * ring,
                       colatitude_[z + 1] - colatitude_[z]);
          }
        }
      }
    }
  }

  // Length of the intersection of two arcs [a, a + wa) and [b, b + wb) on a circle [rad].
  static double arc_overlap(double a, double wa, double b, double wb) {
    double total = 0.0;
    for (int k = -1; k <= 1; k++) {
      const double lo = std::max(a, b + 2.0 * kPi * k),
                   hi = std::min(a + wa, b + wb + 2.0 * kPi * k);
      if (hi > lo) total += hi - lo;
    }
    return std::min(total, std::min(wa, wb));
  }

  void add_face(int a, int b, double edge, double distance) {
    if (a == b) return;
    for (size_t k = 0; k < faces_[a].size(); k++) {
      if (faces_[a][k].other == b) {  // two sectors of a zone of two share both meridians
        faces_[a][k].edge += edge;
        for (size_t j = 0; j < faces_[b].size(); j++)
          if (faces_[b][j].other == a) faces_[b][j].edge += edge;
        return;
      }
    }
    CellFace fa = {b, edge, distance}, fb = {a, edge, distance};
    faces_[a].push_back(fa);
    faces_[b].push_back(fb);
  }
};

}  // namespace hearth

#endif
