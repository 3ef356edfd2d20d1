#pragma once
/// @file batch_lanes.hpp (private to src/fe)
/// Pieces of UpdateStress3D written over the kBatchLanes lanes of the batched kernels
/// (shell_batch.cpp, hex_batch.cpp): the same IEEE operations per lane as the scalar function,
/// always inlined so that each target clone of a batched kernel compiles them for its ISA.
#include <cmath>
#include <vector>

#include "kernels.hpp"

namespace underride::fe::detail::lanes {

constexpr int W = kBatchLanes;

/// a[3n + i] of the N nodes n of each lane's element (cn: N node indices per element, the
/// lanes' elements one after another) as out[I][i][lane].
template <int N>
[[gnu::always_inline]] inline void GatherNodal(const std::vector<double>& a, const Index* cn, double (&out)[N][3][W]) {
  for (int l = 0; l < W; ++l)
    for (int I = 0; I < N; ++I) {
      const std::size_t n = 3 * static_cast<std::size_t>(cn[N * l + I]);
      for (int i = 0; i < 3; ++i) out[I][i][l] = a[n + static_cast<std::size_t>(i)];
    }
}

/// UpdateStress3D's elastic trial from sn: s = sn + λ tr(Δε) I + 2G Δε (tensor shears) and the
/// step's total effective strain rate √(⅔ Δε:Δε)/Δt, with Δε_zz = ezz (apart from de[2], so that
/// the plane-stress iteration can vary it).
[[gnu::always_inline]] inline void ElasticTrial(const double (&sn)[6][W], const double (&de)[6][W],
                                                const double (&ezz)[W], double lambda, double G, double dt,
                                                double (&s)[6][W], double (&rate)[W]) {
  for (int l = 0; l < W; ++l) {
    const double tr = de[0][l] + de[1][l] + ezz[l];
    const double dd = de[0][l] * de[0][l] + de[1][l] * de[1][l] + ezz[l] * ezz[l] +
                      2.0 * (de[3][l] * de[3][l] + de[4][l] * de[4][l] + de[5][l] * de[5][l]);
    rate[l] = std::sqrt(2.0 / 3.0 * dd) / dt;
    const double lt = lambda * tr;
    s[0][l] = sn[0][l] + (lt + 2.0 * G * de[0][l]);
    s[1][l] = sn[1][l] + (lt + 2.0 * G * de[1][l]);
    s[2][l] = sn[2][l] + (lt + 2.0 * G * ezz[l]);
    s[3][l] = sn[3][l] + 2.0 * G * de[3][l];
    s[4][l] = sn[4][l] + 2.0 * G * de[4][l];
    s[5][l] = sn[5][l] + 2.0 * G * de[5][l];
  }
}

/// UpdateStress3D's deviator ξ = s − ⅓ tr(s) I and ξ:ξ (tensor shears counted twice).
[[gnu::always_inline]] inline void Deviator(const double (&s)[6][W], double (&xi)[6][W], double (&j2x2)[W]) {
#pragma GCC unroll 1  // (a loop this short is otherwise unrolled whole before it can be vectorised)
  for (int l = 0; l < W; ++l) {
    const double mean = (s[0][l] + s[1][l] + s[2][l]) / 3.0;
    xi[0][l] = s[0][l] - mean;
    xi[1][l] = s[1][l] - mean;
    xi[2][l] = s[2][l] - mean;
    xi[3][l] = s[3][l];
    xi[4][l] = s[4][l];
    xi[5][l] = s[5][l];
    j2x2[l] = xi[0][l] * xi[0][l] + xi[1][l] * xi[1][l] + xi[2][l] * xi[2][l] +
              2.0 * (xi[3][l] * xi[3][l] + xi[4][l] * xi[4][l] + xi[5][l] * xi[5][l]);
  }
}

}  // namespace underride::fe::detail::lanes
