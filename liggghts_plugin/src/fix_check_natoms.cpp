#include "fix_check_natoms.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "atom.h"
#include "error.h"
#include "force.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixCheckNatoms::FixCheckNatoms(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), expected_(-1), last_count_(0) {
  if (narg < 4)
    error->fix_error(FLERR, this,
                     "expected 'check/natoms N [expect M]' with N = check "
                     "interval in steps");
  nevery = force->inumeric(FLERR, arg[3]);
  if (nevery < 1) {
    char msg[200];
    std::snprintf(msg, sizeof(msg),
                  "interval N must be >= 1 step, got '%s'", arg[3]);
    error->fix_error(FLERR, this, msg);
  }
  int iarg = 4;
  while (iarg < narg) {
    if (std::strcmp(arg[iarg], "expect") == 0) {
      if (iarg + 2 > narg)
        error->fix_error(FLERR, this, "keyword 'expect' needs a value (atom count >= 0)");
      expected_ = force->inumeric(FLERR, arg[iarg + 1]);
      if (expected_ < 0) {
        char msg[200];
        std::snprintf(msg, sizeof(msg),
                      "keyword 'expect' must be an atom count >= 0, got '%s'",
                      arg[iarg + 1]);
        error->fix_error(FLERR, this, msg);
      }
      iarg += 2;
    } else {
      char msg[200];
      std::snprintf(msg, sizeof(msg), "unknown keyword '%s' (accepted: expect)",
                    arg[iarg]);
      error->fix_error(FLERR, this, msg);
    }
  }
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
}

int FixCheckNatoms::setmask() { return END_OF_STEP; }

bigint FixCheckNatoms::count_group() const {
  bigint local = 0;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) local++;
  bigint total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  return total;
}

void FixCheckNatoms::check(const char *when) {
  last_count_ = count_group();
  if (expected_ < 0) expected_ = last_count_;
  if (last_count_ != expected_) {
    char msg[300];
    std::snprintf(msg, sizeof(msg),
                  "%s step " BIGINT_FORMAT ": group holds " BIGINT_FORMAT
                  " atoms, expected " BIGINT_FORMAT " (atoms were lost or added)",
                  when, update->ntimestep, last_count_, expected_);
    error->fix_error(FLERR, this, msg);
  }
}

void FixCheckNatoms::setup(int) { check("at setup,"); }

void FixCheckNatoms::end_of_step() { check("at"); }

double FixCheckNatoms::compute_scalar() { return static_cast<double>(last_count_); }
