/// \file
/// [[phase]]: name, start time, systems.
#include "core/scene/phase_reader.hpp"

#include <string>
#include <vector>

namespace ejecta::scene {

void readPhases(io::DeckTable& root, Scene& s) {
  const unsigned have = sceneSystems(s);
  for (auto& t : root.tableArray("phase")) {
    PhaseDef p;
    p.name = t.string("name");
    for (const PhaseDef& o : s.phases)
      if (o.name == p.name) t.error("name", "a phase named '" + p.name + "' already exists");
    p.start = t.quantity("start", units::dim::Time, 0.0);
    if (s.phases.empty() && p.start != 0.0)
      t.error("start", "the first phase starts at 0 s (the run starts in it)");
    if (!s.phases.empty() && !(p.start > s.phases.back().start))
      t.error("start", "must be later than the previous phase's start");
    if (!(p.start < s.run.end_time)) t.error("start", "must be earlier than the run's end_time");
    for (const std::string& name : t.stringArray("systems")) {
      const SystemName* sys = nullptr;
      for (const SystemName& k : kSystemNames)
        if (name == k.name) sys = &k;
      if (!sys) t.error("systems", "unknown system '" + name + "' (hex, sph, contact)");
      if (!(have & sys->bit))
        t.error("systems", "system '" + name + "' needs " + sys->needs + ", which the scene lacks");
      if (p.systems & sys->bit) t.error("systems", "lists '" + name + "' twice");
      p.systems |= sys->bit;
    }
    t.finish();
    s.phases.push_back(p);
  }
}

}  // namespace ejecta::scene
