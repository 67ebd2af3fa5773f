// Restart files (placement kind = "file", core/output/snapshot_reader.hpp):
// a file written by dpm reads back; a truncated file, or one whose objects
// have the wrong rank, shape or type or hold unusable values, ends in a
// SceneError that names the file and the object (exit code 2 at the CLI),
// never in a crash or an allocation the machine cannot hold. A snapshot of
// a file whose particle count varies gives its own particles only
// (docs/output.md, "Particle counts").
#include <hdf5.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/output/output_file.hpp"
#include "core/output/snapshot_reader.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm;
namespace fs = std::filesystem;

namespace {

// A dry 2-D scene of 6 particles; `placement` is the species' placement.
std::string scene_text(const std::string& placement) {
  return R"([scene]
name = "restart"
dimension = 2
duration = 0.01
[domain]
width = 0.05
height = 0.05
[time]
dt = 1e-4
[particles]
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2e-3
count = 6
placement = )" +
         placement + R"(
[soft_sphere]
normal_stiffness = 100.0
)";
}

// The file `dpm run` writes for that scene after one snapshot.
std::string write_restart_file(const test::ScratchDir& dir) {
  const Scene s =
      parse_scene_text(scene_text(R"({ kind = "lattice", region = [0.0, 0.05, 0.0, 0.05] })"), "restart.toml");
  const HostParticles p = place_particles(s);
  OutputFile out(dir.path.string(), s, RunInfo{}, p.size(), {"time"});
  out.write_snapshot(0.0, 0, p);
  return out.path();
}

// A copy of `src` changed by `edit` (the file opened for writing).
std::string edited(const test::ScratchDir& dir, const std::string& src, const std::string& name,
                   const std::function<void(hid_t)>& edit) {
  const std::string dst = dir.file(name);
  fs::copy_file(src, dst, fs::copy_options::overwrite_existing);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(dst.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  edit(f);
  H5Fclose(f);
  return dst;
}

// Replaces dataset `name` by one of `type` and `dims`, every entry `value`.
void replace_dataset(hid_t f, const char* name, hid_t type, std::vector<hsize_t> dims, double value) {
  REQUIRE(H5Ldelete(f, name, H5P_DEFAULT) >= 0);
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t d = H5Dcreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(d >= 0);
  hsize_t n = 1;
  for (hsize_t k : dims) n *= k;
  std::vector<double> v(n, value);
  REQUIRE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  H5Dclose(d);
  H5Sclose(space);
}

// Replaces the root attribute `name` by one long.
void replace_attribute(hid_t f, const char* name, long value) {
  REQUIRE(H5Adelete(f, name) >= 0);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(f, name, H5T_NATIVE_LONG, space, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(H5Awrite(a, H5T_NATIVE_LONG, &value) >= 0);
  H5Aclose(a);
  H5Sclose(space);
}

// Writes `value` into entry `i` of snapshot 0 of the 2-D particle dataset `name`.
void set_entry(hid_t f, const char* name, hsize_t i, double value) {
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t fs_ = H5Dget_space(d);
  const hsize_t start[2] = {0, i}, cnt[2] = {1, 1};
  H5Sselect_hyperslab(fs_, H5S_SELECT_SET, start, nullptr, cnt, nullptr);
  hid_t ms = H5Screate_simple(2, cnt, nullptr);
  REQUIRE(H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs_, H5P_DEFAULT, &value) >= 0);
  H5Sclose(ms);
  H5Sclose(fs_);
  H5Dclose(d);
}

// The scene that places its species from `file`.
Scene file_scene(const std::string& file) {
  return parse_scene_text(scene_text("{ kind = \"file\", file = \"" + file + "\" }"), "restart.toml");
}

long snapshot_rows(const std::string& file, const char* name) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t s = H5Dget_space(d);
  hsize_t dims[3] = {0, 0, 0};
  H5Sget_simple_extent_dims(s, dims, nullptr);
  H5Sclose(s);
  H5Dclose(d);
  H5Fclose(f);
  return static_cast<long>(dims[0]);
}

}  // namespace

TEST_CASE("a restart file written by dpm places its particles", "[placement][restart]") {
  test::ScratchDir dir("restart-ok");
  const std::string file = write_restart_file(dir);
  const SnapshotData snap = read_snapshot(file, -1, "glass", 2);
  REQUIRE(snap.count() == 6);
  const HostParticles p = place_particles(file_scene(file));
  REQUIRE(p.size() == 6);
  CHECK(p.radius[0] == Approx(1e-3));
  // an edit that changes nothing the reader checks leaves it readable (the
  // edits below are what makes them fail)
  const std::string same = edited(dir, file, "same.h5", [](hid_t f) { replace_attribute(f, "particle_count", 6); });
  CHECK(read_snapshot(same, 0, "glass", 2).count() == 6);
  // a file written before /snapshots/particle_count existed: every row counts
  const std::string older = edited(
      dir, file, "older.h5", [](hid_t f) { REQUIRE(H5Ldelete(f, "snapshots/particle_count", H5P_DEFAULT) >= 0); });
  const SnapshotData old_snap = read_snapshot(older, -1, "glass", 2);
  CHECK(old_snap.count() == 6);
  CHECK(old_snap.id == snap.id);
  CHECK(old_snap.position == snap.position);
}

