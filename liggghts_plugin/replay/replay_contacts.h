// The conductance of every contact of a recorded frame, for the batch replay
// (replay.h) and a fed floor's (replay_open.h): the thermal parameters are
// fixed for a whole replay, so each recorded contact's is computed once.
#ifndef HEARTH_REPLAY_CONTACTS_H
#define HEARTH_REPLAY_CONTACTS_H

#include <string>
#include <vector>

#include "hearth_record.h"
#include "hearth_thermal_step.h"

namespace hearth_replay {

// wall_particle(k), pair_particles(k, a, b): the recorded particles of the
// frame's k-th wall contact and pair.  Appends to wall_h and pair_h (pairs
// only with particle_particle on); a wall index or facet group out of range
// is a RecordError.
template <class WallParticle, class PairParticles>
void frame_conductances(const hearth::ThermalModel &m, const hearth::ContactFrame &fr,
                        WallParticle wall_particle, PairParticles pair_particles,
                        std::vector<hearth::ContactConductance> &wall_h,
                        std::vector<hearth::ContactConductance> &pair_h) {
  const int nwall = static_cast<int>(m.walls.size());
  for (size_t k = 0; k < fr.walls.size(); k++) {
    const hearth::WallContactEntry &c = fr.walls[k];
    if (c.wall < 0 || c.wall >= nwall) throw hearth::RecordError("wall index out of range");
    const int group = fr.wall_group.empty() ? 0 : fr.wall_group[k];
    if (group > static_cast<int>(m.facets.size()) ||
        (group > 0 && m.facets[group - 1].wall != c.wall))
      throw hearth::RecordError("facet group " + std::to_string(group) + " out of range");
    const hearth::RecordedParticle &q = wall_particle(k);
    wall_h.push_back(m.wall_recorded(q.type, q.radius, c.wall, c.F_n, group));
  }
  if (!m.particle_particle) return;
  for (size_t k = 0; k < fr.pairs.size(); k++) {
    const hearth::RecordedParticle *a = NULL, *b = NULL;
    pair_particles(k, a, b);
    pair_h.push_back(m.pair_recorded(a->type, b->type, a->radius, b->radius, fr.pairs[k].F_n));
  }
}

}  // namespace hearth_replay

#endif
