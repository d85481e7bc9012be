// The output layout of hearth_outputs.def as C++ enums (no other dependency:
// hearth_thermal_step.h fills the layout).
#ifndef HEARTH_OUTPUTS_H
#define HEARTH_OUTPUTS_H

namespace hearth {

#define HEARTH_LEDGER(id, name, text) LEDGER_##id,
#define HEARTH_CONTACT_STAT(id, name, text)
#define HEARTH_FLOW(id, name, text)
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
#undef HEARTH_LEDGER
#undef HEARTH_CONTACT_STAT
#undef HEARTH_FLOW

// Columns of f_ID_flows: (H_c, H_g) per wall, then the FlowColumn entries.
inline int flow_columns(int nwall) { return 2 * nwall + FLOW_TAIL; }
inline int flow_column(int nwall, FlowColumn c) { return 2 * nwall + c; }

}  // namespace hearth

#endif
