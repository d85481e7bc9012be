// fix ID group check/natoms N [expect M]
//
// Stops the run with an error as soon as the number of atoms in the group
// differs from the expected count (lost through a wall, out of the box, ...).
// A silent loss would make every bed average meaningless.
#ifndef LMP_FIX_CHECK_NATOMS_H
#define LMP_FIX_CHECK_NATOMS_H

#include "fix.h"

namespace LAMMPS_NS {

class FixCheckNatoms : public Fix {
 public:
  FixCheckNatoms(class LAMMPS *, int, char **);
  int setmask();
  void setup(int);
  void end_of_step();
  double compute_scalar();

 private:
  bigint count_group() const;
  void check(const char *when);

  bigint expected_;   // -1: take the count at the first setup
  bigint last_count_;
};

}  // namespace LAMMPS_NS

#endif
