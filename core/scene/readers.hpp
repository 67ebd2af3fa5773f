#pragma once
// The parsers of the tables of a scene file, one per table (docs/scenes.md),
// called in this order by parse_scene_text (core/scene/parse_scene.cpp):
// later tables are validated against the earlier ones.
#include "core/scene/scene.hpp"
#include "core/scene/table_reader.hpp"

namespace dpm {

void read_scene_table(TableReader& top, Scene& s);  // [scene]
void read_domain(TableReader& top, Scene& s);       // [domain]
// [time]; returns the line of time.dt (0: unknown), which the [gas] check
// of the viscous time-step limit names
long read_time(TableReader& top, Scene& s);
void read_gas(TableReader& top, Scene& s, long dt_line);  // [gas]
void read_particles(TableReader& top, Scene& s);          // [particles]
void read_collisions(TableReader& top, Scene& s);         // [collisions]
void read_soft_sphere(TableReader& top, Scene& s);        // [soft_sphere]
void read_hard_sphere(TableReader& top, Scene& s);        // [hard_sphere]
void read_effects(TableReader& top, Scene& s);            // [effects]
void read_probes(TableReader& top, Scene& s);             // [[probes]]
void read_statistics(TableReader& top, Scene& s);         // [[statistics]]
void read_tracers(TableReader& top, Scene& s);            // [tracers]

}  // namespace dpm
