// The output layout of hearth_outputs.def as C++ enums (no other dependency:
// hearth_thermal_step.h fills the layout).
#ifndef HEARTH_OUTPUTS_H
#define HEARTH_OUTPUTS_H

#include <vector>

namespace hearth {

#define HEARTH_LEDGER(id, name, text) LEDGER_##id,
#define HEARTH_CONTACT_STAT(id, name, text)
#define HEARTH_FLOW(id, name, text)
#define HEARTH_DUMP(id, name, text)
enum LedgerColumn {
#include "hearth_outputs.def"
  LEDGER_COLUMNS
};
#undef HEARTH_LEDGER
#undef HEARTH_CONTACT_STAT
#define HEARTH_LEDGER(id, name, text)
#define HEARTH_CONTACT_STAT(id, name, text) STAT_##id,
enum ContactStat {
#include "hearth_outputs.def"
  CONTACT_STATS
};
#undef HEARTH_CONTACT_STAT
#undef HEARTH_FLOW
#define HEARTH_CONTACT_STAT(id, name, text)
#define HEARTH_FLOW(id, name, text) FLOW_##id,
enum FlowColumn {
#include "hearth_outputs.def"
  FLOW_TAIL
};
#undef HEARTH_FLOW
#undef HEARTH_DUMP
#define HEARTH_FLOW(id, name, text)
#define HEARTH_DUMP(id, name, text) DUMP_##id,
enum DumpColumn {
#include "hearth_outputs.def"
  DUMP_COLUMNS
};
#undef HEARTH_DUMP
// the dump's column names (DUMP_MODEL, DUMP_FLOWS: the groups' names)
#define HEARTH_DUMP(id, name, text) #name,
inline const char *dump_column_name(int c) {
  static const char *const names[] = {
#include "hearth_outputs.def"
  };
  return names[c];
}
#undef HEARTH_LEDGER
#undef HEARTH_CONTACT_STAT
#undef HEARTH_FLOW
#undef HEARTH_DUMP

// Columns of f_ID_flows: (H_c, H_g) per wall, then the FlowColumn entries.
inline int flow_columns(int nwall) { return 2 * nwall + FLOW_TAIL; }
inline int flow_column(int nwall, FlowColumn c) { return 2 * nwall + c; }

// The columns of f_ID_flows in the dump's FLOWS group, 1-based: the first
// wall's H_c and H_g, then every FlowColumn (postprocess/layout.py
// dump_flow_columns, which outputs.in's dump_columns ends with).
inline std::vector<int> dump_flow_columns(int nwall) {
  std::vector<int> cols;
  cols.push_back(1);
  cols.push_back(2);
  for (int c = 0; c < FLOW_TAIL; c++) cols.push_back(flow_column(nwall, FlowColumn(c)) + 1);
  return cols;
}

}  // namespace hearth

#endif
