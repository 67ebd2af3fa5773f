// Catch2 v2 main with Kokkos initialised around the session.
#define CATCH_CONFIG_RUNNER
#include <Kokkos_Core.hpp>
#include <catch2/catch.hpp>
#include <cstdlib>

int main(int argc, char* argv[]) {
  setenv("OMP_PROC_BIND", "false", 0);
  int kargc = 1;
  Kokkos::initialize(kargc, argv);
  int result = Catch::Session().run(argc, argv);
  Kokkos::finalize();
  return result;
}
