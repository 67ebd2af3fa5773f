// The [soft_sphere] and [hard_sphere] tables (docs/scenes.md): the settings
// of the two contact models. Both are validated whatever the model, so that
// one scene runs with either; the contact-time check concerns the
// soft-sphere model only.
#include <cmath>
#include <limits>
#include <sstream>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

// eq 2.55 / 2.58 with B2 per pair kind: the smallest contact time in the
// scene must span at least 3 contact steps (thesis §5.3).
void check_contact_time(TableReader& r, const Scene& s) {
  const double dtc = s.time.contact_dt();
  double worst = std::numeric_limits<double>::infinity();
  std::string worst_pair;
  for (const PairContactTime& c : contact_times(s))
    if (c.shortest() < worst) {
      worst = c.shortest();
      worst_pair = c.pair;
    }
  if (worst / dtc > 3.0) return;
  std::ostringstream o;
  o << "contact time " << fmt(worst) << " s (eq 2.55, pair " << worst_pair << ") spans only " << fmt(worst / dtc)
    << " contact steps of " << fmt(dtc) << " s; the thesis needs more than 3 (§5.3). ";
  const double substeps = std::floor(3.0 * s.time.dt / worst) + 1;  // inf for a zero contact time
  if (substeps <= 1e6)
    o << "Raise time.contact_substeps to at least " << static_cast<long>(substeps) << " or lower the stiffness";
  else o << "No time.contact_substeps up to 1e6 suffices: lower the stiffness or time.dt, or use heavier particles";
  r.fail("normal_stiffness", o.str());
}

}  // namespace

void read_soft_sphere(TableReader& top, Scene& s) {
  const bool soft = s.particles.model == ParticleModel::SoftSphere && s.has_particles();
  std::optional<TableReader> t = top.table("soft_sphere", soft);
  if (!t) return;
  TableReader& r = *t;
  SoftSphereSpec& ss = s.soft_sphere;
  ss.normal_stiffness = r.number("normal_stiffness", std::nullopt, 0.0, 1e12, true, "N/m");
  ss.tangential_stiffness_ratio = r.number("tangential_stiffness_ratio", 2.0 / 7.0, 0.0, 100.0);
  ss.neighbor_skin = r.number("neighbor_skin", 0.25, 0.0, 10.0, true);
  ss.max_overlap = r.number("max_overlap", 0.1, 0.0, 1.0, true);
  if (soft) check_contact_time(r, s);
  r.finish();
}

void read_hard_sphere(TableReader& top, Scene& s) {
  std::optional<TableReader> t = top.table("hard_sphere", false);
  if (!t) return;
  TableReader& r = *t;
  HardSphereSpec& h = s.hard_sphere;
  h.neighbor_list_size = r.number("neighbor_list_size", 3.0, 2.0, 1000.0, true, "diameters");
  h.neighbor_list_interval = static_cast<int>(r.integer("neighbor_list_interval", 0, 0, 1000000));
  h.elastic_below = r.number("elastic_below", 1.0e-4, 0.0, 1e3, false, "m/s");
  h.max_collisions_per_particle = r.integer("max_collisions_per_particle", 1000, 1, 1000000000);
  h.overlap_tolerance = r.number("overlap_tolerance", 1.0e-6, 0.0, 0.1, true);
  h.event_search = r.choice<EventSearch>("event_search", EventSearch::Calendar);
  h.processor = r.choice<EventProcessor>("processor", EventProcessor::Auto);
  h.regions = static_cast<int>(r.integer("regions", 2, 1, 4096));
  h.region_cuts = r.choice<RegionCuts>("region_cuts", RegionCuts::Balanced);
  r.finish();
}

}  // namespace dpm
