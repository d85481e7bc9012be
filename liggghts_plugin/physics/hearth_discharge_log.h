// The discharge log of a fed floor, shared by its writers (fix heat/shells
// keyword discharge_log, hearth-replay --open) and its readers (keyword
// feed_stream, hearth-replay --feed-stream): one row per particle, written
// once when its centre first fell below the discharge height:
//   step time_s tag step_seen residence_s T_surface_K T_mean_K mass_kg
//   radius_m type n T_1 ... T_n
// (T_1 .. T_n: the particle's whole thermal state, the shells core first,
// then the cells' nodes, to the last bit).  No LIGGGHTS types here.
#ifndef HEARTH_DISCHARGE_LOG_H
#define HEARTH_DISCHARGE_LOG_H

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hearth {

// The columns before the state, the last of them its size n.
const int kDischargeLogColumns = 11;

// The log's two comment lines: where it cuts (z [m]; NaN: where the
// recorded floor did, for a replay) and its columns.
inline void write_discharge_log_header(FILE *fp, const char *writer, double z) {
  if (z == z)
    std::fprintf(fp, "# %s: each particle once, when its centre first fell below z = %g m\n",
                 writer, z);
  else
    std::fprintf(fp, "# %s: each particle once, where its recorded history was logged\n", writer);
  std::fprintf(fp,
               "# step time_s tag step_seen residence_s T_surface_K T_mean_K mass_kg radius_m "
               "type n T_1 ... T_n (the thermal state: shells, core first, then the cells' "
               "nodes)\n");
}

// One row: discharged at `step` (of `timestep` s), joined its floor at `seen`.
inline void write_discharge_row(FILE *fp, long long step, double timestep, int tag, long long seen,
                                double T_surface, double T_mean, double mass, double radius,
                                int type, const double *state, int size) {
  std::fprintf(fp, "%lld %.10g %d %lld %.10g %.15g %.15g %.17g %.17g %d %d", step, step * timestep,
               tag, seen, (step - seen) * timestep, T_surface, T_mean, mass, radius, type, size);
  for (int v = 0; v < size; v++) std::fprintf(fp, " %.17g", state[v]);
  std::fputc('\n', fp);
}

// A row as a feed reads it: what the joining particle must match, its state.
struct DischargeRow {
  long step, seen;  // discharged, joined its floor
  int tag, type;
  double radius;
  std::vector<double> state;  // shells, core first, then the nodes
};

// The rows of a log's text in the order of (step, tag), each particle once
// (a particle is its tag and the step it joined: LIGGGHTS may give a lost
// atom's tag to a new one; one written twice, its floor resumed from before
// its discharge, counts once, as last written).  Returns the line number
// of the first row that is no discharge-log row with a state, 0 if none.
inline int parse_discharge_log(const std::string &text, std::vector<DischargeRow> &out) {
  std::istringstream in(text);
  std::vector<DischargeRow> rows;
  std::map<std::pair<int, long>, size_t> last;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    number++;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    double v[kDischargeLogColumns];
    int k = 0;
    while (k < kDischargeLogColumns && (words >> v[k])) k++;
    const int size = k == kDischargeLogColumns ? static_cast<int>(v[kDischargeLogColumns - 1]) : -1;
    DischargeRow r;
    r.state.resize(size > 0 ? size : 0);
    int got = 0;
    while (size > 0 && got < size && (words >> r.state[got])) got++;
    std::string more;
    if (k < kDischargeLogColumns || size < 1 || got < size || (words >> more)) return number;
    r.step = static_cast<long>(v[0]);
    r.tag = static_cast<int>(v[2]);
    r.seen = static_cast<long>(v[3]);
    r.radius = v[8];
    r.type = static_cast<int>(v[9]);
    last[std::make_pair(r.tag, r.seen)] = rows.size();
    rows.push_back(r);
  }
  out.clear();
  for (size_t k = 0; k < rows.size(); k++)
    if (last[std::make_pair(rows[k].tag, rows[k].seen)] == k) out.push_back(rows[k]);
  std::stable_sort(out.begin(), out.end(), [](const DischargeRow &a, const DischargeRow &b) {
    return a.step < b.step || (a.step == b.step && a.tag < b.tag);
  });
  return 0;
}

// What a feed says of a bad row (line: parse_discharge_log's result).
inline std::string discharge_row_error(const std::string &keyword, const std::string &path,
                                       int line) {
  return keyword + ": " + path + ":" + std::to_string(line) +
         " is no discharge-log row with a thermal state (step time_s tag step_seen "
         "residence_s T_surface_K T_mean_K mass_kg radius_m type n T_1 ... T_n; a log of an "
         "older build has no state)";
}

}  // namespace hearth

#endif
