// The equal-area partition of a particle's surface (orientation-resolved particles).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "hearth_sphere_cells.h"

using namespace hearth;

namespace {
const int kCounts[] = {1, 2, 4, 6, 12, 24, 48, 96, 192, 384, 768};

// The discrete Laplace-Beltrami operator of the two-point flux on the faces,
// applied to the field z (an l = 1 harmonic: exact -2 z); the relative L1 error.
double laplacian_error(const SphereCells &cells) {
  double err = 0.0, norm = 0.0;
  const double omega = cells.solid_angle();
  for (int c = 0; c < cells.size(); c++) {
    double sum = 0.0;
    for (size_t k = 0; k < cells.faces(c).size(); k++) {
      const CellFace &f = cells.faces(c)[k];
      sum += f.edge / f.distance * (cells.centre(f.other)[2] - cells.centre(c)[2]);
    }
    err += std::fabs(sum / omega + 2.0 * cells.centre(c)[2]) * omega;
    norm += std::fabs(2.0 * cells.centre(c)[2]) * omega;
  }
  return err / norm;
}
}  // namespace

TEST(SphereCells, EqualAreasAndZones) {
  for (int n : kCounts) {
    SphereCells cells(n);
    ASSERT_EQ(cells.size(), n);
    const std::vector<double> &lim = cells.zone_limits();
    EXPECT_DOUBLE_EQ(lim.front(), 0.0);
    EXPECT_DOUBLE_EQ(lim.back(), kPi);
    // every zone holds a whole number of cells of area 4 pi / n
    for (size_t z = 0; z + 1 < lim.size(); z++) {
      ASSERT_LT(lim[z], lim[z + 1]);
      const double cells_in_zone =
          2.0 * kPi * (std::cos(lim[z]) - std::cos(lim[z + 1])) / cells.solid_angle();
      EXPECT_NEAR(cells_in_zone, std::floor(cells_in_zone + 0.5), 1e-9)
          << "n " << n << " zone " << z;
    }
  }
}

TEST(SphereCells, CountsThatLeaveARingAreRefused) {
  EXPECT_THROW(SphereCells(3), std::invalid_argument);
  EXPECT_THROW(SphereCells(0), std::invalid_argument);
}

TEST(SphereCells, DirectionsFindTheirCell) {
  std::srand(7);
  for (int n : kCounts) {
    SphereCells cells(n);
    for (int c = 0; c < n; c++) {
      const double *p = cells.centre(c);
      EXPECT_NEAR(p[0] * p[0] + p[1] * p[1] + p[2] * p[2], 1.0, 1e-12);
      EXPECT_EQ(cells.cell_of(p[0], p[1], p[2]), c) << "n " << n;
      EXPECT_EQ(cells.cell_of(3 * p[0], 3 * p[1], 3 * p[2]), c);  // any length
    }
    // random directions: counted per cell, equal areas give equal counts
    std::vector<int> hits(n, 0);
    const int draws = 2000 * n;
    for (int k = 0; k < draws; k++) {
      double x, y, z, r2;
      do {
        x = 2.0 * std::rand() / RAND_MAX - 1;
        y = 2.0 * std::rand() / RAND_MAX - 1;
        z = 2.0 * std::rand() / RAND_MAX - 1;
        r2 = x * x + y * y + z * z;
      } while (r2 > 1.0 || r2 < 1e-6);
      hits[cells.cell_of(x, y, z)]++;
    }
    for (int c = 0; c < n; c++) EXPECT_NEAR(hits[c], 2000, 6 * std::sqrt(2000.0)) << "n " << n;
  }
}

TEST(SphereCells, FacesAreSymmetricAndCloseEveryCell) {
  for (int n : kCounts) {
    SphereCells cells(n);
    double total_edge = 0.0;
    for (int c = 0; c < n; c++) {
      for (size_t k = 0; k < cells.faces(c).size(); k++) {
        const CellFace &f = cells.faces(c)[k];
        ASSERT_NE(f.other, c);
        ASSERT_GT(f.distance, 0.0);
        bool found = false;
        for (size_t j = 0; j < cells.faces(f.other).size(); j++) {
          const CellFace &g = cells.faces(f.other)[j];
          if (g.other == c) {
            found = true;
            EXPECT_DOUBLE_EQ(g.edge, f.edge);
            EXPECT_DOUBLE_EQ(g.distance, f.distance);
          }
        }
        EXPECT_TRUE(found);
        total_edge += f.edge;
      }
    }
    if (n >= 3) {
      // the caps' rims: each cap cell's faces add up to its circumference 2 pi sin(theta_c)
      double cap = 0.0;
      for (size_t k = 0; k < cells.faces(0).size(); k++) cap += cells.faces(0)[k].edge;
      EXPECT_NEAR(cap, 2.0 * kPi * std::sin(cells.zone_limits()[1]), 1e-9) << "n " << n;
    }
    EXPECT_GE(total_edge, 0.0);
  }
}

// The two-point flux between centroids converges to the Laplace-Beltrami
// operator on these cells as they get finer (tangential conduction).
TEST(SphereCells, TangentialConductionConverges) {
  const double e48 = laplacian_error(SphereCells(48));
  const double e192 = laplacian_error(SphereCells(192));
  const double e768 = laplacian_error(SphereCells(768));
  EXPECT_LT(e192, e48);
  EXPECT_LT(e768, e192);
  EXPECT_LT(e192, 0.10);
}
