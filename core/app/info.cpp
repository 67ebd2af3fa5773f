// dpm info: version, Kokkos backends, threads, precision; and, for the
// documentation, the time-series columns (core/output/series.hpp).
#include <Kokkos_Core.hpp>
#include <ostream>

#include "core/app/commands.hpp"
#include "core/output/series.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

int info_command(std::ostream& out, const std::string& default_backend, bool series_columns) {
  if (series_columns) {
    write_series_docs(out);
    return 0;
  }
  out << "dpm " << dpm_version() << " (git " << dpm_git_hash() << ")\n";
  out << "Kokkos " << KOKKOS_VERSION / 10000 << "." << (KOKKOS_VERSION / 100) % 100 << "." << KOKKOS_VERSION % 100
      << "\n";
  out << "backends:";
  for (auto& b : available_backends())
    out << " " << b << " (" << backend_description(b) << ", " << backend_concurrency(b) << " threads)";
  out << "\nbackend used by run and check unless --backend says otherwise: " << default_backend << "\n";
  out << "precision: double (64-bit) everywhere\n";
  return 0;
}

}  // namespace dpm
