// The XDMF index of an output file (core/output/output_file.hpp), which lets
// ParaView (or VisIt) open the snapshots of the .h5 file as a time series:
// one temporal collection whose member k is snapshot k, a spatial collection
// of the particles (a point cloud) and the gas (a 2-D co-rectilinear mesh).
// The file is written once with no snapshot; each snapshot then appends its
// grid in place of the closing tags, the grid and the closing tags in one
// write, so that the file stays a complete document and a snapshot costs
// the same however many came before it (docs/output.md).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/output/output_file.hpp"

namespace dpm {

namespace {

// The first `rows` particles of snapshot k of a particle dataset [C, N(,
// width)] as an XDMF hyperslab (rows = n_k, the snapshot's particle count;
// the rows after them are fill, docs/output.md): cols < 0 all `width`
// columns, cols > 0 column `col` of `cols`, cols = 0 a rank-2 dataset.
std::string particle_slab(const std::string& file, const std::string& ds, long C, long N, long rows, long width, long k,
                          long cols, long col, const char* type) {
  std::ostringstream o;
  o << "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" << rows << (cols < 0 ? " " + std::to_string(width) : "")
    << "\" Type=\"HyperSlab\">\n";
  if (cols < 0) {
    o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0 1 1 1 1 " << rows << " " << width
      << "</DataItem>\n";
    o << "<DataItem Dimensions=\"" << C << " " << N << " " << width << "\" NumberType=\"" << type
      << "\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << ds << "</DataItem>\n";
  } else if (cols > 0) {
    o << "<DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 " << col << " 1 1 1 1 " << rows << " 1"
      << "</DataItem>\n";
    o << "<DataItem Dimensions=\"" << C << " " << N << " " << cols << "\" NumberType=\"" << type
      << "\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << ds << "</DataItem>\n";
  } else {
    o << "<DataItem Dimensions=\"3 2\" Format=\"XML\">" << k << " 0 1 1 1 " << rows << "</DataItem>\n";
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

namespace {

const char kXdmfTail[] = "</Grid>\n</Domain>\n</Xdmf>\n";

}  // namespace

// snapshot k's `n` particles (n > 0): a Polyvertex grid with its point data
void OutputFile::write_xdmf_particles(std::ostream& x, long k, long n) const {
  const long C = snap_cap_, N = n_, D = dim_, R = dim_ == 2 ? 1 : 3;
  auto slab = [&](const std::string& ds, long cols, long col, const char* type) {
    return particle_slab(h5_name_, ds, C, N, n, ds == "particles/angular_velocity" ? R : D, k, cols, col, type);
  };
  x << "<Grid Name=\"particles\" GridType=\"Uniform\">\n"
    << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
    << "<Geometry GeometryType=\"" << (D == 2 ? "XY" : "XYZ") << "\">\n"
    << slab("particles/position", -1, 0, "Float") << "</Geometry>\n";
  if (D == 3) {
    x << "<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << slab("particles/velocity", -1, 0, "Float") << "</Attribute>\n"
      << "<Attribute Name=\"angular_velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << slab("particles/angular_velocity", -1, 0, "Float") << "</Attribute>\n";
  } else {
    const char* comp[2] = {"velocity_x", "velocity_y"};
    for (int c = 0; c < 2; ++c)
      x << "<Attribute Name=\"" << comp[c] << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << slab("particles/velocity", D, c, "Float") << "</Attribute>\n";
    x << "<Attribute Name=\"angular_velocity\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << slab("particles/angular_velocity", 1, 0, "Float") << "</Attribute>\n";
  }
  x << "<Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
    << slab("particles/radius", 0, 0, "Float") << "</Attribute>\n"
    << "<Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n"
    << slab("particles/species", 0, 0, "Int") << "</Attribute>\n"
    << "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
    << slab("particles/id", 0, 0, "Int") << "</Attribute>\n"
    << "</Grid>\n";
}

// snapshot k's gas: a 2-D co-rectilinear mesh of (ny + 1) x (nx + 1) nodes,
// cell-centred void fraction, pressure and velocity components
void OutputFile::write_xdmf_gas(std::ostream& x, long k) const {
  const long C = snap_cap_, NX = gnx_, NY = gny_;
  auto slab = [&](const std::string& ds, long comps, long comp) {
    return cell_slab(h5_name_, ds, C, NX, NY, k, comps, comp);
  };
  x << "<Grid Name=\"gas\" GridType=\"Uniform\">\n"
    << "<Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << NY + 1 << " " << NX + 1 << "\"/>\n"
    << "<Geometry GeometryType=\"ORIGIN_DXDY\">\n"
    << "<DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 0</DataItem>\n"
    << "<DataItem Dimensions=\"2\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << gdy_ << " " << gdx_
    << "</DataItem>\n</Geometry>\n";
  x << "<Attribute Name=\"void_fraction\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << slab("gas/void_fraction", 0, 0) << "</Attribute>\n"
    << "<Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << slab("gas/pressure", 0, 0) << "</Attribute>\n"
    << "<Attribute Name=\"gas_velocity_x\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << slab("gas/cell_velocity", 2, 0) << "</Attribute>\n"
    << "<Attribute Name=\"gas_velocity_y\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
    << slab("gas/cell_velocity", 2, 1) << "</Attribute>\n"
    << "</Grid>\n";
}

// the document without snapshots; keeps it open for the appends
void OutputFile::create_xdmf() {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n<Domain>\n"
    << "<Grid Name=\"" << scene_name_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::string head = x.str();
  const std::string tmp = xdmf_path_ + ".tmp";
  {
    std::ofstream f(tmp);
    f << head << kXdmfTail;
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), xdmf_path_.c_str()) != 0) throw std::runtime_error("cannot write " + xdmf_path_);
  xdmf_fd_ = ::open(xdmf_path_.c_str(), O_WRONLY | O_CLOEXEC);
  if (xdmf_fd_ < 0) throw std::runtime_error("cannot open " + xdmf_path_ + ": " + std::strerror(errno));
  xdmf_end_ = static_cast<long>(head.size());
}

// snapshot k at `time` with `particles` particles, in place of the closing
// tags, which follow it again. A snapshot without particles has no
// particle grid, rather than a Polyvertex grid of no points whose data
// items would have extent 0 (which XDMF readers are not known to take):
// its spatial collection holds the gas grid, or in a dry scene only its
// time; the XDMF 2 schema allows a collection of no grids (docs/output.md,
// "The XDMF file and ParaView").
void OutputFile::append_xdmf(long k, double time, long particles) {
  if (n_ == 0 && !gas_) return;
  std::ostringstream x;
  x.precision(17);
  x << "<Grid Name=\"snapshot_" << k << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n<Time Value=\"" << time
    << "\"/>\n";
  if (particles > 0) write_xdmf_particles(x, k, particles);
  if (gas_) write_xdmf_gas(x, k);
  x << "</Grid>\n";
  const std::string grid = x.str();
  const std::string out = grid + kXdmfTail;
  // one write: a reader (or a kill) sees the document before or after it
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t w = ::pwrite(xdmf_fd_, out.data() + done, out.size() - done, xdmf_end_ + static_cast<long>(done));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error("cannot write " + xdmf_path_ + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(w);
  }
  xdmf_end_ += static_cast<long>(grid.size());
}

}  // namespace dpm