TEST_CASE("a restart file of varying particle counts gives the particles of the snapshot read",
          "[placement][restart]") {
  test::ScratchDir dir("restart-varying");
  const Scene s =
      parse_scene_text(scene_text(R"({ kind = "lattice", region = [0.0, 0.05, 0.0, 0.05] })"), "restart.toml");
  const HostParticles all = place_particles(s);
  REQUIRE(all.size() == 6);
  // the particles i of `keep`, in that order
  auto subset = [&](const std::vector<int>& keep) {
    HostParticles p;
    p.dimension = 2;
    for (int i : keep) {
      for (int k = 0; k < 2; ++k) p.position.push_back(all.position[2 * i + k]);
      for (int k = 0; k < 2; ++k) p.velocity.push_back(all.velocity[2 * i + k]);
      p.angular_velocity.push_back(all.angular_velocity[i]);
      p.radius.push_back(all.radius[i]);
      p.mass.push_back(all.mass[i]);
      p.species.push_back(all.species[i]);
      p.id.push_back(all.id[i]);
    }
    return p;
  };
  std::string file;
  {
    OutputFile out(dir.path.string(), s, RunInfo{}, 6, {"time"});
    out.write_snapshot(0.0, 0, all);
    out.write_snapshot(0.001, 10, subset({4, 1, 5}));
    out.write_snapshot(0.002, 20, subset({}));
    out.write_snapshot(0.003, 30, subset({2}));
    file = out.path();
  }
  const SnapshotData s0 = read_snapshot(file, 0, "glass", 2);
  CHECK(s0.count() == 6);
  CHECK(s0.id == all.id);
  const SnapshotData s1 = read_snapshot(file, 1, "glass", 2);
  REQUIRE(s1.count() == 3);
  CHECK(s1.id == std::vector<int>{all.id[4], all.id[1], all.id[5]});
  CHECK(s1.position == std::vector<double>{all.position[8], all.position[9], all.position[2], all.position[3],
                                           all.position[10], all.position[11]});
  CHECK(s1.time == 0.001);
  CHECK(read_snapshot(file, 2, "glass", 2).count() == 0);
  const SnapshotData last = read_snapshot(file, -1, "glass", 2);
  REQUIRE(last.count() == 1);
  CHECK(last.id[0] == all.id[2]);
  CHECK(last.radius[0] == all.radius[2]);
  // the placement sees the last snapshot's one particle (the scene asks for 6)
  CHECK_THROWS_WITH(place_particles(file_scene(file)),
                    Catch::Contains("holds 1 particles of species \"glass\", not 6"));
}

TEST_CASE("a truncated restart file is refused with a SceneError", "[placement][restart]") {
  test::ScratchDir dir("restart-truncated");
  const std::string file = write_restart_file(dir);
  const auto size = static_cast<long>(fs::file_size(file));
  REQUIRE(size > 2048);
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  for (long cut : {0L, 8L, 100L, 512L, 1024L, size / 4, size / 2, 3 * size / 4, size - 100, size - 1}) {
    INFO("the first " << cut << " of " << size << " bytes");
    const std::string t = dir.file("cut" + std::to_string(cut) + ".h5");
    std::ofstream(t, std::ios::binary).write(bytes.data(), cut);
    CHECK_THROWS_WITH(read_snapshot(t, -1, "glass", 2), Catch::Contains(t));
    CHECK_THROWS_AS(place_particles(file_scene(t)), SceneError);
  }
}

