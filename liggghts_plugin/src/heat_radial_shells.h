// fix heat/shells' radial model: each particle N concentric shells, all
// contact and loss heat through the surface shell (physics:
// hearth::RadialStep, hearth_thermal_step.h).  It keeps only ID_shells.
#ifndef LMP_HEAT_RADIAL_SHELLS_H
#define LMP_HEAT_RADIAL_SHELLS_H

#include "heat_particle_model.h"

namespace LAMMPS_NS {

class RadialShells : public HeatParticleModel {
 public:
  RadialShells(FixHeatShells *fix, const hearth::ThermalModel &model)
      : HeatParticleModel(fix, model, new hearth::RadialStep(model)) {}
};

}  // namespace LAMMPS_NS

#endif
