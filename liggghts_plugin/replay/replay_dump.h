// hearth-replay's particle dumps in the LIGGGHTS `dump custom` layout of
// cases/hearth/in.hearth: the HEARTH_DUMP columns of hearth_outputs.def (the
// deck's lists, cases/outputs.in, are generated from the same entries), for
// the batch replay (replay.h) and a fed floor's (replay_open.h).
#ifndef HEARTH_REPLAY_DUMP_H
#define HEARTH_REPLAY_DUMP_H

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hearth_model_state.h"
#include "hearth_outputs.h"
#include "hearth_record.h"

namespace hearth_replay {

// One particle of a dump: views into the replay's storage.
struct DumpParticle {
  int id, type;
  const double *x;       // 3
  double radius;         // [m]
  const double *shells;  // nshells, core first
  const double *flows;   // hearth::flow_columns(nwall)
  size_t model_slot;     // its values beside the shells in `model`
};

// DIR/particles.<step>.txt of `count` particles, particle(k) the k-th;
// the model's columns from `model` (its dump_header/dump_values).  Written
// to NAME.part and renamed when complete.
template <class Particle>
void write_particle_dump(const std::string &dir, long long step, const std::string &fix_id,
                         int nshells, int nwall, const hearth::ModelState &model, size_t count,
                         Particle particle) {
  const std::string path = dir + "/particles." + std::to_string(step) + ".txt";
  const std::string part = path + ".part";
  FILE *fp = std::fopen(part.c_str(), "w");
  if (!fp) throw hearth::RecordError(part + ": cannot write (" + std::strerror(errno) + ")");
  std::fprintf(fp, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\n", step, count);
  double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {0.0, 0.0, 0.0};
  for (size_t k = 0; k < count; k++) {
    const DumpParticle p = particle(k);
    for (int d = 0; d < 3; d++) {
      lo[d] = k == 0 ? p.x[d] - p.radius : std::min(lo[d], p.x[d] - p.radius);
      hi[d] = k == 0 ? p.x[d] + p.radius : std::max(hi[d], p.x[d] + p.radius);
    }
  }
  std::fprintf(fp, "ITEM: BOX BOUNDS ff ff ff\n");
  for (int d = 0; d < 3; d++) std::fprintf(fp, "%.9g %.9g\n", lo[d], hi[d]);
  const std::vector<int> flow_cols = hearth::dump_flow_columns(nwall);
  std::fprintf(fp, "ITEM: ATOMS");
  for (int c = 0; c < hearth::DUMP_COLUMNS; c++) {
    if (c == hearth::DUMP_MODEL) {
      model.dump_header(fp, fix_id, nshells);
    } else if (c == hearth::DUMP_FLOWS) {
      for (size_t k = 0; k < flow_cols.size(); k++)
        std::fprintf(fp, " f_%s_flows[%d]", fix_id.c_str(), flow_cols[k]);
    } else {
      std::fprintf(fp, " %s", hearth::dump_column_name(c));
    }
  }
  std::fprintf(fp, "\n");
  for (size_t k = 0; k < count; k++) {
    const DumpParticle p = particle(k);
    for (int c = 0; c < hearth::DUMP_COLUMNS; c++) {
      const char *sep = c == 0 ? "" : " ";
      switch (c) {
        case hearth::DUMP_ID:
          std::fprintf(fp, "%s%d", sep, p.id);
          break;
        case hearth::DUMP_TYPE:
          std::fprintf(fp, "%s%d", sep, p.type);
          break;
        case hearth::DUMP_X:
        case hearth::DUMP_Y:
        case hearth::DUMP_Z:
          std::fprintf(fp, "%s%.12g", sep, p.x[c - hearth::DUMP_X]);
          break;
        case hearth::DUMP_RADIUS:
          std::fprintf(fp, "%s%.9g", sep, p.radius);
          break;
        case hearth::DUMP_TEMP:
          std::fprintf(fp, "%s%.15g", sep, p.shells[nshells - 1]);
          break;
        case hearth::DUMP_MODEL:
          model.dump_values(fp, p.model_slot, p.shells, nshells);
          break;
        case hearth::DUMP_FLOWS:
          for (size_t q = 0; q < flow_cols.size(); q++)
            std::fprintf(fp, " %.9g", p.flows[flow_cols[q] - 1]);
          break;
      }
    }
    std::fprintf(fp, "\n");
  }
  if (std::fclose(fp) != 0) throw hearth::RecordError(part + ": write failed");
  hearth::publish_part(path);
}

}  // namespace hearth_replay

#endif
