#pragma once
/// @file mesh_gen.hpp
/// Programmatic meshes for tests and benchmarks: structured hex bricks and shell plates, plus
/// small helpers to add materials, sections and parts. Everything returns/extends a plain Model.
#include <cmath>
#include <string>

#include "underride/fe/model.hpp"

namespace underride::fe::mesh {

/// Adds a material and returns its index.
inline Index AddMaterial(Model& m, Material mat) {
  if (mat.id == 0) mat.id = static_cast<int>(m.materials.size()) + 1;
  m.materials.push_back(std::move(mat));
  return static_cast<Index>(m.materials.size() - 1);
}

inline Material Elastic(double rho, double E, double nu) {
  Material mat;
  mat.type = MaterialType::kElastic;
  mat.density = rho;
  mat.youngs = E;
  mat.poisson = nu;
  return mat;
}

/// Bilinear elastic-plastic material (MAT 024 with a yield stress and a tangent modulus only).
inline Material Bilinear(double rho, double E, double nu, double yield, double tangent) {
  Material mat;
  mat.type = MaterialType::kPiecewiseLinear;
  mat.density = rho;
  mat.youngs = E;
  mat.poisson = nu;
  mat.yield = yield;
  mat.tangent = tangent;
  return mat;
}

/// Gives every node of the model the initial velocity v + ω × (x − center).
inline void MoveAllNodes(Model& m, Vec3 velocity, Vec3 omega = {0.0, 0.0, 0.0},
                         Vec3 center = {0.0, 0.0, 0.0}) {
  InitialVelocity iv;
  iv.nodes.reserve(m.nodes.size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) iv.nodes.push_back(static_cast<Index>(i));
  iv.velocity = velocity;
  iv.omega = omega;
  iv.center = center;
  m.initial_velocities.push_back(std::move(iv));
}

/// Adds a curve and returns its index.
inline Index AddCurve(Model& m, std::vector<double> x, std::vector<double> y,
                      Curve::Extrapolation ex = Curve::Extrapolation::kConstant) {
  Curve c;
  c.id = static_cast<int>(m.curves.size()) + 1;
  c.x = std::move(x);
  c.y = std::move(y);
  c.extrapolate = ex;
  m.curves.push_back(std::move(c));
  return static_cast<Index>(m.curves.size() - 1);
}

inline Index AddSection(Model& m, Section s) {
  if (s.id == 0) s.id = static_cast<int>(m.sections.size()) + 1;
  m.sections.push_back(std::move(s));
  return static_cast<Index>(m.sections.size() - 1);
}

/// *HOURGLASS IHQ/QM as a new hourglass set; returns its index (for AddPart).
inline Index AddHourglass(Model& m, int ihq, double qm) {
  Hourglass hg;
  hg.id = static_cast<int>(m.hourglasses.size()) + 1;
  hg.ihq = ihq;
  hg.qm = qm;
  m.hourglasses.push_back(hg);
  return static_cast<Index>(m.hourglasses.size() - 1);
}

/// A fixed, frictionless, infinite planar rigid wall through `point` with `normal` (toward the
/// nodes it holds back); returns its index.
inline Index AddFixedWall(Model& m, Vec3 normal, Vec3 point = {0.0, 0.0, 0.0}) {
  RigidWall w;
  w.id = static_cast<int>(m.rigid_walls.size()) + 1;
  w.normal = normal;
  w.point = point;
  m.rigid_walls.push_back(w);
  return static_cast<Index>(m.rigid_walls.size() - 1);
}

inline Index AddPart(Model& m, Index section, Index material, Index hourglass = kNone) {
  Part p;
  p.id = static_cast<int>(m.parts.size()) + 1;
  p.section = section;
  p.material = material;
  p.hourglass = hourglass;
  m.parts.push_back(p);
  return static_cast<Index>(m.parts.size() - 1);
}

inline Index AddNode(Model& m, double x, double y, double z) {
  Node n;
  n.id = static_cast<int>(m.nodes.size()) + 1;
  n.x = {x, y, z};
  m.nodes.push_back(n);
  return static_cast<Index>(m.nodes.size() - 1);
}

/// Structured brick [x0, x0+lx] × [0, ly] × [0, lz] of nx × ny × nz hexes in `part`.
/// Node (i, j, k) has index first + i + (nx+1)(j + (ny+1) k). Returns the first node index.
inline Index AddHexBrick(Model& m, Index part, int nx, int ny, int nz, double lx, double ly, double lz,
                         double x0 = 0.0) {
  const Index first = static_cast<Index>(m.nodes.size());
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) AddNode(m, x0 + lx * i / nx, ly * j / ny, lz * k / nz);
  auto id = [&](int i, int j, int k) { return first + i + (nx + 1) * (j + (ny + 1) * k); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        SolidElement e;
        e.id = static_cast<int>(m.solids.size()) + 1;
        e.part = part;
        e.n = {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
               id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        m.solids.push_back(e);
      }
  return first;
}

/// A straight line of n beams along x from x0 to x0 + length in `part` (no orientation node).
/// Node i has index first + i. Returns the first node index.
inline Index AddBeamLine(Model& m, Index part, int n, double length, double x0 = 0.0) {
  const Index first = static_cast<Index>(m.nodes.size());
  for (int i = 0; i <= n; ++i) AddNode(m, x0 + length * i / n, 0.0, 0.0);
  for (int i = 0; i < n; ++i) {
    BeamElement b;
    b.id = static_cast<int>(m.beams.size()) + 1;
    b.part = part;
    b.n = {first + i, first + i + 1, kNone};
    m.beams.push_back(b);
  }
  return first;
}

/// Structured plate [0, lx] × [0, ly] at z = 0 of nx × ny BT shells in `part`.
/// Node (i, j) has index first + i + (nx+1) j.
inline Index AddShellPlate(Model& m, Index part, int nx, int ny, double lx, double ly) {
  const Index first = static_cast<Index>(m.nodes.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) AddNode(m, lx * i / nx, ly * j / ny, 0.0);
  auto id = [&](int i, int j) { return first + i + (nx + 1) * j; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      ShellElement e;
      e.id = static_cast<int>(m.shells.size()) + 1;
      e.part = part;
      e.n = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      m.shells.push_back(e);
    }
  return first;
}

inline Section ShellSection(double t, int nip, int id = 0) {
  Section s;
  s.id = id;
  s.kind = SectionKind::kShell;
  s.elform = 2;
  s.nip = nip;
  s.thickness = {t, t, t, t};
  return s;
}

/// Integrated box beam section (square, outer width `width`, wall `wall`, nip points per side).
inline Section BoxBeamSection(double width, double wall, int nip, int id = 0) {
  Section s;
  s.id = id;
  s.kind = SectionKind::kBeam;
  s.shape = BeamShape::kBox;
  s.ts1 = s.tt1 = width;
  s.wall = wall;
  s.nip = nip;
  return s;
}

inline Section SolidSection(int id = 0) {
  Section s;
  s.id = id;
  s.kind = SectionKind::kSolid;
  s.elform = 1;
  return s;
}

inline Section DiscreteSection(int id = 0) {
  Section s;
  s.id = id;
  s.kind = SectionKind::kDiscrete;
  return s;
}

/// Table 4.1 (thesis; MODEL.md §9): yield stress of steel vs strain rate, Pa vs 1/s.
inline Index AddTable41Curve(Model& m) {
  return AddCurve(m, {0.001, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0},
                  {273e6, 298e6, 322e6, 372e6, 471e6, 570e6, 694e6});
}

/// Table 4.2 sheet steel as material 19 with the Table 4.1 rate curve (SI).
inline Material Mat19Steel(Index rate_curve) {
  Material mat;
  mat.type = MaterialType::kStrainRatePlasticity;
  mat.density = 7860.0;
  mat.youngs = 200e9;
  mat.poisson = 0.33;
  mat.tangent = 200e6;
  mat.yield_vs_rate = rate_curve;
  return mat;
}

}  // namespace underride::fe::mesh
