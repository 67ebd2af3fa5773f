// The XDMF index of an output file (core/output/output_file.hpp), which lets
// ParaView (or VisIt) open the snapshots of the .h5 file as a time series:
// the particles as point clouds, the gas as a 2-D co-rectilinear mesh.
// Rewritten after every snapshot (into a temporary file, then renamed).
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/output/output_file.hpp"

namespace dpm {

namespace {

// One snapshot k of a particle dataset [C, N(, width)] as an XDMF hyperslab:
// cols < 0 all `width` columns, cols > 0 column `col` of `cols`, cols = 0 a
// rank-2 dataset.
std::string particle_slab(const std::string& file, const std::string& ds, long C, long N, long width, long k, long cols,
                          long col, const char* type) {
  std::ostringstream o;
  o << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << N << (cols < 0 ? " " + std::to_string(width) : "")
    << "\" Type=\"HyperSlab\">\n";
  if (cols < 0) {
    o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0 1 1 1 1 " << N << " " << width << "</DataItem>\n";
    o << "<DataItem Dimensions=\"" << C << " " << N << " " << width << "\" NumberType=\"" << type
      << "\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << ds << "</DataItem>\n";
  } else if (cols > 0) {
    o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 " << col << " 1 1 1 1 " << N << " 1"
      << "</DataItem>\n";
    o << "<DataItem Dimensions=\"" << C << " " << N << " " << cols << "\" NumberType=\"" << type
      << "\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << ds << "</DataItem>\n";
  } else {
    o << "<DataItem Dimensions=\"3 2\" Format=\"XML\">" << k << " 0 1 1 1 " << N << "</DataItem>\n";
    o << "<DataItem Dimensions=\"" << C << " " << N << "\" NumberType=\"" << type << "\" Precision=\""
      << (std::string(type) == "Int" ? 4 : 8) << "\" Format=\"HDF\">" << file << ":/" << ds << "</DataItem>\n";
  }
  o << "</DataItem>\n";
  return o.str();
}

// One snapshot k of a cell field [C, ny, nx(, comps)], component `comp`.
std::string cell_slab(const std::string& file, const std::string& ds, long C, long NX, long NY, long k, long comps,
                      long comp) {
  std::ostringstream o;
  o << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << NY << " " << NX << "\" Type=\"HyperSlab\">\n";
  if (comps == 0) {
    o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0 1 1 1 1 " << NY << " " << NX
      << "</DataItem>\n<DataItem Dimensions=\"" << C << " " << NY << " " << NX;
  } else {
    o << "<DataItem Dimensions=\"3 4\" Format=\"XML\">" << k << " 0 0 " << comp << " 1 1 1 1 1 " << NY << " " << NX
      << " 1</DataItem>\n<DataItem Dimensions=\"" << C << " " << NY << " " << NX << " " << comps;
  }
  o << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << ds << "</DataItem>\n</DataItem>\n";
  return o.str();
}

}  // namespace

void OutputFile::write_xdmf_particles(std::ostream& x) const {
  const long C = snap_cap_, N = n_, D = dim_, R = dim_ == 2 ? 1 : 3;
  auto slab = [&](const std::string& ds, long k, long cols, long col, const char* type) {
    return particle_slab(h5_name_, ds, C, N, ds == "particles/angular_velocity" ? R : D, k, cols, col, type);
  };
  x << "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < snap_times_.size(); ++k) {
    const long kk = static_cast<long>(k);
    x << "<Grid Name=\"snapshot_" << k << "\" GridType=\"Uniform\">\n<Time Value=\"" << snap_times_[k] << "\"/>\n"
      << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\" NodesPerElement=\"1\"/>\n"
      << "<Geometry GeometryType=\"" << (D == 2 ? "XY" : "XYZ") << "\">\n"
      << slab("particles/position", kk, -1, 0, "Float") << "</Geometry>\n";
    if (D == 3) {
      x << "<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << slab("particles/velocity", kk, -1, 0, "Float") << "</Attribute>\n"
        << "<Attribute Name=\"angular_velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << slab("particles/angular_velocity", kk, -1, 0, "Float") << "</Attribute>\n";
    } else {
      const char* comp[2] = {"velocity_x", "velocity_y"};
      for (int c = 0; c < 2; ++c)
        x << "<Attribute Name=\"" << comp[c] << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
          << slab("particles/velocity", kk, D, c, "Float") << "</Attribute>\n";
      x << "<Attribute Name=\"angular_velocity\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << slab("particles/angular_velocity", kk, 1, 0, "Float") << "</Attribute>\n";
    }
    x << "<Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/radius", kk, 0, 0, "Float") << "</Attribute>\n"
      << "<Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/species", kk, 0, 0, "Int") << "</Attribute>\n"
      << "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/id", kk, 0, 0, "Int") << "</Attribute>\n"
      << "</Grid>\n";
  }
  x << "</Grid>\n";
}

// the gas grid: a 2-D co-rectilinear mesh of (ny + 1) x (nx + 1) nodes,
// cell-centred void fraction, pressure and velocity components
void OutputFile::write_xdmf_gas(std::ostream& x) const {
  const long C = snap_cap_, NX = gnx_, NY = gny_;
  auto slab = [&](const std::string& ds, long k, long comps, long comp) {
    return cell_slab(h5_name_, ds, C, NX, NY, k, comps, comp);
  };
  x << "<Grid Name=\"gas\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < snap_times_.size(); ++k) {
    const long kk = static_cast<long>(k);
    x << "<Grid Name=\"gas_" << k << "\" GridType=\"Uniform\">\n<Time Value=\"" << snap_times_[k] << "\"/>\n"
      << "<Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << NY + 1 << " " << NX + 1 << "\"/>\n"
      << "<Geometry GeometryType=\"ORIGIN_DXDY\">\n"
      << "<DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 0</DataItem>\n"
      << "<DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << gdy_ << " " << gdx_
      << "</DataItem>\n</Geometry>\n";
    x << "<Attribute Name=\"void_fraction\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << slab("gas/void_fraction", kk, 0, 0) << "</Attribute>\n"
      << "<Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << slab("gas/pressure", kk, 0, 0) << "</Attribute>\n"
      << "<Attribute Name=\"gas_velocity_x\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << slab("gas/cell_velocity", kk, 2, 0) << "</Attribute>\n"
      << "<Attribute Name=\"gas_velocity_y\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << slab("gas/cell_velocity", kk, 2, 1) << "</Attribute>\n"
      << "</Grid>\n";
  }
  x << "</Grid>\n";
}

void OutputFile::write_xdmf() const {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n<Domain>\n";
  if (n_ > 0) write_xdmf_particles(x);
  if (gas_) write_xdmf_gas(x);
  x << "</Domain>\n</Xdmf>\n";
  const std::string tmp = xdmf_path_ + ".tmp";
  {
    std::ofstream f(tmp);
    f << x.str();
  }
  std::rename(tmp.c_str(), xdmf_path_.c_str());
}

}  // namespace dpm