TEST_CASE("a restart file whose objects have the wrong rank, shape or type is refused", "[placement][restart]") {
  test::ScratchDir dir("restart-shape");
  const std::string file = write_restart_file(dir);
  const hsize_t C = static_cast<hsize_t>(snapshot_rows(file, "particles/position"));
  REQUIRE(C >= 1);
  struct Case {
    const char* name;
    std::function<void(hid_t)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"position of rank 2",
       [&](hid_t f) {
         replace_dataset(f, "particles/position", H5T_NATIVE_DOUBLE, {C, 6}, 0.01);
       },
       "'particles/position' has rank 2, expected 3"},
      {"position of 7 particles",
       [&](hid_t f) {
         replace_dataset(f, "particles/position", H5T_NATIVE_DOUBLE, {C, 7, 2}, 0.01);
       },
       "'particles/position' has shape [" + std::to_string(C) + ", 7, 2], expected"},
      {"position in 3-D",
       [&](hid_t f) {
         replace_dataset(f, "particles/position", H5T_NATIVE_DOUBLE, {C, 6, 3}, 0.01);
       },
       "particle_count = 6, 2]"},
      {"no snapshot rows",
       [&](hid_t f) {
         replace_dataset(f, "particles/radius", H5T_NATIVE_DOUBLE, {0, 6}, 1e-3);
       },
       "'particles/radius' has shape [0, 6]"},
      {"integer radii",
       [&](hid_t f) {
         replace_dataset(f, "particles/radius", H5T_NATIVE_INT, {C, 6}, 1.0);
       },
       "'particles/radius' does not hold floating-point numbers"},
      {"float species",
       [&](hid_t f) {
         replace_dataset(f, "particles/species", H5T_NATIVE_DOUBLE, {C, 6}, 0.0);
       },
       "'particles/species' does not hold integers"},
      {"numbers as species names", [&](hid_t f) { replace_dataset(f, "species/name", H5T_NATIVE_DOUBLE, {1}, 1.0); },
       "'species/name' does not hold strings"},
      {"two snapshot counts", [&](hid_t f) { replace_dataset(f, "snapshots/count", H5T_NATIVE_LONG, {2}, 1.0); },
       "'snapshots/count' does not hold one integer"},
      {"more snapshots than rows",
       [&](hid_t f) { replace_dataset(f, "snapshots/count", H5T_NATIVE_LONG, {1}, static_cast<double>(C + 5)); },
       "expected [snapshots >= " + std::to_string(C + 5)},
      {"no ids", [&](hid_t f) { REQUIRE(H5Ldelete(f, "particles/id", H5P_DEFAULT) >= 0); },
       "no dataset 'particles/id'"},
      {"no particles group", [&](hid_t f) { REQUIRE(H5Ldelete(f, "particles", H5P_DEFAULT) >= 0); },
       "no dataset 'particles/position'"},
      {"1e15 particles", [&](hid_t f) { replace_attribute(f, "particle_count", 1000000000000000L); },
       "'particle_count' is 1000000000000000: reading that many particles needs"},
      {"negative particle count", [&](hid_t f) { replace_attribute(f, "particle_count", -3); },
       "'particle_count' is -3"},
      {"dimension 7", [&](hid_t f) { replace_attribute(f, "dimension", 7); }, "'dimension' is 7, not 2 or 3"},
      {"a particle count above the capacity",
       [&](hid_t f) { replace_dataset(f, "snapshots/particle_count", H5T_NATIVE_LONG, {C}, 7.0); },
       "snapshot 0 holds 7 particles by 'snapshots/particle_count', not between 0 and the attribute "
       "'particle_count' = 6"},
      {"a negative particle count",
       [&](hid_t f) { replace_dataset(f, "snapshots/particle_count", H5T_NATIVE_LONG, {C}, -2.0); },
       "snapshot 0 holds -2 particles by 'snapshots/particle_count'"},
      {"float particle counts",
       [&](hid_t f) { replace_dataset(f, "snapshots/particle_count", H5T_NATIVE_DOUBLE, {C}, 6.0); },
       "'snapshots/particle_count' does not hold integers"},
      {"particle counts of rank 2",
       [&](hid_t f) {
         replace_dataset(f, "snapshots/particle_count", H5T_NATIVE_LONG, {C, 1}, 6.0);
       },
       "'snapshots/particle_count' has rank 2, expected 1"},
      {"no particle count of the snapshot",
       [&](hid_t f) { replace_dataset(f, "snapshots/particle_count", H5T_NATIVE_LONG, {0}, 6.0); },
       "'snapshots/particle_count' has shape [0], expected [snapshots >= 1]"},
      {"no dimension", [&](hid_t f) { REQUIRE(H5Adelete(f, "dimension") >= 0); }, "no 'dimension' attribute"},
      {"a NaN radius", [&](hid_t f) { set_entry(f, "particles/radius", 2, std::nan("")); }, "has the radius nan"},
      {"a negative radius", [&](hid_t f) { set_entry(f, "particles/radius", 4, -1e-3); }, "has the radius -0.001"},
      {"an infinite position",
       [&](hid_t f) {
         replace_dataset(f, "particles/position", H5T_NATIVE_DOUBLE, {C, 6, 2}, HUGE_VAL);
       },
       "a position or velocity that is not a finite number"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string bad = edited(dir, file, "bad.h5", c.edit);
    CHECK_THROWS_WITH(read_snapshot(bad, -1, "glass", 2), Catch::Contains(c.message) && Catch::Contains(bad));
    CHECK_THROWS_AS(place_particles(file_scene(bad)), SceneError);
  }
}

TEST_CASE("a restart file that is not a regular HDF5 file is refused", "[placement][restart]") {
  test::ScratchDir dir("restart-kind");
  CHECK_THROWS_WITH(read_snapshot(dir.file("absent.h5"), -1, "glass", 2), Catch::Contains("no such file"));
  CHECK_THROWS_WITH(read_snapshot(dir.path.string(), -1, "glass", 2), Catch::Contains("not a regular file"));
  const std::string text = dir.write("scene.h5", scene_text("{}"));
  CHECK_THROWS_WITH(read_snapshot(text, -1, "glass", 2), Catch::Contains("not an HDF5 file"));
}
