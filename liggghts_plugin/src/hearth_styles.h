// The one list of fix styles this plugin adds to LIGGGHTS.
// Each entry: HEARTH_FIX_STYLE("style/name", ClassName).
#ifndef HEARTH_STYLES_H
#define HEARTH_STYLES_H

#include "fix_check_natoms.h"
#include "fix_heat_shells.h"
#include "fix_heat_walls.h"

#define HEARTH_FIX_STYLES                                     \
  HEARTH_FIX_STYLE("check/natoms", LAMMPS_NS::FixCheckNatoms) \
  HEARTH_FIX_STYLE("heat/shells", LAMMPS_NS::FixHeatShells)   \
  HEARTH_FIX_STYLE("heat/walls", LAMMPS_NS::FixHeatWalls)

#endif
