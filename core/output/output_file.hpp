#pragma once
// HDF5 output (+ XDMF for ParaView; core/output/xdmf.cpp). The snapshot
// reader of placement kind = "file" is core/output/snapshot_reader.hpp.
//
// Layout of OUT/<name>.h5 (format "dpm-1"):
//   /                      attributes: format, dpm_version, git_hash, scene_name,
//                          scene_text, kokkos_backend, threads, dimension, domain,
//                          particle_count (N, the particle capacity below)
//   /species/name, /species/density          one entry per species
//   /snapshots/count       number of snapshots written (read this first)
//   /snapshots/time, /snapshots/step         [capacity]
//   /snapshots/particle_count [capacity]     n_k, the particles of snapshot k
//   /particles/position    [capacity, N, D]   m
//   /particles/velocity    [capacity, N, D]   m/s
//   /particles/angular_velocity [capacity, N, 1 (2-D) or 3]  1/s
//   /particles/radius      [capacity, N]      m
//   /particles/species     [capacity, N]      index into /species/name
//   /particles/id          [capacity, N]      stable particle id
//   /series/count          number of time-series rows written
//   /series/<column>       [capacity]         see docs/output.md
//   /tracers/...           scenes with [tracers]: count, id, and per sample
//                          time, position, velocity (docs/output.md)
//   /gas/...               scenes with an enabled [gas]: grid geometry and
//                          flags, and per snapshot void_fraction, pressure,
//                          u, v and cell_velocity (docs/output.md)
// N is the particle capacity, the most particles a snapshot can hold (the
// fixed particle count of a scene without particle feeds). Record k of a
// /particles/* dataset holds its n_k <= N particles in rows 0 .. n_k - 1
// and the fill value (NaN, -1 for species and id) in the rows after them
// (docs/output.md, "Particle counts").
// Every dataset is allocated in full when the file is created and all
// metadata is flushed then; a snapshot is raw data written in place (with
// the pending time-series rows), a flush, then the counts, and a flush. So
// a snapshot that was reported as written survives a kill -9 of the run:
// nothing written later touches the file's structure. A snapshot writes the
// same bytes whether it is the first or the ten-thousandth, and whatever
// its particle count: its records in full (the fill rows included, so that
// a record written again with fewer particles keeps no stale rows), two
// counts, and its grid appended to the XDMF index.
#include <hdf5.h>

#include <iosfwd>
#include <string>
#include <vector>

#include "core/output/statistics_result.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"

namespace dpm {

class GasSolver;

struct RunInfo {
  std::string version;
  std::string git_hash;
  std::string backend;
  int threads = 1;
};

// Where a resumed run continues its output file (a checkpoint's counts).
struct OutputResume {
  long snapshots = 0;    // snapshots written before the checkpoint
  long series_rows = 0;  // time-series rows written before it
  long tracer_rows = 0;  // [tracers] samples written before it
};

class OutputFile {
 public:
  // `particle_capacity` is N, the most particles a snapshot may hold.
  OutputFile(const std::string& dir, const Scene& scene, const RunInfo& info, long particle_capacity,
             const std::vector<std::string>& series_columns);
  // Opens the file of an earlier run of the same scene to continue it from
  // a checkpoint (docs/output.md): the counts are set back to the
  // checkpoint's (what the run wrote after it is written again, with the
  // same bits) and the XDMF index is rewritten for those snapshots, with
  // their particle counts from /snapshots/particle_count. Throws
  // std::runtime_error when the file is missing or does not have the
  // scene's layout (`particle_capacity` included).
  OutputFile(const std::string& dir, const Scene& scene, long particle_capacity,
             const std::vector<std::string>& series_columns, const OutputResume& at);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Writes a snapshot (and the pending time-series rows), then flushes.
  // `gas` is the gas phase of a scene with [gas] (nullptr in a dry scene).
  // `p` holds at most the particle capacity (std::runtime_error otherwise);
  // the rows of the records after its particles are written with the fill.
  void write_snapshot(double time, long step, const HostParticles& p, const GasSolver* gas = nullptr);
  void append_series(const std::vector<double>& row);
  // One sample of the scene's [tracers] (core/output/tracer_output.cpp):
  // its time and, per tracer, position then velocity (Simulation::tracer_state).
  // Kept with the pending series rows and written with them.
  void append_tracers(double time, const std::vector<double>& state);
  // The averages of the scene's [[statistics]] from their running sums, in
  // /statistics/<name> (core/output/statistics_output.cpp, docs/output.md);
  // written at the end of a run (and when it stops), replacing earlier ones.
  void write_statistics(const std::vector<StatisticsResult>& stats);
  void flush_series();
  long snapshots_written() const { return snapshots_; }
  long series_rows_written() const { return series_rows_ + static_cast<long>(pending_.size()); }
  long tracer_rows_written() const { return tracer_rows_ + static_cast<long>(pending_tracer_times_.size()); }
  long snapshot_capacity() const { return snap_cap_; }
  long particle_capacity() const { return n_; }
  const std::string& path() const { return path_; }
  const std::string& xdmf_path() const { return xdmf_path_; }

 private:
  void set_names(const std::string& dir, const Scene& s);
  void set_gas_layout(const Scene& s);
  void write_run_attributes(const Scene& s, const RunInfo& info);
  void create_species(const Scene& s);
  void create_snapshots();
  void create_gas(const Scene& s);
  void create_series();
  void create_statistics(const Scene& s);
  void create_xdmf();
  void append_xdmf(long k, double time, long particles);
  void write_xdmf_particles(std::ostream& x, long k, long particles) const;
  void write_xdmf_gas(std::ostream& x, long k) const;
  void write_pending_series();
  void set_tracer_layout(const Scene& s);
  void create_tracers(const Scene& s);
  bool tracers_match(const Scene& s) const;
  bool write_pending_tracers();  // whether there were any
  void write_gas(const GasSolver& gas);
  std::string path_, xdmf_path_, h5_name_, scene_name_;
  int xdmf_fd_ = -1;
  long xdmf_end_ = 0;  // where the closing tags of the XDMF document begin
  bool gas_ = false;
  int gnx_ = 0, gny_ = 0;
  double gdx_ = 0.0, gdy_ = 0.0;
  hid_t file_ = -1;
  int dim_ = 2;
  long n_ = 0;  // the particle capacity N, the extent of /particles/*
  long snap_cap_ = 0, snapshots_ = 0;
  long series_cap_ = 0, series_rows_ = 0;
  std::vector<std::string> series_columns_;
  std::vector<std::vector<double>> pending_;
  long tracer_cap_ = 0, tracer_rows_ = 0, tracer_width_ = 0;  // [tracers]: samples, written, values per sample
  std::vector<double> pending_tracer_times_, pending_tracer_state_;
  std::vector<double> fill_double_;  // a record of fewer than N particles, padded
  std::vector<int> fill_int_;
};

}  // namespace dpm
