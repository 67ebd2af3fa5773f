// The [tracers] of a run in its output file (core/output/output_file.hpp,
// docs/output.md): per sample its time and each tracer's position and
// velocity, kept with the pending time-series rows and written with them,
// so that a counted sample is on disk as a counted series row is.
#include <cmath>
#include <vector>

#include "core/output/hdf5_helpers.hpp"
#include "core/output/output_file.hpp"

namespace dpm {

using namespace h5;

namespace {

// the samples a run of scene s takes: at start + k interval up to its end,
// and one more for the rounding of the last step's time
long tracer_capacity(const Scene& s) {
  const TracerSpec& t = s.tracers;
  return static_cast<long>(std::floor((s.duration - t.start) / t.interval + 1e-9)) + 2;
}

}  // namespace

void OutputFile::set_tracer_layout(const Scene& s) {
  if (!s.tracers.enabled()) return;
  tracer_cap_ = tracer_capacity(s);
  tracer_width_ = static_cast<long>(2 * s.tracers.ids.size() * s.dimension);
}

void OutputFile::create_tracers(const Scene& s) {
  if (!s.tracers.enabled()) return;
  const double nan = std::nan("");
  const long zero = 0;
  const hsize_t T = static_cast<hsize_t>(tracer_cap_), K = s.tracers.ids.size(), D = s.dimension;
  hid_t g = checked(H5Gcreate2(file_, "tracers", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "tracers");
  attr_doubles(g, "interval", {s.tracers.interval});
  attr_doubles(g, "start", {s.tracers.start});
  H5Dclose(make_dataset(g, "count", H5T_NATIVE_LONG, {1}, &zero));
  hid_t d = make_dataset(g, "id", H5T_NATIVE_LONG, {K}, &zero);
  check(H5Dwrite(d, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.tracers.ids.data()), "tracers/id");
  H5Dclose(d);
  H5Dclose(make_dataset(g, "time", H5T_NATIVE_DOUBLE, {T}, &nan));
  H5Dclose(make_dataset(g, "position", H5T_NATIVE_DOUBLE, {T, K, D}, &nan));
  H5Dclose(make_dataset(g, "velocity", H5T_NATIVE_DOUBLE, {T, K, D}, &nan));
  H5Gclose(g);
}

// The file of a resumed run has the scene's tracer layout (none without
// [tracers]).
bool OutputFile::tracers_match(const Scene& s) const {
  if (!s.tracers.enabled()) return dataset_extents(file_, "tracers/time").empty();
  const long T = tracer_capacity(s), K = static_cast<long>(s.tracers.ids.size()), D = s.dimension;
  return dataset_extents(file_, "tracers/time") == std::vector<long>{T} &&
         dataset_extents(file_, "tracers/position") == std::vector<long>{T, K, D} &&
         dataset_extents(file_, "tracers/velocity") == std::vector<long>{T, K, D} &&
         dataset_extents(file_, "tracers/id") == std::vector<long>{K};
}

void OutputFile::append_tracers(double time, const std::vector<double>& state) {
  if (tracer_rows_written() >= tracer_cap_) return;  // capacity is sized from the scene
  if (static_cast<long>(state.size()) != tracer_width_)
    throw std::runtime_error("a tracer sample of " + std::to_string(state.size()) + " values for the file's " +
                             std::to_string(tracer_width_));
  pending_tracer_times_.push_back(time);
  pending_tracer_state_.insert(pending_tracer_state_.end(), state.begin(), state.end());
  if (pending_tracer_times_.size() >= 4096) flush_series();
}

// writes the pending samples (not their count)
bool OutputFile::write_pending_tracers() {
  const long cnt = static_cast<long>(pending_tracer_times_.size());
  if (cnt == 0) return false;
  const long half = tracer_width_ / 2;  // K D: the positions, then the velocities, of one sample
  std::vector<double> pos(cnt * half), vel(cnt * half);
  const long D = dim_;
  for (long r = 0; r < cnt; ++r)
    for (long k = 0; k < half / D; ++k)
      for (long d = 0; d < D; ++d) {
        const double* row = &pending_tracer_state_[r * tracer_width_ + k * 2 * D];
        pos[(r * (half / D) + k) * D + d] = row[d];
        vel[(r * (half / D) + k) * D + d] = row[D + d];
      }
  write_record(file_, "tracers/time", H5T_NATIVE_DOUBLE, tracer_rows_, pending_tracer_times_.data(), cnt);
  write_record(file_, "tracers/position", H5T_NATIVE_DOUBLE, tracer_rows_, pos.data(), cnt);
  write_record(file_, "tracers/velocity", H5T_NATIVE_DOUBLE, tracer_rows_, vel.data(), cnt);
  tracer_rows_ += cnt;
  pending_tracer_times_.clear();
  pending_tracer_state_.clear();
  return true;
}

}  // namespace dpm
