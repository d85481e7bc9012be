// fix ID group check/natoms N [expect M] [hold_up HEAT-ID [inserted INSERT-ID]]
//
// Stops the run with an error as soon as the number of atoms in the group
// differs from the expected count (lost through a wall, out of the box, ...).
// A silent loss would make every bed average meaningless.  With hold_up, on
// a fed floor, the expected count is M + charged - gone of fix heat/shells
// HEAT-ID, every particle gone must have passed its discharge height, and
// (inserted) every particle charged must be one fix INSERT-ID inserted.
#ifndef LMP_FIX_CHECK_NATOMS_H
#define LMP_FIX_CHECK_NATOMS_H

#include <string>

#include "fix.h"

namespace LAMMPS_NS {

class FixCheckNatoms : public Fix {
 public:
  FixCheckNatoms(class LAMMPS *, int, char **);
  int setmask();
  void setup(int);
  void init();
  void end_of_step();
  double compute_scalar();

 private:
  bigint count_group() const;
  void check(const char *when);

  bigint expected_;  // -1: take the count at the first setup
  bigint last_count_;
  std::string heat_id_, insert_id_;  // hold_up, inserted (empty: not given)
  class FixHeatShells *heat_;
  class Fix *insert_;
};

}  // namespace LAMMPS_NS

#endif
