#include "output.hpp"

#include <cmath>
#include <cstdio>

#include "kernels.hpp"
#include "underride/common/csv.hpp"
#include "underride/common/error.hpp"

namespace underride::fe::detail {
namespace {

std::FILE* Open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr)
    throw InputError(InputError::Detail{{path, 0}, "", "cannot write file", "", "", "check that the output directory is writable"});
  return f;
}

double VonMises(const double* s) {
  const double a = s[0] - s[1], b = s[1] - s[2], c = s[2] - s[0];
  return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

}  // namespace

void WriteVtu(const std::string& path, const Engine& eng) {
  std::FILE* f = Open(path);
  std::size_t ncell = 0, nconn = 0;
  for (const Block& b : eng.blocks) {
    for (std::size_t e = 0; e < b.elem.size(); ++e) {
      ++ncell;
      if (b.kind == BlockKind::kShell) {
        const Index* cn = &b.conn[4 * e];
        nconn += cn[3] == cn[2] ? 3 : 4;
      } else if (b.kind == BlockKind::kHex) {
        nconn += 8;
      } else {
        nconn += b.conn[2 * e + 1] == kNone ? 1 : 2;
      }
    }
  }
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
  std::fprintf(f, "<Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n", eng.nn, ncell);
  std::fprintf(f, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < eng.nn; ++i) std::fprintf(f, "%.9g %.9g %.9g\n", eng.x[3 * i], eng.x[3 * i + 1], eng.x[3 * i + 2]);
  std::fprintf(f, "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (const Block& b : eng.blocks)
    for (std::size_t e = 0; e < b.elem.size(); ++e) {
      const std::size_t npe = static_cast<std::size_t>(b.nodes_per_elem);
      const Index* cn = &b.conn[npe * e];
      std::size_t k = npe;
      if (b.kind == BlockKind::kShell && cn[3] == cn[2]) k = 3;
      if (b.kind == BlockKind::kDiscrete && cn[1] == kNone) k = 1;
      for (std::size_t j = 0; j < k; ++j) std::fprintf(f, "%d ", cn[j]);
      std::fputc('\n', f);
    }
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  std::size_t off = 0;
  for (const Block& b : eng.blocks)
    for (std::size_t e = 0; e < b.elem.size(); ++e) {
      const Index* cn = &b.conn[static_cast<std::size_t>(b.nodes_per_elem) * e];
      std::size_t k = static_cast<std::size_t>(b.nodes_per_elem);
      if (b.kind == BlockKind::kShell && cn[3] == cn[2]) k = 3;
      if (b.kind == BlockKind::kDiscrete && cn[1] == kNone) k = 1;
      off += k;
      std::fprintf(f, "%zu\n", off);
    }
  std::fprintf(f, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
  for (const Block& b : eng.blocks)
    for (std::size_t e = 0; e < b.elem.size(); ++e) {
      int type = 12;  // VTK_HEXAHEDRON
      if (b.kind == BlockKind::kShell) type = b.conn[4 * e + 3] == b.conn[4 * e + 2] ? 5 : 9;
      if (b.kind == BlockKind::kDiscrete) type = b.conn[2 * e + 1] == kNone ? 1 : 3;
      if (b.kind == BlockKind::kBeam) type = 3;
      std::fprintf(f, "%d\n", type);
    }
  std::fprintf(f, "</DataArray>\n</Cells>\n<PointData Vectors=\"displacement\">\n");
  std::fprintf(f, "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < eng.nn; ++i)
    std::fprintf(f, "%.9g %.9g %.9g\n", eng.x[3 * i] - eng.x0[3 * i], eng.x[3 * i + 1] - eng.x0[3 * i + 1], eng.x[3 * i + 2] - eng.x0[3 * i + 2]);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (std::size_t i = 0; i < eng.nn; ++i) std::fprintf(f, "%.9g %.9g %.9g\n", eng.v[3 * i], eng.v[3 * i + 1], eng.v[3 * i + 2]);
  std::fprintf(f, "</DataArray>\n</PointData>\n<CellData Scalars=\"plastic_strain\">\n");
  std::fprintf(f, "<DataArray type=\"Int32\" Name=\"part\" format=\"ascii\">\n");
  for (const Block& b : eng.blocks)
    for (std::size_t e = 0; e < b.elem.size(); ++e) std::fprintf(f, "%d\n", eng.model->parts[static_cast<std::size_t>(b.part)].id);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"stress\" NumberOfComponents=\"6\" format=\"ascii\">\n");
  std::vector<double> vm, ep, th;
  for (const Block& b : eng.blocks)
    for (std::size_t e = 0; e < b.elem.size(); ++e) {
      double s[6] = {0, 0, 0, 0, 0, 0};
      double emax = 0.0;
      const std::size_t np = static_cast<std::size_t>(b.npts);
      if (b.kind != BlockKind::kDiscrete) {
        for (std::size_t k = 0; k < np; ++k) {
          const PointState& p = b.pts[e * np + k];
          for (int j = 0; j < 6; ++j) s[j] += p.s[j] / static_cast<double>(np);
          emax = std::max(emax, p.eps_p);
        }
        if (b.kind == BlockKind::kShell) {
          double R[3][3], g[6];
          ShellFrame(eng, &b.conn[4 * e], R);
          ShellStressToGlobal(R, s, g);
          for (int j = 0; j < 6; ++j) s[j] = g[j];
        }
      } else {
        s[0] = b.aux[3 * e + 1];  // axial force
      }
      std::fprintf(f, "%.6g %.6g %.6g %.6g %.6g %.6g\n", s[0], s[1], s[2], s[3], s[4], s[5]);
      vm.push_back(VonMises(s));
      ep.push_back(emax);
      th.push_back(b.kind == BlockKind::kShell ? b.thick[e] : 0.0);
    }
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"von_mises\" format=\"ascii\">\n");
  for (double v : vm) std::fprintf(f, "%.6g\n", v);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"plastic_strain\" format=\"ascii\">\n");
  for (double v : ep) std::fprintf(f, "%.6g\n", v);
  std::fprintf(f, "</DataArray>\n<DataArray type=\"Float64\" Name=\"thickness\" format=\"ascii\">\n");
  for (double v : th) std::fprintf(f, "%.6g\n", v);
  std::fprintf(f, "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
  CloseWritten(f, path);
}

void WritePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& states) {
  std::FILE* f = Open(path);
  std::fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n");
  for (const auto& [t, file] : states)
    std::fprintf(f, "<DataSet timestep=\"%.9g\" group=\"\" part=\"0\" file=\"%s\"/>\n", t, file.c_str());
  std::fprintf(f, "</Collection>\n</VTKFile>\n");
  CloseWritten(f, path);
}

}  // namespace underride::fe::detail
